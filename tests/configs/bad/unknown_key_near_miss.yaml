# expect: unknown_key_near_miss.yaml:4:3: | ilc.lamda: unknown key (did you mean 'lambda'?) | allowed keys in ilc: iterations, Wu, lambda, weighting, scale_weights, solver
ilc:
  Wu: 0.1
  lamda: 1

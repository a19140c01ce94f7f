# expect: unknown_key_in_case.yaml:4:26: | cases[1].Wuu: unknown key (did you mean 'Wu'?) | allowed keys in a case: name, Wu, lambda, weighting, scale_weights, solver
cases:
  - {name: a, Wu: 1}
  - {name: b, lambda: 1, Wuu: 2}

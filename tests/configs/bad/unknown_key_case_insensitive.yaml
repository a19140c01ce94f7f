# expect: unknown_key_case_insensitive.yaml:3:1: | Sampling: unknown key (did you mean 'sampling'?) | allowed keys in the top level: plant, controller, sampling
plant: {}
Sampling: {Ts: 1.0e-3}

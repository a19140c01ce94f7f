# expect: n_too_small.yaml:3:6: | sampling.N: 1: must be >= 2
sampling:
  N: 1

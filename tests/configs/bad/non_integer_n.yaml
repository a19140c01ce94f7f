# expect: non_integer_n.yaml:3:6: | sampling.N: 1e3: expected an integer
sampling:
  N: 1e3

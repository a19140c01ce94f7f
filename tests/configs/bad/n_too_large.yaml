# expect: n_too_large.yaml:2:15: | sampling.N: 10000001: too large; must be <= 10000000
sampling: {N: 10000001}

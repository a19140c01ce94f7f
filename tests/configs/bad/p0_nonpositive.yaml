# expect: p0_nonpositive.yaml:3:16: | estimator.P0[1]: 0: must be > 0
estimator:
  P0: [1.0e-4, 0, 1.0e-4, 1.0e-4]

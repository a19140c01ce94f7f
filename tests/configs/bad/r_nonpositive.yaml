# expect: r_nonpositive.yaml:3:7: | estimator.R[0]: -1.0e-4: must be > 0
estimator:
  R: [-1.0e-4, 1.0e-4]

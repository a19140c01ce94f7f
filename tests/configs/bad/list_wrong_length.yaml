# expect: list_wrong_length.yaml:3:7: | estimator.P0: [list of 3]: expected a list of 4 numbers, got 3
estimator:
  P0: [1.0e-4, 1.0e-4, 1.0e-4]

# expect: wrong_type_scalar_for_list.yaml:3:6: | estimator.R: 1.0e-4: expected a list of 2 numbers, got a scalar
estimator:
  R: 1.0e-4

# expect: null_list_item.yaml:3:15: | estimator.R[1]: null: a value is required (a number)
estimator:
  R: [1.0e-4, null]

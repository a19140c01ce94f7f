# expect: wu_lambda_zero_ilc.yaml:4:11: | ilc: Wu = 0, lambda = 0: Wu + lambda must be > 0
ilc:
  Wu: 0
  lambda: 0

# expect: wu_lambda_zero_inherited.yaml:5:19: | cases[0]: Wu = 0, lambda = 0: Wu + lambda must be > 0 | lambda is inherited from ilc
ilc:
  lambda: 0
cases:
  - {name: a, Wu: 0}

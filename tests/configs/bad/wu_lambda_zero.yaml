# expect: wu_lambda_zero.yaml:6:13: | cases[1]: Wu = 0, lambda = 0: Wu + lambda must be > 0
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - name: Test 2
    Wu: 0
    lambda: 0

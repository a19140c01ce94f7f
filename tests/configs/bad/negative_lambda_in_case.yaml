# expect: negative_lambda_in_case.yaml:4:37: | cases[1].lambda: -1: must be >= 0
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.1, lambda: -1}

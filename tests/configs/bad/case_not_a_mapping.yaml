# expect: case_not_a_mapping.yaml:4:5: | cases[1]: Test 2: expected a mapping with keys name, Wu, lambda, weighting, scale_weights, solver, got a scalar
cases:
  - {name: Test 1}
  - Test 2

# expect: unclosed_bracket.yaml:4:4: | YAML syntax error | did not find expected ',' or ']' | flow sequence at line 3, column 6
estimator:
  R: [1.0e-4, 1.0e-4
ilc: {}

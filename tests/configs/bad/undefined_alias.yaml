# expect: undefined_alias.yaml:3:6: | undefined alias '*r'
estimator:
  R: *r

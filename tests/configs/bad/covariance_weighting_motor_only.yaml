# expect: covariance_weighting_motor_only.yaml:8:26: | cases[1].weighting: covariance: estimator.type motor_only gives no covariance to weight with; use weighting: identity
estimator:
  type: motor_only
ilc:
  weighting: identity
cases:
  - {name: a}
  - {name: b, weighting: covariance}

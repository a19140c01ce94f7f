# expect: covariance_weighting_oracle.yaml:4:9: | ilc.weighting: covariance: estimator.type oracle gives no covariance to weight with; use weighting: identity (covariance is the default weighting)
# weighting is not given: covariance, the default, is inherited
estimator:
  type: oracle
cases:
  - {name: a, Wu: 0.1}

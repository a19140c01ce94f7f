# expect: covariance_weighting_none.yaml:10:14: | ilc.weighting: covariance: estimator.type none gives no covariance to weight with; use weighting: identity
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {type: none}
ilc:
  weighting: covariance

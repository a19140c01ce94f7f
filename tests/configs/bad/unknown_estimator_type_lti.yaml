# expect: unknown_estimator_type_lti.yaml:8:19: | estimator.type: ukf: unknown value (did you mean 'kf'?); allowed values: kf, stationary_kf, none (for plant.type lti)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {type: ukf, R: 1.0e-2}

# expect: unknown_estimator_type_lti.yaml:8:19: | estimator.type: ukff: unknown value (did you mean 'ukf'?); allowed values: kf, stationary_kf, none, ukf, pf (for plant.type lti)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {type: ukff, R: 1.0e-2}

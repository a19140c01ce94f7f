# expect: joint_estimator_on_lti.yaml:8:19: | estimator.type: ekf: an estimator of plant.type flexible_joint; allowed values for plant.type lti: kf, stationary_kf, none, ukf, pf
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {type: ekf, R: 1.0e-2}

# expect: lti_estimator_on_joint.yaml:3:9: | estimator.type: kf: an estimator of plant.type lti; allowed values for plant.type flexible_joint: ekf, oracle, motor_only, ukf, pf
estimator:
  type: kf

# expect: unknown_estimator_type.yaml:2:19: | estimator.type: ukff: unknown value (did you mean 'ukf'?); allowed values: ekf, oracle, motor_only, ukf, pf
estimator: {type: ukff}

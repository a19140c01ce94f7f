# expect: unknown_estimator_type.yaml:2:19: | estimator.type: ukf: unknown value (did you mean 'ekf'?); allowed values: ekf
estimator: {type: ukf}

# expect: smoother_oracle.yaml:6:13: | estimator.smoother: rts: estimator.type oracle | smoother_oracle.yaml:5) has no smoother; estimator.smoother rts needs estimator.type ekf
# the smoother runs over a filter's history: the true state has none
estimator:
  # the estimator line is named in the message
  type: oracle
  smoother: rts
ilc: {weighting: identity}

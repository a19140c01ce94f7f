# expect: smoother_case_ukf.yaml:7:48: | cases[0].estimator.smoother: rts: cases[0].estimator.type ukf | has no smoother; cases[0].estimator.smoother rts needs cases[0].estimator.type ekf
# a case's own estimator with a smoother it does not have
plant: {type: flexible_joint}
estimator: {type: ekf}
ilc: {iterations: 1}
cases:
  - {name: u, estimator: {type: ukf, smoother: rts}}

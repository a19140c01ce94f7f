# expect: smoother_none.yaml:11:13: | estimator.smoother: rts: estimator.type none | has no smoother; estimator.smoother rts needs estimator.type kf
# z measured directly: there is no estimate to smooth
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cz: [[0.0, 1.0]]
estimator:
  type: none
  # with none, smoother is still a key of estimator: the rule names both keys
  smoother: rts
ilc: {weighting: identity}

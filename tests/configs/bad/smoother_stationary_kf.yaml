# expect: smoother_stationary_kf.yaml:11:44: | estimator.smoother: rts: estimator.type stationary_kf | has no smoother; estimator.smoother rts needs estimator.type kf
# the stationary filter keeps no time-varying history to smooth (use kf, whose P(t|t) converges to it)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  process_noise_cov: [1.0e-3, 1.0e-3]
  measurement_noise_cov: [1.0e-2]
estimator: {type: stationary_kf, smoother: rts}

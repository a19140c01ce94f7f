# expect: lti_r_inherited_not_pd.yaml:9:19: | estimator.R: [[0]]: not given, so R is plant.measurement_noise_cov, which is not positive definite; estimator.type stationary_kf needs R positive definite: estimator.R must be given when the plant's measurement noise is zero (or singular)
# The plant has no measurement noise (the default) and estimator.R is not given.
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {type: stationary_kf}

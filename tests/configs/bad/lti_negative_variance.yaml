# expect: lti_negative_variance.yaml:8:31: | plant.process_noise_cov[1]: -1.0e-4: must be >= 0
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  process_noise_cov: [1.0e-4, -1.0e-4]
estimator: {R: 1.0e-2}

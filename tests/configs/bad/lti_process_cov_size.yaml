# expect: lti_process_cov_size.yaml:9:22: | plant.process_noise_cov: [[1, 0], [0, 1]]: is 2 x 2; G is 2 x 1, so process_noise_cov must be nw x nw = 1 x 1 (or its diagonal, a list of 1 number)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  G: [[1], [0]]
  process_noise_cov: [[1, 0], [0, 1]]
estimator: {R: 1.0e-2}

# expect: lti_cov_not_symmetric.yaml:8:22: | plant.process_noise_cov: [[1.0e-4, 1.0e-5], [2.0e-5, 1.0e-4]]: not symmetric: [0][1] = 1e-05 but [1][0] = 2e-05 (must be symmetric to within 1e-12 of its largest entry)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  process_noise_cov: [[1.0e-4, 1.0e-5], [2.0e-5, 1.0e-4]]
estimator: {R: 1.0e-2}

# expect: lti_cov_not_psd.yaml:8:22: | plant.process_noise_cov: [[1, 2], [2, 1]]: not positive semidefinite: its smallest eigenvalue is -1
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  process_noise_cov: [[1, 2], [2, 1]]
estimator: {R: 1.0e-2}

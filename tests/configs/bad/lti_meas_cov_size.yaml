# expect: lti_meas_cov_size.yaml:8:26: | plant.measurement_noise_cov: [1.0e-2, 1.0e-2]: is a diagonal of 2 entries; Cy is 1 x 2, so measurement_noise_cov must be ny x ny = 1 x 1 (or its diagonal, a list of 1 number)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  measurement_noise_cov: [1.0e-2, 1.0e-2]

# expect: lti_g_rows_mismatch.yaml:8:6: | plant.G: [[1], [0], [0]]: has 3 rows; A is 2 x 2, so G must have nx = 2 rows
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  G: [[1], [0], [0]]
estimator: {R: 1.0e-2}

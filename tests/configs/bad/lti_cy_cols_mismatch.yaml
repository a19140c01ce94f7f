# expect: lti_cy_cols_mismatch.yaml:6:7: | plant.Cy: [[1.0, 0.0, 0.0]]: has 3 columns; A is 2 x 2, so Cy must have nx = 2 columns
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

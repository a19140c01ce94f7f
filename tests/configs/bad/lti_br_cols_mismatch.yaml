# expect: lti_br_cols_mismatch.yaml:8:7: | plant.Br: [[0, 0], [0, 0]]: has 2 columns; Cz is 1 x 2, so Br must have nz = 1 column
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  Br: [[0, 0], [0, 0]]
estimator: {R: 1.0e-2}

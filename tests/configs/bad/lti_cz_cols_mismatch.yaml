# expect: lti_cz_cols_mismatch.yaml:7:7: | plant.Cz: [[1.0]]: has 1 column; A is 2 x 2, so Cz must have nx = 2 columns
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[1.0]]
estimator: {R: 1.0e-2}

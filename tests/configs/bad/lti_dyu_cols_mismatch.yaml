# expect: lti_dyu_cols_mismatch.yaml:8:8: | plant.Dyu: [[0, 0]]: has 2 columns; Bu is 2 x 1, so Dyu must have nu = 1 column
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  Dyu: [[0, 0]]
estimator: {R: 1.0e-2}

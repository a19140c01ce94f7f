# expect: lti_bu_rows_mismatch.yaml:5:7: | plant.Bu: [[0], [1], [2]]: has 3 rows; A is 2 x 2, so Bu must have nx = 2 rows
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0], [1], [2]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

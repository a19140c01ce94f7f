# expect: lti_ragged_row.yaml:6:7: | plant.A[1]: [-0.2]: has 1 entry, but row 0 has 2; every row of a matrix has the same length
plant:
  type: lti
  A:
    - [0.9, 0.2]
    - [-0.2]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

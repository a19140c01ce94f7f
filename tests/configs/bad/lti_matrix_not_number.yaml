# expect: lti_matrix_not_number.yaml:4:26: | plant.A[1][1]: a: expected a number
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, a]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

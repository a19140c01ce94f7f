# expect: lti_matrix_nan.yaml:4:13: | plant.A[0][1]: .nan: not a finite number; NaN and infinity are not allowed
plant:
  type: lti
  A: [[0.9, .nan], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

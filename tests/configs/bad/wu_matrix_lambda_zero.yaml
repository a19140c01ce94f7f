# expect: wu_matrix_lambda_zero.yaml:11:11: | ilc: Wu = [[1, 0], [0, 0]], lambda = 0: lambda must be > 0 or Wu positive definite (this Wu is only positive semidefinite)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0, 1.0], [0.1, 0.0]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
ilc:
  Wu: [[1, 0], [0, 0]]
  lambda: 0

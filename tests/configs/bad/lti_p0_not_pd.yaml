# expect: lti_p0_not_pd.yaml:10:7: | estimator.P0: [[1, 2], [2, 1]]: not positive definite (its leading 2 x 2 block is not; Cholesky fails there)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator:
  R: 1.0e-2
  P0: [[1, 2], [2, 1]]

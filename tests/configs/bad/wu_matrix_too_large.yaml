# expect: wu_matrix_too_large.yaml:10:7: | ilc.Wu: [1, 1, 1, 1, 1, 1, 1, 1, 1]: a matrix Wu needs nu <= 8, but nu = 9 (plant.Bu is 1 x 9); give a number (a multiple of the identity)
plant:
  type: lti
  A: [[0.9]]
  Bu: [[1, 1, 1, 1, 1, 1, 1, 1, 1]]
  Cy: [[1.0]]
  Cz: [[1.0]]
estimator: {R: 1.0e-2}
ilc:
  Wu: [1, 1, 1, 1, 1, 1, 1, 1, 1]

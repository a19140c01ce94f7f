# expect: wu_matrix_wrong_size.yaml:11:9: | cases[0].Wu: [[1, 0], [0, 1]]: is 2 x 2; plant.Bu is 2 x 1, so Wu must be a number or nu x nu = 1 x 1 (or its diagonal, a list of 1 number)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
cases:
  - name: a
    Wu: [[1, 0], [0, 1]]

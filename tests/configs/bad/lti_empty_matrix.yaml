# expect: lti_empty_matrix.yaml:5:7: | plant.Bu: [list of 0]: empty matrix; expected a matrix: a list of rows, each a list of numbers, e.g. [[1, 0], [0, 1]] (each dimension 1..64)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: []
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

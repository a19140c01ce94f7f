# expect: lti_matrix_flat_list.yaml:7:7: | plant.Cz: [0.0, 1.0]: expected a matrix (a list of rows), got a flat list; write [[a, b]] for a row or [[a], [b]] for a column
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [0.0, 1.0]
estimator: {R: 1.0e-2}

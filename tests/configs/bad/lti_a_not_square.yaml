# expect: lti_a_not_square.yaml:4:6: | plant.A: [[0.9, 0.2, 0], [-0.2, 0.9, 0]]: is 2 x 3; A must be square (nx x nx)
plant:
  type: lti
  A: [[0.9, 0.2, 0], [-0.2, 0.9, 0]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

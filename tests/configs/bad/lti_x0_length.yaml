# expect: lti_x0_length.yaml:8:7: | plant.x0: [0, 0, 0]: has 3 entries; A is 2 x 2, so x0 must have nx = 2 entries
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  x0: [0, 0, 0]
estimator: {R: 1.0e-2}

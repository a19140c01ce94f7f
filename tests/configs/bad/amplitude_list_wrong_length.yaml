# expect: amplitude_list_wrong_length.yaml:10:14: | reference.amplitude: [0.5, 0.25]: has 2 entries; plant.Cz is 1 x 2, so amplitude must be a number or a list of nz = 1 numbers
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
reference:
  amplitude: [0.5, 0.25]

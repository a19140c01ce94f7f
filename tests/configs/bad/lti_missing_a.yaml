# expect: lti_missing_a.yaml:3:3: | plant.A: required for plant.type lti (the nx x nx state matrix)
plant:
  type: lti
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

# expect: lti_missing_cy.yaml:3:3: | plant.Cy: required for plant.type lti (the ny x nx matrix of the measured output y; only estimator.type none works without it)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}

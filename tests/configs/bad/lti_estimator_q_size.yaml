# expect: lti_estimator_q_size.yaml:10:6: | estimator.Q: [1, 1, 1]: is a diagonal of 3 entries; plant.G is omitted (the identity, nw = nx = 2), so estimator.Q must be nw x nw = 2 x 2 (or its diagonal, a list of 2 numbers)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator:
  R: 1.0e-2
  Q: [1, 1, 1]

# expect: lti_p0_size.yaml:10:7: | estimator.P0: [[1]]: is 1 x 1; plant.A is 2 x 2, so estimator.P0 must be nx x nx = 2 x 2 (or its diagonal, a list of 2 numbers)
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator:
  R: 1.0e-2
  P0: [[1]]

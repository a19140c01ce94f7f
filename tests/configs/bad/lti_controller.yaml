# expect: lti_controller.yaml:10:3: | controller: {mapping}: not used with plant.type lti: the system S includes any controller (write the closed loop in plant.A, Bu, ...); leave the section out
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
estimator: {R: 1.0e-2}
controller:
  kp: 1

# expect: joint_key_under_lti.yaml:8:3: | plant.Jm: unknown key for plant.type lti; allowed keys: type, A, Bu, Br, G, Cy, Dyu, Dyr, Cz, Dzu, Dzr, process_noise_cov, measurement_noise_cov, x0; Jm is a key of plant.type flexible_joint
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  Jm: 5.0e-3
estimator: {R: 1.0e-2}

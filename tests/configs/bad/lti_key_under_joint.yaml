# expect: lti_key_under_joint.yaml:4:3: | plant.A: unknown key; allowed keys in plant: type, Jm, Ja, k1, k3, d, fv, fc, mu_k, alpha, beta, arm_length, gear_ratio, process_noise_var, measurement_noise_var, x0; A is a key of plant.type lti
plant:
  Jm: 5.0e-3
  A: [[1]]

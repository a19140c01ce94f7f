# expect: model_unknown_key_joint.yaml:4:3: | model.process_noise_var: unknown key for plant.type flexible_joint; allowed keys: Jm, Ja, k1, k3, d, fv, fc, mu_k, alpha, beta, arm_length, gear_ratio; process_noise_var is a key of plant only (the model is the system the estimator and the ILC assume; their noise is estimator.Q and estimator.R)
model:
  Ja: 0.063
  process_noise_var: 1.0e-6

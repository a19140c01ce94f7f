# expect: negative_variance.yaml:3:22: | plant.process_noise_var: -1.0e-6: must be >= 0
plant:
  process_noise_var: -1.0e-6

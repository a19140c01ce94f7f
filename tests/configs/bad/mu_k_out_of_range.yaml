# expect: mu_k_out_of_range.yaml:3:9: | plant.mu_k: 1.5: must be in [0, 1]
plant:
  mu_k: 1.5

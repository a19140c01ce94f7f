# expect: negative_list_item.yaml:3:35: | plant.measurement_noise_var[1]: -1.0e-4: must be >= 0
plant:
  measurement_noise_var: [1.0e-4, -1.0e-4]

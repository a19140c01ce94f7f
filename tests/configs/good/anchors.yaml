# Anchors and aliases are expanded (merge keys `<<` are not supported).
estimator:
  R: &noise [2.0e-4, 2.0e-4]
plant:
  measurement_noise_var: *noise
cases:
  - {name: &first Test A, Wu: 0.2}
  - {name: Test B, lambda: 0.5}
output:
  csv: *first

# configs/paper.yaml with the flexible joint as a plugin (examples/plugins/flexible_joint.c):
# the same numbers as the built-in joint (ctest plugin_equals_builtin compares the CSVs).
# The library is the one CMake builds in build/; the path is relative to this file's folder
# (give another with --set plant.library=PATH).
plant:
  type: plugin
  library: ../../build/examples/plugins/libflexible_joint.so
  process_noise_cov: 1.0e-6
  measurement_noise_cov: [1.0e-4, 1.0e-4]
controller:
  Cy: [[1, 0]]          # the motor encoder
  Kp: 1.0               # Nm/rad: the paper's P controller
  injection: reference  # tau = Kp (r + u - qm)
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator:
  type: ekf
  Q: 1.0e-6
  R: [1.0e-4, 1.0e-4]
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc:
  iterations: 100
  weighting: covariance
  scale_weights: true
  solver: riccati
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.01, lambda: 1}
  - {name: Test 3, Wu: 1, lambda: 1}
  - {name: Test 4, Wu: 0.1, lambda: 0.1}
  - {name: Test 5, Wu: 0.1, lambda: 10}
output:
  csv: results/plugin_flexible_joint.csv

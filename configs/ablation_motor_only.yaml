# Ablation: no accelerometer and no estimator (estimator.type: motor_only) — the ILC takes the
# measured motor angle for the arm angle, as a controller with only the motor encoder does. T
# is the map u -> qm of the P-controlled joint (linearised along the true trajectory); weighting
# is identity. The motor angle is learned, the arm angle follows through the flexible gear.
plant:
  type: flexible_joint
  process_noise_var: 1.0e-6
  measurement_noise_var: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: motor_only}
ilc: {iterations: 100, weighting: identity, solver: riccati}
montecarlo: {runs: 100, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: Test 2, Wu: 0.01, lambda: 1}
  - {name: Test 3, Wu: 1, lambda: 1}
  - {name: Test 4, Wu: 0.1, lambda: 0.1}
  - {name: Test 5, Wu: 0.1, lambda: 10}
output: {csv: results/ablation_motor_only.csv}

# A two-link flexible-joint arm in a vertical plane (examples/plugins/two_link_flexible.c):
# both axes follow a smooth reference of the link angles under PD control of the motor angles
# (referred to the link side: Cy = diag(1/r1, 1/r2)), the ILC signal added to the reference;
# the EKF estimates all 8 states from the motor encoders and the 2-D tool accelerometer.
plant:
  type: plugin
  library: ../../build/examples/plugins/libtwo_link_flexible.so
  process_noise_cov: [1.0e-6, 1.0e-6]
  # encoders: 1e-4 rad (motor side) standard deviation; accelerometer: 0.01 m/s^2
  measurement_noise_cov: [1.0e-8, 1.0e-8, 1.0e-4, 1.0e-4]
controller:
  Cy: [[0.2, 0, 0, 0], [0, 0.2, 0, 0]]
  Kp: [[20, 0], [0, 20]]     # Nm per rad of link angle
  Kd: [[1, 0], [0, 1]]       # Nm s/rad
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: [0.3, 0.2], fir_length: 100, fir_passes: 4}
estimator:
  type: ekf
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc: {iterations: 50, weighting: covariance, solver: riccati}
montecarlo: {runs: 20, seed: 1}
cases:
  - {name: Wu 0.1 lambda 1, Wu: 0.1, lambda: 1}
  - {name: Wu 0.01 lambda 1, Wu: 0.01, lambda: 1}
  - {name: Wu 0.1 lambda 10, Wu: 0.1, lambda: 10}
output: {csv: results/two_link.csv}

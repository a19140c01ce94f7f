# The minimal plugin (examples/plugins/pendulum.c: no Jacobians, eilc's central differences)
# under PD control of the measured angle, the ILC signal added to the reference, with the EKF.
plant:
  type: plugin
  library: ../../build/examples/plugins/libpendulum.so
  params: {m: 1.0, l: 0.5, b: 0.05}
  process_noise_cov: 1.0e-6
  measurement_noise_cov: 1.0e-6
controller:
  Cy: 1
  Kp: 5.0     # Nm/rad
  Kd: 0.5     # Nm s/rad
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.5, fir_length: 100, fir_passes: 4}
estimator: {type: ekf, P0: [1.0e-4, 1.0e-4]}
ilc: {iterations: 20, Wu: 0.01, lambda: 1, solver: riccati}
montecarlo: {runs: 4, seed: 1}
output: {csv: results/pendulum.csv}

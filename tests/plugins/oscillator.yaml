# The test plugin (tests/plugins/oscillator.c) under P control, for tests/plugins/plugins.sh,
# which names the variant's library with --set plant.library=... or a copy of this file.
plant:
  type: plugin
  library: ../../build/tests/plugins/liboscillator_good.so
  process_noise_cov: 1.0e-6
  measurement_noise_cov: 1.0e-6
controller: {Cy: 1, Kp: 10, Kd: 1}
sampling: {Ts: 1.0e-3, N: 300}
reference: {amplitude: 0.25, fir_length: 50, fir_passes: 2}
estimator: {type: ekf, P0: [1.0e-4, 1.0e-4]}
ilc: {iterations: 3, Wu: 0.01, lambda: 1}
montecarlo: {runs: 2, seed: 1}

# A two-input two-output coupled system: two carts (1 kg each) joined by a spring (k12 = 2 N/m),
# each held by its own P position controller (Kp = 4 N/m, damping 0.5 N s/m), explicit Euler
# with Ts = 10 ms; x = (q1, q2, q1', q2'), u and r enter at both carts' controllers, y = both
# positions with noise, z = both positions. The reference moves the carts in opposite
# directions, so the coupling must be learned. Case "matrix Wu" uses a full input weight (a cost
# on the carts' inputs moving together); "identity We" weighs cart 2's error four times more.
plant:
  type: lti
  A: [[1.0, 0.0, 0.01, 0.0],
      [0.0, 1.0, 0.0, 0.01],
      [-0.06, 0.02, 0.995, 0.0],
      [0.02, -0.06, 0.0, 0.995]]
  Bu: [[0.0, 0.0], [0.0, 0.0], [0.04, 0.0], [0.0, 0.04]]
  Br: [[0.0, 0.0], [0.0, 0.0], [0.04, 0.0], [0.0, 0.04]]
  Cy: [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
  Cz: [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
  process_noise_cov: [1.0e-8, 1.0e-8, 1.0e-6, 1.0e-6]
  measurement_noise_cov: [1.0e-4, 1.0e-4]
sampling: {Ts: 0.01, N: 600}
reference: {amplitude: [1.0, -0.5], fir_length: 50, fir_passes: 4}
estimator:
  type: kf
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc: {iterations: 30, weighting: covariance, scale_weights: true, Wu: 0.01, lambda: 0.1}
montecarlo: {runs: 20, seed: 1}
cases:
  - {name: covariance}
  - {name: identity We, weighting: identity, We: [[1.0, 0.0], [0.0, 4.0]]}
  - {name: matrix Wu, Wu: [[0.02, 0.01], [0.01, 0.02]]}
output: {csv: results/mimo_coupled.csv}

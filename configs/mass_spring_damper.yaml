# A second-order mass-spring-damper under a P position controller (SISO), the simplest plant
# of the paper's Section 4: m q'' + c q' + k q = F, F = Kp (r + u - q), m = 1 kg, c = 0.5 N s/m,
# k = 1 N/m, Kp = 4 N/m, explicit Euler with Ts = 10 ms; x = (q, q'). The position is measured
# with noise (sd 1 cm) and is also the controlled output z, so the Kalman filter's job is to
# smooth it; weighting: covariance weights each sample by the filter's confidence.
#   A = [1, Ts; -Ts (k+Kp)/m, 1 - Ts c/m],  Bu = Br = [0; Ts Kp/m],  Cy = Cz = [1 0]
plant:
  type: lti
  A: [[1.0, 0.01], [-0.05, 0.995]]
  Bu: [[0.0], [0.04]]
  Br: [[0.0], [0.04]]
  Cy: [[1.0, 0.0]]
  Cz: [[1.0, 0.0]]
  process_noise_cov: [1.0e-8, 1.0e-6]
  measurement_noise_cov: [[1.0e-4]]
sampling: {Ts: 0.01, N: 600}
reference: {amplitude: 1.0, fir_length: 50, fir_passes: 4}
estimator:
  type: kf
  P0: [1.0e-4, 1.0e-4]
ilc: {iterations: 30, weighting: covariance, scale_weights: true}
montecarlo: {runs: 20, seed: 1}
cases:
  - {name: kf, Wu: 0.01, lambda: 0.1}
  - {name: kf identity, Wu: 0.01, lambda: 0.1, weighting: identity}
output: {csv: results/mass_spring_damper.csv}

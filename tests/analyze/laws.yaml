# eilc analyze on the learning laws (tests/analyze/check_laws.py): a second-order SISO LTI plant
# with a Kalman filter and no noise (the filter's estimate is the state: the ILC sees the true
# error), identity weights so the weights do not depend on the filter, five laws.
plant:
  type: lti
  A: [[0.9, 0.2], [-0.2, 0.9]]
  Bu: [[0.0], [0.1]]
  Cy: [[1.0, 0.0]]
  Cz: [[0.0, 1.0]]
  process_noise_cov: [0.0, 0.0]
  measurement_noise_cov: [[1.0e-4]]
sampling: {N: 80, Ts: 0.01}
reference: {amplitude: 0.5, fir_length: 10, fir_passes: 4}
estimator:
  type: kf
  Q: [1.0e-6, 1.0e-6]
  R: [[1.0e-4]]
ilc: {iterations: 3, weighting: identity, We: 2.0}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: normopt, Wu: 0.05, lambda: 0.5}
  - {name: normoptQ, Wu: 0.05, lambda: 0.5, q_filter: {cutoff: 8}}
  - {name: pd, law: pd, kp: 3.0, kd: 1.0, lead: 1}
  - {name: pdQ, law: pd, kp: 3.0, lead: 1, q_filter: {cutoff: 6}}
  - {name: gr, law: gradient, beta: 0.5, solver: riccati}
  - {name: grl, law: gradient, beta: 0.5, solver: lifted}
  - {name: grbig, law: gradient, beta: 4.0, solver: riccati}

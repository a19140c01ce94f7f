# Estimation-based norm-optimal ILC against the classic laws on the paper's joint and noise
# (docs/laws.md): Table 1's Test 1 with the covariance weights of Section 6 and with identity
# weights, PD-type ILC without and with a zero-phase Q filter, gradient ILC with either weight,
# all on the same plant noise (seed 1), each tuned as a practitioner tunes it:
#   pd: the lead d cancels the plant's phase lag in the reference's band: the frequency view of
#       the joint's LTI version (eilc analyze configs/joint_lti.yaml --frequency) gives
#       arg G = -100 degrees at 1 Hz, i.e. d = 1.74 rad / (2 pi rad/s x 1 ms) = 277 samples:
#       d = 250; kp the largest of 0.5, 1, 2 with which the runs stay inside the joint's stable
#       region (kp = 2 leaves it by iteration 5 even with the filter); the Q filter's cutoff,
#       5 Hz, the highest of 2, 3, 5, 8, 12, 20 Hz with which, for kp = 1, conv < 1 at every
#       frequency (max 0.81) and a model error of 120 % is tolerated everywhere (delta_max >=
#       1.2; 8 Hz tolerates 107 %, 12 Hz only 81 %). Without the filter conv > 1 between 20 and
#       70 rad/s: kp = 1 leaves the stable region at iteration 98, kp = 0.5 is the largest of
#       the three that finishes.
#   gradient: beta = 1 / lambda_max(T'WT) of the noise-free trial, printed by eilc analyze
#       (200.4 with the covariance weights, 2.649 with identity weights): the steepest step
#       that still contracts every direction.
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator: {type: ekf}
ilc: {iterations: 100, weighting: covariance, scale_weights: true, solver: riccati}
montecarlo: {runs: 20, seed: 1}
cases:
  - {name: norm_optimal, Wu: 0.1, lambda: 1}
  - {name: norm_optimal identity, Wu: 0.1, lambda: 1, weighting: identity}
  - {name: pd, law: pd, kp: 0.5, lead: 250}
  - {name: pd + Q, law: pd, kp: 1, lead: 250, q_filter: {cutoff: 5}}
  - {name: gradient, law: gradient, beta: 0.005}
  - {name: gradient identity, law: gradient, beta: 0.378, weighting: identity}
output: {csv: results/laws.csv}

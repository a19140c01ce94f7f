# The learning laws of docs/definition.md §13 on the flexible joint: noise-free plant, EKF with an
# initial error (as joint_deterministic.yaml), N = 300, 5 iterations. The ilc section's law is the
# default, norm_optimal (`--set ilc.solver=...` picks the gradient cases' solver too); cases:
#   gradient              beta = 0.2, covariance weights scaled (the W of the norm-optimal update)
#   gradient_identity_q   identity weights We = 2 and a Q filter of 40 Hz
#   pd                    PD-type, lead 3 (the joint's relative degree), kd = 2: e(N) = 0 makes the
#                         derivative term jump at t = N - 3 (the rule "e = 0 outside the trial")
#   pd_q                  the same with a Q filter of 25 Hz
#   pd_d0                 lead 0 (e(t - 1) at t = 0 is 0)
#   norm_optimal_q        the norm-optimal update (33) with ilc's Wu and lambda (Test 1), followed
#                         by a Q filter of 25 Hz
# ref_joint_laws.csv was written by eilc_ref.py.
plant: {type: flexible_joint, process_noise_var: 0, measurement_noise_var: [0, 0]}
sampling: {N: 300}
estimator: {x0: [0.005, 0.0, -0.01, 0.0]}
ilc: {iterations: 5, Wu: 0.1, lambda: 1}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: gradient, law: gradient, beta: 0.2}
  - {name: gradient_identity_q, law: gradient, beta: 5, weighting: identity, We: 2, q_filter: {cutoff: 40}}
  - {name: pd, law: pd, kp: 0.6, kd: 2, lead: 3}
  - {name: pd_q, law: pd, kp: 0.6, kd: 2, lead: 3, q_filter: {cutoff: 25}}
  - {name: pd_d0, law: pd, kp: 0.3, kd: 1, lead: 0}
  - {name: norm_optimal_q, q_filter: {cutoff: 25}}
output: {csv: ref_joint_laws.csv}

# Issue 11: the particle filter on the flexible joint, deterministic plant (no noise): the PF's
# own draws come from eilc's stream of (seed, run, iteration, tag 1), which ref_pf.py ports, so
# the run is reproducible row by row. ref_joint_pf.csv was written by eilc_ref.py. 64 particles,
# systematic resampling below ESS 0.5 Np; N = 200, 4 iterations.
plant:
  type: flexible_joint
  process_noise_var: 0
  measurement_noise_var: [0, 0]
sampling: {N: 200}
estimator:
  type: pf
  x0: [0.005, 0.0, -0.01, 0.0]
  particles: 64
ilc: {iterations: 4, solver: lifted}
montecarlo: {runs: 1, seed: 3}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}
  - {name: identity, Wu: 0.1, lambda: 1, weighting: identity}
output: {csv: ref_joint_pf.csv}

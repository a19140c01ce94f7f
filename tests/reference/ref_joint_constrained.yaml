# The constrained update of docs/definition.md §14 on the flexible joint: noise-free plant, EKF with
# an initial error (as joint_deterministic.yaml), Test 1's Wu = 0.1 and lambda = 1, N = 300,
# 5 iterations. The unconstrained update's input peaks at 0.58 (iteration 1) and 0.51 (later), its
# rate at 0.023 per sample, and its predicted output passes 0.2 before the trial ends. Cases:
#   u_bounds   0 <= u <= 0.45 (the upper bound active in iterations 0, 3, 4; the lower in none)
#   rate       |u(t) - u(t-1)| <= 10 Ts (du_max = 10 rad/s), active in iterations 0, 1, 4
#   output     -0.01 <= z_hat + T du <= 0.2 (the upper bound active at the trial's end)
#   all        all three kinds at once, each active in some iteration
# ref_joint_constrained.csv was written by eilc_ref.py with Clarabel (tolerances 1e-12); the
# bounds active in each iteration are printed by eilc_ref.py (`eilc_ref qp:` lines) and checked by
# check_constrained.sh.
plant: {type: flexible_joint, process_noise_var: 0, measurement_noise_var: [0, 0]}
sampling: {N: 300}
estimator: {x0: [0.005, 0.0, -0.01, 0.0]}
ilc: {iterations: 5, Wu: 0.1, lambda: 1}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: u_bounds, constraints: {u_min: 0, u_max: 0.45}}
  - {name: rate, constraints: {du_max: 10}}
  - {name: output, constraints: {z_min: -0.01, z_max: 0.2}}
  - {name: all, constraints: {u_min: 0, u_max: 0.47, du_max: 11, z_max: 0.21}}
output: {csv: ref_joint_constrained.csv}

# The flexible joint of docs/definition.md §1 (the paper's defaults), one case, a shorter trial: the
# configuration of the offline-loop test (loop.sh) and of tools/hardware_loop.sh.
plant:
  type: flexible_joint
sampling: {Ts: 1.0e-3, N: 1000}
estimator:
  type: ekf
ilc: {iterations: 3}
montecarlo: {runs: 2, seed: 1}
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}

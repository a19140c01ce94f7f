# The model eilc step learns with on tools/examples/machine.py (tools/hardware_loop.sh): the
# flexible joint of docs/definition.md §1 with its default parameters (the machine's are a little
# off), the EKF with the default covariances, Test 1 of the paper (Wu = 0.1, lambda = 1).
plant:
  type: flexible_joint
sampling: {Ts: 1.0e-3, N: 1000}
estimator:
  type: ekf
cases:
  - {name: Test 1, Wu: 0.1, lambda: 1}

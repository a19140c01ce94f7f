# The classic laws of configs/laws.yaml on the joint's LTI version (configs/joint_lti.yaml), for
# their frequency view (docs/laws.md):
#   eilc analyze configs/laws_lti.yaml --frequency results/laws_frequency.csv
# The gradient steps are 1 / lambda_max(T'WT) of this model's noise-free trial (eilc analyze:
# 129.7 with the covariance weights, 0.1961 with identity weights: the model is linearised at
# rest, where the friction damps it most, so its T is smaller than the moving joint's).
#
# The flexible joint of docs/definition.md §1 linearised at rest, as a user-defined LTI plant
# (plant.type: lti): x = (qa, qm, qa', qm'), explicit Euler with Ts = 1 ms, the P controller
# tau = kp (r + u - qm) closed around the motor angle (on the true qm: a linear plant cannot feed
# its measurement noise back), the spring at its rest stiffness k1 (the cubic term vanishes at
# Delta = 0) and the friction at its rest slope dF/dv(0) = fv + fc alpha = 1.006 Nm s/rad.
#   A  = I + Ts Ac,  Ac = [0 0 1 0; 0 0 0 1; -k1/Ja k1/Ja -d/Ja d/Ja;
#                          k1/Jm -(k1+kp)/Jm d/Jm -(d+F')/Jm]
#   Bu = Br = Ts kp/Jm e4,  G = Ts/Jm e4 (torque noise),  y = (qm, (l/gear) qa''),  z = qa.
# The Kalman filter is exact here (the EKF's linear case), so the only model error left is the
# one of the linearisation — compare with configs/paper.yaml (the nonlinear joint).
plant:
  type: lti
  A: [[1.0, 0.0, 0.001, 0.0],
      [0.0, 1.0, 0.0, 0.001],
      [-0.397619047619, 0.397619047619, 0.997619047619, 0.002380952381],
      [3.34, -3.54, 0.02, 0.7788]]
  Bu: [[0.0], [0.0], [0.0], [0.2]]
  Br: [[0.0], [0.0], [0.0], [0.2]]
  G: [[0.0], [0.0], [0.0], [0.2]]
  Cy: [[0.0, 1.0, 0.0, 0.0],
       [-2.76525974026, 2.76525974026, -0.016558441558, 0.016558441558]]
  Cz: [[1.0, 0.0, 0.0, 0.0]]
  process_noise_cov: [1.0e-6]
  measurement_noise_cov: [1.0e-4, 1.0e-4]
sampling: {Ts: 1.0e-3, N: 1000}
reference: {amplitude: 0.25, fir_length: 100, fir_passes: 4}
estimator:
  type: kf
  Q: [1.0e-6]
  R: [1.0e-4, 1.0e-4]
  P0: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
ilc: {iterations: 100, weighting: covariance, scale_weights: true, solver: riccati}
montecarlo: {runs: 20, seed: 1}
cases:
  - {name: norm_optimal, Wu: 0.1, lambda: 1}
  - {name: norm_optimal identity, Wu: 0.1, lambda: 1, weighting: identity}
  - {name: pd, law: pd, kp: 0.5, lead: 250}
  - {name: pd + Q, law: pd, kp: 1, lead: 250, q_filter: {cutoff: 5}}
  - {name: gradient, law: gradient, beta: 0.00771}
  - {name: gradient identity, law: gradient, beta: 5.10, weighting: identity}
output: {csv: results/laws_lti.csv}

# A particle filter whose covariance collapses (issue 24): the mass-spring-damper of
# configs/mass_spring_damper.yaml with a PF of 5 particles whose model has no process noise
# (estimator.Q = 0): once resampled, the few particles stay close together and the variance of
# z falls by tens of decades over the trial, so the covariance weights Sigma_e^-1 span more
# decades than the update can solve in double precision. Without a floor the run stops with a
# message naming t, var_z and the span (exit 1); --set ilc.weight_floor=1e-6 runs
# (docs/definition.md §3.4, docs/numerics.md). tests/weights/collapse.sh checks both.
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
  type: pf
  particles: 5
  Q: [0.0, 0.0]
  P0: [1.0e-4, 1.0e-4]
ilc: {iterations: 2, weighting: covariance, scale_weights: true, Wu: 0.01, lambda: 0.1}
montecarlo: {runs: 1, seed: 1}

# Checks estimator.type: none on an LTI plant: no estimator, z is measured directly
# (e_bar = r - (z + v), here v = 0, so rmse_est = rmse), Cy omitted, identity weighting only.
# z has a direct feedthrough Dzu = 0.3 (T has Dzu on its diagonal), and the reference also drives
# the plant (Br) and z (Dzr). Case "We2": W(t) = We = 2 with scale_weights on, which has no effect
# with identity weighting (W = 2, not 1). Noise-free: any correct implementation reproduces
# ref_lti_none.csv.
plant:
  type: lti
  A: [[0.8, 0.3], [-0.3, 0.8]]
  Bu: [[0.0], [0.2]]
  Br: [[0.05], [0.0]]
  Cz: [[1.0, 0.5]]
  Dzu: [[0.3]]
  Dzr: [[0.1]]
  measurement_noise_cov: 0
  x0: [0.05, 0]
sampling: {N: 80}
reference: {amplitude: 1.0, fir_length: 8, fir_passes: 3}
estimator: {type: none}
ilc: {iterations: 6, weighting: identity}
montecarlo: {runs: 1, seed: 1}
cases:
  - {name: We1, Wu: 0.01, lambda: 0.5}
  - {name: We2, Wu: 0.01, lambda: 0.5, We: 2, scale_weights: true}
output: {csv: ref_lti_none.csv}

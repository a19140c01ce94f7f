# expect: reference_zero_error.yaml:6:24: | reference.amplitude: 0: the error r - z of the first trial without noise is zero at every t >= 1 | rho_k = |e_k| / |e_0| is undefined
# A linear plant at rest with a zero reference and no noise: the error at k = 0 is zero, so rho
# has nothing to be measured against.
plant: {type: lti, A: 0.5, Bu: 1, Cy: 1, Cz: 1, measurement_noise_cov: 1e-2}
sampling: {N: 500}
reference: {amplitude: 0}

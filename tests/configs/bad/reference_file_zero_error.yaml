# expect: reference_file_zero_error.yaml:5:9: | reference.file: reference_zeros.csv: the error r - z of the first trial without noise is zero at every t >= 1
plant: {type: lti, A: 0.5, Bu: 1, Cy: 1, Cz: 1, measurement_noise_cov: 1e-2}
sampling: {N: 5}
reference:
  file: reference_zeros.csv

# expect: n_below_default_fir_length.yaml:2:15: | sampling.N: 50: must be >= reference.fir_length (100, the default)
sampling: {N: 50}

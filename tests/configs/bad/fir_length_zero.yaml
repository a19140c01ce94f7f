# expect: fir_length_zero.yaml:2:25: | reference.fir_length: 0: must be >= 1
reference: {fir_length: 0}

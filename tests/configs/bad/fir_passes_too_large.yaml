# expect: fir_passes_too_large.yaml:2:25: | reference.fir_passes: 101: too large; must be <= 100
reference: {fir_passes: 101}

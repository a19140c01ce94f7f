# expect: fir_length_gt_n.yaml:3:25: | reference.fir_length: 100: must be <= sampling.N (50)
sampling: {N: 50}
reference: {fir_length: 100}

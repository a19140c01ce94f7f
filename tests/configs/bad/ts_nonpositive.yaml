# expect: ts_nonpositive.yaml:2:16: | sampling.Ts: -1.0e-3: must be > 0
sampling: {Ts: -1.0e-3}

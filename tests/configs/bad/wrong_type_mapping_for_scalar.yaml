# expect: wrong_type_mapping_for_scalar.yaml:4:5: | sampling.Ts: {mapping}: expected a number, got a mapping
sampling:
  Ts:
    value: 1.0e-3

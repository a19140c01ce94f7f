# expect: model_out_of_range.yaml:3:7: | model.Ja: 0: must be > 0
model:
  Ja: 0

# expect: null_value.yaml:4:7: | plant.Ja: ~: a value is required (a number)
plant:
  Jm: 5.0e-3
  Ja: ~

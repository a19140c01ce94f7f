# expect: bad_indentation.yaml:4:7: | YAML syntax error | mapping values are not allowed
plant:
  Jm: 5.0e-3
    Ja: 0.042

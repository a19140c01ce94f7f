# expect: invalid_utf8.yaml:2:13: | YAML syntax error | invalid input
plant: {Jm: ÿ}

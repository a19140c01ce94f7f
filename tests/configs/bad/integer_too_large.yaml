# expect: integer_too_large.yaml:2:20: | montecarlo.seed: 9223372036854775808: too large; must be <= 9223372036854775807
montecarlo: {seed: 9223372036854775808}

# expect: wrong_type_bool_for_number.yaml:3:14: | reference.amplitude: true: expected a number
reference:
  amplitude: true

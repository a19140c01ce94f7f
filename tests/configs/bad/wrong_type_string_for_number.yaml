# expect: wrong_type_string_for_number.yaml:3:7: | plant.Jm: "5.0e-3": expected a number, got a quoted string
plant:
  Jm: "5.0e-3"

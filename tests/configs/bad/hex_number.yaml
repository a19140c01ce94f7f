# expect: hex_number.yaml:3:7: | plant.Ja: 0x10: expected a number
plant:
  Ja: 0x10

# expect: list_item_not_number.yaml:3:14: | plant.x0[2]: zero: expected a number
plant:
  x0: [0, 0, zero, 0]

# expect: duplicate_key.yaml:5:3: | ilc.lambda: duplicate key | first defined at line 3, column 3
ilc:
  lambda: 1
  Wu: 0.1
  lambda: 2

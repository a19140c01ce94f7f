# expect: bad_boolean.yaml:3:18: | ilc.scale_weights: maybe: expected a boolean (true/false, yes/no, on/off)
ilc:
  scale_weights: maybe

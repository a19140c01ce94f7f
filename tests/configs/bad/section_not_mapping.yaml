# expect: section_not_mapping.yaml:2:13: | controller: 5: expected a mapping with keys kp, got a scalar
controller: 5

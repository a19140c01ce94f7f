# expect: not_a_mapping.yaml:2:1: | [list of 2]: the configuration must be a mapping of sections | got a list
- plant
- ilc

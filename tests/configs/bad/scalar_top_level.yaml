# expect: scalar_top_level.yaml:2:1: | paper: the configuration must be a mapping of sections | got a scalar
paper

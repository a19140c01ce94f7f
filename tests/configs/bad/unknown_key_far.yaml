# expect: unknown_key_far.yaml:2:16: | plant.gravity: unknown key; allowed keys in plant: type, Jm, Ja, k1, k3, d
plant: {Jm: 1, gravity: 9.81}

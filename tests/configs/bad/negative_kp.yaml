# expect: negative_kp.yaml:2:18: | controller.kp: -1: must be >= 0
controller: {kp: -1}

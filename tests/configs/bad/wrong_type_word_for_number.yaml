# expect: wrong_type_word_for_number.yaml:2:18: | controller.kp: one: expected a number
controller: {kp: one}

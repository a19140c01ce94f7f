# expect: quoted_boolean.yaml:2:25: | cases[0].scale_weights: "true": expected a boolean | got a quoted string
cases: [{scale_weights: "true"}]

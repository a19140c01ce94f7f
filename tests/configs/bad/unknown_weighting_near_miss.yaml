# expect: unknown_weighting_near_miss.yaml:2:34: | cases[0].weighting: identiy: unknown value (did you mean 'identity'?); allowed values: covariance, identity
cases: [{name: plain, weighting: identiy}]

# expect: smoother_unknown.yaml:4:13: | estimator.smoother: RTS: unknown value | allowed values: none, rts
# the names are lower case, as every enumeration's
estimator:
  smoother: RTS

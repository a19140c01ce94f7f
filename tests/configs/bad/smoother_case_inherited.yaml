# expect: smoother_case_inherited.yaml:8:33: | cases[1].estimator.type: pf: cases[1].estimator.type pf | has no smoother; cases[1].estimator.smoother rts needs cases[1].estimator.type ekf (the case inherits estimator.smoother: give it smoother: none)
# a case inherits the section's smoother: a type without one must say smoother: none
plant: {type: flexible_joint}
estimator: {type: ekf, smoother: rts}
ilc: {iterations: 1}
cases:
  - {name: e}
  - {name: p, estimator: {type: pf, particles: 10}}
  - {name: q, estimator: {type: pf, particles: 10, smoother: none}}

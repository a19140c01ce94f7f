# expect: model_type_mismatch.yaml:6:9: | model.type: lti: must be plant.type (flexible_joint) or left out
# model.type may repeat the plant's type, nothing else
plant:
  type: flexible_joint
model:
  type: lti
  Ja: 0.05

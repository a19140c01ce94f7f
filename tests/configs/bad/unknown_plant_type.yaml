# expect: unknown_plant_type.yaml:3:9: | plant.type: rigid_arm: unknown value; allowed values: flexible_joint
plant:
  type: rigid_arm

# Sections with nothing under them are empty: every key keeps its default.
plant:
controller:
ilc: ~
output:
  trajectories:

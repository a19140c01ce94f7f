# expect: csv_null.yaml:3:7: | output.csv: null: a value is required (a file path)
output:
  csv:
  trajectories: traj.csv

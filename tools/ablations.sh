#!/usr/bin/env bash
# Run the ablations of the paper's choices and the model-mismatch study on the default
# experiment (configs/ablation_*.yaml, configs/mismatch_ja.yaml; 100 runs each, Riccati solver,
# about 20 s each on 2 cores), plot each like Fig. 3 and print the table of mean rho.
#   tools/ablations.sh [eilc run options, e.g. --runs 20]
# Output: results/<config>.csv and results/<config>.png; results/ablations.md (the table)
set -euo pipefail
cd "$(dirname "$0")/.."

tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target eilc >/dev/null
py=$(tools/python.sh)
mkdir -p results
csvs=(results/paper.csv)
build/eilc run configs/paper.yaml -o results/paper.csv -q "$@"
for c in ablation_weighting ablation_oracle ablation_motor_only mismatch_ja; do
  build/eilc run "configs/$c.yaml" -o "results/$c.csv" -q "$@"
  "$py" tools/plot_rho.py "results/$c.csv" -o "results/$c.png" --title "$c (configs/$c.yaml)"
  csvs+=("results/$c.csv")
done
# the estimators side by side at identity weights (Test 1 .. 5): EKF, oracle, motor only
build/eilc run configs/paper.yaml --set ilc.weighting=identity -o results/paper_identity.csv -q "$@"
"$py" tools/plot_rho.py results/paper_identity.csv results/ablation_oracle.csv \
  results/ablation_motor_only.csv -o results/ablation_estimators.png --no-band \
  --title "EKF vs oracle vs motor only, identity weights"
csvs+=(results/paper_identity.csv)
"$py" tools/summary.py "${csvs[@]}" --k 1,10,100 | tee results/ablations.md
echo "figures: results/{ablation_weighting,ablation_oracle,ablation_motor_only,mismatch_ja,ablation_estimators}.png"

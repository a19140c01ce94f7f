#!/usr/bin/env bash
# Fresh machine: install what is missing, build, run the paper's simulation study
# (configs/paper.yaml: 5 cases of Table 1 x 100 Monte Carlo runs x 100 ILC iterations) and
# plot it like the paper's Fig. 3.  Extra arguments go to `eilc run`, e.g.
#   tools/reproduce.sh --runs 20
#   tools/reproduce.sh --set ilc.solver=lifted      # the paper's own lifted solve
# Output: results/paper.csv, results/paper.effective.yaml, results/paper.png
set -euo pipefail
cd "$(dirname "$0")/.."

tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target eilc
mkdir -p results
build/eilc run configs/paper.yaml -o results/paper.csv "$@"
py=$(tools/python.sh)
"$py" tools/plot_rho.py results/paper.csv -o results/paper.png \
  --title "Estimation-based norm-optimal ILC, flexible joint (paper Fig. 3)"
echo "figure: results/paper.png"

#!/usr/bin/env bash
# The estimator study (docs/estimators.md, "Estimators beyond the EKF"; issue 11): Table 1's
# cases with the EKF, the EKF + RTS smoother, the UKF and a particle filter of 1000 particles on
# the same plant noise, and the RMS estimation error of the arm angle per estimator.
#   tools/estimators_study.sh [RUNS] [OUTDIR]     RUNS (default 100) Monte Carlo runs
# Writes OUTDIR/estimators.csv (default results/), OUTDIR/estimators.png and prints the tables.
# The estimation error comes from the traces (z, z_hat) of SEEDS single runs of 3 iterations,
# seeds 1..SEEDS (default 20): the traces file holds run 0 only.
# Time: the pf cases dominate; about 50 s per run on one core here, so 100 runs take about
# 40 min with --jobs 2 (the other estimators together about 2 s per run).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-100}
out=${2:-results}
seeds=${SEEDS:-20}
mkdir -p "$out"
[ -x build/eilc ] || { tools/deps.sh && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null &&
  cmake --build build -j "$(nproc)" >/dev/null; }
py=$(tools/python.sh)

start=$SECONDS
build/eilc run configs/estimators.yaml --runs "$runs" -o "$out/estimators.csv" --quiet
echo "estimators_study: $runs runs in $((SECONDS - start)) s" >&2

traces=()
for s in $(seq 1 "$seeds"); do
  build/eilc run configs/estimators.yaml --runs 1 --seed "$s" --set ilc.iterations=3 --quiet \
    --set output.trajectories="$out/estimators_traces_$s.csv" -o "$out/estimators_seed_$s.csv"
  traces+=("$out/estimators_traces_$s.csv")
done
"$py" tools/estimators_study.py "$out/estimators.csv" --traces "${traces[@]}" \
  -o "$out/estimators.png"

#!/bin/bash
# Slurm job array: one shard of a large Monte Carlo batch per array task, then merge.
#
#   sbatch --array=0-19 tools/slurm/eilc-array.sbatch configs/paper.yaml 1000 results/big
#   # when all tasks are done (or chain it: sbatch --dependency=afterok:<jobid> ...):
#   build/eilc merge -o results/big.csv results/big.shard*.csv
#
# Arguments: CONFIG TOTAL_RUNS OUTPUT_PREFIX [extra eilc run arguments...]. Task i of an
# array of n tasks computes runs [i*TOTAL/n, (i+1)*TOTAL/n). Every noise sample depends only on
# (seed, run, iteration), so the merged file equals an unsharded run byte for byte. A task that
# was preempted is resubmitted with the same command: --resume keeps the runs it finished.
#SBATCH --job-name=eilc
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=eilc-%A_%a.log
set -euo pipefail
config=$1
total=$2
prefix=$3
shift 3
n=${SLURM_ARRAY_TASK_COUNT:?run this with sbatch --array=0-(n-1)}
i=${SLURM_ARRAY_TASK_ID:?}
first=$(( i * total / n ))
end=$(( (i + 1) * total / n ))
[ "$end" -gt "$first" ] || { echo "task $i: no runs (more tasks than runs)"; exit 0; }
exec "${EILC:-build/eilc}" run "$config" --runs "$first:$end" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --resume -o "$(printf '%s.shard%05d.csv' "$prefix" "$i")" "$@"

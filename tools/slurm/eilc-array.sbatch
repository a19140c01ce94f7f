#!/bin/bash
# Slurm job array: one shard of a large Monte Carlo batch per array task.
#
#   sbatch --array=0-19 --output=results/big/eilc-%A_%a.log \
#       tools/slurm/eilc-array.sbatch configs/paper.yaml 1000 20 results/big
#   # then, when all tasks are done (each task's log ends with the exact command once the last
#   # shard is complete), or as a dependent job:
#   sbatch --dependency=afterok:<jobid> tools/slurm/eilc-merge.sbatch results/big
#
# Arguments: CONFIG TOTAL_RUNS TASKS OUTDIR [extra eilc run arguments, e.g. --set K=V ...]
# Task i (0 <= i < TASKS) computes runs [i*TOTAL/TASKS, (i+1)*TOTAL/TASKS) of TOTAL (eilc run
# --runs A:B --of TOTAL) into OUTDIR/shard-<i, 5 digits>.csv, with its effective configuration
# next to it (shard-<i>.effective.yaml, which states the batch's TOTAL runs, so that eilc merge
# refuses any set of shards that does not cover them, the last one's included). TASKS is an argument, not taken from the array's size, so that one
# task can be resubmitted on its own (sbatch --array=7 ... same arguments) and still computes the
# same runs. Every noise sample depends only on (seed, run, iteration), so the merged file
# equals an unsharded `eilc run CONFIG --runs TOTAL` byte for byte.
#
# Preemption and cancellation: on SIGTERM (scancel, preemption, the time limit) eilc writes the
# runs it completed, marks the shard incomplete and exits 143. The task is requeueable: after
# `scontrol requeue <jobid>_<i>` (or automatically, with PreemptMode=REQUEUE), or resubmitted
# by hand, it runs again with --resume and computes only the missing runs.
#
# The eilc binary: $EILC, else build/eilc relative to the submission folder.
#SBATCH --job-name=eilc
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=eilc-%A_%a.log
#SBATCH --open-mode=append
#SBATCH --requeue
set -euo pipefail

usage() {
  echo "usage: sbatch --array=0-(TASKS-1) eilc-array.sbatch CONFIG TOTAL_RUNS TASKS OUTDIR [eilc run args...]" >&2
  exit 2
}
[ $# -ge 4 ] || usage
config=$1
total=$2
tasks=$3
outdir=$4
shift 4
for n in "$total" "$tasks"; do
  case $n in '' | *[!0-9]* | 0*) usage ;; esac
done
[ "$tasks" -le "$total" ] || { echo "eilc-array: $tasks tasks for $total runs: some would have no runs" >&2; exit 2; }
i=${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=0-$((tasks - 1))}
[ "$i" -lt "$tasks" ] || { echo "eilc-array: array task $i, but TASKS is $tasks (use --array=0-$((tasks - 1)))" >&2; exit 2; }
eilc=${EILC:-build/eilc}
[ -x "$eilc" ] || { echo "eilc-array: $eilc is not an executable (set EILC=/path/to/eilc)" >&2; exit 2; }
eilc=$(realpath "$eilc")
mkdir -p "$outdir"
outdir=$(realpath "$outdir")

# The folder's manifest: what the merge helper needs to know which shards make the batch. Every
# task writes the same one; a folder already holding a batch split differently is refused (its
# shards would overlap ours and the merge would fail later, after all the computing).
manifest="$outdir/eilc-array.manifest"
want=$(printf 'total=%s\ntasks=%s\neilc=%s\n' "$total" "$tasks" "$eilc")
if [ -f "$manifest" ]; then
  if [ "$(grep -E '^(total|tasks)=' "$manifest")" != "$(grep -E '^(total|tasks)=' <<<"$want")" ]; then
    echo "eilc-array: $outdir holds a batch of another split ($(tr '\n' ' ' <"$manifest")); use another OUTDIR" >&2
    exit 2
  fi
else
  tmp=$(mktemp "$manifest.XXXXXX")
  echo "$want" >"$tmp"
  mv -f "$tmp" "$manifest"
fi

first=$((i * total / tasks))
end=$(((i + 1) * total / tasks))
csv=$(printf '%s/shard-%05d.csv' "$outdir" "$i")
echo "eilc-array: task $i of $tasks (job ${SLURM_ARRAY_JOB_ID:-?}_$i, attempt $((${SLURM_RESTART_COUNT:-0} + 1)), $(hostname -s), $(date '+%F %T')): runs $first..$((end - 1)) -> $csv"

# eilc runs as a child, not exec'd, so that this script can report how it ended. Slurm signals
# every process of the job; the trap keeps this shell alive (and passes the signal on, for a
# `scancel --batch`, which signals only this shell) until eilc has written its runs.
"$eilc" run "$config" --runs "$first:$end" --of "$total" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --resume -o "$csv" "$@" &
pid=$!
trap 'kill -TERM "$pid" 2>/dev/null || true' TERM
trap 'kill -INT "$pid" 2>/dev/null || true' INT
while :; do
  # wait returns early (status > 128) when a trapped signal arrives; eilc then still runs
  wait "$pid" && rc=0 || rc=$?
  kill -0 "$pid" 2>/dev/null || break
done
trap - TERM INT

case $rc in
  0) echo "eilc-array: task $i: runs $first..$((end - 1)) complete in $csv" ;;
  130 | 143)
    echo "eilc-array: task $i: interrupted (exit $rc); the completed runs are in $csv." \
      "Requeue (scontrol requeue ${SLURM_ARRAY_JOB_ID:-JOBID}_$i) or resubmit this task: --resume computes the rest"
    exit "$rc"
    ;;
  *)
    echo "eilc-array: task $i FAILED: eilc exited with status $rc; shard $csv is missing or incomplete" >&2
    exit "$rc"
    ;;
esac

# The last task to finish says so, with the exact merge command (%q: quoted for the shell).
missing=0
for ((t = 0; t < tasks; t++)); do
  s=$(printf '%s/shard-%05d.csv' "$outdir" "$t")
  # complete: the shard is there, without a journal, and its effective file says so
  if [ ! -f "$s" ] || [ -e "$s.partial" ] || ! grep -q '^# complete:' "${s%.csv}.effective.yaml" 2>/dev/null; then
    missing=$((missing + 1))
  fi
done
if [ "$missing" -eq 0 ]; then
  echo "eilc-array: all $tasks shards are complete. Merge them with:"
  printf '  %q merge -o %q %q/shard-*.csv\n' "$eilc" "$outdir/merged.csv" "$outdir"
  printf 'eilc-array: or, checking the shards first: EILC=%q tools/slurm/eilc-merge.sbatch %q\n' "$eilc" "$outdir"
else
  echo "eilc-array: $((tasks - missing)) of $tasks shards complete"
fi

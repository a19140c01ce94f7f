#!/bin/bash
# Merge the shards of a tools/slurm/eilc-array.sbatch batch, as a job that starts when the array
# has succeeded, or by hand (it is a plain bash script too):
#
#   jid=$(sbatch --parsable --array=0-19 --output=results/big/eilc-%A_%a.log \
#             tools/slurm/eilc-array.sbatch configs/paper.yaml 1000 20 results/big)
#   sbatch --dependency=afterok:$jid --output=results/big/merge-%j.log \
#       tools/slurm/eilc-merge.sbatch results/big
#   tools/slurm/eilc-merge.sbatch results/big            # the same, without Slurm
#
# Arguments: OUTDIR [MERGED.csv] (default OUTDIR/merged.csv). The split (total runs, tasks) and
# the eilc binary come from OUTDIR/eilc-array.manifest, which the array's tasks write; $EILC
# overrides the binary.
#
# Before merging it checks that every task's shard is there and complete, and names the tasks
# and runs that are not (`eilc merge` refuses such a set too: every shard states the batch's
# total, --of TOTAL, so a missing last shard is a gap like any other; this names the task).
# After merging it checks that the merged file holds all TOTAL runs.
#
# With afterok, a failed task leaves this job pending forever (squeue: DependencyNeverSatisfied);
# scancel it, fix and resubmit the task, then submit the merge again.
#SBATCH --job-name=eilc-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=eilc-merge-%j.log
set -euo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ]; then echo "usage: eilc-merge.sbatch OUTDIR [MERGED.csv]" >&2; exit 2; fi
outdir=$1
manifest=$outdir/eilc-array.manifest
[ -f "$manifest" ] || { echo "eilc-merge: no $manifest: is $outdir the OUTDIR of an eilc-array.sbatch batch?" >&2; exit 2; }
merged=${2:-$outdir/merged.csv}
total=$(sed -n 's/^total=//p' "$manifest")
tasks=$(sed -n 's/^tasks=//p' "$manifest")
eilc=${EILC:-$(sed -n 's/^eilc=//p' "$manifest")}
[ -x "$eilc" ] || { echo "eilc-merge: $eilc is not an executable (set EILC=/path/to/eilc)" >&2; exit 2; }

shards=()
bad=0
for ((i = 0; i < tasks; i++)); do
  first=$((i * total / tasks))
  last=$(((i + 1) * total / tasks - 1))
  s=$(printf '%s/shard-%05d.csv' "$outdir" "$i")
  why=
  if [ -e "$s.partial" ]; then
    why="still running, or killed (its journal $s.partial is there)"
  elif [ ! -f "$s" ]; then
    why="no $s (the task failed before computing, or never ran)"
  elif grep -q '^# incomplete:' "${s%.csv}.effective.yaml" 2>/dev/null; then
    why="interrupted: $(grep '^# incomplete:' "${s%.csv}.effective.yaml" | head -1)"
  elif ! grep -q '^# complete:' "${s%.csv}.effective.yaml" 2>/dev/null; then
    why="its effective file ${s%.csv}.effective.yaml does not say that it is complete"
  fi
  if [ -n "$why" ]; then
    echo "eilc-merge: task $i (runs $first..$last): $why" >&2
    bad=$((bad + 1))
  fi
  shards+=("$s")
done
if [ "$bad" -ne 0 ]; then
  echo "eilc-merge: $bad of $tasks shards missing or incomplete; nothing merged." \
    "Requeue or resubmit those tasks (sbatch --array=<i> with the same arguments): --resume completes them" >&2
  exit 1
fi

"$eilc" merge -o "$merged" "${shards[@]}"

# the merged effective configuration states how many runs the file holds
eff=${merged%.csv}.effective.yaml
runs=$(awk '/^montecarlo:/ {m = 1; next} /^[^ #]/ {m = 0} m && $1 == "runs:" {print $2}' "$eff")
if [ "$runs" != "$total" ]; then
  echo "eilc-merge: $merged holds $runs runs, expected $total" >&2
  exit 1
fi
echo "eilc-merge: $merged: all $total runs of $tasks shards"

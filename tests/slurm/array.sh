#!/usr/bin/env bash
# The Slurm recipe of docs/batches.md on a real one-node Slurm cluster
# (tools/slurm/local-cluster.sh):
#   1. a 4-task array (tools/slurm/eilc-array.sbatch) of configs/paper.yaml and a merge job
#      depending on it (tools/slurm/eilc-merge.sbatch): the merged file equals the unsharded
#      `eilc run` byte for byte, and the exact merge command a task prints gives it too;
#   2. a task cancelled with scancel while it computes (its journal holds completed runs),
#      then requeued: its --resume completes the shard and the merge is again identical;
#   3. a task that fails (a bad --set): its exit status is reported (scontrol, the
#      job-completion log, its output file), the dependent merge job never starts, and the
#      merge refuses the gap, naming the missing runs.
# Each task's exit status is checked in `scontrol show job` and in the job-completion log
# (the minimal cluster has no accounting database for sacct; `sacct -c` reads that log).
#
#   tests/slurm/array.sh EILC_BINARY        (ctest -L slurm runs it with build/eilc)
#
# The test starts its own cluster in $EILC_SLURM_DIR (default: a new folder under /tmp) and
# stops it on exit; a cluster already running in $EILC_SLURM_DIR is used and left running.
# Exit 77 (ctest: skipped) only if Slurm is not installed and cannot be installed; with
# EILC_SLURM_REQUIRED=1 (CI) that is a failure too. Every wait is bounded; on a failure the
# jobs, their output and the daemons' logs are printed.
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: $0 EILC_BINARY" >&2; exit 2; }
t_start=$(date +%s%N)
eilc=$(realpath "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
cluster=$src/tools/slurm/local-cluster.sh
array=$src/tools/slurm/eilc-array.sbatch
merge=$src/tools/slurm/eilc-merge.sbatch
paper=$src/configs/paper.yaml
export EILC=$eilc OPENBLAS_NUM_THREADS=1

# ---- the cluster --------------------------------------------------------------------------
if ! "$cluster" install; then
  if [ "${EILC_SLURM_REQUIRED:-0}" = 1 ]; then
    echo "FAIL: Slurm could not be installed (EILC_SLURM_REQUIRED=1)" >&2
    exit 1
  fi
  echo "SKIPPED: Slurm (munge, slurmctld, slurmd, slurm-client) is not installed and cannot be" \
    "installed here (no apt-get, or not root and no sudo); tools/slurm/local-cluster.sh install"
  exit 77
fi
own_dir=0
if [ -z "${EILC_SLURM_DIR:-}" ]; then
  # /tmp, not the build tree: slurmd's socket paths must stay short
  EILC_SLURM_DIR=$(mktemp -d /tmp/eilc-slurm.XXXXXX)
  own_dir=1
fi
export EILC_SLURM_DIR
work=$(mktemp -d "${TMPDIR:-/tmp}/eilc-slurm-test.XXXXXX")
started=0
finish() {
  local rc=$?
  if [ $started = 1 ]; then
    "$cluster" stop >/dev/null 2>&1 || true
  fi
  if [ $rc -eq 0 ]; then
    rm -rf "$work"
    [ $own_dir = 0 ] || [ $started = 1 ] || rm -rf "$EILC_SLURM_DIR"
  else
    echo "(the test's files are kept in $work; the cluster's in $EILC_SLURM_DIR)" >&2
  fi
}
trap finish EXIT
if "$cluster" status >/dev/null 2>&1; then
  echo "using the cluster already running in $EILC_SLURM_DIR"
else
  started=1
  "$cluster" start
fi
eval "$("$cluster" env)"

# client commands never hang the test: slurmctld answers within seconds or the test fails
sl() { timeout 30 "$@"; }

diagnose() {
  echo "==== squeue" >&2
  sl squeue >&2 || true
  echo "==== scontrol show job" >&2
  sl scontrol show job >&2 || true
  local f
  for f in "$work"/*/*.log; do
    [ -f "$f" ] || continue
    echo "==== $f" >&2
    cat "$f" >&2
  done
  # the daemons' log files, and the last lines of their output (startup errors before the log
  # file opens; the rest of it repeats the log)
  for f in "$EILC_SLURM_DIR"/log/*.log; do
    [ -f "$f" ] || continue
    echo "==== $f (last 40 lines)" >&2
    tail -40 "$f" >&2
  done
  for f in "$EILC_SLURM_DIR"/log/*.out; do
    [ -f "$f" ] || continue
    echo "==== $f (last 5 lines)" >&2
    tail -5 "$f" >&2
  done
}
fail() {
  echo "FAIL: $*" >&2
  diagnose
  exit 1
}
ok() { echo "ok: $*"; }
# elapsed T0: seconds since T0 (a `date +%s%N`), one decimal
elapsed() {
  local ds=$((($(date +%s%N) - $1) / 100000000))
  echo "$((ds / 10)).$((ds % 10))"
}

# wait_gone SECONDS JOB...: until none of the jobs (array tasks included) is in the queue
wait_gone() {
  local t=$1 i
  shift
  local ids
  ids=$(IFS=,; echo "$*")
  for ((i = 0; i < t * 10; i++)); do
    [ -z "$(sl squeue -h -j "$ids" -o %i 2>/dev/null)" ] && return 0
    sleep 0.1
  done
  fail "jobs $ids still queued or running after ${t}s"
}
# field JOB FIELD: one field of `scontrol show job` (JobState, ExitCode, Restarts, Reason, ...)
field() {
  sl scontrol show job "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -1
}
# expect_task JOB_TASK STATE EXITCODE: as scontrol reports it, and as the job-completion log
# recorded it (the log keeps every attempt: the last record of the task counts). For a
# cancelled job Slurm writes that record when it kills the job, before the exit code is known
# (it says 0:0), so only its state is checked there.
expect_task() {
  local jt=$1 state=$2 code=$3 s c rec
  s=$(field "$jt" JobState)
  c=$(field "$jt" ExitCode)
  if [ "$s" != "$state" ] || [ "$c" != "$code" ]; then
    fail "$jt: scontrol show job says JobState=$s ExitCode=$c, expected $state $code"
  fi
  rec=$(grep -E "ArrayJobId=${jt%_*} ArrayTaskId=${jt#*_} " "$EILC_SLURM_DIR/log/jobcomp.log" | tail -1)
  [ -n "$rec" ] || fail "$jt: no record in the job-completion log"
  [ "$state" != CANCELLED ] || code='[0-9]*:[0-9]*'
  if ! grep -q "JobState=$state " <<<"$rec" || ! grep -q " ExitCode=$code " <<<"$rec"; then
    fail "$jt: the job-completion log says: $rec; expected JobState=$state ExitCode=$code"
  fi
}
# submit NAME ARGS...: sbatch --parsable, one CPU per task (two tasks at once on two cores)
submit() {
  local name=$1
  shift
  mkdir -p "$work/$name"
  sl sbatch --parsable --cpus-per-task=1 --mem=256M --output="$work/$name/eilc-%A_%a.log" \
    "$@" || fail "sbatch $*"
}
same() { cmp "$1" "$2" || fail "$2 differs from $1"; }

node=$(sl sinfo -h -N -o '%N %c CPUs %m MB')
echo "cluster: node $node, SLURM_CONF=$SLURM_CONF"

# ---- 1. four tasks and a dependent merge job ----------------------------------------------
small=(--set ilc.iterations=5)
"$eilc" run "$paper" --runs 8 "${small[@]}" -q -o "$work/ref1.csv" || fail "unsharded eilc run"
t1=$(date +%s%N)
j1=$(submit a1 --array=0-3 "$array" "$paper" 8 4 "$work/a1/out" "${small[@]}")
m1=$(sl sbatch --parsable --dependency=afterok:"$j1" --output="$work/a1/merge-%j.log" \
  "$merge" "$work/a1/out") || fail "sbatch of the merge job"
wait_gone 60 "$j1"
t_array=$(elapsed "$t1")
wait_gone 30 "$m1"
t_merge=$(elapsed "$t1")
for i in 0 1 2 3; do
  expect_task "${j1}_$i" COMPLETED 0:0
  grep -q "eilc-array: task $i: runs .* complete" "$work/a1/eilc-${j1}_$i.log" ||
    fail "task $i's output does not say its shard is complete"
done
[ "$(field "$m1" JobState)" = COMPLETED ] || fail "merge job $m1: $(field "$m1" JobState)"
same "$work/ref1.csv" "$work/a1/out/merged.csv"
ok "4-task array + afterok merge job: merged.csv = unsharded eilc run, byte for byte (array ${t_array}s, with the merge job ${t_merge}s)"
# the exact command the last task printed, run as printed
cmd=$(cat "$work"/a1/eilc-"${j1}"_*.log | grep -A1 'shards are complete. Merge them with:' | tail -1)
[ -n "$cmd" ] || fail "no task printed the merge command"
rm -f "$work/a1/out/merged.csv"
(cd "$work" && eval "$cmd") >/dev/null || fail "the printed merge command failed: $cmd"
same "$work/ref1.csv" "$work/a1/out/merged.csv"
ok "the printed command (${cmd#"${cmd%%[! ]*}"}) writes the same file"
# Without the last task's shard the gap is at the end: the helper knows the split from the
# folder's manifest and names the task; eilc merge alone refuses too, since every shard states
# the batch's total (--of TOTAL: montecarlo.runs of its effective file; issue 15).
mv "$work/a1/out/shard-00003.csv" "$work/a1/shard-00003.csv.aside"
set +e
msg=$("$merge" "$work/a1/out" "$work/a1/short.csv" 2>&1)
rc=$?
set -e
if [ $rc -ne 1 ] || ! grep -q 'task 3 (runs 6..7): no ' <<<"$msg" || [ -f "$work/a1/short.csv" ]; then
  fail "eilc-merge.sbatch with the last shard missing: exit $rc: $msg"
fi
ok "eilc-merge.sbatch refuses a missing last shard: $(head -1 <<<"$msg")"
set +e
msg=$("$eilc" merge -o "$work/a1/short.csv" "$work"/a1/out/shard-*.csv 2>&1)
rc=$?
set -e
if [ $rc -ne 2 ] || ! grep -q 'runs 6..7 are in no shard' <<<"$msg" || [ -f "$work/a1/short.csv" ]; then
  fail "eilc merge with the last shard missing: exit $rc, expected 2 naming runs 6..7: $msg"
fi
ok "eilc merge alone refuses a missing last shard (exit 2): $(head -1 <<<"$msg")"
mv "$work/a1/shard-00003.csv.aside" "$work/a1/out/shard-00003.csv"

# ---- 2. scancel a task while it computes, requeue it ----------------------------------------
# 16 runs of 100 iterations: each task has 4 runs x 5 cases of 101 trials, about 1.5 s on one
# core; the cancel comes once the journal holds one complete (case, run), a 101st of that
big=(--set ilc.iterations=100)
"$eilc" run "$paper" --runs 16 "${big[@]}" -q -o "$work/ref2.csv" || fail "unsharded eilc run"
j2=$(submit a2 --array=0-3 "$array" "$paper" 16 4 "$work/a2/out" "${big[@]}")
s0=$work/a2/out/shard-00000.csv
rows() { awk '!/^#/ && !/^case,/' "$1" 2>/dev/null | wc -l; }
for ((i = 0; ; i++)); do
  [ "$(rows "$s0.partial")" -ge 101 ] && break
  [ -f "$s0" ] && fail "task 0 finished before it could be cancelled (make its work larger)"
  [ $i -lt 600 ] || fail "task 0's journal $s0.partial holds no complete run after 30 s"
  sleep 0.05
done
sl scancel "${j2}_0" || fail "scancel ${j2}_0"
wait_gone 30 "${j2}_0"
expect_task "${j2}_0" CANCELLED 143:0
trailer=$(grep '^# incomplete:' "${s0%.csv}.effective.yaml") ||
  fail "${s0%.csv}.effective.yaml does not say incomplete: task 0 was not interrupted"
kept=$(rows "$s0")
if [ "$kept" -lt 101 ] || [ "$kept" -ge 2020 ]; then fail "$s0 holds $kept rows after the cancel"; fi
ok "task 0 cancelled while running: ExitCode 143:0, its shard keeps $kept rows and says: $trailer"
grep -q 'interrupted (exit 143)' "$work/a2/eilc-${j2}_0.log" || fail "task 0's output does not report the interruption"
sl scontrol requeue "${j2}_0" || fail "scontrol requeue ${j2}_0"
# a requeued job may start only after the credential lifetime (AuthInfo cred_expire, 120 s by
# default); its owner can move the start forward
sl scontrol update JobId="${j2}_0" StartTime=now || fail "scontrol update StartTime=now"
wait_gone 90 "$j2"
for i in 0 1 2 3; do expect_task "${j2}_$i" COMPLETED 0:0; done
[ "$(field "${j2}_0" Restarts)" = 1 ] || fail "task 0 Restarts=$(field "${j2}_0" Restarts), expected 1"
log0=$work/a2/eilc-${j2}_0.log
grep -q 'attempt 2' "$log0" || fail "task 0's output shows no second attempt"
grep -q 'runs already complete' "$log0" || fail "task 0's second attempt did not resume"
"$merge" "$work/a2/out" >/dev/null || fail "merge after the requeue"
same "$work/ref2.csv" "$work/a2/out/merged.csv"
ok "requeued task 0 resumed ($(grep -o '[0-9]* of [0-9]* case-runs already complete' "$log0" | head -1)); merged.csv = unsharded run, byte for byte"

# ---- 3. a failing task: reported, and no silently short merge ------------------------------
# tasks 0, 1 and 3 as in step 1; task 2 resubmitted by hand with a typo in its --set
j3=$(submit a3 --array=0,1,3 "$array" "$paper" 8 4 "$work/a3/out" "${small[@]}")
j3b=$(submit a3 --array=2 "$array" "$paper" 8 4 "$work/a3/out" --set ilc.iterations=-1)
m3=$(sl sbatch --parsable --dependency=afterok:"$j3":"$j3b" --output="$work/a3/merge-%j.log" \
  "$merge" "$work/a3/out") || fail "sbatch of the merge job"
wait_gone 60 "$j3" "$j3b"
for i in 0 1 3; do expect_task "${j3}_$i" COMPLETED 0:0; done
expect_task "${j3b}_2" FAILED 2:0
grep -q 'ilc.iterations: -1: must be >= 0' "$work/a3/eilc-${j3b}_2.log" ||
  fail "task 2's output does not show eilc's error"
grep -q 'task 2 FAILED: eilc exited with status 2' "$work/a3/eilc-${j3b}_2.log" ||
  fail "task 2's output does not report the failure"
ok "task 2 FAILED with ExitCode 2:0 (scontrol, job-completion log, its output: $(grep 'must be' "$work/a3/eilc-${j3b}_2.log"))"
# the merge job waits on a dependency that can never be satisfied
for ((i = 0; ; i++)); do
  r=$(sl squeue -h -j "$m3" -o %r)
  [ "$r" = DependencyNeverSatisfied ] && break
  [ $i -lt 100 ] || fail "merge job $m3: reason '$r', expected DependencyNeverSatisfied"
  sleep 0.1
done
sl scancel "$m3"
[ ! -f "$work/a3/out/merged.csv" ] || fail "a merged.csv was written despite the failed task"
ok "the afterok merge job did not run (squeue: $r)"
set +e
msg=$("$eilc" merge -o "$work/a3/out/merged.csv" "$work"/a3/out/shard-*.csv 2>&1)
rc=$?
set -e
[ $rc -eq 2 ] || fail "eilc merge with task 2's shard missing: exit $rc, expected 2: $msg"
grep -q 'runs 4..5 are in no shard' <<<"$msg" || fail "eilc merge does not name the missing runs: $msg"
[ ! -f "$work/a3/out/merged.csv" ] || fail "eilc merge wrote a file despite the gap"
ok "eilc merge refuses the gap (exit 2): $(head -1 <<<"$msg")"
set +e
msg=$("$merge" "$work/a3/out" 2>&1)
rc=$?
set -e
if [ $rc -ne 1 ] || ! grep -q 'task 2 (runs 4..5): no ' <<<"$msg"; then
  fail "eilc-merge.sbatch with task 2 missing: exit $rc: $msg"
fi
ok "eilc-merge.sbatch refuses too: $(head -1 <<<"$msg")"
echo "every job's state and exit code, from the job-completion log (sacct -c; plain job ids):"
sl sacct -c -o JobID,JobName,State,ExitCode 2>/dev/null | sed 's/^/  /' || true

# ---- the end: nothing left in the queue; the cluster stops and leaves nothing running ------
[ -z "$(sl squeue -h -o %i)" ] || fail "jobs left in the queue: $(sl squeue -h)"
if [ $started = 1 ]; then
  pids=$(cat "$EILC_SLURM_DIR"/run/{munged,slurmctld,slurmd}.pid)
  "$cluster" stop
  started=0
  for p in $pids; do
    st=$(sed 's/^.*) //' "/proc/$p/stat" 2>/dev/null | cut -d' ' -f1 || true)
    [ -z "$st" ] || [ "$st" = Z ] || fail "pid $p still running after stop"
  done
  ! "$cluster" status >/dev/null 2>&1 || fail "local-cluster.sh status still reports a cluster"
  ok "local-cluster.sh stop: munged, slurmctld, slurmd (pids ${pids//$'\n'/ }) ended"
fi
echo "PASS: the Slurm recipe on a one-node cluster, in $(elapsed "$t_start")s (4-task array: ${t_array}s)"

#!/usr/bin/env bash
# Signals while a call does not return (issue 15), with eilc-fault's hanging calls
# (EILC_FAULT=CLASS:N:hang, tests/fault/fault.c) standing for a worker stuck inside a library
# call (OpenBLAS 0.3.21 retrying a failed mmap for ever) or a write to a hung file server:
#   1. the watchdog: one SIGTERM while the only worker hangs in the journal's first sync; eilc
#      ends STOP_GRACE_SECONDS (5 s) later with 143, says why, leaves no temporary and no lock,
#      and its journal resumes to the uninterrupted file;
#   2. a second signal (more than a second after the first) ends it at once, the same way;
#   3. a merge interrupted while it writes its output: 130 at once, nothing under the final
#      names, no temporary, no lock;
#   4. a merge killed (SIGKILL) there leaves its temporary and its lock file; the next merge
#      removes the temporary (its writer is dead: the lock is free) and writes the file;
# and, without a signal, a file system without locks (EILC_FAULT_NOLOCKS=1: flock fails with
# ENOLCK): the run says so and writes its files, without a lock file.
#
#   tests/fault/signals.sh EILC_FAULT_BINARY        (ctest "fault_signals", label fault)
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 EILC_FAULT_BINARY" >&2; exit 2; }
eilc=$(realpath "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/eilc-signals.XXXXXX")
pid=
trap '[ -z "$pid" ] || kill -9 "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT
export OPENBLAS_NUM_THREADS=1
unset EILC_FAULT EILC_FAULT_COUNT
cfg=$src/tests/reference/joint_deterministic.yaml
small=(--set sampling.N=200 --set ilc.iterations=5 --runs 2 --jobs 1 -q)

fail() {
  echo "FAIL: $*" >&2
  [ ! -f "$work/err" ] || sed 's/^/    /' "$work/err" >&2
  exit 1
}
ok() { echo "ok: $*"; }
now() { date +%s%N; }
ms_since() { echo $((($(now) - $1) / 1000000)); }
# wait_file FILE SECONDS: until FILE exists
wait_file() {
  local i
  for ((i = 0; i < $2 * 50; i++)); do
    [ -e "$1" ] && return 0
    sleep 0.02
  done
  fail "no $1 after $2 s"
}
# the process is blocked (hung in the fault), not computing: its state is S
wait_blocked() {
  local i
  for ((i = 0; i < 500; i++)); do
    [ "$(sed 's/^.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1)" = S ] && return 0
    sleep 0.02
  done
  fail "pid $1 is not blocked after 10 s"
}
# finish PID: its exit status in st
finish() {
  st=0
  wait "$1" || st=$?
  pid=
}
no_leftovers() { # DIR
  if ls "$1" | grep -q -e '\.tmp\.' -e '\.lock$'; then
    fail "left behind in $1: $(ls "$1" | tr '\n' ' ')"
  fi
}

mkdir -p "$work/ref"
"$eilc" run "$cfg" "${small[@]}" -o "$work/ref/out.csv" || fail "the uninterrupted run"

# ---- 1, 2: a worker that does not return ------------------------------------------------------
for how in watchdog second; do
  d=$work/$how
  mkdir -p "$d"
  EILC_FAULT=sync:3:hang "$eilc" run "$cfg" "${small[@]}" -o "$d/out.csv" 2>"$work/err" &
  pid=$!
  wait_file "$d/out.csv.partial" 10
  wait_blocked "$pid"
  t0=$(now)
  kill -TERM "$pid"
  if [ $how = second ]; then
    sleep 1.3
    kill -TERM "$pid"
  fi
  finish "$pid"
  took=$(ms_since "$t0")
  [ "$st" = 143 ] || fail "$how: exit $st, expected 143"
  if [ $how = watchdog ]; then
    [ "$took" -ge 4800 ] && [ "$took" -lt 8000 ] || fail "watchdog: ended $took ms after SIGTERM, expected 5 s"
    grep -q 'did not stop within 5 s of the signal' "$work/err" || fail "watchdog: no note"
  else
    [ "$took" -lt 2500 ] || fail "second signal: ended $took ms after the first, expected at once after the second (1.3 s)"
    grep -q 'stopped at once by a second signal' "$work/err" || fail "second signal: no note"
  fi
  grep -q 'continue with --resume' "$work/err" || fail "$how: the note does not say how to continue"
  no_leftovers "$d"
  [ ! -e "$d/out.csv" ] || fail "$how: an out.csv was written"
  grep -q '^Test 1,0,5,' "$d/out.csv.partial" || fail "$how: the journal does not hold the completed run"
  "$eilc" run "$cfg" "${small[@]}" -o "$d/out.csv" --resume || fail "$how: the resume"
  cmp -s "$d/out.csv" "$work/ref/out.csv" || fail "$how: the resumed file differs"
  no_leftovers "$d"
  ok "$how: exit 143 $took ms after the first SIGTERM, journal resumed to the uninterrupted file"
done

# ---- 3, 4: a merge that hangs while writing ----------------------------------------------------
s=$work/shards
mkdir -p "$s"
"$eilc" run "$cfg" "${small[@]}" --runs 0:1 --of 2 -o "$s/a.csv" || fail "shard a"
"$eilc" run "$cfg" "${small[@]}" --runs 1:2 --of 2 -o "$s/b.csv" || fail "shard b"
# the merge's write of its 5th row: inside the temporary OUT.csv
hang=write:5:hang
for sig in INT KILL; do
  d=$work/merge-$sig
  mkdir -p "$d"
  EILC_FAULT=$hang "$eilc" merge -q -o "$d/m.csv" "$s/a.csv" "$s/b.csv" 2>"$work/err" &
  pid=$!
  wait_blocked "$pid"
  ls "$d" | grep -q '^m\.csv\.tmp\.' || fail "merge: no temporary file while it writes: $(ls "$d")"
  t0=$(now)
  kill -"$sig" "$pid"
  finish "$pid"
  took=$(ms_since "$t0")
  if [ $sig = INT ]; then
    [ "$st" = 130 ] || fail "merge: exit $st after SIGINT, expected 130"
    [ "$took" -lt 1000 ] || fail "merge: ended $took ms after SIGINT"
    grep -q 'merge interrupted by a signal; nothing was written' "$work/err" || fail "merge: no note"
    no_leftovers "$d"
    [ -z "$(ls "$d")" ] || fail "merge: left $(ls "$d")"
    ok "merge interrupted: exit 130 after $took ms, nothing left"
  else
    ls "$d" | grep -q '\.tmp\.' || fail "merge killed: expected its temporary left behind"
    "$eilc" merge -o "$d/m.csv" "$s/a.csv" "$s/b.csv" >"$work/out" 2>"$work/err" || fail "the merge after the kill"
    no_leftovers "$d"
    [ "$(ls "$d" | tr '\n' ' ')" = "m.csv m.effective.yaml " ] || fail "after the merge: $(ls "$d")"
    cmp -s "$d/m.csv" "$work/ref/out.csv" || fail "the merge after the kill differs from the unsharded run"
    ok "merge killed with SIGKILL: the next merge removed its temporary and wrote the file"
  fi
done
# ---- a file system without locks --------------------------------------------------------------
d=$work/nolocks
mkdir -p "$d"
EILC_FAULT_NOLOCKS=1 "$eilc" run "$cfg" --set sampling.N=200 --set ilc.iterations=5 --runs 2 \
  --jobs 1 -o "$d/out.csv" >/dev/null 2>"$work/err" || fail "no locks: the run failed"
grep -q 'the file system has no locks (No locks available): a second eilc writing it at the same time would not be refused' "$work/err" ||
  fail "no locks: no note"
cmp -s "$d/out.csv" "$work/ref/out.csv" || fail "no locks: the file differs"
no_leftovers "$d"
ok "a file system without locks: the run says so and writes its files"
echo "PASS: signals while a call hangs, a file system without locks"

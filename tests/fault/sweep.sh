#!/usr/bin/env bash
# Fault-injection sweep, SQLite-style (issue 15): every allocation, write, rename and sync eilc
# makes in a short resumed run (with traces) and in a merge fails in turn (tests/fault/fault.c,
# EILC_FAULT=CLASS:N), and after each:
#   - eilc exited 1 with a message — a runtime failure: never 2, which says the usage or the
#     configuration is wrong (or 0 with every output exactly the uninterrupted one:
#     a call whose failure does not matter — the pid written into the lock file, the removal of
#     dead writers' temporaries, closing the journal or the trace files once the outputs are
#     written; the sweep lists them), not by a signal, and the sanitizers (an EILC_SANITIZE
#     build) found no error and no leak;
#   - every file under a final name is whole: OUT.csv absent, as it was before, or a plain
#     results file whose rows are the uninterrupted file's and whose SHA-256 and size its
#     effective file records; OUT.effective.yaml and the traces absent or exactly the
#     uninterrupted ones; no temporary file, no lock file left;
#   - a --resume (or the merge again) without the fault ends with the uninterrupted files.
#
#   tests/fault/sweep.sh EILC_FAULT_BINARY [CLASS...]     (classes: alloc write rename sync)
#   EILC_SWEEP_ONLY=CLASS:N tests/fault/sweep.sh ...      one fault only, in each scenario, with
#                                                         the stack of the failing call and eilc's
#                                                         messages (to see what it is)
#
# ctests "fault_sweep_alloc" (alloc) and "fault_sweep_io" (write rename sync) (label fault, in a build with -DEILC_FAULT_INJECTION=ON) runs it; so does
# .ci/run, on the sanitizer build.
set -uo pipefail
[ $# -ge 1 ] || { echo "usage: $0 EILC_FAULT_BINARY [CLASS...]" >&2; exit 2; }
eilc=$(realpath "$1")
shift
classes=("$@")
[ ${#classes[@]} -gt 0 ] || classes=(alloc write rename sync)
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/eilc-fault.XXXXXX")
trap 'rm -rf "$work"' EXIT
export OPENBLAS_NUM_THREADS=1
# a sanitizer's report is an exit status of its own, never 1 or 2
export ASAN_OPTIONS=detect_leaks=1:exitcode=86 UBSAN_OPTIONS=halt_on_error=1:exitcode=87
unset EILC_FAULT EILC_FAULT_COUNT

# The run: 2 cases x 2 runs of 2 trials, N = 8, with the traces of run 0; one job, so that the
# n-th call is the same call every time. It resumes an interrupted batch: run 0 of every case
# in OUT.csv (its effective file saying which runs are missing), case 0 run 1 in the journal.
cfg=$src/configs/mass_spring_damper.yaml
small=(--set sampling.N=8 --set reference.fir_length=2 --set ilc.iterations=1 --runs 2 --jobs 1 -q)
ref=$work/ref
pre=$work/pre
d=$work/d
mkdir -p "$ref" "$pre" "$d"
run_cmd=(run "$cfg" "${small[@]}" -o "$d/out.csv" --set "output.trajectories=$d/t.csv" --resume)
# the uninterrupted files (a resume of nothing computes everything), written in d/ as every
# command of the sweep is, since the effective file names its outputs
"$eilc" "${run_cmd[@]}" || { echo "sweep: the uninterrupted run failed" >&2; exit 1; }
mv "$d"/* "$ref/"
# the earlier batch: run 0 of every case in OUT.csv, marked incomplete in its effective file
# (which records the CSV's sha256 and size, computed here by sha256sum and stat); case kf run 1
# in the journal (what SIGINT after those runs, then a crash, leaves)
{
  head -n 1 "$ref/out.csv"
  grep -E '^[^,]*,0,' "$ref/out.csv"
} >"$pre/out.csv"
hash=$(sed -n 's/^# config-hash: //p' "$ref/out.effective.yaml")
sed -e "s/^# csv-sha256: .*/# csv-sha256: $(sha256sum <"$pre/out.csv" | cut -d' ' -f1)/" \
  -e "s/^# csv-bytes: .*/# csv-bytes: $(stat -c %s "$pre/out.csv")/" \
  -e 's/^# complete: .*/# incomplete: 2 of 4 runs missing: case kf run 1; case kf identity run 1;/' \
  "$ref/out.effective.yaml" >"$pre/out.effective.yaml"
{
  printf '# eilc journal: config-hash %s, runs 0:2\n' "$hash"
  head -n 1 "$ref/out.csv"
  grep '^kf,1,' "$ref/out.csv"
} >"$pre/out.csv.partial"
# the resume from pre/ without a fault must give the uninterrupted files (else nothing is checked)
cp "$pre"/* "$d/"
"$eilc" "${run_cmd[@]}" 2>"$work/err" || { cat "$work/err" >&2; echo "sweep: the resume failed" >&2; exit 1; }
grep -q 'runs already complete' "$work/err" || true
for f in out.csv out.effective.yaml t.csv; do
  cmp -s "$d/$f" "$ref/$f" || { echo "sweep: the resume without a fault: $f differs" >&2; exit 1; }
done
rm -rf "$d"

# The merge: two shards of a batch of 2 runs (--of), merged.
shards=$work/shards
mkdir -p "$shards"
for s in 0 1; do
  "$eilc" run "$cfg" "${small[@]}" --runs "$s:$((s + 1))" --of 2 -o "$shards/s$s.csv" || exit 1
done
merge_cmd=(merge -q -o "$d/m.csv" "$shards/s0.csv" "$shards/s1.csv")
mkdir -p "$d"
"$eilc" "${merge_cmd[@]}" || exit 1
mv "$d"/* "$ref/"

failures=0
declare -A ended # how the faulty commands ended: "SCENARIO STATUS" -> count
fail() { # CLASS N WHAT
  echo "FAIL $1:$2: $3" >&2
  sed 's/^/    /' "$work/err" | head -20 >&2
  failures=$((failures + 1))
}

# A results CSV under the final name other than the uninterrupted one: the header and rows of
# the uninterrupted file only, whose sha256 and size the effective file beside it records.
whole_csv() { # FILE REFERENCE EFFECTIVE
  [ "$(head -n 1 "$1")" = "$(head -n 1 "$2")" ] || return 1
  grep -q -x "# csv-sha256: $(sha256sum <"$1" | cut -d' ' -f1)" "$3" 2>/dev/null || return 1
  grep -q -x "# csv-bytes: $(stat -c %s "$1")" "$3" || return 1
  # every line is a row of the reference
  ! grep -v -x -F -f "$2" "$1" | grep -q .
}

# An effective file without the lines that describe its CSV (its digest, size, completeness).
statement_free() { grep -v -e '^# csv-sha256: ' -e '^# csv-bytes: ' -e '^# complete: ' -e '^# incomplete: ' "$1"; }

# After a fault: what may be under the final names, and nothing else: each file the
# uninterrupted one, or (exit 1) as it was before the command, or a whole results file with the
# effective file that describes it (the uninterrupted one's configuration).
check_files() { # CLASS N STATUS NAME...
  local c=$1 n=$2 status=$3 f before
  shift 3
  for f in "$@"; do
    [ -e "$work/d/$f" ] || continue
    cmp -s "$work/d/$f" "$ref/$f" && continue
    before=
    [ "$scenario_now" = run ] && [ -e "$pre/$f" ] && before=$pre/$f
    if [ "$status" = 0 ]; then
      fail "$c" "$n" "exit 0, and $f differs from the uninterrupted one"
    elif [ -n "$before" ] && cmp -s "$work/d/$f" "$before"; then
      continue
    elif [ "$f" = "${f%.effective.yaml}.effective.yaml" ] &&
      [ "$(statement_free "$work/d/$f")" = "$(statement_free "$ref/$f")" ] &&
      whole_csv "$work/d/${f%.effective.yaml}.csv" "$ref/${f%.effective.yaml}.csv" "$work/d/$f"; then
      continue # the effective file of the runs that completed: it describes the CSV beside it
    elif [ "${f##*.}" != csv ] || [ "$f" = t.csv ]; then
      fail "$c" "$n" "$f differs from the uninterrupted one${before:+ and from the one before}"
    elif ! whole_csv "$work/d/$f" "$ref/$f" "$work/d/${f%.csv}.effective.yaml"; then
      fail "$c" "$n" "$f is not a whole results file of its effective file, nor as it was"
    fi
  done
  if ls "$work/d" | grep -q -e '\.tmp\.' -e '\.lock$'; then
    fail "$c" "$n" "left behind: $(ls "$work/d" | grep -e '\.tmp\.' -e '\.lock$' | tr '\n' ' ')"
  fi
}

# One injected fault: CLASS N SCENARIO (run | merge)
one() {
  local c=$1 n=$2 scenario=$3 st=0
  rm -rf "$work/d"
  mkdir -p "$work/d"
  if [ "$scenario" = run ]; then
    cp "$pre"/* "$work/d/"
    EILC_FAULT=$c:$n "$eilc" "${run_cmd[@]}" >"$work/out" 2>"$work/err" || st=$?
  else
    EILC_FAULT=$c:$n "$eilc" "${merge_cmd[@]}" >"$work/out" 2>"$work/err" || st=$?
  fi
  last_status=$st
  cp "$work/err" "$work/fault_err"
  ended["$scenario $st"]=$((${ended["$scenario $st"]:-0} + 1))
  if [ $st -eq 0 ]; then
    absorbed+=("$c:$n")
  fi
  if [ $st -ne 0 ] && [ $st -ne 1 ] && [ $st -ne 2 ]; then
    fail "$c" "$n" "$scenario: exit $st (a crash, a signal or a sanitizer's report)"
    return
  fi
  [ $st -ne 2 ] || fail "$c" "$n" "$scenario: exit 2, a usage or configuration error, for a runtime fault"
  if grep -q -e 'Sanitizer' -e 'runtime error' "$work/err"; then
    fail "$c" "$n" "$scenario: a sanitizer's report"
    return
  fi
  if [ $st -ne 0 ] && ! grep -q '^eilc: ' "$work/err"; then
    fail "$c" "$n" "$scenario: exit $st without a message"
  fi
  scenario_now=$scenario
  if [ "$scenario" = run ]; then
    check_files "$c" "$n" "$st" out.csv out.effective.yaml t.csv
    [ $st -ne 0 ] || [ ! -e "$work/d/out.csv.partial" ] || fail "$c" "$n" "exit 0, journal left"
    # what is left resumes to the uninterrupted files
    "$eilc" "${run_cmd[@]}" >"$work/out" 2>"$work/err" || { fail "$c" "$n" "the resume failed"; return; }
    for f in out.csv out.effective.yaml t.csv; do
      cmp -s "$work/d/$f" "$ref/$f" || fail "$c" "$n" "after the resume, $f differs"
    done
  else
    check_files "$c" "$n" "$st" m.csv m.effective.yaml
    "$eilc" "${merge_cmd[@]}" >"$work/out" 2>"$work/err" || { fail "$c" "$n" "the merge again failed"; return; }
    for f in m.csv m.effective.yaml; do
      cmp -s "$work/d/$f" "$ref/$f" || fail "$c" "$n" "after the merge again, $f differs"
    done
  fi
}

if [ -n "${EILC_SWEEP_ONLY:-}" ]; then
  for scenario in run merge; do
    export EILC_FAULT_BACKTRACE=1
    one "${EILC_SWEEP_ONLY%:*}" "${EILC_SWEEP_ONLY#*:}" "$scenario"
    echo "sweep: $scenario with the fault $EILC_SWEEP_ONLY: exit $last_status" >&2
    frames=$(grep -o '(+0x[0-9a-f]*)' "$work/fault_err" | tr -d '(+)' | head -8)
    [ -z "$frames" ] || addr2line -f -p -e "$eilc" $frames | grep -v '^hit_at\|^__wrap' >&2
    grep '^eilc' "$work/fault_err" >&2 || true
    unset EILC_FAULT_BACKTRACE
  done
  exit 0
fi

t0=$(date +%s)
total=0
absorbed=()
for scenario in run merge; do
  # how many calls of each class the scenario makes, without a fault
  rm -rf "$work/d" && mkdir -p "$work/d"
  [ "$scenario" = run ] && cp "$pre"/* "$work/d/"
  if [ "$scenario" = run ]; then
    EILC_FAULT_COUNT=$work/count "$eilc" "${run_cmd[@]}" || exit 1
  else
    EILC_FAULT_COUNT=$work/count "$eilc" "${merge_cmd[@]}" || exit 1
  fi
  line="$scenario:"
  for c in "${classes[@]}"; do
    read -r count nsites < <(sed -n "s/^$c //p" "$work/count")
    [ -n "${count:-}" ] || { echo "sweep: unknown class '$c'" >&2; exit 2; }
    for ((n = 1; n <= count; n++)); do
      one "$c" "$n" "$scenario"
    done
    total=$((total + count))
    line="$line $c $count ($nsites sites)"
  done
  echo "sweep: $line"
  echo "sweep: $scenario: exit 1: ${ended["$scenario 1"]:-0}, exit 2: ${ended["$scenario 2"]:-0}," \
    "exit 0 with the uninterrupted outputs: ${ended["$scenario 0"]:-0}${absorbed[*]:+ (}${absorbed[*]}${absorbed[*]:+)}"
  absorbed=()
done
echo "sweep: $total faults injected in $(($(date +%s) - t0)) s; $failures failed"
[ $failures -eq 0 ]

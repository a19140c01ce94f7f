#!/usr/bin/env bash
# Fault-injection sweep of the offline commands (as tests/fault/sweep.sh does for run and merge):
# every allocation, write, rename and sync of `eilc step` (U_NEXT, the report and the trace,
# with a baseline), `eilc simulate` (the log and the truth file, with an input) and `eilc evaluate -o`
# fails in turn (tests/fault/fault.c, EILC_FAULT=CLASS:N), each output existing before with
# other contents, and after each:
#   - eilc exited 1 with a message (never 2, a usage or configuration error; not a signal; no
#     sanitizer report), or 0 with every output exactly the uninterrupted one;
#   - every output is either as it was before or exactly the uninterrupted one; no temporary
#     file, no lock file left;
#   - the outputs are one set and the message says so truthfully: "nothing was written" only
#     when every output is as it was; step and simulate name those written ("written: PATH")
#     when a failure came after some were renamed into place;
#   - the command again without the fault writes the uninterrupted outputs.
#
#   tests/fault/offline_sweep.sh EILC_FAULT_BINARY [CLASS...]   (classes: alloc write rename sync)
#
# ctest "fault_sweep_offline" (label fault, in a build with -DEILC_FAULT_INJECTION=ON).
set -uo pipefail
[ $# -ge 1 ] || { echo "usage: $0 EILC_FAULT_BINARY [CLASS...]" >&2; exit 2; }
eilc=$(realpath "$1")
shift
classes=("$@")
[ ${#classes[@]} -gt 0 ] || classes=(alloc write rename sync)
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/eilc-fault-offline.XXXXXX")
trap 'rm -rf "$work"' EXIT
export OPENBLAS_NUM_THREADS=1
export ASAN_OPTIONS=detect_leaks=1:exitcode=86 UBSAN_OPTIONS=halt_on_error=1:exitcode=87
unset EILC_FAULT EILC_FAULT_COUNT

# The inputs: the mass-spring-damper with its Kalman filter, N = 8; a trial, a baseline, an input.
in=$work/in
mkdir -p "$in"
cfg=$in/cfg.yaml
cp "$src/tests/offline/msd.yaml" "$cfg"
small=(--set sampling.N=8 --set reference.fir_length=2)
"$eilc" simulate "$cfg" "${small[@]}" -o "$in/trial0.csv" --truth "$in/truth0.csv" &&
  "$eilc" step "$cfg" "${small[@]}" --trial "$in/trial0.csv" -o "$in/u1.csv" &&
  "$eilc" simulate "$cfg" "${small[@]}" --input "$in/u1.csv" --iteration 1 -o "$in/trial1.csv" \
    --truth "$in/truth1.csv" || { echo "offline_sweep: the inputs failed" >&2; exit 1; }

d=$work/d
ref=$work/ref
mkdir -p "$ref"
# scenario -> its command (outputs in $d) and its outputs
command_of() {
  case $1 in
    step) echo step "$cfg" "${small[@]}" --trial "$in/trial1.csv" --baseline "$in/trial0.csv" \
      --iteration 1 -o "$d/u.csv" --report "$d/r.yaml" --trace "$d/tr.csv" ;;
    simulate) echo simulate "$cfg" "${small[@]}" --input "$in/u1.csv" --iteration 1 \
      -o "$d/t.csv" --truth "$d/z.csv" ;;
    evaluate) echo evaluate "$in/truth0.csv" "$in/truth1.csv" -o "$d/rho.csv" ;;
  esac
}
outputs_of() {
  case $1 in
    step) echo u.csv r.yaml tr.csv ;;
    simulate) echo t.csv z.csv ;;
    evaluate) echo rho.csv ;;
  esac
}
# the outputs before: other contents
prepare() { # SCENARIO
  rm -rf "$d"
  mkdir -p "$d"
  local f
  for f in $(outputs_of "$1"); do echo "old $f" >"$d/$f"; done
}

failures=0
declare -A ended
fail() { # CLASS N SCENARIO WHAT
  echo "FAIL $1:$2 $3: $4" >&2
  sed 's/^/    /' "$work/err" | head -20 >&2
  failures=$((failures + 1))
}

one() { # CLASS N SCENARIO
  local c=$1 n=$2 s=$3 st=0 f old=0 new=0
  prepare "$s"
  # shellcheck disable=SC2046 # the command's words (paths without blanks)
  EILC_FAULT=$c:$n "$eilc" $(command_of "$s") >"$work/out" 2>"$work/err" || st=$?
  ended["$s $st"]=$((${ended["$s $st"]:-0} + 1))
  if [ $st -ne 0 ] && [ $st -ne 1 ]; then
    fail "$c" "$n" "$s" "exit $st (2: a configuration error for a runtime fault; else a crash, a signal or a sanitizer)"
    return
  fi
  if grep -q -e 'Sanitizer' -e 'runtime error' "$work/err"; then
    fail "$c" "$n" "$s" "a sanitizer's report"
    return
  fi
  [ $st -eq 0 ] || grep -q '^eilc: ' "$work/err" || fail "$c" "$n" "$s" "exit $st without a message"
  for f in $(outputs_of "$s"); do
    if [ "$(cat "$d/$f" 2>/dev/null)" = "old $f" ]; then
      old=$((old + 1))
    elif cmp -s "$d/$f" "$ref/$f"; then
      new=$((new + 1))
    else
      fail "$c" "$n" "$s" "$f is neither as it was nor the uninterrupted one"
    fi
  done
  if ls "$d" | grep -q -e '\.tmp\.' -e '\.lock$'; then
    fail "$c" "$n" "$s" "left behind: $(ls "$d" | grep -e '\.tmp\.' -e '\.lock$' | tr '\n' ' ')"
  fi
  [ $st -ne 0 ] || [ $old -eq 0 ] || fail "$c" "$n" "$s" "exit 0, but an output was not written"
  # (a failure after the command, flushing standard output, is said as that)
  if [ $st -ne 0 ] && [ "$s" != evaluate ] && [ $new -gt 0 ] &&
     ! grep -q "cannot write to standard output" "$work/err"; then
    grep -q "nothing was written" "$work/err" && fail "$c" "$n" "$s" "'nothing was written', but $new output(s) were"
    grep -q "; written: " "$work/err" || fail "$c" "$n" "$s" "$new output(s) written, not named"
  fi
  if [ $new -gt 0 ] && grep -q "nothing was written" "$work/err"; then
    fail "$c" "$n" "$s" "'nothing was written', but $new output(s) were"
  fi
  # shellcheck disable=SC2046
  "$eilc" $(command_of "$s") >"$work/out" 2>"$work/err" || { fail "$c" "$n" "$s" "again without the fault: failed"; return; }
  for f in $(outputs_of "$s"); do
    cmp -s "$d/$f" "$ref/$f" || fail "$c" "$n" "$s" "again without the fault: $f differs"
  done
}

t0=$(date +%s)
total=0
for s in step simulate evaluate; do
  # the uninterrupted outputs, and how many calls of each class the command makes
  prepare "$s"
  # shellcheck disable=SC2046
  EILC_FAULT_COUNT=$work/count "$eilc" $(command_of "$s") >/dev/null 2>&1 ||
    { echo "offline_sweep: $s without a fault failed" >&2; exit 1; }
  for f in $(outputs_of "$s"); do cp "$d/$f" "$ref/$f"; done
  line="$s:"
  for c in "${classes[@]}"; do
    read -r count nsites < <(sed -n "s/^$c //p" "$work/count")
    [ -n "${count:-}" ] || { echo "offline_sweep: unknown class '$c'" >&2; exit 2; }
    for ((n = 1; n <= count; n++)); do
      one "$c" "$n" "$s"
    done
    total=$((total + count))
    line="$line $c $count ($nsites sites)"
  done
  echo "offline_sweep: $line"
  echo "offline_sweep: $s: exit 1: ${ended["$s 1"]:-0}, exit 0 with the uninterrupted outputs: ${ended["$s 0"]:-0}"
done
echo "offline_sweep: $total faults injected in $(($(date +%s) - t0)) s; $failures failed"
[ $failures -eq 0 ]

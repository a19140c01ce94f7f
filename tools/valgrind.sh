#!/usr/bin/env bash
# Memcheck the program and the unit tests: no invalid access, no use of uninitialised values, no
# leak (definite, indirect or possible). "Still reachable" blocks are not counted (OpenBLAS keeps
# its thread pool and buffers until exit, by design).
#   tools/valgrind.sh
# Builds a Debug binary without sanitizers in build-valgrind/, then runs under valgrind:
#   (a) short lifted runs (one job; two jobs with 2 OpenBLAS threads each) and (b) a short
#       Riccati run (two jobs) of configs/paper.yaml,
#   (c) a run with a bad configuration (exit 2 expected, still no leak),
#   (p) plugin plants: runs of the two-link arm and of the joint as a plugin, check-model, a
#       library that is not one and one cut short (exit 2),
#   (e) every unit test binary build-valgrind/tests/test_*
# ((d), an interrupted run, is not done here: tests/test_reliability.c covers the signals).
# Prints per run the exit status and memcheck's error and leak summary; exits non-zero if any
# run has a memcheck error, a leak, or an unexpected exit status. Logs: build-valgrind/vg-*.log.
# tools/valgrind.supp holds the suppressions (see the comments there).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v valgrind >/dev/null 2>&1; then
  tools/deps.sh --dev
fi
tools/deps.sh

build=build-valgrind
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DEILC_WERROR=ON -DEILC_SANITIZE=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" >/dev/null

out="$build/vg-out"
rm -rf "$out"
mkdir -p "$out"

vg=(valgrind --tool=memcheck --leak-check=full
    --show-leak-kinds=definite,indirect,possible
    --errors-for-leak-kinds=definite,indirect,possible
    --error-exitcode=99 --track-origins=yes --num-callers=30
    --suppressions=tools/valgrind.supp)

failed=0
summary=()

# field REGEX LOG: the number in the last line of LOG matching REGEX (empty if none).
field() {
  { grep -Eo "$1" "$2" || true; } | tail -1 | { grep -Eo '[0-9,]+' || true; } | tr -d ,
}

# run NAME EXPECTED_STATUS COMMAND...: memcheck one command, report, remember failures.
run() {
  local name="$1" want="$2"
  shift 2
  local log="$build/vg-$name.log"
  local t0 rc
  t0=$(date +%s)
  set +e
  "${vg[@]}" --log-file="$log" "$@" >"$build/vg-$name.out" 2>&1
  rc=$?
  set -e
  local errors definite indirect possible reachable suppressed
  errors=$(field 'ERROR SUMMARY: [0-9,]+ errors' "$log")
  definite=$(field 'definitely lost: [0-9,]+ bytes' "$log")
  indirect=$(field 'indirectly lost: [0-9,]+ bytes' "$log")
  possible=$(field 'possibly lost: [0-9,]+ bytes' "$log")
  reachable=$(field 'still reachable: [0-9,]+ bytes' "$log")
  suppressed=$(field 'suppressed: [0-9,]+ bytes' "$log")
  if grep -q 'All heap blocks were freed' "$log"; then
    definite=0 indirect=0 possible=0 reachable=0
  fi
  local verdict=ok
  if [ "$rc" -ne "$want" ] || [ "${errors:-1}" != 0 ] || [ "${definite:-0}" != 0 ] ||
     [ "${indirect:-0}" != 0 ] || [ "${possible:-0}" != 0 ]; then
    verdict=FAILED
    failed=$((failed + 1))
  fi
  local line
  line=$(printf '%-34s exit %3d (want %d)  errors %s  lost: definite %s, indirect %s, possible %s; reachable %s, suppressed %s  %ds  %s' \
    "$name" "$rc" "$want" "${errors:-?}" "${definite:-0}" "${indirect:-0}" "${possible:-0}" \
    "${reachable:-0}" "${suppressed:-0}" "$(($(date +%s) - t0))" "$verdict")
  echo "$line"
  summary+=("$line")
  if [ "$verdict" = FAILED ]; then
    echo "  --- $log:" >&2
    grep -E -A25 '^==[0-9]+== (Invalid|Conditional|Use of|Syscall param|Mismatched|[0-9,]+ bytes in)' \
      "$log" | head -60 >&2 || true
    echo "  --- output:" >&2
    tail -5 "$build/vg-$name.out" >&2 || true
  fi
}

short=(--runs 2 --set ilc.iterations=3 --set sampling.N=200 --quiet)
run paper-lifted 0 "$build/eilc" run configs/paper.yaml -o "$out/lifted.csv" \
  --set ilc.solver=lifted --jobs 1 "${short[@]}"
# worker threads and OpenBLAS's own thread pool
run paper-lifted-threads 0 "$build/eilc" run configs/paper.yaml -o "$out/lifted2.csv" \
  --set ilc.solver=lifted --jobs 2 --blas-threads 2 "${short[@]}"
run paper-riccati 0 "$build/eilc" run configs/paper.yaml -o "$out/riccati.csv" \
  --set ilc.solver=riccati --jobs 2 "${short[@]}"
run bad-config 2 "$build/eilc" run tests/configs/bad/multiple_errors.yaml -o "$out/bad.csv"
run bad-override 2 "$build/eilc" run configs/paper.yaml -o "$out/bad.csv" \
  --set ilc.lamda=1 --set 'cases[9].Wu=1' --set 'estimator.R=[1e-3,'

# plugin plants (issue 13): a dlopen'd model with the EKF, two jobs; check-model; a loading error
plugins="$PWD/$build/examples/plugins"
run plugin-two-link 0 "$build/eilc" run configs/plugins/two_link.yaml -o "$out/two_link.csv" \
  --set "plant.library=$plugins/libtwo_link_flexible.so" --jobs 2 "${short[@]}"
run plugin-flexible-joint 0 "$build/eilc" run configs/plugins/flexible_joint.yaml \
  -o "$out/plugin_joint.csv" --set "plant.library=$plugins/libflexible_joint.so" --jobs 2 \
  "${short[@]}"
run plugin-check-model 0 "$build/eilc" check-model configs/plugins/pendulum.yaml \
  --set "plant.library=$plugins/libpendulum.so"
run plugin-load-error 2 "$build/eilc" run configs/plugins/pendulum.yaml -o "$out/bad.csv" \
  --set "plant.library=$PWD/tools/valgrind.sh"
# a library cut short: read and refused before dlopen (plants/plugin_elf.c)
head -c 9000 "$plugins/libpendulum.so" >"$out/cut.so"
run plugin-cut-short 2 "$build/eilc" run configs/plugins/pendulum.yaml -o "$out/bad.csv" \
  --set "plant.library=$PWD/$out/cut.so"

for t in "$build"/tests/test_*; do
  [ -x "$t" ] || continue
  # the tests find their data through absolute paths compiled in; OPENBLAS_NUM_THREADS as ctest
  OPENBLAS_NUM_THREADS=1 run "$(basename "$t")" 0 "$t"
done

echo
echo "valgrind: ${#summary[@]} runs, $failed failed (logs in $build/vg-*.log)"
[ "$failed" -eq 0 ]

#!/usr/bin/env bash
# Fresh machine: install what is missing, build (warnings are errors), run the test suite.
#   tools/test.sh                 Release build in build/, all tests
#   tools/test.sh --sanitize      AddressSanitizer + UBSan build in build-asan/, all tests, and
#                                 eilc-fault with its fault-injection tests (label fault:
#                                 tests/fault/, a leak or a crash on any failed call is an error)
#   extra arguments after -- go to ctest (e.g. tools/test.sh -- -R lifted)
set -euo pipefail
cd "$(dirname "$0")/.."

build=build
cmake_args=(-DCMAKE_BUILD_TYPE=Release -DEILC_WERROR=ON)
if [ "${1:-}" = "--sanitize" ]; then
  build=build-asan
  cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DEILC_WERROR=ON -DEILC_SANITIZE=ON
    -DEILC_FAULT_INJECTION=ON)
  shift
fi
[ "${1:-}" = "--" ] && shift

tools/deps.sh
cmake -S . -B "$build" "${cmake_args[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)"
# The Slurm test (label slurm) brings up a one-node cluster, installing Slurm as root: not for
# every developer run. .ci/run runs it; so does `tools/test.sh -- -L slurm` (any -L/-LE given
# replaces this default).
labels=(-LE slurm)
for a in "$@"; do
  case $a in -L | -LE | --label-regex | --label-exclude) labels=() ;; esac
done
# --no-tests=error: a run that executes no test is a failure
ctest --test-dir "$build" --output-on-failure --no-tests=error -j "$(nproc)" "${labels[@]}" "$@"

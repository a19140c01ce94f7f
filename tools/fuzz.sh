#!/usr/bin/env bash
# Fuzz the configuration loader (tests/fuzz/fuzz_config.c) with libFuzzer, ASan and UBSan.
#   tools/fuzz.sh [SECONDS]     default 60; CI runs a short smoke run (tools/fuzz.sh 20)
# Builds build-fuzz/fuzz_config from the library (src/*.c but the command line); seeds
# build-fuzz/corpus (kept between runs, so the coverage found accumulates) with configs/*.yaml,
# tests/configs/**/*.yaml and tests/reference/*.yaml; runs for SECONDS; prints the number of
# executions. Exits non-zero if a crash, leak or timeout was found; the reproducer is left in
# build-fuzz/ (crash-*, leak-*, timeout-*, oom-*): replay it with
#   build-fuzz/fuzz_config build-fuzz/crash-...
# Environment: FUZZ_ARGS adds libFuzzer options (e.g. FUZZ_ARGS="-jobs=2 -workers=2").
set -euo pipefail
cd "$(dirname "$0")/.."

secs="${1:-60}"
case "$secs" in
  '' | *[!0-9]*) echo "usage: tools/fuzz.sh [SECONDS]" >&2; exit 2 ;;
esac

if ! command -v clang >/dev/null 2>&1; then
  tools/deps.sh --dev
fi

out=build-fuzz
mkdir -p "$out/corpus"

# -O1 -g: the usual libFuzzer build; every UBSan finding aborts, so it counts as a crash.
clang -g -O1 -fno-omit-frame-pointer \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -std=c11 -Wall -Wextra \
  -D_POSIX_C_SOURCE=200809L -DEILC_VERSION='"fuzz"' -Iinclude -Isrc \
  -I/usr/include/x86_64-linux-gnu/openblas-pthread \
  tests/fuzz/fuzz_config.c $(ls src/*.c | grep -v '^src/cli\.c$') \
  -lyaml -llapacke -lopenblas -lpthread -lm -o "$out/fuzz_config"

# Seeds: named by content, so re-seeding does not duplicate them.
shopt -s nullglob globstar
nseeds=0
for f in configs/*.yaml tests/configs/**/*.yaml tests/reference/*.yaml; do
  sum=$(sha1sum "$f" | cut -c1-16)
  cp -f "$f" "$out/corpus/seed-$sum"
  nseeds=$((nseeds + 1))
done

# Seeds for the override path: the target takes a first line with '=' as a --set.
i=0
for o in 'ilc.lambda=2' 'cases[0].Wu=0.5' 'cases=[{name: a, Wu: 1}, {name: b}]' \
         'plant.x0=[1, 2, 3, 4]' 'controller.kp=' 'output.csv="r/a\x85b.csv"' \
         'sampling={N: 200}' 'cases[1]={name: "\u2028"}'; do
  { printf '%s\n' "$o"; cat configs/paper.yaml; } >"$out/corpus/seed-override-$i"
  i=$((i + 1))
done

# Dictionary: the schema's words and YAML's punctuation help the fuzzer past the key checks.
dict="$out/config.dict"
{
  for w in plant controller sampling reference estimator ilc montecarlo cases output \
           type flexible_joint Jm Ja k1 k3 d fv fc mu_k alpha beta arm_length gear_ratio \
           process_noise_var measurement_noise_var x0 kp Ts N amplitude fir_length fir_passes \
           ekf Q R P0 iterations Wu lambda weighting covariance identity scale_weights solver \
           lifted riccati runs seed name csv trajectories true false null .nan .inf \
           '---' '...' '<<' '!!str' '!!int' '&a' '*a' '? ' ': ' '- ' '{' '}' '[' ']' "'" \
           '#' '|' '>' '1e308' '-0' '9223372036854775807' 'cases[0].' '=' ; do
    printf '"%s"\n' "$w"
  done
  printf '%s\n' '"\""' '"\\"' '"\x0a"' '"\x09"' '"\xc2\x85"' '"\xef\xbb\xbf"'
} >"$dict"

# Reproducers of earlier runs: replay them; the ones that no longer fail go to $out/fixed/.
stale=0
for f in "$out"/crash-* "$out"/leak-* "$out"/timeout-* "$out"/oom-*; do
  if "$out/fuzz_config" -timeout=10 "$f" >"$out/replay.log" 2>&1; then
    mkdir -p "$out/fixed"
    mv "$f" "$out/fixed/"
    echo "fuzz: $f no longer fails (moved to $out/fixed/)" >&2
  else
    echo "fuzz: $f still fails:" >&2
    grep -E -A20 '^==[0-9]+==ERROR|runtime error|fuzz_config: ' "$out/replay.log" | head -30 >&2 || true
    stale=$((stale + 1))
  fi
done
if [ "$stale" -gt 0 ]; then
  echo "fuzz: FAILED: $stale reproducer(s) of earlier runs still fail" >&2
  exit 1
fi

before=$(find "$out/corpus" -type f | wc -l)
echo "fuzz: $secs s on $before corpus files ($nseeds seeds) -> $out/fuzz.log" >&2
set +e
# shellcheck disable=SC2086
ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1}" \
UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
  "$out/fuzz_config" -max_total_time="$secs" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -dict="$dict" -artifact_prefix="$out/" -print_final_stats=1 ${FUZZ_ARGS:-} \
  "$out/corpus" >"$out/fuzz.log" 2>&1
rc=$?
set -e

execs=$(grep -h 'stat::number_of_executed_units' "$out/fuzz.log" | awk '{s += $2} END {print s + 0}')
rate=$(grep -h 'stat::average_exec_per_sec' "$out/fuzz.log" | awk '{s += $2} END {print s + 0}')
after=$(find "$out/corpus" -type f | wc -l)
cov=$(grep -Eo 'cov: [0-9]+' "$out/fuzz.log" | tail -1 | cut -d' ' -f2)
echo "fuzz: $execs executions in $secs s ($rate/s), coverage ${cov:-?} edges," \
  "corpus $before -> $after files"

found=("$out"/crash-* "$out"/leak-* "$out"/timeout-* "$out"/oom-*)
if [ "$rc" -ne 0 ] || [ ${#found[@]} -gt 0 ]; then
  grep -E -A40 '^==[0-9]+==ERROR|runtime error|fuzz_config: |Test unit written|Timeout|out-of-memory' \
    "$out/fuzz.log" | head -80 >&2 || true
  echo "fuzz: FAILED (libFuzzer exit $rc); reproducers: ${found[*]:-none}" >&2
  exit 1
fi
echo "fuzz: no crash, leak or timeout"

#!/usr/bin/env bash
# Fuzz eilc's parsers with libFuzzer, ASan and UBSan: one target per parser, tests/fuzz/fuzz_NAME.c.
#   tools/fuzz.sh [SECONDS] [TARGET...]   each TARGET for SECONDS (default 60), one after the
#                                         other, one libFuzzer process; default: every target
# Targets:
#   config       the configuration loader (YAML with its aliases, every section), a first line
#                with '=' as a --set
#   set          --set PATH=VALUE overrides, one a line, on two fixed configurations
#   reference    reference.file, read through the loader
#   triallog     the trial logs of eilc step / simulate --input / evaluate (triallog.c)
#   results_csv  the results CSV reader of --resume and merge
#   journal      the journal reader of --resume (OUT.csv.partial)
#   stepreport   the report of eilc step (STEP.yaml), which eilc writes and does not read: its
#                content from the input, the text parsed back by libyaml
#   plugin       the plugin loader on ELF files (plants/plugin_elf.c, plugin_load.c): the check of
#                the bytes in the fuzzer's process, each load of a file it accepts in a child
#                process, whose end tells a refusal (a message), a load, or a fault of the
#                library's own code (its initialisers: the crash guard's case) from a crash of
#                the loader or of eilc's checks (a finding; tests/fuzz/fuzz_plugin.c). Seeds:
#                the example plugins and variants of tests/plugins/oscillator.c built with cc
#                and clang, with DT_HASH, DT_RELR, without RELRO or section headers, then cut
#                short and with their class and machine patched
# CI runs a smoke run of every target (.ci/run: tools/fuzz.sh 10).
#
# Builds build-fuzz/fuzz_TARGET from the library (src/*/*.c but the command line, compiled once
# into build-fuzz/obj and again only when a source or header changes) and tests/fuzz/fuzz_common.c;
# seeds build-fuzz/TARGET/corpus (kept between runs, so the coverage found accumulates) from the
# repository's files; runs; prints per target the executions, the time, the coverage (edges) and
# the corpus. Exits non-zero if a target found a crash, leak or timeout; the reproducer is left in
# build-fuzz/TARGET/ (crash-*, leak-*, timeout-*, oom-*): replay it with
#   build-fuzz/fuzz_TARGET build-fuzz/TARGET/crash-...
# Reproducers of earlier runs are replayed first; those that no longer fail move to
# build-fuzz/TARGET/fixed/. Every finding becomes a regression test (a rule file or a unit test).
# Environment: FUZZ_ARGS adds libFuzzer options (e.g. FUZZ_ARGS=-runs=1000000 stops a target
# after that many executions).
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  echo "usage: tools/fuzz.sh [SECONDS] [TARGET...]; targets: ${all[*]}" >&2
  exit 2
}
all=()
for f in tests/fuzz/fuzz_*.c; do
  t=${f#tests/fuzz/fuzz_}
  t=${t%.c}
  [ "$t" = common ] || all+=("$t")
done

secs=60
if [ $# -gt 0 ]; then
  case "$1" in
    '' | *[!0-9]*) ;;
    *) secs=$1; shift ;;
  esac
fi
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  if [ ! -f "tests/fuzz/fuzz_$t.c" ] || [ "$t" = common ]; then usage; fi
done

if ! command -v clang >/dev/null 2>&1; then
  tools/deps.sh --dev
fi

out=build-fuzz
mkdir -p "$out/obj"

# -O1 -g: the usual libFuzzer build; every UBSan finding aborts, so it counts as a crash.
# shellcheck disable=SC2054 # -fsanitize takes a list
cflags=(-g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined
  -std=c11 -Wall -Wextra -D_POSIX_C_SOURCE=200809L -DEILC_VERSION='"fuzz"' -Iinclude -Isrc
  -I/usr/include/x86_64-linux-gnu/openblas-pthread)
libs=(-lyaml -llapacke -lopenblas -lpthread -lm)

# The library and the shared harness, compiled without libFuzzer's main: an object is rebuilt
# when its source, or any header, is newer.
# shellcheck disable=SC2012 # the names have no blanks
newest_header=$(ls -t include/eilc/*.h src/*/*.h src/*/*/*.h tests/fuzz/*.h | head -1)
sources=()
objects=() # of the sources there are now (an object of a file since moved or removed is not linked)
for f in src/*/*.c src/*/*/*.c tests/fuzz/fuzz_common.c; do
  # the programs' own mains: the command line and the man page writer
  [ "$f" = src/cli/cli.c ] || [ "$f" = src/cli/mkman.c ] && continue
  o="$out/obj/$(basename "$f" .c).o"
  objects+=("$o")
  if [ ! -e "$o" ] || [ "$f" -nt "$o" ] || [ "$newest_header" -nt "$o" ]; then
    sources+=("$f")
  fi
done
if [ ${#sources[@]} -gt 0 ]; then
  # shellcheck disable=SC2016 # $@ and $(basename) are the inner shell's
  printf '%s\n' "${sources[@]}" | xargs -P 2 -I{} sh -c \
    'clang "$@" -fsanitize=fuzzer-no-link -c {} -o "'"$out"'/obj/$(basename {} .c).o"' \
    clang "${cflags[@]}"
fi
for t in "${targets[@]}"; do
  clang "${cflags[@]}" -fsanitize=fuzzer "tests/fuzz/fuzz_$t.c" "${objects[@]}" "${libs[@]}" \
    -o "$out/fuzz_$t"
done

shopt -s nullglob globstar

# Seeds: named by content, so that seeding again does not duplicate them.
seed() { # seed TARGET FILE...
  local t=$1 f sum
  shift
  for f in "$@"; do
    sum=$(sha1sum "$f" | cut -c1-16)
    cp -f "$f" "$out/$t/corpus/seed-$sum"
  done
}
seed_text() { # seed_text TARGET TEXT
  local tmp
  tmp=$(mktemp)
  printf '%s' "$2" >"$tmp"
  seed "$1" "$tmp"
  rm -f "$tmp"
}
# The results CSVs of the repository (header case,run,iteration,...).
results_csvs() {
  local f
  for f in tests/golden/expected/*.csv tests/reference/*.csv; do
    if [ "$(head -c 15 "$f")" = "case,run,iterat" ]; then echo "$f"; fi
  done
}
# The key paths of the configuration tables (docs/configuration.md).
key_paths() {
  # shellcheck disable=SC2016 # the backquotes are the page's
  grep -o '^| `[a-z_]*\(\.[A-Za-z0-9_]*\)\?`' docs/configuration.md | tr -d '|` ' | sort -u
}

seeds_config() {
  seed config configs/*.yaml tests/configs/**/*.yaml tests/reference/*.yaml
  # the override path: the target takes a first line with '=' as a --set
  local o
  for o in 'ilc.lambda=2' 'cases[0].Wu=0.5' 'cases=[{name: a, Wu: 1}, {name: b}]' \
           'plant.x0=[1, 2, 3, 4]' 'controller.kp=' 'output.csv="r/a\x85b.csv"' \
           'sampling={N: 200}' 'cases[1]={name: "\u2028"}'; do
    seed_text config "$o"$'\n'"$(cat configs/paper.yaml)"
  done
}
seeds_set() {
  local k o
  for k in $(key_paths); do
    seed_text set "$k=1"
    seed_text set "$k=[0.5, 2]"$'\n'"$k=[[1]]"
  done
  # the examples of docs/usage.md and a few sequences of overrides
  for o in 'ilc.lambda=10' "cases[1].Wu=0.5" 'estimator.R=[1e-3, 1e-3]' \
           'cases=[{name: only, Wu: 0.1, lambda: 1}]' 'controller.kp=2' 'ilc.solver=lifted' \
           $'sampling.N=20\nreference.fir_length=3\ncases[0].name="#1"' \
           $'plant.type=lti\nplant.A=[[0.5]]\nplant.Bu=1\nplant.Cy=1\nplant.Cz=[[1], [2]]' \
           $'reference={amplitude: [1, 2]}\ncases[1]={name: x, We: [[1, 0], [0, 2]]}' \
           $'cases[5].Wu=1\nmodel.Ja=0.05\noutput.trajectories='; do
    seed_text set "$o"
  done
}
seeds_reference() {
  seed reference tests/configs/**/*.csv tests/reference/ref_lti_reffile_r.csv
  seed_text reference $'r1, r2\n0,1\n0.5,-1e-3\r\n0.25 , 2\n\n'
  seed_text reference $'"r, the step"\n1\n2\n3\n'
  seed_text reference $'1.5\n-2\n3e-300\n-0\n.5\n5.\n+1e+2\n'
}
seeds_results_csv() {
  local f tmp
  # shellcheck disable=SC2046 # paths without blanks
  seed "$1" $(results_csvs)
  tmp=$(mktemp)
  for f in $(results_csvs); do
    head -c -7 "$f" >"$tmp" # a torn last line
    seed "$1" "$tmp"
    { head -n 8 "$f"; echo '# incomplete: 1 of 2 runs missing: case Test 1 run 1;'; } >"$tmp"
    seed "$1" "$tmp"
  done
  # complete runs (K = 5: 6 rows) of the names a reader could misread, as eilc writes them
  local name m k
  {
    echo 'case,run,iteration,rho,rmse,rmse_est'
    for name in '"#1"' '"a,b"' '" q"""' '"# incomplete"' 'Test 1'; do
      for m in 0 2; do
        for k in 0 1 2 3 4 5; do
          echo "$name,$m,$k,$((100 - 10 * k)).5,0.$((k + 1))25,1e-$((300 + k))"
        done
      done
    done
    echo '"#1",1,0,100,1,1'
  } >"$tmp"
  seed "$1" "$tmp"
  rm -f "$tmp"
}
seeds_triallog() {
  local d
  d=$(mktemp -d)
  seed triallog tests/logs/bad/*.csv
  # good logs of the joint as eilc simulate writes them (t, u, qm, acc, r), some with r absent
  if [ -x build/eilc ]; then # tools/test.sh built it
    build/eilc simulate tests/offline/joint.yaml --set sampling.N=40 -o "$d/a.csv" >/dev/null 2>&1 &&
      seed triallog "$d/a.csv"
  fi
  seed_text triallog $'t,u,qm,acc\n0,0,1,2\n0.001,0,1,2\n0.002,1e-3,-1,2\n'
  seed_text triallog $'acc,"qm",t,u,r\r\n1,2,0,0,0\r\n1,2,0.001,0,0\r\n'
  rm -rf "$d"
}
seeds_stepreport() {
  # the report's content as the target reads it: flags, 13 doubles, N, delay, dof (int32), then
  # the case, solver and estimator names (NUL-separated); the numbers of a golden report
  local tmp name
  tmp=$(mktemp)
  for name in kf 'Test 1' '*x' 'a: b' null yes '[x' $'\xff\xfe' '' ' q"' $'\xe2\x80\xa8'; do
    for flags in 0 15 7; do
      python3 -c 'import struct, sys
flags, name = int(sys.argv[1]), sys.argv[2].encode("utf-8", "surrogateescape")
v = [0.046630743764748787, 0.048062755032967745, 97.020538528769961, 0.90909090909090906,
     0.12760944010714909, 0.13382565742098682, 1.8618052665898779, 1.6545137517182524,
     2.3830321337023253, 0.050635615968579739, 7.3777589082278663, 0.045, 0.089696195570136666]
sys.stdout.buffer.write(bytes([flags]) + struct.pack("<13d3i", *v, 200, 0, 2) + name +
                        b"\0lifted\0ekf")' "$flags" "$name" >"$tmp"
      seed stepreport "$tmp"
    done
  done
  rm -f "$tmp"
}
seeds_plugin() {
  local d f cc flags v size n=0
  d=$(mktemp -d)
  for cc in cc clang; do
    command -v "$cc" >/dev/null 2>&1 || continue
    for flags in "-O2" "-O0 -Wl,--hash-style=sysv" "-O2 -Wl,-z,pack-relative-relocs" \
                 "-O2 -Wl,-z,norelro -Wl,-z,noseparate-code" "-O1 -s"; do
      n=$((n + 1))
      # shellcheck disable=SC2086 # flags are words
      for f in examples/plugins/*.c; do
        "$cc" -shared -fPIC $flags -Iinclude "$f" -lm -o "$d/$(basename "$f" .c)-$n.so" 2>/dev/null || true
      done
      for v in GOOD MISBEHAVE NO_SYMBOL BAD_ABI INTEGRATOR; do
        "$cc" -shared -fPIC $flags -Iinclude -DVARIANT="$v" tests/plugins/oscillator.c -lm \
          -o "$d/osc-$v-$n.so" 2>/dev/null || true
      done
    done
  done
  for f in "$d"/*.so; do
    seed plugin "$f"
  done
  # cut short and patched copies of a few
  for f in "$d"/osc-GOOD-1.so "$d"/pendulum-2.so "$d"/osc-MISBEHAVE-3.so; do
    [ -f "$f" ] || continue
    size=$(wc -c <"$f")
    for n in 16 64 700 $((size / 2)) $((size - 200)) $((size - 1)); do
      head -c "$n" "$f" >"$d/cut.so"
      seed plugin "$d/cut.so"
    done
    cp "$f" "$d/p.so" && printf '\001' | dd of="$d/p.so" bs=1 seek=4 conv=notrunc status=none
    seed plugin "$d/p.so"
    cp "$f" "$d/p.so" && printf '\267\000' | dd of="$d/p.so" bs=1 seek=18 conv=notrunc status=none
    seed plugin "$d/p.so"
  done
  rm -rf "$d"
}
seeds_journal() {
  seeds_results_csv journal
  seed_text journal $'# eilc journal: config-hash 0123456789abcdef, runs 0:3\ncase,run,iteration,rho,rmse,rmse_est\n'
}

# Dictionaries: the words that get the fuzzer past each parser's checks.
dict_words() {
  case "$1" in
    config | set)
      printf '%s\n' plant controller sampling reference estimator ilc montecarlo cases output \
        type flexible_joint lti Jm Ja k1 k3 d fv fc mu_k alpha beta arm_length gear_ratio \
        process_noise_var measurement_noise_var x0 kp Ts N amplitude fir_length fir_passes \
        file ekf kf stationary_kf none oracle motor_only Q R P0 A Bu Br G Cy Dyu Dyr Cz Dzu Dzr \
        process_noise_cov measurement_noise_cov model iterations Wu lambda weighting \
        covariance identity scale_weights solver lifted riccati We runs seed name csv \
        trajectories true false null .nan .inf '---' '...' '<<' '!!str' '!!int' '&a' '*a' \
        '? ' ': ' '- ' '{' '}' '[' ']' "'" '#' '|' '>' '1e308' '-0' '9223372036854775807' \
        'cases[0].' '=' '[[1, 0], [0, 1]]'
      ;;
    reference)
      printf '%s\n' ',' '"' '""' 'r1' 'nan' '.inf' '-Infinity' 'e-308' '1e308' '2.2e-308' \
        '0x1p3' '+' '-' '.' '-0' '9' '   ' '	'
      ;;
    triallog)
      printf '%s\n' 't,u,qm,acc' 't,u,qm,acc,r' ',' '"' 'nan' 'inf' '0.001' '0.002' '1e-3' \
        '-0' '1e308' '"t"' 'qm' 'acc' 'r' 'u'
      ;;
    stepreport)
      printf '%s\n' null true yes on '~' '*' '&' '!' '[' ']' '{' '}' ': ' ' #' '#' '"' "'" \
        '\\' '%' '@' '`' '|' '>' '-' '?' lifted riccati ekf kf none 'Test 1' '1e3' '.inf'
      ;;
    plugin) # and the binary words of write_dict
      printf '%s\n' eilc_plugin_v1 libm.so.6 libc.so.6 GLIBC_2.2.5 GNU
      ;;
    results_csv | journal)
      printf '%s\n' 'case,run,iteration,rho,rmse,rmse_est' '# incomplete:' \
        '# eilc journal: config-hash ' ', runs ' '0:3' '"#1"' '"a,b"' '" q"""' 'Test 1' \
        'covariance scaled' ',0,0,100,' ',2,5,' 'nan' 'inf' '-0' '1e-320' '""' ',' '#'
      ;;
  esac
}
write_dict() { # write_dict TARGET FILE
  local w
  {
    while IFS= read -r w; do
      w=${w//\\/\\\\}
      printf '"%s"\n' "${w//\"/\\\"}"
    done < <(dict_words "$1")
    printf '%s\n' '"\x0a"' '"\x0d\x0a"' '"\x09"' '"\x00"' '"\xc2\x85"' '"\xef\xbb\xbf"'
    # an ELF file's identification, sizes and tags (DT_RELA 7, DT_RELASZ 8, DT_GNU_HASH)
    [ "$1" != plugin ] || printf '%s\n' '"\x7fELF\x02\x01\x01"' '"\x00\x00\x00\x00\x00\x00\x00\x00"' \
      '"\xff\xff\xff\xff"' '"\x07\x00\x00\x00\x00\x00\x00\x00"' '"\x08\x00\x00\x00"' \
      '"\xf5\xfe\xff\x6f"' '"\x18\x00\x00\x00"' '"\x00\x10\x00\x00"'
  } >"$2"
}

max_len() {
  case "$1" in
    config | set) echo 4096 ;;
    plugin) echo 65536 ;; # the seeds are 6 to 17 KB
    *) echo 8192 ;; # the CSV readers: the golden CSVs are 4 KB; a line of reference.file 4 KiB
  esac
}

failed=()
for t in "${targets[@]}"; do
  dir="$out/$t"
  mkdir -p "$dir/corpus"
  "seeds_$t" "$t"
  write_dict "$t" "$out/$t.dict"

  # Reproducers of earlier runs: replay them; the ones that no longer fail go to $dir/fixed/.
  stale=0
  for f in "$dir"/crash-* "$dir"/leak-* "$dir"/timeout-* "$dir"/oom-*; do
    if "$out/fuzz_$t" -timeout=10 "$f" >"$dir/replay.log" 2>&1; then
      mkdir -p "$dir/fixed"
      mv "$f" "$dir/fixed/"
      echo "fuzz $t: $f no longer fails (moved to $dir/fixed/)" >&2
    else
      echo "fuzz $t: $f still fails:" >&2
      grep -E -A20 '^==[0-9]+==ERROR|runtime error|^fuzz: ' "$dir/replay.log" | head -30 >&2 || true
      stale=$((stale + 1))
    fi
  done
  if [ "$stale" -gt 0 ]; then
    echo "fuzz $t: FAILED: $stale reproducer(s) of earlier runs still fail" >&2
    failed+=("$t")
    continue
  fi

  before=$(find "$dir/corpus" -type f | wc -l)
  echo "fuzz $t: $secs s on $before corpus files -> $dir/fuzz.log" >&2
  start=$SECONDS
  set +e
  # shellcheck disable=SC2086 # FUZZ_ARGS are words
  ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1}" \
  UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
    "$out/fuzz_$t" -max_total_time="$secs" -max_len="$(max_len "$t")" -timeout=10 \
    -rss_limit_mb=2048 -dict="$out/$t.dict" -artifact_prefix="$dir/" -print_final_stats=1 \
    ${FUZZ_ARGS:-} "$dir/corpus" >"$dir/fuzz.log" 2>&1
  rc=$?
  set -e
  took=$((SECONDS - start))

  execs=$(grep -h 'stat::number_of_executed_units' "$dir/fuzz.log" | awk '{s += $2} END {print s + 0}')
  rate=$(grep -h 'stat::average_exec_per_sec' "$dir/fuzz.log" | awk '{s += $2} END {print s + 0}')
  after=$(find "$dir/corpus" -type f | wc -l)
  cov=$(grep -Eo 'cov: [0-9]+' "$dir/fuzz.log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -Eo 'ft: [0-9]+' "$dir/fuzz.log" | tail -1 | cut -d' ' -f2)
  echo "fuzz $t: $execs executions in $took s ($rate/s), coverage ${cov:-?} edges" \
    "(${ft:-?} features), corpus $before -> $after files"

  found=("$dir"/crash-* "$dir"/leak-* "$dir"/timeout-* "$dir"/oom-*)
  if [ "$rc" -ne 0 ] || [ ${#found[@]} -gt 0 ]; then
    grep -E -A40 '^==[0-9]+==ERROR|runtime error|^fuzz: |Test unit written|Timeout|out-of-memory' \
      "$dir/fuzz.log" | head -80 >&2 || true
    echo "fuzz $t: FAILED (libFuzzer exit $rc); reproducers: ${found[*]:-none}" >&2
    failed+=("$t")
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no crash, leak or timeout in ${targets[*]}"

#!/usr/bin/env bash
# ctest "keep_going" (issue 22, item 8): `eilc run --keep-going` on a plant whose runs 0, 5 and 7
# (of 10) meet a numerical fault for a seed-dependent reason: the test oscillator's f gives NaN
# above x = 0.28735 (tests/plugins/oscillator.c, variant nan), which only the noise of those
# runs reaches, in trial 2. Checks:
#   - without --keep-going the batch stops at the first fault (exit 1), as before;
#   - with it, exit 1, one line on stderr per failed run (case, run, iteration, message), the
#     CSV holds the 7 runs that complete, and their rows are those of the same runs with the
#     oscillator without the NaN (variant good: the same f below the threshold), byte for byte;
#     the effective file says `# incomplete: 3 of 10 runs missing` and names each failed run
#     (`# failed: case default run M iteration 2: ...`); --jobs 1 and 2 write the same files;
#     the summary counts 7 runs;
#   - merge reports an incomplete shard's missing runs and refuses it;
#   - --resume treats the failed runs as missing: it keeps the 7, computes the 3 again (they fail
#     again, the same way) and ends with the same files.
# usage: keep_going.sh EILC SOURCE_DIR TEST_PLUGINS_DIR
set -uo pipefail
eilc=$(realpath "$1") src=$(realpath "$2") tp=$(realpath "$3")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/eilc-keep-going.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fails=0
ok() { echo "ok: $1"; }
fail() { echo "FAIL: $1"; fails=$((fails + 1)); }

cfg=$src/tests/plugins/oscillator.yaml
common=(--set ilc.iterations=2 --runs 10)
nan=(--set "plant.library=$tp/liboscillator_nan.so" --set plant.params.nan_above=0.28735)

# without --keep-going: the first fault stops the batch
"$eilc" run "$cfg" "${common[@]}" "${nan[@]}" --jobs 1 -q -o stop.csv 2>stop.err
st=$?
[ $st -eq 1 ] && grep -q "case 'default', run 0, iteration 2, t = " stop.err &&
  ! grep -q 'left out' stop.err && [ "$(wc -l <stop.csv)" -eq 1 ] &&
  ok "without --keep-going: exit 1 at run 0, iteration 2, the batch stopped" ||
  { fail "without --keep-going (exit $st)"; cat stop.err; }

# with it, one job and two
for j in 1 2; do
  "$eilc" run "$cfg" "${common[@]}" "${nan[@]}" --jobs $j -q --keep-going -o kg$j.csv 2>kg$j.err
  echo $? >kg$j.status
done
[ "$(cat kg1.status)" = 1 ] && [ "$(cat kg2.status)" = 1 ] && ok "--keep-going: exit 1" ||
  fail "--keep-going: exit $(cat kg1.status), $(cat kg2.status)"
for m in 0 5 7; do
  [ "$(grep -c "^eilc: left out, the other runs go on (--keep-going): case 'default', run $m, iteration 2, t = [0-9]*: the plugin 'test_oscillator' returned a non-finite value from f" kg1.err)" = 1 ] ||
    fail "stderr does not name run $m once: $(cat kg1.err)"
done
[ "$(grep -c "^eilc: left out" kg1.err)" = 3 ] && ok "stderr: one line per failed run (0, 5, 7)" ||
  fail "stderr: $(grep -c "^eilc: left out" kg1.err) lines"
grep -q "eilc: 3 of 10 runs met a numerical fault and were left out (--keep-going; each is named above)" kg1.err &&
  grep -q "7 of 10 runs completed and written to kg1.csv, 3 left out (named in kg1.effective.yaml; --resume computes them again)" kg1.err &&
  ok "the last lines: 3 left out, 7 written" || fail "the last lines: $(tail -2 kg1.err)"
cmp -s kg1.csv kg2.csv && cmp -s <(grep -v '^  csv:' kg1.effective.yaml) <(grep -v '^  csv:' kg2.effective.yaml) &&
  ok "--jobs 1 and 2: the same CSV and effective file" || fail "--jobs 1 and 2 differ"

# the rows: those of the same runs without the NaN
"$eilc" run "$cfg" "${common[@]}" --set "plant.library=$tp/liboscillator_good.so" --jobs 2 -q -o good.csv ||
  fail "the run without the NaN"
runs=$(awk -F, 'NR > 1 {print $2}' kg1.csv | sort -un | tr '\n' ' ')
[ "$runs" = "1 2 3 4 6 8 9 " ] && ok "the CSV holds runs 1 2 3 4 6 8 9" || fail "the CSV holds runs $runs"
[ "$(wc -l <kg1.csv)" -eq $((1 + 7 * 3)) ] || fail "kg1.csv has $(wc -l <kg1.csv) lines"
awk -F, 'NR == 1 || ($2 != 0 && $2 != 5 && $2 != 7)' good.csv >good7.csv
cmp -s kg1.csv good7.csv && ok "their rows are the rows of those runs without the NaN, byte for byte" ||
  fail "the rows differ from the run without the NaN"
python3 - kg1.csv <<'PY' && ok "a plain CSV reader: 21 rows of 6 fields" || fail "a plain CSV reader"
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
sys.exit(0 if len(rows) == 22 and all(len(r) == 6 for r in rows) and not any(r[0].startswith("#") for r in rows) else 1)
PY

# the effective file: the digest, incomplete, the failed runs
grep -qx "# csv-sha256: $(sha256sum <kg1.csv | cut -d' ' -f1)" kg1.effective.yaml &&
  grep -qx "# csv-bytes: $(stat -c %s kg1.csv)" kg1.effective.yaml &&
  grep -qx '# incomplete: 3 of 10 runs missing: case default run 0, run 5, run 7;' kg1.effective.yaml &&
  ok "the effective file: the CSV's digest, incomplete, 3 of 10 runs missing" ||
  { fail "the effective file's statement"; grep '^# ' kg1.effective.yaml; }
n=0
for m in 0 5 7; do
  grep -q "^# failed: case default run $m iteration 2: case 'default', run $m, iteration 2, t = [0-9]*: the plugin 'test_oscillator' returned a non-finite value from f" kg1.effective.yaml && n=$((n + 1))
done
[ $n = 3 ] && [ "$(grep -c '^# failed: ' kg1.effective.yaml)" = 3 ] &&
  ok "the effective file names each failed run, its iteration and message" ||
  { fail "the failed lines"; grep '^# failed' kg1.effective.yaml; }

# the summary: 7 runs
"$eilc" run "$cfg" "${common[@]}" "${nan[@]}" --jobs 2 --keep-going -o sum.csv >sum.out 2>/dev/null
grep -Eq '^default +7 ' sum.out && ok "the summary counts the 7 runs that completed" ||
  { fail "the summary"; cat sum.out; }

# merge: an incomplete shard is reported and refused
"$eilc" run "$cfg" "${common[@]}" "${nan[@]}" --runs 0:5 --of 10 --keep-going -q -o s0.csv 2>/dev/null
"$eilc" run "$cfg" "${common[@]}" "${nan[@]}" --runs 5:10 --of 10 --keep-going -q -o s1.csv 2>/dev/null
"$eilc" merge -o m.csv s0.csv s1.csv 2>merge.err
st=$?
[ $st -eq 2 ] && [ ! -e m.csv ] &&
  grep -q '^eilc: merge: s0.csv: 1 of 5 runs missing: case default run 0;$' merge.err &&
  grep -q '^eilc: merge: s0.csv: 1 of them met a numerical fault (--keep-going): named in s0.effective.yaml$' merge.err &&
  grep -q "^eilc: merge: s0.csv is incomplete" merge.err &&
  ok "merge reports the shard's missing run and refuses it, nothing written" ||
  { fail "merge (exit $st)"; cat merge.err; }

# --resume: the failed runs are missing; computed again (they fail again), the same files
cp kg1.csv before.csv
"$eilc" run "$cfg" "${common[@]}" "${nan[@]}" --jobs 2 --keep-going --resume -o kg1.csv >/dev/null 2>res.err
st=$?
[ $st -eq 1 ] && grep -q -- '--resume: 7 of 10 case-runs already complete' res.err &&
  [ "$(grep -c "^eilc: left out" res.err)" = 3 ] && cmp -s kg1.csv before.csv &&
  cmp -s <(grep -v '^  csv:' kg1.effective.yaml) <(grep -v '^  csv:' kg2.effective.yaml) &&
  ok "--resume keeps the 7 runs, computes the 3 again, the same files" ||
  { fail "--resume (exit $st)"; cat res.err; }

[ $fails -eq 0 ] && echo "keep_going: all ok" || { echo "keep_going: $fails failed"; exit 1; }

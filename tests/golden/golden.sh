#!/usr/bin/env bash
# Golden outputs: what eilc writes for every configuration in configs/ (short runs), every
# reference configuration in tests/reference/, `eilc analyze` of each, a merge of two shards and
# the messages of every rule file in tests/configs/bad/ — recorded once, before a refactor, and
# compared byte for byte after every step (ctest "golden_outputs").
#
#   tests/golden/golden.sh check  EILC_BINARY   compare with tests/golden/expected/ (exit 1 on a difference)
#   tests/golden/golden.sh record EILC_BINARY   (re)write tests/golden/expected/ — only on purpose
#
# Paths that depend on where the checkout or the temporary folder lives are replaced by @SRC@
# and @OUT@ (effective files name their output paths; a reference file is resolved to an
# absolute path), so the files compare across machines. Every command runs from the source
# folder with relative config paths, so messages name them the same way everywhere.
set -euo pipefail
mode=${1:?usage: golden.sh check|record EILC_BINARY}
eilc=$(cd "$(dirname "${2:?usage: golden.sh check|record EILC_BINARY}")" && pwd)/$(basename "$2")
src=$(cd "$(dirname "$0")/../.." && pwd)
expected=$src/tests/golden/expected
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$src"
export OPENBLAS_NUM_THREADS=1
# OpenBLAS picks its kernels by CPU (an AVX-512 machine rounds some products differently from an
# AVX2 one): the same kernels everywhere, so that the recording compares across machines
export OPENBLAS_CORETYPE=Haswell

# One command: stdout, stderr and the exit status go to NAME.out, NAME.err, NAME.status.
run() {
  local name=$1
  shift
  local st=0
  "$eilc" "$@" >"$out/$name.out" 2>"$out/$name.err" || st=$?
  echo "$st" >"$out/$name.status"
}

short=(--runs 2 --set ilc.iterations=5 --jobs 1 -q)
# configs/: a short run of each (its CSV and effective YAML), and analyze on a shorter trial —
# of the configurations recorded (those added since have their own tests)
if [ "$mode" = check ]; then
  configs=$(cd "$expected" && ls -- run_*.status | sed 's/^run_//; s/\.status$/.yaml/' |
    while read -r c; do if [ -f "$src/configs/$c" ]; then echo "configs/$c"; fi; done)
else
  configs=$(ls configs/*.yaml)
fi
for f in $configs; do
  b=$(basename "$f" .yaml)
  # configurations added since the recording (configs/estimators.yaml) have their own tests
  [ "$mode" = check ] && [ ! -e "$expected/run_$b.status" ] && continue
  run "run_$b" run "$f" "${short[@]}" -o "$out/$b.csv"
  run "analyze_$b" analyze "$f" --set sampling.N=300
done
# the paper's experiment with the lifted solver, and traces of run 0 (joint and a MIMO plant)
run run_paper_lifted run configs/paper.yaml "${short[@]}" --set ilc.solver=lifted \
  -o "$out/paper_lifted.csv"
run run_paper_traj run configs/paper.yaml --runs 1 --set ilc.iterations=2 --set sampling.N=200 \
  --jobs 1 -q --set "output.trajectories=$out/paper_traj.traj.csv" -o "$out/paper_traj.csv"
run run_mimo_traj run configs/mimo_coupled.yaml --runs 1 --set ilc.iterations=2 \
  --set sampling.N=100 --jobs 1 -q --set "output.trajectories=$out/mimo_traj.traj.csv" \
  -o "$out/mimo_traj.csv"
# two shards and their merge
run run_shard0 run configs/mass_spring_damper.yaml --runs 0:2 --set ilc.iterations=3 --jobs 1 -q \
  -o "$out/shard0.csv"
run run_shard1 run configs/mass_spring_damper.yaml --runs 2:3 --set ilc.iterations=3 --jobs 1 -q \
  -o "$out/shard1.csv"
run merge merge -q -o "$out/merged.csv" "$out/shard0.csv" "$out/shard1.csv"
# tests/reference/: the whole run (they are short and deterministic) and analyze — of the
# reference configurations recorded (those added since are compared with their CSVs by test_cli)
if [ "$mode" = check ]; then
  references=$(cd "$expected" && ls -- ref_*.status | sed 's/^ref_//; s/\.status$/.yaml/; s|^|tests/reference/|')
else
  references=$(ls tests/reference/*.yaml)
fi
for f in $references; do
  b=$(basename "$f" .yaml)
  # reference configurations added since the recording are compared by their own tests
  [ "$mode" = check ] && [ ! -e "$expected/ref_$b.status" ] && continue
  run "ref_$b" run "$f" --jobs 1 -q -o "$out/ref_$b.csv"
  run "analyze_ref_$b" analyze "$f"
done
# tests/configs/bad/: the messages (and the exit status: 2, with no output file) — of the rule
# files recorded (rule files added since have their own tests, not a golden output)
mkdir -p "$out/bad"
if [ "$mode" = check ]; then
  rules=$(cd "$expected/bad" && ls -- *.status | sed 's/\.status$/.yaml/; s|^|tests/configs/bad/|')
else
  rules=$(ls tests/configs/bad/*.yaml)
fi
for f in $rules; do
  b=$(basename "$f" .yaml)
  run "bad/$b" run "$f" -q -o "$out/bad/$b.csv"
  if [ -e "$out/bad/$b.csv" ]; then echo "an output file was created" >>"$out/bad/$b.status"; fi
done

# Added for the second architecture step (recorded with the unchanged binary before it): the
# keys table; the plugin plants (a short run, analyze, check-model), their libraries named where
# this build put them (@BUILD@); the offline commands on the logs of simulate (step with its
# report, evaluate) for the joint, an LTI plant with a filter and without, and a case's own
# estimator.
build=$(dirname "$eilc")
run keys config --keys
if [ "$mode" = record ] || [ -e "$expected/plugin_flexible_joint.status" ]; then
  for f in configs/plugins/*.yaml; do
    b=$(basename "$f" .yaml)
    lib=$(sed -n 's|^ *library: .*/\([^/]*\.so\)$|\1|p' "$f")
    run "plugin_$b" run "$f" "${short[@]}" --set "plant.library=$build/examples/plugins/$lib" \
      -o "$out/plugin_$b.csv"
    run "analyze_plugin_$b" analyze "$f" --set sampling.N=300 \
      --set "plant.library=$build/examples/plugins/$lib"
    run "check_plugin_$b" check-model "$f" --set sampling.N=300 \
      --set "plant.library=$build/examples/plugins/$lib"
  done
  for f in tests/offline/joint.yaml tests/offline/msd.yaml tests/offline/msd_none.yaml \
           tests/offline/joint_cases.yaml tests/offline/plugin_cases.yaml; do
    b=off_$(basename "$f" .yaml)
    set=(--set sampling.N=200)
    case $f in *plugin*) set+=(--set "plant.library=$build/examples/plugins/libflexible_joint.so") ;; esac
    case=$(sed -n 's/^ *- {name: \([^,]*\),.*/\1/p' "$f" | tail -n 1)
    run "${b}_sim0" simulate "$f" "${set[@]}" -o "$out/${b}_trial0.csv" --truth "$out/${b}_truth0.csv"
    run "${b}_step0" step "$f" "${set[@]}" --case "$case" --trial "$out/${b}_trial0.csv" \
      -o "$out/${b}_u1.csv" --report "$out/${b}_step0.yaml"
    run "${b}_sim1" simulate "$f" "${set[@]}" --input "$out/${b}_u1.csv" --iteration 1 \
      -o "$out/${b}_trial1.csv" --truth "$out/${b}_truth1.csv"
    run "${b}_step1" step "$f" "${set[@]}" --case "$case" --trial "$out/${b}_trial1.csv" \
      -o "$out/${b}_u2.csv" --report "$out/${b}_step1.yaml" --baseline "$out/${b}_trial0.csv" \
      --iteration 1
    run "${b}_eval" evaluate "$out/${b}_truth0.csv" "$out/${b}_truth1.csv"
  done
fi

# the machine-dependent paths
find "$out" -type f -print0 | xargs -0 sed -i -e "s#$out#@OUT@#g" -e "s#$build#@BUILD@#g" \
  -e "s#$src#@SRC@#g"

# What issue 15 added, normalised here and nowhere else (everything else stays byte for byte):
#   - the effective files have `blas_threads: 1` under montecarlo (montecarlo.blas_threads), and
#     the hash covers it, so every config-hash changed: the line is dropped and the hash's value
#     replaced by @HASH@ on both sides (test_schema holds the hash to the schema's keys).
# A results CSV is plain (issue 22: its header and rows, no comment line; it used to end with
# `# config-hash: H`), and its effective file ends with its SHA-256, its size and whether it is
# complete: each pair is checked here with sha256sum and stat (not eilc), and the lines stay in
# the recording.
normalise_hashes() { # FOLDER: the effective files' hash values
  find "$1" -name '*.effective.yaml' -print0 |
    xargs -0 -r sed -i -E 's/^# config-hash: [0-9a-f]{16}$/# config-hash: @HASH@/'
}
pairs=0
for eff in "$out"/*.effective.yaml; do
  csv=${eff%.effective.yaml}.csv
  [ -f "$csv" ] || continue
  want="# csv-sha256: $(sha256sum <"$csv" | cut -d' ' -f1)
# csv-bytes: $(stat -c %s "$csv")"
  got=$(grep -e '^# csv-sha256: ' -e '^# csv-bytes: ' "$eff")
  if [ "$got" != "$want" ]; then
    echo "golden: $eff does not record the sha256 and size of $csv: [$got], want [$want]" >&2
    exit 1
  fi
  if grep -q '^#' "$csv"; then
    echo "golden: $csv has a comment line (a results CSV is its header and rows only)" >&2
    exit 1
  fi
  sed -i '/^montecarlo:$/,/^[^ ]/{/^  blas_threads: 1$/d}' "$eff"
  pairs=$((pairs + 1))
done
normalise_hashes "$out"

if [ "$mode" = record ]; then
  rm -rf "$expected"
  mkdir -p "$expected"
  cp -r "$out"/. "$expected"/
  echo "golden: recorded $(find "$expected" -type f | wc -l) files in $expected"
  exit 0
fi
[ "$mode" = check ] || { echo "golden.sh: unknown mode '$mode'" >&2; exit 2; }
want=$(mktemp -d)
trap 'rm -rf "$out" "$want"' EXIT
cp -r "$expected"/. "$want"/
normalise_hashes "$want"
if diff -r "$want" "$out" >"$out.diff" 2>&1; then
  echo "golden: $(find "$out" -type f | wc -l) files identical to tests/golden/expected" \
    "($pairs CSVs are plain and what their effective files record: sha256 and size)"
  rm -f "$out.diff"
  exit 0
fi
echo "golden: outputs differ from tests/golden/expected:" >&2
head -c 20000 "$out.diff" >&2
rm -f "$out.diff"
exit 1

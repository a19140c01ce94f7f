#!/usr/bin/env bash
# ctest "numpy_reference_live": run the numpy implementation of docs/definition.md (eilc_ref.py) and
# the C tool (both solvers) on deterministic configurations that have no checked-in CSV — variants
# of the reference configurations made with --set — and compare row by row to 1e-8 relative; and
# check that both refuse or accept the same variants of the learning laws' keys.
#   check_live.sh EILC_BINARY
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
eilc=$1
py=$("$here/../../tools/python.sh")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# name | config | --set overrides (both tools take the same)
cases=(
  "joint_n300|joint_deterministic.yaml|--set sampling.N=300 --set ilc.iterations=4 --set cases[0].lambda=2"
  "lti_siso|lti_siso_kf.yaml|--set cases[0].Wu=0.2 --set sampling.N=80 --set ilc.iterations=5"
  "lti_mimo|ref_lti_mimo.yaml|--set ilc.lambda=0.3 --set ilc.iterations=4"
  "lti_stationary|ref_lti_stationary.yaml|--set ilc.iterations=4 --set reference.amplitude=0.7"
  "joint_oracle|ref_joint_oracle.yaml|--set ilc.iterations=3 --set cases[0].Wu=0.05"
  "joint_pf_multinomial|ref_joint_pf.yaml|--set estimator.resampling=multinomial --set ilc.iterations=2"
  "lti_pf_stratified|ref_lti_pf.yaml|--set estimator.resampling=stratified --set estimator.ess_threshold=1 --set ilc.iterations=3"
  "lti_pf_3state|ref_lti_pf.yaml|--set plant.A=[[0.9,0.2,0.0],[-0.2,0.9,0.1],[0.0,0.05,0.8]] --set plant.Bu=[[0.0],[0.1],[0.05]] --set plant.Cy=[[1.0,0.0,0.0],[0.0,0.0,1.0]] --set plant.Cz=[[0.0,1.0,0.0]] --set plant.x0=[0,0,0] --set estimator.Q=[1.0e-3,1.0e-3,1.0e-3] --set estimator.R=[[1.0e-2,0.0],[0.0,2.0e-2]] --set estimator.P0=[0.1,0.1,0.1] --set estimator.x0=[0.2,-0.1,0.05] --set estimator.resampling=systematic --set ilc.iterations=3"
  "joint_laws_n200|ref_joint_laws.yaml|--set sampling.N=200 --set ilc.iterations=3 --set cases[0].beta=0.3 --set cases[2].lead=2 --set cases[3].q_filter.cutoff=10 --set cases[5].lambda=0.5"
  'joint_pd_oracle|ref_joint_oracle.yaml|--set ilc.iterations=3 --set cases=[{"name":"pd","law":"pd","kp":0.5,"lead":3},{"name":"pdq","law":"pd","kp":1,"kd":0.01,"lead":2,"q_filter":{"cutoff":20}}]'
)
for entry in "${cases[@]}"; do
  IFS='|' read -r name config sets <<<"$entry"
  # shellcheck disable=SC2086 # the overrides are words
  "$py" "$here/eilc_ref.py" "$here/$config" $sets -o "$tmp/$name.ref.csv"
  for solver in lifted riccati; do
    # shellcheck disable=SC2086
    "$eilc" run "$here/$config" $sets --set ilc.solver=$solver -q -o "$tmp/$name.$solver.csv"
    echo -n "$name, $solver: "
    "$py" "$here/compare_csv.py" "$tmp/$name.$solver.csv" "$tmp/$name.ref.csv" --rtol 1e-8
  done
done

# The learning laws' key rules (docs/definition.md §13.5, §13.2): variants of ref_joint_laws.yaml
# that both tools refuse (2) or accept (0) alike (key_verdicts.sh).
# shellcheck source=key_verdicts.sh
. "$here/key_verdicts.sh"
ref_numpy() { "$py" "$here/eilc_ref.py" "$@"; }
key_verdicts ref_numpy "$eilc" "$here/ref_joint_laws.yaml" \
  "2|cases[2].Wu=0.1" "2|cases[0].kp=1" "2|cases[5].beta=1" "2|ilc.kp=1" "2|ilc.law=pd" \
  "2|cases[1].q_filter={cutoff: 0}" "2|cases[1].q_filter={order: 2}" "0|cases[1].q_filter={}" \
  "2|cases[1].q_filter=5" "2|cases[0].q_filter={cutoff: .inf}" "2|cases[2].lead=-1" \
  "2|cases[2].lead=300" "0|cases[2].lead=299" "2|cases[2].lead=2.5" "2|cases[2].kp=[[1, 2]]" \
  "0|cases[2].kp=[[1]]" "2|cases[2].kp=[1]" "0|cases[0].beta=[[1]]" "2|cases[0].law=foo" \
  "2|cases=[{name: g, law: gradient}]" "2|cases=[{name: g, law: gradient, beta: .nan}]" \
  "2|cases[2].constraints={u_max: 1}"

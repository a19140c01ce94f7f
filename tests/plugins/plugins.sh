#!/usr/bin/env bash
# Plugin plants through the binary (issue 13). Usage:
#   plugins.sh MODE EILC EXAMPLES_DIR TEST_PLUGINS_DIR
# EXAMPLES_DIR holds build/examples/plugins/lib*.so, TEST_PLUGINS_DIR the variants of
# tests/plugins/oscillator.c (liboscillator_<variant>.so). MODE:
#   equals_builtin   configs/paper.yaml and configs/plugins/flexible_joint.yaml give the same
#                    results rows (every row, every field to 1e-12 relative), with both solvers,
#                    and with model mismatch (model.k3 against model.params.k3); the oracle, the
#                    ukf, the pf and the EKF with the RTS smoother likewise
#   runs             --jobs 1 and 2 byte-identical (the EKF and the pf), two shards merged = the unsharded file,
#                    an interrupted run resumed = the uninterrupted file (pendulum, two-link)
#   load_errors      each loading error and each params error: exit 2, its message, located
#                    (and a measurement named as a log's column: step and simulate refuse it)
#   check_model      the good variant passes, the deliberately wrong Jacobian fails (exit 1)
#   nan              a plugin whose f returns NaN: exit 1 naming f, case, run, iteration, t
#   smoother         the EKF with the RTS smoother on the two-link arm (nz = 2, z = the link
#                    angles, Gz constant): on the first trial (the same data for both) every
#                    diagonal entry of Sigma_e(t) = Gz P(t|N-1) Gz' is <= the filter's
#                    Gz P(t|t) Gz' (Loewner order of the RTS covariance; 1e-12 relative), equal at
#                    t = N-1 (1e-12), and the smoothed estimate's squared error below the filter's
set -uo pipefail
mode="$1" eilc="$2" ex="$3" tp="$4"
src="$(cd "$(dirname "$0")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

# rows A B: the results rows of two CSVs agree (same fields; numbers to 1e-12 relative)
same_rows() {
  awk -F, '
    FNR == NR { if ($0 !~ /^#/) a[++n] = $0; next }
    $0 !~ /^#/ { b[++m] = $0 }
    END {
      if (n != m) { printf "rows: %d vs %d\n", n, m; exit 1 }
      worst = 0
      for (i = 1; i <= n; i++) {
        na = split(a[i], x, ","); nb = split(b[i], y, ",")
        if (na != nb) { printf "row %d: %d vs %d fields\n", i, na, nb; exit 1 }
        for (j = 1; j <= na; j++) {
          if (x[j] == y[j]) continue
          if (x[j] !~ /^[-+0-9.eE]+$/) { printf "row %d field %d: %s vs %s\n", i, j, x[j], y[j]; exit 1 }
          d = x[j] - y[j]; if (d < 0) d = -d
          s = x[j] < 0 ? -x[j] : x[j]; if (s < 1) s = 1
          if (d / s > worst) worst = d / s
        }
      }
      printf "%d rows, worst relative difference %.3g\n", n, worst
      exit worst > 1e-12
    }' "$1" "$2"
}

# expect STATUS PATTERN... -- COMMAND...: the exit status and each pattern in stderr+stdout
expect() {
  local want="$1"; shift
  local pats=()
  while [ "$1" != "--" ]; do pats+=("$1"); shift; done
  shift
  "$@" >"$tmp/out" 2>&1
  local rc=$?
  if [ "$rc" -ne "$want" ]; then
    fail "exit $rc, want $want: $*"; sed 's/^/  | /' "$tmp/out" | head -8; return
  fi
  for p in "${pats[@]}"; do
    if ! grep -qF -- "$p" "$tmp/out"; then
      fail "'$p' not in the output of: $*"; sed 's/^/  | /' "$tmp/out" | head -8; return
    fi
  done
  ok "exit $want: $(head -c 160 "$tmp/out" | head -1)"
}

fj=(--set "plant.library=$ex/libflexible_joint.so")
case "$mode" in
equals_builtin)
  cd "$tmp"
  for solver in riccati lifted; do
    a=(--runs 2 --set ilc.iterations=10 --set "ilc.solver=$solver" --set "cases[0].solver=$solver"
       --set "cases[1].solver=$solver" --set "cases[2].solver=$solver" --set "cases[3].solver=$solver"
       --set "cases[4].solver=$solver" --jobs 2 -q)
    "$eilc" run "$src/configs/paper.yaml" -o builtin.csv "${a[@]}" || fail "built-in run"
    "$eilc" run "$src/configs/plugins/flexible_joint.yaml" -o plugin.csv "${a[@]}" "${fj[@]}" ||
      fail "plugin run"
    if r=$(same_rows builtin.csv plugin.csv); then ok "$solver: $r"; else fail "$solver: $r"; fi
  done
  # model mismatch: the model's k3 20 % low, the built-in way and the plugin way
  m=(--runs 2 --set ilc.iterations=10 -q)
  "$eilc" run "$src/configs/paper.yaml" -o mb.csv "${m[@]}" --set model.k3=1.2e4 || fail "built-in mismatch"
  "$eilc" run "$src/configs/plugins/flexible_joint.yaml" -o mp.csv "${m[@]}" "${fj[@]}" \
    --set model.params.k3=1.2e4 || fail "plugin mismatch"
  if r=$(same_rows mb.csv mp.csv); then ok "model mismatch: $r"; else fail "model mismatch: $r"; fi
  # the oracle (linearised along the true state)
  o=(--runs 2 --set ilc.iterations=5 -q --set estimator.type=oracle --set ilc.weighting=identity)
  "$eilc" run "$src/configs/paper.yaml" -o ob.csv "${o[@]}" || fail "built-in oracle"
  "$eilc" run "$src/configs/plugins/flexible_joint.yaml" -o op.csv "${o[@]}" "${fj[@]}" || fail "plugin oracle"
  if r=$(same_rows ob.csv op.csv); then ok "oracle: $r"; else fail "oracle: $r"; fi
  # the other estimators through the plugin: the ukf, the pf (the same particles and seed: its
  # own stream is keyed alike) and the EKF with the RTS smoother (the smoothed estimate and
  # covariance, T along the smoothed trajectory)
  for e in "ukf|--set estimator.type=ukf --set ilc.solver=lifted" \
           "pf|--set estimator.type=pf --set estimator.particles=300 --set estimator.resampling=stratified" \
           "ekf+rts lifted|--set estimator.smoother=rts --set ilc.solver=lifted" \
           "ekf+rts|--set estimator.smoother=rts"; do
    name=${e%%|*}
    read -ra sets <<<"${e#*|}"
    x=(--runs 2 --set ilc.iterations=5 -q "${sets[@]}")
    "$eilc" run "$src/configs/paper.yaml" -o eb.csv "${x[@]}" || fail "built-in $name"
    "$eilc" run "$src/configs/plugins/flexible_joint.yaml" -o ep.csv "${x[@]}" "${fj[@]}" ||
      fail "plugin $name"
    if r=$(same_rows eb.csv ep.csv); then ok "$name: $r"; else fail "$name: $r"; fi
  done
  # the smoother changes the numbers (so that the rows above test it, not the filter twice):
  # ep.csv is the last of the loop, ekf+rts with the config's riccati
  "$eilc" run "$src/configs/plugins/flexible_joint.yaml" -o ef.csv --runs 2 --set ilc.iterations=5 -q "${fj[@]}" ||
    fail "plugin ekf"
  if r=$(same_rows ef.csv ep.csv); then fail "plugin ekf+rts gives the filter's rows ($r)"
  else ok "plugin ekf+rts differs from the plugin's filter: $r"; fi
  ;;
smoother)
  cd "$tmp"
  tl=(--set "plant.library=$ex/libtwo_link_flexible.so" --set ilc.iterations=1 --set sampling.N=400
      --runs 1 -q)
  "$eilc" run "$src/configs/plugins/two_link.yaml" "${tl[@]}" -o f.csv --set output.trajectories=tf.csv ||
    fail "two-link ekf"
  "$eilc" run "$src/configs/plugins/two_link.yaml" "${tl[@]}" -o s.csv --set output.trajectories=ts.csv \
    --set estimator.smoother=rts || fail "two-link ekf + rts"
  [ "$(head -1 ts.csv)" = "case,iteration,t,r_q1,r_q2,u_q1,u_q2,z_q1,z_q2,z_hat_q1,z_hat_q2,var_q1,var_q2" ] ||
    fail "traces header: $(head -1 ts.csv)"
  # iteration 0 of the first case: fields 8-9 z, 10-11 z_hat, 12-13 var (the filter's), +13 the smoother's
  c1=$(awk -F, 'NR == 2 {print $1}' tf.csv)
  if r=$(paste -d, <(awk -F, -v c="$c1" '$1 == c && $2 == 0' tf.csv) <(awk -F, -v c="$c1" '$1 == c && $2 == 0' ts.csv) |
    awk -F, '
      { n++; for (i = 12; i <= 13; i++) if ($(i + 13) > $i * (1 + 1e-12)) bad++
        ef += ($8 - $10)^2 + ($9 - $11)^2; es += ($21 - $23)^2 + ($22 - $24)^2
        if (n == 1) { v0f = $12; v0s = $25 }
        lf1 = $12; ls1 = $25; lf2 = $13; ls2 = $26 }
      END {
        d1 = lf1 - ls1; if (d1 < 0) d1 = -d1; d2 = lf2 - ls2; if (d2 < 0) d2 = -d2
        printf "%d samples: smoothed > filtered at %d; t = N-1: %.3g, %.3g relative; t = 0: var_q1 %.3g -> %.3g; squared error %.3g -> %.3g\n",
          n, bad, d1 / lf1, d2 / lf2, v0f, v0s, ef, es
        exit !(n == 400 && bad == 0 && d1 <= 1e-12 * lf1 && d2 <= 1e-12 * lf2 && es < ef)
      }'); then ok "two-link, ekf + rts: $r"; else fail "two-link, ekf + rts: $r"; fi
  ;;
runs)
  cd "$tmp"
  pend=(--set "plant.library=$ex/libpendulum.so" --set ilc.iterations=4 --set sampling.N=400 -q)
  cfg="$src/configs/plugins/pendulum.yaml"
  "$eilc" run "$cfg" "${pend[@]}" --runs 20 --jobs 1 -o j1.csv || fail "jobs 1"
  "$eilc" run "$cfg" "${pend[@]}" --runs 20 --jobs 2 -o j2.csv || fail "jobs 2"
  cmp -s j1.csv j2.csv && ok "pendulum: --jobs 1 and 2 byte-identical" || fail "--jobs 1 vs 2 differ"
  "$eilc" run "$cfg" "${pend[@]}" --runs 1 -o tr.csv --set output.trajectories=traces.csv || fail "traces"
  [ "$(head -1 traces.csv)" = "case,iteration,t,r_theta,u_theta,z_theta,z_hat_theta,var_theta" ] &&
    ok "traces columns named after the plugin's output" || fail "traces header: $(head -1 traces.csv)"
  "$eilc" run "$cfg" "${pend[@]}" --runs 0:5 --of 20 -o s0.csv || fail "shard 0"
  "$eilc" run "$cfg" "${pend[@]}" --runs 5:20 --of 20 -o s1.csv --jobs 2 || fail "shard 1"
  "$eilc" merge -o merged.csv s0.csv s1.csv >/dev/null || fail "merge"
  cmp -s merged.csv j1.csv && ok "pendulum: two shards merged = the unsharded file" ||
    fail "merged shards differ from the unsharded run"
  (trap '' XFSZ; ulimit -f 4; exec "$eilc" run "$cfg" "${pend[@]}" --runs 20 --jobs 1 -o r.csv) 2>/dev/null
  [ -f r.csv.partial ] || fail "the interrupted run left no journal"
  "$eilc" run "$cfg" "${pend[@]}" --runs 20 --jobs 1 -o r.csv --resume 2>/dev/null || fail "resume"
  cmp -s r.csv j1.csv && ok "pendulum: an interrupted run resumed = the uninterrupted file" ||
    fail "the resumed file differs"
  # the configuration hash follows the plugin's parameters and the library's bytes
  hash() { grep -m1 '^# config-hash' "${1%.csv}.effective.yaml"; }
  "$eilc" run "$cfg" "${pend[@]}" --runs 1 -o h0.csv || fail "hash run"
  "$eilc" run "$cfg" "${pend[@]}" --runs 1 -o h1.csv --set plant.params.m=1.5 || fail "hash run m"
  cp "$ex/libpendulum.so" copy.so && printf '\0' >>copy.so
  "$eilc" run "$cfg" "${pend[@]}" --runs 1 -o h2.csv --set "plant.library=$tmp/copy.so" || fail "hash run copy"
  cp "$ex/libpendulum.so" same.so
  "$eilc" run "$cfg" "${pend[@]}" --runs 1 -o h3.csv --set "plant.library=$tmp/same.so" || fail "hash run same"
  [ "$(hash h0.csv)" != "$(hash h1.csv)" ] && ok "plant.params changes the config hash" ||
    fail "plant.params.m does not change the hash"
  [ "$(hash h2.csv)" != "$(hash h3.csv)" ] && ok "the library's bytes change the config hash" ||
    fail "a changed library does not change the hash"
  "$eilc" run "$cfg" "${pend[@]}" --runs 1 -o h0.csv --set plant.params.m=1.5 --resume 2>err.txt
  [ $? -eq 2 ] && grep -q "another configuration" err.txt && ok "--resume refuses other params" ||
    { fail "--resume with other params"; cat err.txt; }
  tl=(--set "plant.library=$ex/libtwo_link_flexible.so" --set ilc.iterations=2 --set sampling.N=200
      --runs 3 -q)
  "$eilc" run "$src/configs/plugins/two_link.yaml" "${tl[@]}" --jobs 1 -o t1.csv || fail "two-link jobs 1"
  "$eilc" run "$src/configs/plugins/two_link.yaml" "${tl[@]}" --jobs 2 -o t2.csv || fail "two-link jobs 2"
  cmp -s t1.csv t2.csv && ok "two-link: --jobs 1 and 2 byte-identical" || fail "two-link --jobs 1 vs 2 differ"
  # the particle filter on a plugin: each trial's particles come from the stream of (seed, run,
  # iteration), so the worker that runs it does not matter
  pf=(--set estimator.type=pf --set estimator.particles=200 --runs 6 --set ilc.iterations=3 -q)
  "$eilc" run "$cfg" "${pend[@]}" "${pf[@]}" --jobs 1 -o p1.csv || fail "pendulum pf jobs 1"
  "$eilc" run "$cfg" "${pend[@]}" "${pf[@]}" --jobs 2 -o p2.csv || fail "pendulum pf jobs 2"
  cmp -s p1.csv p2.csv && ok "pendulum, pf: --jobs 1 and 2 byte-identical" || fail "pf --jobs 1 vs 2 differ"
  ;;
load_errors)
  cd "$tmp"
  cp "$tp"/liboscillator_*.so .
  echo "not ELF" >notalib.so
  # a copy of the test configuration naming LIB (relative: resolved against this folder)
  conf() { sed "s|^  library: .*|  library: $1|" "$src/tests/plugins/oscillator.yaml" >"$2"; }
  conf missing.so c1.yaml
  expect 2 "c1.yaml:5:12: plant.library:" "$tmp/missing.so" "No such file or directory" -- \
    "$eilc" run c1.yaml -o o.csv
  conf notalib.so c2.yaml
  expect 2 "c2.yaml:5:12: plant.library:" "not a shared library" -- "$eilc" run c2.yaml -o o.csv
  cp "$src/tests/plugins/oscillator.yaml" notelf.so 2>/dev/null
  printf '\177ELF garbage' >badelf.so
  conf badelf.so c3.yaml
  expect 2 "c3.yaml:5:12" "not a loadable shared library" -- "$eilc" run c3.yaml -o o.csv
  conf liboscillator_no_symbol.so c4.yaml
  expect 2 "c4.yaml:5:12" "missing symbol 'eilc_plugin_v1'" -- "$eilc" run c4.yaml -o o.csv
  conf liboscillator_bad_abi.so c5.yaml
  expect 2 "c5.yaml:5:12" "ABI version mismatch: the plugin is built for version 2" -- \
    "$eilc" run c5.yaml -o o.csv
  conf liboscillator_bad_sizes.so c6.yaml
  expect 2 "c6.yaml:5:12" "size out of range: nx = 0, allowed 1 .. 32" -- "$eilc" run c6.yaml -o o.csv
  conf liboscillator_no_f.so c7.yaml
  expect 2 "c7.yaml:5:12" "lacks the required function f" -- "$eilc" run c7.yaml -o o.csv
  conf liboscillator_bad_default.so c8.yaml
  expect 2 "c8.yaml:5:12" "parameter 'nan_above': default -1 is not in its range [0, inf]" -- \
    "$eilc" run c8.yaml -o o.csv
  conf liboscillator_bad_name.so c10.yaml
  expect 2 "c10.yaml:5:12" "state_names[0] is missing or not a name (1 to 63 letters, digits and '_')" -- \
    "$eilc" run c10.yaml -o o.csv
  conf . c9.yaml
  expect 2 "c9.yaml:5:12" "not a regular file" -- "$eilc" run c9.yaml -o o.csv
  # a measurement named as another column of a log: step and simulate refuse, nothing written
  # (run does not write logs and works)
  conf liboscillator_log_clash.so c11.yaml
  expect 2 "c11.yaml:5:12" "the measurement 'u' has the name of another column of the log" -- \
    "$eilc" simulate c11.yaml -o trial.csv
  [ -e trial.csv ] && fail "simulate wrote trial.csv"
  conf liboscillator_good.so c12.yaml
  "$eilc" simulate c12.yaml -o trial.csv || fail "simulate on the good oscillator"
  expect 2 "c11.yaml:5:12" "the measurement 'u' has the name of another column of the log" -- \
    "$eilc" step c11.yaml --trial trial.csv -o u1.csv
  [ -e u1.csv ] && fail "step wrote u1.csv"
  expect 0 "wrote" -- "$eilc" run c11.yaml -o o11.csv --runs 1
  # params and the keys sized by the plugin
  conf liboscillator_good.so good.yaml
  expect 2 "plant.params.kk: unknown key" "did you mean 'k'" -- \
    "$eilc" run good.yaml -o o.csv --set plant.params.kk=1
  expect 2 "plant.params.m: -1: out of range: the plugin allows 1e-06 ≤ m ≤ 1000000 kg" -- \
    "$eilc" run good.yaml -o o.csv --set plant.params.m=-1
  expect 2 "model.params.c: \"soft\"" -- "$eilc" run good.yaml -o o.csv --set 'model.params.c="soft"'
  expect 2 "plant.params: [list of 2]: expected a mapping of parameter names" -- \
    "$eilc" run good.yaml -o o.csv --set 'plant.params=[1, 2]'
  expect 2 "controller.Kp" "so it must be 1 x 1" -- "$eilc" run good.yaml -o o.csv --set 'controller.Kp=[[1, 2]]'
  expect 2 "plant.x0" -- "$eilc" run good.yaml -o o.csv --set 'plant.x0=[0, 0, 0]'
  expect 2 "estimator.type: kf" "allowed values for plant.type plugin: ekf, oracle" -- \
    "$eilc" run good.yaml -o o.csv --set estimator.type=kf
  sed '/^controller:/d' good.yaml >noctl.yaml
  expect 2 "controller.Cy: required with plant.type plugin" -- "$eilc" run noctl.yaml -o o.csv
  [ ! -e o.csv ] && ok "no output written by any failed load" || fail "o.csv was written"
  ;;
check_model)
  cd "$tmp"
  cfg="$src/tests/plugins/oscillator.yaml"
  expect 0 "A = dF/dx (-I)   yes" "tolerance 1e-06: OK" -- \
    "$eilc" check-model "$cfg" --set "plant.library=$tp/liboscillator_good.so"
  expect 1 "tolerance 1e-06: FAILED: A = dF/dx (-I)" -- \
    "$eilc" check-model "$cfg" --set "plant.library=$tp/liboscillator_wrong_jac.so"
  expect 0 "tolerance 10: OK" -- \
    "$eilc" check-model "$cfg" --set "plant.library=$tp/liboscillator_wrong_jac.so" --tolerance 10
  for p in flexible_joint two_link; do
    lib=$([ $p = two_link ] && echo two_link_flexible || echo $p)
    expect 0 "tolerance 1e-06: OK" -- "$eilc" check-model "$src/configs/plugins/$p.yaml" \
      --set "plant.library=$ex/lib$lib.so"
  done
  expect 2 "check-model checks the Jacobians of a plugin plant" -- "$eilc" check-model "$src/configs/paper.yaml"
  expect 2 "--tolerance: 'x' is not a number" -- "$eilc" check-model "$cfg" --tolerance x
  ;;
nan)
  cd "$tmp"
  expect 1 "case 'default', run 0, iteration 0" "returned a non-finite value from f" "t = " -- \
    "$eilc" run "$src/tests/plugins/oscillator.yaml" -o o.csv --jobs 1 \
    --set "plant.library=$tp/liboscillator_nan.so" --set plant.params.nan_above=0.1
  # the estimator's model (model.params) gives the NaN: named too
  expect 1 "case 'default', run 0, iteration 0" "returned a non-finite value from f (the time update from t - 1) of the estimator's model" -- \
    "$eilc" run "$src/tests/plugins/oscillator.yaml" -o o.csv --jobs 1 \
    --set "plant.library=$tp/liboscillator_nan.so" --set model.params.nan_above=0.1
  ;;
*)
  echo "unknown mode $mode"; exit 2 ;;
esac
[ "$fails" -eq 0 ] && echo "plugins $mode: all ok" || { echo "plugins $mode: $fails failed"; exit 1; }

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
#   check_model      the good variant passes, the deliberately wrong Jacobian fails (exit 1); an
#                    integrator (dF/dx = I) passes with its exact Jacobian and fails with an error
#                    e in df/dx by the closed-form relative error Ts e / 1e-3
#   nan              a plugin whose f returns NaN: exit 1 naming f, case, run, iteration, t
#   truncated        the test plugin cut short at lengths from 0 to size - 1, a 32-bit,
#                    big-endian and other-machine copy, and text: run, simulate, step and
#                    check-model each exit 2 at plant.library with the reason (before the check
#                    of the file, a copy cut short crashed them with SIGBUS inside dlopen)
#   misbehave        liboscillator_misbehave: each function (f, h, g, f_x, f_tau, f_w, h_x, g_x,
#                    check) that exits (exit, _exit, _Exit, quick_exit, pthread_exit, with
#                    status 0 or not) or crashes (SIGSEGV, SIGFPE, SIGBUS, SIGILL, abort, a stack
#                    overflow) inside run, simulate, step or check-model: exit 1, one message
#                    naming the plugin and the function; a function the command does not call:
#                    exit 0; its constructor or destructor: exit 2 / 1; run keeps its journal
#                    (the completed runs, resumable to the file of a run that did not fail), step
#                    leaves an earlier U_NEXT as it was, simulate writes no log; the library cut
#                    short while a run has it mapped: exit 1, SIGBUS, the plugin named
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
  [ "$(head -1 ts.csv)" = "case,iteration,t,time_s,r_q1,r_q2,u_q1,u_q2,z_q1,z_q2,z_hat_q1,z_hat_q2,var_q1,var_q2" ] ||
    fail "traces header: $(head -1 ts.csv)"
  # iteration 0 of the first case: fields 9-10 z, 11-12 z_hat, 13-14 var (the filter's), +14 the smoother's
  c1=$(awk -F, 'NR == 2 {print $1}' tf.csv)
  if r=$(paste -d, <(awk -F, -v c="$c1" '$1 == c && $2 == 0' tf.csv) <(awk -F, -v c="$c1" '$1 == c && $2 == 0' ts.csv) |
    awk -F, '
      { n++; for (i = 13; i <= 14; i++) if ($(i + 14) > $i * (1 + 1e-12)) bad++
        ef += ($9 - $11)^2 + ($10 - $12)^2; es += ($23 - $25)^2 + ($24 - $26)^2
        if (n == 1) { v0f = $13; v0s = $27 }
        lf1 = $13; ls1 = $27; lf2 = $14; ls2 = $28 }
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
  [ "$(head -1 traces.csv)" = "case,iteration,t,time_s,r_theta,u_theta,z_theta,z_hat_theta,var_theta" ] &&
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
  expect 1 "tolerance 1e-06: FAILED: A = dF/dx (-I), f_x = df/dx" -- \
    "$eilc" check-model "$cfg" --set "plant.library=$tp/liboscillator_wrong_jac.so"
  # the continuous plugin's own f_x, f_tau, f_w are checked against differences of f itself:
  # the wrong sign of df2/dx1 (wrong_jac) is a relative error of 2 there as in A
  r=$(awk '/^f_x = df\/dx/ {print $5}' "$tmp/out")
  awk -v r="$r" 'BEGIN {d = r - 2; if (d < 0) d = -d; exit !(d <= 1e-6)}' &&
    ok "wrong_jac: f_x's relative error $r = 2" || fail "wrong_jac: f_x's relative error '$r', want 2"
  expect 0 "tolerance 10: OK" -- \
    "$eilc" check-model "$cfg" --set "plant.library=$tp/liboscillator_wrong_jac.so" --tolerance 10
  for plug in flexible_joint two_link; do
    lib=$([ $plug = two_link ] && echo two_link_flexible || echo $plug)
    expect 0 "tolerance 1e-06: OK" -- "$eilc" check-model "$src/configs/plugins/$plug.yaml" \
      --set "plant.library=$ex/lib$lib.so"
    # the rows of f's own partials only for a continuous plugin (two_link; flexible_joint is
    # discrete)
    n=$(grep -cE '^f_(x|tau|w) = ' "$tmp/out")
    want=$([ $plug = two_link ] && echo 3 || echo 0)
    [ "$n" -eq "$want" ] && ok "$plug: $n rows of f's own partials" ||
      fail "$plug: $n rows of f's own partials, want $want"
  done
  # an integrator, dF/dx = I exactly: A - I = 0, judged against the floor 1e-3 max|A| = 1e-3
  # (check_model.h). The exact Jacobian passes (the central differences' rounding, ~1e-13 here);
  # f_x with e added to df1/dx1 gives A(0,0) = 1 + Ts e against 1, a relative error of
  # Ts e / 1e-3 = e (Ts = 1e-3): 0.5 and 1e-4, both failures at 1e-6
  ig=(--set "plant.library=$tp/liboscillator_integrator.so")
  expect 0 "tolerance 1e-06: OK" -- "$eilc" check-model "$cfg" "${ig[@]}"
  r=$(awk '/^A = dF\/dx/ {print $6}' "$tmp/out")
  awk -v r="$r" 'BEGIN {exit !(r <= 1e-10)}' && ok "integrator, exact: A's relative error $r <= 1e-10" ||
    fail "integrator, exact: A's relative error $r"
  for e in 0.5 1e-4; do
    expect 1 "tolerance 1e-06: FAILED: A = dF/dx (-I)" -- "$eilc" check-model "$cfg" "${ig[@]}" \
      --set plant.params.jac_err=$e
    r=$(awk '/^A = dF\/dx/ {print $6}' "$tmp/out")
    awk -v r="$r" -v e="$e" 'BEGIN {d = r - e; if (d < 0) d = -d; exit !(d <= 5e-4 * e)}' &&
      ok "integrator, jac_err $e: relative error $r = Ts e / 1e-3 (to the 4 digits printed)" ||
      fail "integrator, jac_err $e: relative error $r, want $e"
    # f_x itself: e against the exact 0, judged on the floor 1e-3 / Ts = 1: the same e
    r=$(awk '/^f_x = df\/dx/ {print $5}' "$tmp/out")
    awk -v r="$r" -v e="$e" 'BEGIN {d = r - e; if (d < 0) d = -d; exit !(d <= 5e-4 * e)}' &&
      ok "integrator, jac_err $e: f_x's relative error $r = e" ||
      fail "integrator, jac_err $e: f_x's relative error '$r', want $e"
  done
  expect 0 "tolerance 0.001: OK" -- "$eilc" check-model "$cfg" "${ig[@]}" --set plant.params.jac_err=1e-4 \
    --tolerance 1e-3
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
  # a NaN from a Jacobian (f_x, f_tau, h_x) is named by its function, not as a covariance
  # found not positive definite, nor as a failed update
  for fn in "4 f_x (the time update from t - 1)" "5 f_tau (the linearisation at t - 1)" \
            "7 h_x (the measurement update)"; do
    expect 1 "case 'default', run 0, iteration 0" "returned a non-finite value from ${fn#* } of the estimator's model" "t = " -- \
      "$eilc" run "$src/tests/plugins/oscillator.yaml" -o o.csv --jobs 1 \
      --set "plant.library=$tp/liboscillator_nan.so" --set plant.params.nan_above=0.1 \
      --set "plant.params.nan_fn=${fn%% *}"
  done
  ;;
truncated)
  cd "$tmp"
  good="$tp/liboscillator_good.so"
  size=$(wc -c <"$good")
  conf() { sed "s|^  library: .*|  library: $1|" "$src/tests/plugins/oscillator.yaml" >"$2"; }
  conf lib.so c.yaml
  "$eilc" simulate "$src/tests/plugins/oscillator.yaml" --set "plant.library=$good" -o trial.csv ||
    fail "simulate with the good plugin"
  # each command: exit 2, the located key, the reason, and no output written
  each() { # REASON...
    local cmd
    for cmd in run simulate step check-model; do
      rm -f o.csv t.csv u.csv
      case $cmd in
        run) set -- "$@" ; args=(run c.yaml -o o.csv -q) ;;
        simulate) args=(simulate c.yaml -o t.csv) ;;
        step) args=(step c.yaml --trial trial.csv -o u.csv) ;;
        check-model) args=(check-model c.yaml) ;;
      esac
      expect 2 "c.yaml:5:12: plant.library: lib.so: $tmp/lib.so: " "$@" -- "$eilc" "${args[@]}"
      [ -e o.csv ] || [ -e t.csv ] || [ -e u.csv ] && fail "$cmd wrote an output"
    done
  }
  for n in 0 3 4 15 16 63 64 65 200 567 568 1000 4095 4096 8000 12311 12312 $((size - 100)) $((size - 1)); do
    head -c "$n" "$good" >lib.so
    if [ "$n" -lt 4 ]; then each "not a shared library (no ELF header)"
    else each "not a loadable shared library: the file is cut short" "the file has $n"; fi
  done
  # a copy whose bytes say another class, byte order or machine (e_machine at byte 18, LE)
  patch() { cp "$good" lib.so; printf "$2" | dd of=lib.so bs=1 seek="$1" conv=notrunc status=none; }
  patch 4 '\001'; each "a 32-bit ELF file (ELFCLASS32)"
  patch 5 '\002'; each "the other byte order (big-endian)"
  patch 18 '\267\000'; each "built for AArch64 (e_machine 183)"
  patch 18 '\050\000'; each "built for ARM (32-bit) (e_machine 40)"
  echo "not a library" >lib.so; each "not a shared library (no ELF header)"
  ;;
misbehave)
  cd "$tmp"
  lib="$tp/liboscillator_misbehave.so"
  cfg="$src/tests/plugins/oscillator.yaml"
  m=(--set "plant.library=$lib")
  "$eilc" simulate "$cfg" --set "plant.library=$tp/liboscillator_good.so" -o trial.csv ||
    fail "simulate with the good plugin"
  fns=(- f h g f_x f_tau f_w h_x g_x check)
  hows=("called exit(0)" "called quick_exit()" "crashed in its function @: SIGSEGV"
        "crashed in its function @: SIGFPE" "crashed in its function @: SIGBUS"
        "crashed in its function @: SIGILL" "crashed in its function @: SIGABRT"
        "crashed in its function @: SIGSEGV" "ended its thread (pthread_exit)" "called _exit(0)"
        "called _Exit(0)")
  # the functions each command calls (a function it does not call must leave it at exit 0)
  declare -A calls=([run]="1 2 3 4 5 6 7 8 9" [simulate]="1 2 3 4 6 7 8 9"
                    [step]="1 2 3 4 5 6 7 8 9" [check-model]="1 2 3 4 5 6 7 8")
  one() { # CMD FN HOW [STATUS]
    local cmd=$1 fn=$2 how=$3 status=${4:-0} args want
    case $cmd in
      run) args=(run "$cfg" -o o.csv -q --runs 1 --set ilc.iterations=1 --jobs 1) ;;
      simulate) args=(simulate "$cfg" -o t.csv) ;;
      step) args=(step "$cfg" --trial trial.csv -o u.csv) ;;
      check-model) args=(check-model "$cfg") ;;
    esac
    rm -f o.csv t.csv u.csv o.csv.partial
    local p=(--set plant.params.bad_fn="$fn" --set plant.params.bad_how="$how"
             --set plant.params.bad_status="$status")
    if [[ " ${calls[$cmd]} " == *" $fn "* ]]; then
      want=${hows[$how]//@/${fns[$fn]}}
      want=${want/(0)/($status)}
      [[ $want == called* || $want == ended* ]] && want="$want in its function ${fns[$fn]}"
      expect 1 "eilc: the plugin 'test_oscillator' $want" "eilc: stopped by a failure inside the plugin" \
        -- "$eilc" "${args[@]}" "${m[@]}" "${p[@]}"
      [ "$(grep -c "the plugin 'test_oscillator'" "$tmp/out")" -eq 1 ] ||
        fail "$cmd, ${fns[$fn]}, $how: not one message"
      if [ -e t.csv ] || [ -e u.csv ] || ls | grep -q '\.tmp\.\|\.lock$'; then
        fail "$cmd, ${fns[$fn]}, how $how: left $(ls | tr '\n' ' ')"
      fi
    else
      expect 0 -- "$eilc" "${args[@]}" "${m[@]}" "${p[@]}"
    fi
  }
  for cmd in run simulate step check-model; do
    # every function, exiting with status 0 (the exit that looked like success) or 3, by _exit,
    # and crashing
    for fn in 1 2 3 4 5 6 7 8 9; do
      one "$cmd" "$fn" 0 0; one "$cmd" "$fn" 0 3; one "$cmd" "$fn" 9 0; one "$cmd" "$fn" 2
    done
    # every way of not returning, in f and in one other function
    for how in 0 1 2 3 4 5 6 7 8 9 10; do
      one "$cmd" 1 "$how"; one "$cmd" $((how % 8 + 2)) "$how" 4
    done
  done
  # the journal: run 0 completes (g is called 2 N (K + 1) = 2400 times a run), run 1 exits in
  # g at its 3000th call: exit 1, the journal holds run 0, --resume computes run 1 (the count
  # starts again) and fails in run 2, a second --resume ends it; the file's rows are those of a
  # run that did not fail (its hash line differs: the parameters differ)
  j=(--runs 3 --jobs 1 -q --set plant.params.bad_fn=3 --set plant.params.bad_after=3000)
  rm -f o.csv*
  expect 1 "called exit(0) in its function g" \
    "the completed runs are in o.csv.partial (continue with --resume)" -- \
    "$eilc" run "$cfg" -o o.csv "${m[@]}" "${j[@]}"
  [ -e o.csv ] && fail "the failed run wrote o.csv"
  ls | grep -q '\.tmp\.\|\.lock$' && fail "temporaries left: $(ls | tr '\n' ' ')"
  [ "$(grep -c '^default,0,' o.csv.partial)" -eq 4 ] && [ "$(grep -c '^default,[12],' o.csv.partial)" -eq 0 ] &&
    ok "the journal holds run 0 (4 rows), not runs 1 and 2" || { fail "journal:"; cat o.csv.partial; }
  expect 1 "called exit(0) in its function g" -- "$eilc" run "$cfg" -o o.csv "${m[@]}" "${j[@]}" --resume
  [ "$(grep -c '^default,[01],' o.csv.partial)" -eq 8 ] || { fail "journal after one resume:"; cat o.csv.partial; }
  expect 0 -- "$eilc" run "$cfg" -o o.csv "${m[@]}" "${j[@]}" --resume
  "$eilc" run "$cfg" -o ref.csv "${m[@]}" --runs 3 --jobs 1 -q || fail "the run that does not fail"
  if cmp -s <(grep -v '^#' o.csv) <(grep -v '^#' ref.csv); then
    ok "resumed twice after two exits: the rows of the run that did not fail ($(grep -vc '^#' o.csv) lines)"
  else fail "the resumed file differs"; diff <(grep -v '^#' o.csv) <(grep -v '^#' ref.csv) | head; fi
  # step: an earlier U_NEXT stays as it was (as every failed step leaves it)
  "$eilc" step "$cfg" "${m[@]}" --trial trial.csv -o u1.csv || fail "step"
  cp u1.csv u1.before
  expect 1 "called exit(0) in its function f" -- "$eilc" step "$cfg" "${m[@]}" --trial trial.csv -o u1.csv \
    --set plant.params.bad_fn=1
  cmp -s u1.csv u1.before && ok "step: the earlier U_NEXT is untouched" || fail "step changed u1.csv"
  # the library cut short while a run has it mapped (a copy over it, a build rewriting it in
  # place): the next call of its code faults (SIGBUS) inside the guard's mark, and the report
  # names the plugin from its copy of the name (the library's own memory is gone)
  cp "$tp/liboscillator_good.so" live.so
  "$eilc" run "$cfg" --set "plant.library=$tmp/live.so" -o live.csv --runs 100000 --jobs 1 -q \
    2>live.err &
  pid=$!
  for ((i = 0; i < 500; i++)); do [ -s live.csv.partial ] && break; sleep 0.02; done
  : >live.so
  st=0
  wait "$pid" || st=$?
  if [ "$st" -eq 1 ] && grep -q "the plugin 'test_oscillator' crashed in its function .*: SIGBUS" live.err; then
    ok "cut short while mapped: exit 1, $(head -c 120 live.err)"
  else
    fail "cut short while mapped: exit $st"; sed 's/^/  | /' live.err
  fi
  # the constructor (while loading: a configuration error) and the destructor (after the work)
  for cmd in "run $cfg -o o.csv -q --runs 1" "simulate $cfg -o t.csv" "check-model $cfg"; do
    read -ra c <<<"$cmd"
    expect 2 "the plugin library $lib called exit(3) while eilc loaded it (in dlopen" \
      "configuration error: the plugin cannot be loaded (plant.library)" -- env OSC_CTOR=0 "$eilc" "${c[@]}" "${m[@]}"
    expect 2 "the plugin library $lib crashed while eilc loaded it (in dlopen" "SIGSEGV" -- \
      env OSC_CTOR=2 "$eilc" "${c[@]}" "${m[@]}"
    expect 1 "the plugin library $lib crashed while eilc unloaded it (in dlclose: its finalisers): SIGABRT" -- \
      env OSC_DTOR=6 "$eilc" "${c[@]}" "${m[@]}"
  done
  ;;
*)
  echo "unknown mode $mode"; exit 2 ;;
esac
[ "$fails" -eq 0 ] && echo "plugins $mode: all ok" || { echo "plugins $mode: $fails failed"; exit 1; }

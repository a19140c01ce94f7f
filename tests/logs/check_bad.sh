#!/bin/sh
# Bad logs (issue 12): every bad/NAME.csv given to `eilc step` as the trial (and to `eilc
# simulate` as the input, for the rules they share) ends with exit 2, the message of
# bad/NAME.expect as the first line on stderr (after "eilc: "), and nothing written. Then the
# cases without a rule file: the output is the trial, the trial a directory, an estimator that
# needs the truth, an estimator that fails on the log (exit 1, naming the sample).
# usage: check_bad.sh EILC
set -u
eilc=$1
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

# expect STATUS MESSAGE-START COMMAND...: exit status, first stderr line, no output written
expect() {
    want_rc=$1 want=$2
    shift 2
    rm -f "$tmp/out.csv" "$tmp/report.yaml"
    "$@" 2>"$tmp/err" >/dev/null
    rc=$?
    got=$(head -n 1 "$tmp/err")
    [ "$rc" -eq "$want_rc" ] || fail "$*: exit $rc, expected $want_rc ($got)"
    case "$got" in
    "eilc: $want"*) ;;
    *) fail "$*: message '$got', expected 'eilc: $want'" ;;
    esac
    [ ! -e "$tmp/out.csv" ] && [ ! -e "$tmp/report.yaml" ] || fail "$*: wrote an output"
    ls "$tmp" | grep -q '\.tmp\.' && fail "$*: left a temporary file"
}

cd "$here/bad" || exit 1
n=0
for log in *.csv; do
    name=${log%.csv}
    [ -f "$name.expect" ] || { fail "$log has no $name.expect"; continue; }
    msg=$(cat "$name.expect")
    expect 2 "$msg" "$eilc" step config.yaml --trial "$log" -o "$tmp/out.csv" --report "$tmp/report.yaml"
    n=$((n + 1))
done
# simulate reads its input with the same reader (columns t, u)
printf 't,u\n0,0\n0.01,0\n0.02,nan\n0.03,0\n' > "$tmp/u_nan.csv"
expect 2 "$tmp/u_nan.csv:4:6: u: 'nan' is not finite" "$eilc" simulate config.yaml --input "$tmp/u_nan.csv" -o "$tmp/out.csv"
printf 't,u\n0,0\n0.01,0\n0.02,0\n' > "$tmp/u_short.csv"
expect 2 "$tmp/u_short.csv:4:1: the file ends after 3 rows of samples, but sampling.N = 4" "$eilc" simulate config.yaml --input "$tmp/u_short.csv" -o "$tmp/out.csv"

# a byte order mark and CRLF line ends are read
printf '\357\273\277t,u,y1\r\n0,0,0.1\r\n0.01,0,0.1\r\n0.02,0,0.1\r\n0.03,0,0.1\r\n' > "$tmp/bom.csv"
"$eilc" step config.yaml --trial "$tmp/bom.csv" -o "$tmp/out.csv" 2>/dev/null || fail "a log with a BOM and CRLF"
rm -f "$tmp/out.csv"

# spaces and tabs around a number: read, on both sides alike (before, only those in front)
printf 't,u,y1\n0,0,0.1\n0.01,0,0.1\n0.02,0,0.1\n0.03,0,0.1\n' > "$tmp/plain.csv"
printf 't,u,y1\n0 , 0,0.1\t\n 0.01,\t0 ,0.1\n0.02 ,0, 0.1 \n0.03,0,0.1\n' > "$tmp/blanks.csv"
"$eilc" step config.yaml --trial "$tmp/plain.csv" -o "$tmp/u_plain.csv" 2>/dev/null || fail "the plain log"
"$eilc" step config.yaml --trial "$tmp/blanks.csv" -o "$tmp/u_blanks.csv" 2>"$tmp/err" ||
    fail "a log with blanks around its numbers: $(cat "$tmp/err")"
cmp -s "$tmp/u_plain.csv" "$tmp/u_blanks.csv" || fail "blanks around the numbers change U_NEXT"

# columns eilc does not use (a motor current; a text column) are ignored, named in a note on
# stderr, and change nothing (they used to be an error: unknown column)
printf 't,current,u,y1,status\n0,1.5,0,0.1,ok\n0.01,1.6,0,0.1,ok\n0.02,1.7,0,0.1,"a,b"\n0.03,1.8,0,0.1,\n' > "$tmp/extra.csv"
"$eilc" step config.yaml --trial "$tmp/extra.csv" -o "$tmp/u_extra.csv" 2>"$tmp/err" ||
    fail "a log with columns eilc does not use: $(cat "$tmp/err")"
grep -qx "eilc: note: $tmp/extra.csv: ignored the columns eilc does not use: current, status" "$tmp/err" ||
    fail "the note on the ignored columns: $(cat "$tmp/err")"
cmp -s "$tmp/u_plain.csv" "$tmp/u_extra.csv" || fail "columns eilc does not use change U_NEXT"
rm -f "$tmp/u_plain.csv" "$tmp/u_blanks.csv" "$tmp/u_extra.csv"

# log.columns: a renamed column missing, a key that is no column of the log, two columns that
# would be read from one
expect 2 "$tmp/plain.csv:1:1: the header has no column 'enc' (log.columns.y1: the column of y1)" \
    "$eilc" step config.yaml --set 'log.columns={y1: enc}' --trial "$tmp/plain.csv" -o "$tmp/out.csv"
expect 2 "--set log.columns={qm: enc}: log.columns.qm: enc: 'qm' is not a column of this configuration's log (its columns: t, u, y1, r)" \
    "$eilc" step config.yaml --set 'log.columns={qm: enc}' --trial "$tmp/plain.csv" -o "$tmp/out.csv"
expect 2 "--set log.columns={u: y1}: log.columns.u: y1: the file's column 'y1' is also the column of y1" \
    "$eilc" step config.yaml --set 'log.columns={u: y1}' --trial "$tmp/plain.csv" -o "$tmp/out.csv"
# (the loader's own rules: its messages have no "eilc: ")
for rule in "log.columns={u: a, y1: a}|--set log.columns={u: a, y1: a}: log.columns.y1: a: is also the column of log.columns.u" \
            "log.time_unit=min|--set log.time_unit=min: log.time_unit: min: unknown value (did you mean 'ms'?); allowed values: s, ms, us, ns" \
            "log.columns=[enc]|--set log.columns=[enc]: log.columns: [list of 1]: expected a mapping"; do
    "$eilc" step config.yaml --set "${rule%%|*}" --trial "$tmp/plain.csv" -o "$tmp/out.csv" 2>"$tmp/err"
    rc=$?
    [ $rc -eq 2 ] && [ ! -e "$tmp/out.csv" ] && case "$(head -n 1 "$tmp/err")" in "${rule#*|}"*) true ;; *) false ;; esac ||
        fail "--set ${rule%%|*}: exit $rc, $(head -n 1 "$tmp/err")"
done
# a log in ms read as seconds: the sample-time rule names the time unit
printf 't,u,y1\n0,0,0.1\n10,0,0.1\n20,0,0.1\n30,0,0.1\n' > "$tmp/ms.csv"
expect 2 "$tmp/ms.csv:3:1: the sample time t - t_before = 10 s differs from sampling.Ts = 0.01 s by more than 1 % (a sample missing, or another sample rate?)" \
    "$eilc" step config.yaml --trial "$tmp/ms.csv" -o "$tmp/out.csv"

# evaluate: the row count of the first truth file is the rule, and the messages say so (not
# sampling.N, which evaluate does not read), at the file's last line (not one past it)
printf 't,e\n0,1\n1,1\n2,1\n3,1\n' > "$tmp/t0.csv"
printf 't,e\n0,1\n1,1\n2,1\n' > "$tmp/t_short.csv"
printf 't,e\n0,1\n1,1\n2,1\n3,1\n4,1\n' > "$tmp/t_long.csv"
printf 't,e\n' > "$tmp/t_header.csv"
printf 't,e\n0,1\n' > "$tmp/t_one.csv"
expect 2 "$tmp/t_short.csv:4:1: the file ends after 3 rows of samples, but the first truth file '$tmp/t0.csv' has 4" \
    "$eilc" evaluate "$tmp/t0.csv" "$tmp/t_short.csv" -o "$tmp/out.csv"
expect 2 "$tmp/t_long.csv:6:1: more rows of samples than the 4 of the first truth file '$tmp/t0.csv'" \
    "$eilc" evaluate "$tmp/t0.csv" "$tmp/t_long.csv" -o "$tmp/out.csv"
expect 2 "$tmp/t_header.csv:1:1: a header only, no rows of samples (expected 4, as the first truth file '$tmp/t0.csv' has)" \
    "$eilc" evaluate "$tmp/t0.csv" "$tmp/t_header.csv" -o "$tmp/out.csv"
expect 2 "$tmp/t_one.csv:2:1: one row of samples (at least 2)" \
    "$eilc" evaluate "$tmp/t_one.csv" "$tmp/t0.csv" -o "$tmp/out.csv"
expect 2 "$tmp/t_header.csv:1:1: a header only, no rows of samples (expected at least 2)" \
    "$eilc" evaluate "$tmp/t_header.csv" "$tmp/t0.csv" -o "$tmp/out.csv"

# the output is the trial: refused, the trial unchanged
"$eilc" simulate config.yaml -o "$tmp/trial.csv" || fail "simulate"
cp "$tmp/trial.csv" "$tmp/trial.orig"
expect 2 "U_NEXT (-o) '$tmp/trial.csv' is the same file as the trial (--trial) '$tmp/trial.csv'" \
    "$eilc" step config.yaml --trial "$tmp/trial.csv" -o "$tmp/trial.csv"
ln -s "$tmp/trial.csv" "$tmp/link.csv"
expect 2 "U_NEXT (-o) '$tmp/link.csv' is the same file as the trial (--trial)" \
    "$eilc" step config.yaml --trial "$tmp/trial.csv" -o "$tmp/link.csv"
cmp -s "$tmp/trial.csv" "$tmp/trial.orig" || fail "the trial was changed"
expect 2 "the report (--report) '$tmp/report.yaml' is the same file as U_NEXT (-o)" \
    "$eilc" step config.yaml --trial "$tmp/trial.csv" -o "$tmp/report.yaml" --report "$tmp/report.yaml"
mkdir "$tmp/dir.csv"
expect 2 "$tmp/dir.csv: it is a directory, not a regular file" \
    "$eilc" step config.yaml --trial "$tmp/dir.csv" -o "$tmp/out.csv"
expect 2 "$tmp/missing.csv: cannot open: No such file or directory" \
    "$eilc" step config.yaml --trial "$tmp/missing.csv" -o "$tmp/out.csv"

# estimators that see the truth cannot run on a log: exit 2 naming estimator.type
joint=$here/../offline/joint.yaml
"$eilc" simulate "$joint" --set sampling.N=200 -o "$tmp/joint.csv" || fail "simulate joint"
for e in oracle motor_only; do
    expect 2 "--set estimator.type=$e: estimator.type: $e: an estimator that sees the simulated state" \
        "$eilc" step "$joint" --set sampling.N=200 --set estimator.type=$e --set ilc.weighting=identity \
        --trial "$tmp/joint.csv" -o "$tmp/out.csv"
done

# the EKF fails on the log: a motor angle of 1e150 rad at t = 20 (row 22) moves the estimate so far that H, and S = H P H' + R, overflow at t = 21
awk -F, 'BEGIN { OFS = "," } NR == 22 { $3 = "1e150" } { print }' "$tmp/joint.csv" > "$tmp/bad_joint.csv"
expect 1 "$tmp/bad_joint.csv: the ekf on the log (sample t is row t + 2): t = 21: EKF innovation covariance S = H P H' + R is not positive definite" \
    "$eilc" step "$joint" --set sampling.N=200 --trial "$tmp/bad_joint.csv" -o "$tmp/out.csv"

# a step that would not fit under the address-space limit is refused before any work (not
# under AddressSanitizer, which cannot start under such a limit)
if sh -c 'ulimit -v 2000000 && exec "$0" --version' "$eilc" >/dev/null 2>&1; then
"$eilc" simulate "$joint" --set sampling.N=20000 -o "$tmp/long.csv" || fail "simulate N = 20000"
expect 2 "step: sampling.N = 20000 needs" sh -c "ulimit -v 2000000 && exec \"\$0\" \"\$@\"" \
    "$eilc" step "$joint" --set sampling.N=20000 --trial "$tmp/long.csv" -o "$tmp/out.csv" --report "$tmp/report.yaml"
fi

[ "$failures" -eq 0 ] || exit 1
echo "ok: $n rule files and 24 further bad inputs refused, nothing written; blanks around numbers and columns eilc does not use read"

#!/usr/bin/env python3
"""ctest "offline_log_format" (issue 22, items 9 and 10): a machine's files and what step says
of the filter, through the binary, checked against computations made here.

Item 9, real loggers' files:
  - a log with columns eilc does not use (a motor current, a text column), its columns renamed
    (log.columns) and in another order, its time in ms (log.time_unit): step gives the U_NEXT
    (under the file's names, the log's times) and the report of the plain log, bit for bit, and
    names the ignored columns on stderr; simulate writes the logger's format, and reads its
    U_NEXT back as --input to the same trial;
  - a log with the plant input tau the controller applied: with the modelled tau (kp (r + u -
    qm), computed here) the trace is the plain log's bit for bit and the report's difference is
    0; with a tau that differs, the estimate is the EKF's on the log with that tau in the time
    update (an EKF written here, on the joint's equations of tests/reference/eilc_ref.py) and
    the report gives the RMS and largest difference of the two taus.
Item 10, the NIS:
  - R too small (a hundredth of the true noise) and too large (a hundred times): direction high
    and low, the warning on stderr says so and what to do; with R too small on one channel
    only of the joint, that channel is the one too high;
  - the trace's columns, per plant (the joint; an LTI plant with nz = 2; estimator none), and
    its numbers: the Kalman filter on the LTI log written here gives z_hat, Sigma_e, nu, S and
    the NIS; the per-channel NIS, their means, the fractions above and below and the chi2(1)
    and chi2(n)/n bounds against numpy and scipy;
  - --report NAME.json is JSON that Python's json module reads (strictly: no NaN or Infinity),
    equal to the YAML report, also for a case name with quotes, a backslash and non-ASCII.

usage: log_format.py EILC SOURCE_DIR
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import yaml
from scipy.stats import chi2

eilc, src = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(src, "tests", "reference"))
import eilc_ref  # noqa: E402  (the joint's equations, the configuration's defaults)

JOINT = os.path.join(src, "tests/offline/joint.yaml")
MSD = os.path.join(src, "tests/offline/msd.yaml")
MSD_NONE = os.path.join(src, "tests/offline/msd_none.yaml")
MIMO = os.path.join(src, "configs/mimo_coupled.yaml")
failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(*args, ok=True):
    r = subprocess.run([eilc, *args], capture_output=True, text=True)
    if ok and r.returncode != 0:
        print(r.stderr)
        raise SystemExit("eilc %s: exit %d" % (" ".join(args), r.returncode))
    return r


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def columns(path):
    head, rows = read_csv(path)
    return {h: np.array([float(r[i]) for r in rows]) for i, h in enumerate(head)}


def write_csv(path, head, cols):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(head)
        for row in zip(*cols):
            w.writerow([x if isinstance(x, str) else repr(float(x)) for x in row])


def report(path):
    with open(path) as f:
        return yaml.safe_load(f)


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


with tempfile.TemporaryDirectory() as d:
    P = lambda name: os.path.join(d, name)
    N = ["--set", "sampling.N=300"]

    # ---- item 9: a logger's file --------------------------------------------------------------
    run("simulate", JOINT, *N, "-o", P("trial.csv"), "--truth", P("truth.csv"))
    run("step", JOINT, *N, "--trial", P("trial.csv"), "-o", P("u1.csv"), "--report", P("r.yaml"),
        "--trace", P("trace.csv"))
    log = columns(P("trial.csv"))
    # the logger's names, another order, t in ms, a motor current and a text column
    logger = P("logger.csv")
    write_csv(logger, ["motor_current", "acc_tool", "time", "enc_rad", "ilc_ff", "r", "status"],
              [0.1 * np.arange(300), log["acc"], 1000.0 * log["t"], log["qm"], log["u"], log["r"],
               ["ok"] * 300])
    fmt = ["--set", "log.columns={t: time, u: ilc_ff, qm: enc_rad, acc: acc_tool}",
           "--set", "log.time_unit=ms"]
    r = run("step", JOINT, *N, *fmt, "--trial", logger, "-o", P("u1_logger.csv"),
            "--report", P("r_logger.yaml"), "--trace", P("trace_logger.csv"))
    check("ignored the columns eilc does not use: motor_current, status" in r.stderr,
          "step names the columns it ignores: " + r.stderr.strip())
    check(report(P("r_logger.yaml")) == report(P("r.yaml")),
          "the logger's file: the report of the plain log")
    head, rows = read_csv(P("u1_logger.csv"))
    u1 = columns(P("u1.csv"))
    check(head == ["time", "ilc_ff"], "U_NEXT under the file's names: %s" % head)
    check(np.array_equal(np.array([float(x[1]) for x in rows]), u1["u"]) and
          np.array_equal(np.array([float(x[0]) for x in rows]), 1000.0 * log["t"]),
          "U_NEXT: the plain log's u bit for bit, at the log's times in ms")
    a, b = columns(P("trace.csv")), columns(P("trace_logger.csv"))
    check(all(np.array_equal(a[k], b[k]) for k in a if k != "t") and
          np.array_equal(b["t"], 1000.0 * log["t"]), "the trace: the plain log's, t in ms")
    # simulate writes the logger's format, and reads the logger's U_NEXT as its input
    run("simulate", JOINT, *N, *fmt, "--input", P("u1_logger.csv"), "--iteration", "1",
        "-o", P("trial1_logger.csv"))
    run("simulate", JOINT, *N, "--input", P("u1.csv"), "--iteration", "1", "-o", P("trial1.csv"))
    h1, rows1 = read_csv(P("trial1_logger.csv"))
    check(h1 == ["time", "ilc_ff", "enc_rad", "acc_tool", "r"], "simulate's header: %s" % h1)
    t1, c1 = columns(P("trial1_logger.csv")), columns(P("trial1.csv"))
    check(np.array_equal(t1["time"], c1["t"] * 1000.0) and
          all(np.array_equal(t1[n], c1[o]) for n, o in
              (("ilc_ff", "u"), ("enc_rad", "qm"), ("acc_tool", "acc"), ("r", "r"))),
          "simulate in the logger's format = the plain one (t x 1000)")

    # ---- item 9: tau -----------------------------------------------------------------------------
    cfg = eilc_ref.load_config(JOINT, ["sampling.N=300"])
    exp = eilc_ref.prepare(cfg)
    model = exp["model"]
    tau_model = np.array([model.kp * (r_ + u_ - q_) for r_, u_, q_ in
                          zip(log["r"], log["u"], log["qm"])])
    write_csv(P("tau0.csv"), ["t", "u", "qm", "acc", "r", "tau"],
              [log["t"], log["u"], log["qm"], log["acc"], log["r"], tau_model])
    run("step", JOINT, *N, "--trial", P("tau0.csv"), "-o", P("u_tau0.csv"),
        "--report", P("r_tau0.yaml"), "--trace", P("trace_tau0.csv"))
    rt = report(P("r_tau0.yaml"))
    check(rt["tau"]["components"] == 1 and rt["tau"]["rms_difference"] == 0.0 and
          rt["tau"]["max_abs_difference"] == 0.0, "the modelled tau logged: difference 0")
    a, b = columns(P("trace.csv")), columns(P("trace_tau0.csv"))
    check(all(np.array_equal(a[k], b[k]) for k in a), "... and the trace of the log without tau")
    check(np.array_equal(a["tau_model"], tau_model),
          "the trace's tau_model = kp (r + u - qm) computed here, bit for bit")
    # a tau that differs (a torque disturbance the controller model does not know)
    delta = 0.02 * np.sin(np.arange(300) / 15.0)
    tau_log = tau_model + delta
    write_csv(P("tau1.csv"), ["t", "u", "qm", "acc", "r", "tau"],
              [log["t"], log["u"], log["qm"], log["acc"], log["r"], tau_log])
    run("step", JOINT, *N, "--trial", P("tau1.csv"), "-o", P("u_tau1.csv"),
        "--report", P("r_tau1.yaml"), "--trace", P("trace_tau1.csv"))
    rt = report(P("r_tau1.yaml"))
    check(abs(rt["tau"]["rms_difference"] - math.sqrt(np.mean(delta ** 2))) <=
          1e-12 * math.sqrt(np.mean(delta ** 2)),
          "tau.rms_difference = sqrt(mean delta^2) = %.6g" % math.sqrt(np.mean(delta ** 2)))
    check(abs(rt["tau"]["max_abs_difference"] - np.max(np.abs(delta))) <= 1e-12,
          "tau.max_abs_difference")
    check(abs(rt["tau"]["rms_logged"] - math.sqrt(np.mean(tau_log ** 2))) <=
          1e-12 * math.sqrt(np.mean(tau_log ** 2)), "tau.rms_logged")
    # the EKF on the log with the logged tau in the time update
    est = cfg["estimator"]
    R = eilc_ref.as_cov(est["R"], 2)
    GQG = np.outer(model.G, model.G) * float(est["Q"])
    xp, Pp = np.array(est["x0"], float), eilc_ref.as_cov(est["P0"], 4)
    zh, sig, nu, nis = [], [], [], []
    for t in range(300):
        y = np.array([log["qm"][t], log["acc"][t]])
        H = model.H(xp)
        S = H @ Pp @ H.T + R
        K = eilc_ref.chol_solve(S, H @ Pp).T
        v = y - model.h(xp)
        xf = xp + K @ v
        IKH = np.eye(4) - K @ H
        Pf = IKH @ Pp @ IKH.T + K @ R @ K.T
        Pf = 0.5 * (Pf + Pf.T)
        zh.append(xf[0]); sig.append(Pf[0, 0]); nu.append(v); nis.append(v @ np.linalg.solve(S, v))
        F = model.F(xf)
        xp, Pp = model.f(xf, tau_log[t]), F @ Pf @ F.T + GQG
    tr = columns(P("trace_tau1.csv"))
    nu = np.array(nu)
    check(rel(tr["z_hat"], zh) < 1e-9 and rel(tr["Sigma_e"], sig) < 1e-9 and
          rel(tr["nu_qm"], nu[:, 0]) < 1e-8 and rel(tr["nu_acc"], nu[:, 1]) < 1e-8 and
          rel(tr["nis"], nis) < 1e-8,
          "with a logged tau: z_hat, Sigma_e, nu, NIS = the EKF here with that tau (rel. %.2g, "
          "%.2g, %.2g, %.2g)" % (rel(tr["z_hat"], zh), rel(tr["Sigma_e"], sig),
                                 rel(tr["nu_qm"], nu[:, 0]), rel(tr["nis"], nis)))
    check(rel(tr["z_hat"], columns(P("trace.csv"))["z_hat"]) > 1e-6,
          "... which differs from the estimate without it")

    # a plugin under a PID (the controller's integral carried along): its tau_model logged back
    pend = ["--set", "plant.library=" + os.path.join(os.path.dirname(eilc),
                                                     "examples/plugins/libpendulum.so"),
            "--set", "controller.Ki=2.0", "--set", "sampling.N=300"]
    PEND = os.path.join(src, "configs/plugins/pendulum.yaml")
    run("simulate", PEND, *pend, "-o", P("p.csv"))
    run("step", PEND, *pend, "--trial", P("p.csv"), "-o", P("u.csv"), "--trace", P("pt.csv"))
    pl, pt = columns(P("p.csv")), columns(P("pt.csv"))
    head, _ = read_csv(P("p.csv"))
    for name, tau in (("p0.csv", pt["tau_model"]), ("p1.csv", pt["tau_model"] + delta)):
        write_csv(P(name), head + ["tau"], [pl[h] for h in head] + [tau])
        run("step", PEND, *pend, "--trial", P(name), "-o", P("u.csv"), "--trace", P("t_" + name),
            "--report", P("r_" + name + ".yaml"))
    q0, q1 = columns(P("t_p0.csv")), columns(P("t_p1.csv"))
    r0, r1 = report(P("r_p0.csv.yaml"))["tau"], report(P("r_p1.csv.yaml"))["tau"]
    check(r0["rms_difference"] == 0.0 and all(np.array_equal(q0[k], pt[k]) for k in pt),
          "the pendulum under a PID: its tau_model logged, difference 0, the same trace")
    check(abs(r1["rms_difference"] - math.sqrt(np.mean(delta ** 2))) <= 1e-9 *
          math.sqrt(np.mean(delta ** 2)) and rel(q1["z_hat"], pt["z_hat"]) > 1e-6 and
          np.array_equal(q1["tau_model"], pt["tau_model"]),
          "... another tau: the RMS difference, another estimate, the controller's tau unchanged")

    # ---- item 10: the NIS's direction ------------------------------------------------------------
    run("simulate", MSD, "-o", P("msd.csv"))
    for factor, want, words in ((0.01, "high", "raise estimator.R"),
                                (100.0, "low", "lower estimator.R")):
        r = run("step", MSD, "--set", "estimator.R=[[%r]]" % (1e-4 * factor), "--trial",
                P("msd.csv"), "-o", P("u.csv"), "--report", P("d.yaml"))
        rd = report(P("d.yaml"))["nis"]
        check(rd["direction"] == want and not rd["consistent"] and
              rd["channels"][0]["direction"] == want and words in r.stderr and
              ("too " + want) in r.stderr,
              "R x %g: the NIS is too %s (mean %.3g), the warning says '%s'" %
              (factor, want, rd["mean"], words))
    r = run("step", MSD, "--trial", P("msd.csv"), "-o", P("u.csv"), "--report", P("d.yaml"))
    check(report(P("d.yaml"))["nis"]["direction"] == "none" and "warning" not in r.stderr,
          "the true R: consistent, no warning")
    # the joint with the encoder's R too small: that channel is the one too high
    r = run("step", JOINT, *N, "--set", "estimator.R=[1.0e-6, 1.0e-4]", "--trial",
            P("trial.csv"), "-o", P("u.csv"), "--report", P("j.yaml"), "--trace", P("jt.csv"))
    rj = report(P("j.yaml"))["nis"]
    ch = {c["name"]: c for c in rj["channels"]}
    check(rj["direction"] == "high" and ch["qm"]["direction"] == "high" and
          ch["qm"]["mean"] > 10 * ch["acc"]["mean"],
          "the joint, R(qm) a hundredth: qm too high (mean %.3g), acc %.3g (%s)" %
          (ch["qm"]["mean"], ch["acc"]["mean"], ch["acc"]["direction"]))
    check("qm" in r.stderr and "too high" in r.stderr, "the warning names the channel")

    # per channel against numpy and scipy, from the trace's innovations
    tr = columns(P("jt.csv"))
    n = len(tr["nis"])
    lo, hi = chi2.ppf(0.025, 1), chi2.ppf(0.975, 1)
    check(abs(rj["channel_bounds_95"][0] - lo) <= 1e-12 * lo and
          abs(rj["channel_bounds_95"][1] - hi) <= 1e-12 * hi, "chi2(1) bounds = scipy's")
    mlo, mhi = chi2.ppf(0.005, n) / n, chi2.ppf(0.995, n) / n
    check(abs(rj["channel_mean_interval_99"][0] - mlo) <= 1e-10 * mlo and
          abs(rj["channel_mean_interval_99"][1] - mhi) <= 1e-10 * mhi,
          "chi2(n)/n interval = scipy's")
    blo, bhi = chi2.ppf(0.025, 2), chi2.ppf(0.975, 2)
    check(abs(rj["bounds_95"][0] - blo) <= 1e-12 * blo and abs(rj["bounds_95"][1] - bhi) <= 1e-12 * bhi,
          "chi2(2) bounds = scipy's")
    for name in ("qm", "acc"):
        q = tr["nu_" + name] ** 2 / tr["S_%s_%s" % (name, name)]
        c = ch[name]
        check(abs(c["mean"] - q.mean()) <= 1e-10 * q.mean(),
              "channel %s: mean %.6g = numpy's" % (name, q.mean()))
        check(c["fraction_above"] == np.count_nonzero(q > hi) / n and
              c["fraction_below"] == np.count_nonzero(q < lo) / n,
              "channel %s: fractions above and below = numpy's" % name)
    # the total NIS from nu and S (the full matrix) = the trace's and the report's mean
    S = np.array([[tr["S_qm_qm"], tr["S_qm_acc"]], [tr["S_qm_acc"], tr["S_acc_acc"]]]).transpose(2, 0, 1)
    v = np.stack([tr["nu_qm"], tr["nu_acc"]], axis=1)
    nis_np = np.einsum("ti,ti->t", v, np.linalg.solve(S, v[:, :, None])[:, :, 0])
    check(rel(tr["nis"], nis_np) < 1e-10 and abs(rj["mean"] - nis_np.mean()) <= 1e-10 * nis_np.mean(),
          "NIS = nu' S^-1 nu (numpy), its mean the report's")

    # ---- item 10: the trace -----------------------------------------------------------------------
    run("step", MSD, "--trial", P("msd.csv"), "-o", P("u.csv"), "--trace", P("mt.csv"))
    head, _ = read_csv(P("mt.csv"))
    check(head == ["sample", "t", "z_hat", "Sigma_e", "nu_y1", "S_y1_y1", "nis"],
          "the LTI trace's columns: %s" % head)
    head, _ = read_csv(P("jt.csv"))
    check(head == ["sample", "t", "z_hat", "Sigma_e", "tau_model", "nu_qm", "nu_acc", "S_qm_qm",
                   "S_qm_acc", "S_acc_acc", "nis"], "the joint's: %s" % head)
    run("simulate", MSD_NONE, "-o", P("none.csv"))
    run("step", MSD_NONE, "--trial", P("none.csv"), "-o", P("u.csv"), "--trace", P("nt.csv"),
        "--report", P("n.yaml"))
    head, _ = read_csv(P("nt.csv"))
    check(head == ["sample", "t", "z_hat", "Sigma_e"] and report(P("n.yaml"))["nis"] is None,
          "estimator none: no innovation columns, nis null: %s" % head)
    run("simulate", MIMO, "--set", "sampling.N=200", "-o", P("mimo.csv"))
    run("step", MIMO, "--set", "sampling.N=200", "--case", "covariance", "--trial",
        P("mimo.csv"), "-o", P("u.csv"), "--trace", P("mimo_t.csv"))
    head, _ = read_csv(P("mimo_t.csv"))
    check(head == ["sample", "t", "z_hat1", "z_hat2", "Sigma_e_1_1", "Sigma_e_1_2", "Sigma_e_2_2",
                   "nu_y1", "nu_y2", "S_y1_y1", "S_y1_y2", "S_y2_y2", "nis"],
          "nz = 2: z_hat1, z_hat2, the upper triangle of Sigma_e: %s" % head)
    # the Kalman filter on the LTI logs (SISO, and nz = ny = 2), written here
    def kf_replay(config, sets, logpath):
        m = columns(logpath)
        c = eilc_ref.load_config(config, sets)
        e = eilc_ref.prepare(c)
        mod, est = e["model"], e["est"]
        nu_, nz_, ny_ = mod.nu, mod.nz, mod.ny
        uname = ["u"] if nu_ == 1 else ["u%d" % (i + 1) for i in range(nu_)]
        rname = ["r"] if nz_ == 1 else ["r%d" % (i + 1) for i in range(nz_)]
        yname = ["y%d" % (i + 1) for i in range(ny_)]
        xp, Pp = est.xhat0.copy(), est.P0.copy()
        out = {"t": m["t"], "sample": np.arange(len(m["t"]), dtype=float)}
        rows = []
        for t in range(len(m["t"])):
            u_ = np.array([m[k][t] for k in uname])
            r_ = np.array([m[k][t] for k in rname])
            y = np.array([m[k][t] for k in yname])
            S = mod.Cy @ Pp @ mod.Cy.T + est.R
            K = eilc_ref.chol_solve(S, mod.Cy @ Pp).T
            v = y - mod.Cy @ xp - mod.Dyu @ u_ - mod.Dyr @ r_
            xf = xp + K @ v
            IKC = np.eye(mod.nx) - K @ mod.Cy
            Pf = IKC @ Pp @ IKC.T + K @ est.R @ K.T
            Pf = 0.5 * (Pf + Pf.T)
            zhat = mod.Cz @ xf + mod.Dzu @ u_ + mod.Dzr @ r_
            Sig = mod.Cz @ Pf @ mod.Cz.T
            row = {}
            for i in range(nz_):
                row["z_hat" if nz_ == 1 else "z_hat%d" % (i + 1)] = zhat[i]
                for j in range(i, nz_):
                    row["Sigma_e" if nz_ == 1 else "Sigma_e_%d_%d" % (i + 1, j + 1)] = Sig[i, j]
            for i in range(ny_):
                row["nu_" + yname[i]] = v[i]
                for j in range(i, ny_):
                    row["S_%s_%s" % (yname[i], yname[j])] = S[i, j]
            row["nis"] = v @ np.linalg.solve(S, v)
            rows.append(row)
            xp = mod.A @ xf + mod.Bu @ u_ + mod.Br @ r_
            Pp = mod.A @ Pf @ mod.A.T + est.GQG
        for k in rows[0]:
            out[k] = np.array([row[k] for row in rows])
        return out

    for config, sets, logp, tracep in ((MSD, [], P("msd.csv"), P("mt.csv")),
                                       (MIMO, ["sampling.N=200"], P("mimo.csv"), P("mimo_t.csv"))):
        want, got = kf_replay(config, sets, logp), columns(tracep)
        check(sorted(want) == sorted(got), "%s: the trace's columns are the filter's" %
              os.path.basename(config))
        errs = {k: rel(got[k], want[k]) for k in want if k in got and k not in ("sample", "t")}
        check(np.array_equal(got["sample"], want["sample"]) and np.array_equal(got["t"], want["t"])
              and max(errs.values()) < 1e-10,
              "%s: the trace = the Kalman filter here: z_hat, Sigma_e, nu, S, NIS (largest rel. "
              "difference %.2g)" % (os.path.basename(config), max(errs.values())))

    # ---- item 10: the JSON report -----------------------------------------------------------------
    name = 'x: "y" \\ z \u00fc'
    cj = P("named.yaml")
    with open(MSD) as f:
        doc = yaml.safe_load(f)
    doc["cases"][0]["name"] = name
    with open(cj, "w") as f:
        yaml.safe_dump(doc, f, allow_unicode=True)
    run("simulate", cj, "-o", P("n.csv"))
    run("simulate", cj, "--iteration", "1", "-o", P("n1.csv"))
    for rep in ("a.yaml", "a.json"):
        run("step", cj, "--trial", P("n1.csv"), "--baseline", P("n.csv"), "-o", P("u.csv"),
            "--report", P(rep))

    def no_constants(c):
        raise ValueError("a non-finite number in the JSON: %s" % c)

    with open(P("a.json"), encoding="utf-8") as f:
        text = f.read()
    js = json.loads(text, parse_constant=no_constants)
    check(js == report(P("a.yaml")), "the JSON report = the YAML report (every key and value)")
    check(js["case"] == name, "the case name read back: %r" % js["case"])
    check(list(js) == list(report(P("a.yaml"))), "the same keys in the same order")
    jsh = P("h.json")
    run("step", MSD, "--set", "estimator.R=[[1e-6]]", "--trial", P("msd.csv"), "-o", P("u.csv"),
        "--report", jsh)
    with open(jsh) as f:
        jh = json.load(f, parse_constant=no_constants)
    check(jh["nis"]["direction"] == "high" and isinstance(jh["nis"]["channels"], list),
          "JSON: the direction and the channels")

if failures:
    print("offline_log_format: %d failed" % len(failures))
    sys.exit(1)
print("offline_log_format: all passed")

#!/usr/bin/env python3
"""Independent numpy reference implementation of eilc (SPEC.md).

Written from SPEC.md alone, as directly as possible, to check the C tool on deterministic
configurations and to serve as the "what a researcher would write" baseline of the benchmark.
It follows SPEC.md's order of operations literally:

  §1  flexible-joint plant (explicit Euler, motor-side angles, friction, cubic spring),
      measurements y = (qm, l/n * qa''), P controller on the measured motor angle;
  §2  one trial: measure, EKF measurement update (Joseph form, Cholesky solve for the gain),
      control, plant step, EKF time update with analytic Jacobians;
  §3  linearisation at (x_hat(t|t), tau(t)), lifted T built column by column by impulse
      propagation on the 4-state loop of plant and P controller, weights 1/P11(t|t),
      u_{k+1} = H^-1 [(lambda I + T'WT) u_k + T'W e_bar_k], H = T'WT + (Wu + lambda) I,
      by Cholesky and two triangular solves;
  §4  rho_k, rmse, rmse_est.

It also runs `plant.type: lti` with a time-varying Kalman filter (the LTI schema).

Usage:
    /usr/bin/python3 tests/reference/eilc_ref.py CONFIG.yaml -o OUT.csv [--set key=value]...
                     [--time] [--check-separation]

Only the standard library, numpy and PyYAML are used. Noise streams are
numpy.random.default_rng([seed, run, iteration]); they do not match the C tool's generator, so
only deterministic configurations (zero plant noise) can be compared with it.
"""

import argparse
import csv
import json
import math
import sys
import time

import numpy as np
import yaml


# --------------------------------------------------------------------------------------------
# Configuration: the YAML schema of the C tool, every key optional, SPEC.md §1 defaults.
# --------------------------------------------------------------------------------------------

JOINT_DEFAULTS = {
    "type": "flexible_joint",
    "Jm": 5.0e-3, "Ja": 0.042, "k1": 16.7, "k3": 1.5e4, "d": 0.1, "fv": 6.0e-3,
    "fc": 0.01, "mu_k": 0.5, "alpha": 100.0, "beta": 10.0,
    "arm_length": 1.53, "gear_ratio": 220.0,
    "process_noise_var": 1.0e-6, "measurement_noise_var": [1.0e-4, 1.0e-4],
    "x0": [0.0, 0.0, 0.0, 0.0],
}
JOINT_ESTIMATOR_DEFAULTS = {
    "type": "ekf", "Q": 1.0e-6, "R": [1.0e-4, 1.0e-4],
    "P0": [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4], "x0": [0.0, 0.0, 0.0, 0.0],
}
SECTION_DEFAULTS = {
    "controller": {"kp": 1.0},
    "sampling": {"Ts": 1.0e-3, "N": 1000},
    "reference": {"amplitude": 0.25, "fir_length": 100, "fir_passes": 4},
    "ilc": {"iterations": 100, "Wu": 0.1, "lambda": 1.0, "weighting": "covariance",
            "scale_weights": True, "solver": "lifted"},
    "montecarlo": {"runs": 100, "seed": 1},
    "output": {"csv": "results/paper.csv", "trajectories": None},
}
CASE_KEYS = ("Wu", "lambda", "weighting", "scale_weights", "solver")


def apply_set(doc, assignment):
    """Apply one --set `dotted.key[i].key=VALUE` (VALUE parsed as YAML) to the document."""
    if "=" not in assignment:
        raise ValueError("--set expects key=value, got %r" % assignment)
    path, value = assignment.split("=", 1)
    value = yaml.safe_load(value)
    steps = []
    for part in path.split("."):
        name, _, rest = part.partition("[")
        steps.append(name)
        while rest:
            index, _, rest = rest.partition("]")
            steps.append(int(index))
            rest = rest.lstrip("[")
    node = doc
    for step, nxt in zip(steps[:-1], steps[1:]):
        if isinstance(step, int):
            node = node[step]
        else:
            if node.get(step) is None:
                node[step] = [] if isinstance(nxt, int) else {}
            node = node[step]
    node[steps[-1]] = value


LTI_PLANT_KEYS = {"type", "A", "Bu", "Br", "G", "Cy", "Dyu", "Dyr", "Cz", "Dzu", "Dzr",
                  "process_noise_cov", "measurement_noise_cov", "x0"}


def check_keys(section, given, allowed):
    """Unknown keys are errors (a typo must not fall back to a default silently)."""
    unknown = set(given) - set(allowed)
    if unknown:
        raise KeyError("%s: unknown key(s) %s" % (section, ", ".join(sorted(map(str, unknown)))))


def load_config(path, sets=()):
    """Read the YAML file, apply --set overrides, fill in defaults; return a plain dict."""
    with open(path) as fh:
        doc = yaml.safe_load(fh) or {}
    for s in sets:
        apply_set(doc, s)

    check_keys("top level", doc, ["plant", "estimator", "cases", *SECTION_DEFAULTS])
    cfg = {}
    plant_in = dict(doc.get("plant") or {})
    ptype = plant_in.get("type", "flexible_joint")
    est_in = doc.get("estimator") or {}
    check_keys("estimator", est_in, JOINT_ESTIMATOR_DEFAULTS)
    if ptype == "flexible_joint":
        check_keys("plant", plant_in, JOINT_DEFAULTS)
        cfg["plant"] = {**JOINT_DEFAULTS, **plant_in}
        cfg["estimator"] = {**JOINT_ESTIMATOR_DEFAULTS, **est_in}
    elif ptype == "lti":
        check_keys("plant", plant_in, LTI_PLANT_KEYS)
        cfg["plant"] = plant_in                      # completed by LtiModel
        cfg["estimator"] = {"type": "kf", **est_in}
    else:
        raise KeyError("plant.type %r" % ptype)
    for sec, defaults in SECTION_DEFAULTS.items():
        check_keys(sec, doc.get(sec) or {}, defaults)
        cfg[sec] = {**defaults, **(doc.get(sec) or {})}

    ilc = cfg["ilc"]
    cases_in = doc.get("cases")
    if not cases_in:
        cases_in = [{"name": "default"}]
    cfg["cases"] = []
    for i, c in enumerate(cases_in):
        check_keys("cases[%d]" % i, c, ("name",) + CASE_KEYS)
        case = {"name": str(c.get("name", "case%d" % i))}
        for key in CASE_KEYS:
            case[key] = c.get(key, ilc[key])
        cfg["cases"].append(case)
    return cfg


# --------------------------------------------------------------------------------------------
# Reference signal (SPEC.md §1): step of height `amplitude` at t = 0, filtered `passes` times
# by a causal moving average of length L with zero initial state.
# --------------------------------------------------------------------------------------------

def make_reference(amplitude, fir_length, fir_passes, N):
    r = np.full(N, float(amplitude))
    h = np.full(int(fir_length), 1.0 / fir_length)
    for _ in range(int(fir_passes)):
        r = np.convolve(r, h)[:N]
    return r


# --------------------------------------------------------------------------------------------
# §1 The flexible joint: f, its Jacobian, h, its Jacobian.  x = (qa, qm, qa', qm').
# --------------------------------------------------------------------------------------------

class StabilityError(RuntimeError):
    """Explicit Euler left its stability region (or the state is not finite), SPEC.md §1."""


def sech(v):
    return 0.0 if abs(v) > 700.0 else 1.0 / math.cosh(v)


class FlexibleJoint:
    nx = 4

    def __init__(self, p, kp, Ts):
        self.Jm, self.Ja = float(p["Jm"]), float(p["Ja"])
        self.k1, self.k3, self.d = float(p["k1"]), float(p["k3"]), float(p["d"])
        self.fv, self.fc, self.mu_k = float(p["fv"]), float(p["fc"]), float(p["mu_k"])
        self.alpha, self.beta = float(p["alpha"]), float(p["beta"])
        self.lever = float(p["arm_length"]) / float(p["gear_ratio"])
        self.kp, self.Ts = float(kp), float(Ts)
        self.B = np.array([0.0, 0.0, 0.0, self.Ts / self.Jm])      # df/dtau
        self.G = self.B.copy()                                       # df/dw

    def friction(self, v):
        """F(v) = fv v + fc (mu_k + (1 - mu_k)/cosh(beta v)) tanh(alpha v)."""
        return self.fv * v + self.fc * (self.mu_k + (1.0 - self.mu_k) * sech(self.beta * v)) \
            * math.tanh(self.alpha * v)

    def friction_slope(self, v):
        """dF/dv."""
        g = self.mu_k + (1.0 - self.mu_k) * sech(self.beta * v)
        dg = -(1.0 - self.mu_k) * self.beta * sech(self.beta * v) * math.tanh(self.beta * v)
        th = math.tanh(self.alpha * v)
        return self.fv + self.fc * (dg * th + g * self.alpha * (1.0 - th * th))

    def arm_torque(self, x):
        """tau_s + tau_d = k1 D + k3 D^3 + d D'."""
        D, Dd = x[1] - x[0], x[3] - x[2]
        return self.k1 * D + self.k3 * D ** 3 + self.d * Dd

    def tangent_stiffness(self, x):
        D = x[1] - x[0]
        return self.k1 + 3.0 * self.k3 * D * D

    def f(self, x, tau):
        """Explicit Euler step x + Ts xdot(x, tau); tau includes the process noise."""
        ts = self.arm_torque(x)
        qa_dd = ts / self.Ja
        qm_dd = (tau - ts - self.friction(x[3])) / self.Jm
        return x + self.Ts * np.array([x[2], x[3], qa_dd, qm_dd])

    def F(self, x):
        """A = df/dx (does not depend on tau for this model)."""
        kt, d = self.tangent_stiffness(x), self.d
        dfric = self.friction_slope(x[3])
        J = np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-kt / self.Ja, kt / self.Ja, -d / self.Ja, d / self.Ja],
            [kt / self.Jm, -kt / self.Jm, d / self.Jm, (-d - dfric) / self.Jm],
        ])
        return np.eye(4) + self.Ts * J

    def h(self, x):
        """y = (qm, arm_length/gear_ratio * qa'')."""
        return np.array([x[1], self.lever * self.arm_torque(x) / self.Ja])

    def H(self, x):
        kt, d, c = self.tangent_stiffness(x), self.d, self.lever / self.Ja
        return np.array([[0.0, 1.0, 0.0, 0.0],
                         [-c * kt, c * kt, -c * d, c * d]])


# --------------------------------------------------------------------------------------------
# Small linear-algebra helpers: Cholesky solves (no explicit inverse), noise square roots.
# --------------------------------------------------------------------------------------------

def chol_solve(S, B):
    """S^-1 B for symmetric positive definite S: L = chol(S), two triangular solves."""
    L = np.linalg.cholesky(S)
    return np.linalg.solve(L.T, np.linalg.solve(L, B))


def cov_sqrt(C):
    """A matrix S with S S' = C for a positive semidefinite C (zero allowed)."""
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if not C.any():
        return np.zeros_like(C)
    try:
        return np.linalg.cholesky(C)
    except np.linalg.LinAlgError:
        vals, vecs = np.linalg.eigh(C)
        return vecs * np.sqrt(np.clip(vals, 0.0, None))


def as_cov(value, n):
    """Covariance from a scalar (times I), a flat list (diagonal) or a full matrix."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return float(a) * np.eye(n)
    if a.ndim == 1:
        return np.diag(a)
    return a


# --------------------------------------------------------------------------------------------
# §2 One trial of the flexible joint.
# --------------------------------------------------------------------------------------------

def run_trial_joint(model, cfg, r, u, rng, where):
    p, est = cfg["plant"], cfg["estimator"]
    N = len(r)
    R_plant = np.asarray(p["measurement_noise_var"], dtype=float)
    q_plant = float(p["process_noise_var"])
    R = as_cov(est["R"], 2)
    GQG = np.outer(model.G, model.G) * float(est["Q"])
    I4 = np.eye(4)
    d_over_Ts = model.d / model.Ts

    x = np.array(p["x0"], dtype=float)                 # x(0) = x0
    xp = np.array(est["x0"], dtype=float)              # x_hat(0|-1)
    P = as_cov(est["P0"], 4)                           # P(0|-1)
    X = np.zeros((N, 4)); Xf = np.zeros((N, 4)); Pf_all = np.zeros((N, 4, 4))
    K_all = np.zeros((N, 4, 2)); tau_all = np.zeros(N)

    for t in range(N):
        # 1. noise and measurement
        v = rng.standard_normal(2) * np.sqrt(R_plant)
        w = rng.standard_normal() * math.sqrt(q_plant)
        y = model.h(x) + v
        # 2. EKF measurement update at x_hat(t|t-1), Joseph form
        Hm = model.H(xp)
        S = Hm @ P @ Hm.T + R
        K = chol_solve(S, Hm @ P).T                    # K = P H' S^-1
        xf = xp + K @ (y - model.h(xp))
        IKH = I4 - K @ Hm
        Pf = IKH @ P @ IKH.T + K @ R @ K.T
        Pf = 0.5 * (Pf + Pf.T)
        # 3. P controller on the measured motor angle
        tau = model.kp * (r[t] + u[t] - y[0])
        X[t], Xf[t], Pf_all[t], K_all[t], tau_all[t] = x, xf, Pf, K, tau
        # 4. plant step, after the explicit-Euler validity check
        kt = model.tangent_stiffness(x)
        if not np.all(np.isfinite(x)) or not kt < d_over_Ts:
            raise StabilityError(
                "%s, t %d: explicit Euler unstable: tangent stiffness %.6g >= d/Ts = %.6g "
                "(deflection %.6g rad)" % (where, t, kt, d_over_Ts, x[1] - x[0]))
        x = model.f(x, tau + w)
        # 5. EKF time update
        Fm = model.F(xf)
        xp = model.f(xf, tau)
        P = Fm @ Pf @ Fm.T + GQG

    return {"x": X, "xf": Xf, "Pf": Pf_all, "K": K_all, "tau": tau_all,
            "z": X[:, 0], "zhat": Xf[:, 0], "Sigma_e": Pf_all[:, 0, 0]}


# --------------------------------------------------------------------------------------------
# §3 Lifted matrix T of the flexible joint, column by column by impulse propagation on the
# 4-state loop dx(t+1) = (A(t) - Kp B e2') dx(t) + Kp B du(t), dz = e1' dx.
# --------------------------------------------------------------------------------------------

def build_T_joint(model, trial):
    N = len(trial["tau"])
    Kp, B = model.kp, model.B
    Abar = np.array([model.F(trial["xf"][t]) - Kp * np.outer(B, [0.0, 1.0, 0.0, 0.0])
                     for t in range(N)])
    b = Kp * B
    T = np.zeros((N, N))
    for j in range(N):                      # impulse du(j) = 1
        xi = b                              # xi(j+1) = b
        for t in range(j + 1, N):
            T[t, j] = xi[0]                 # T(t, j) = e1' Abar(t-1)...Abar(j+1) b
            xi = Abar[t] @ xi
    return T


def build_T_joint_8state(model, trial):
    """The 8-state loop of plant, P controller and EKF (SPEC.md §3), for the separation check."""
    N = len(trial["tau"])
    Kp, B = model.kp, model.B
    e1, e2 = np.eye(4)[0], np.eye(4)[1]
    I4 = np.eye(4)
    Abar, c = [], []
    for t in range(N):
        A = model.F(trial["xf"][t])
        KC = trial["K"][t] @ model.H(trial["xf"][t])
        top = np.hstack([A - Kp * np.outer(B, e2), np.zeros((4, 4))])
        bot = np.hstack([A @ KC - Kp * np.outer(B, e2), A @ (I4 - KC)])
        Abar.append(np.vstack([top, bot]))
        c.append(e1 @ np.hstack([KC, I4 - KC]))
    b = Kp * np.concatenate([B, B])
    T = np.zeros((N, N))
    for j in range(N):
        xi = b
        for t in range(j + 1, N):
            T[t, j] = c[t] @ xi
            xi = Abar[t] @ xi
    return T


# --------------------------------------------------------------------------------------------
# plant.type: lti with a time-varying Kalman filter.
# --------------------------------------------------------------------------------------------

class LtiModel:
    def __init__(self, p, est):
        mat = lambda v: np.atleast_2d(np.asarray(v, dtype=float))
        self.A = mat(p["A"]); self.nx = self.A.shape[0]
        self.Bu = mat(p["Bu"]); self.nu = self.Bu.shape[1]
        self.Cy = mat(p["Cy"]); self.ny = self.Cy.shape[0]
        self.Cz = mat(p["Cz"]); self.nz = self.Cz.shape[0]
        zeros = lambda key, shape: mat(p[key]) if key in p else np.zeros(shape)
        self.Br = zeros("Br", (self.nx, self.nz))
        self.Dyu = zeros("Dyu", (self.ny, self.nu))
        self.Dyr = zeros("Dyr", (self.ny, self.nz))
        self.Dzu = zeros("Dzu", (self.nz, self.nu))
        self.Dzr = zeros("Dzr", (self.nz, self.nz))
        self.G = mat(p["G"]) if "G" in p else np.eye(self.nx)
        nw = self.G.shape[1]
        self.Qp = as_cov(p.get("process_noise_cov", 0.0), nw)
        self.Rp = as_cov(p.get("measurement_noise_cov", 0.0), self.ny)
        self.x0 = np.asarray(p.get("x0", np.zeros(self.nx)), dtype=float)
        self.Q = as_cov(est["Q"], nw)
        self.R = as_cov(est["R"], self.ny)
        self.P0 = as_cov(est["P0"], self.nx)
        self.xhat0 = np.asarray(est.get("x0", np.zeros(self.nx)), dtype=float)


def run_trial_lti(m, r, u, rng, where):
    """r: N x nz, u: N x nu. SPEC.md §2 order with the KF."""
    N = r.shape[0]
    sq_R, sq_Q = cov_sqrt(m.Rp), cov_sqrt(m.Qp)
    GQG = m.G @ m.Q @ m.G.T
    I = np.eye(m.nx)
    x, xp, P = m.x0.copy(), m.xhat0.copy(), m.P0.copy()
    Z = np.zeros((N, m.nz)); Zhat = np.zeros((N, m.nz))
    Sig = np.zeros((N, m.nz, m.nz)); Xf = np.zeros((N, m.nx)); Ks = np.zeros((N, m.nx, m.ny))
    for t in range(N):
        v = sq_R @ rng.standard_normal(m.ny)
        w = sq_Q @ rng.standard_normal(m.G.shape[1])
        y = m.Cy @ x + m.Dyu @ u[t] + m.Dyr @ r[t] + v
        S = m.Cy @ P @ m.Cy.T + m.R
        K = chol_solve(S, m.Cy @ P).T
        xf = xp + K @ (y - m.Cy @ xp - m.Dyu @ u[t] - m.Dyr @ r[t])
        IKC = I - K @ m.Cy
        Pf = IKC @ P @ IKC.T + K @ m.R @ K.T
        Pf = 0.5 * (Pf + Pf.T)
        Zhat[t] = m.Cz @ xf + m.Dzu @ u[t] + m.Dzr @ r[t]
        Z[t] = m.Cz @ x + m.Dzu @ u[t] + m.Dzr @ r[t]
        Sig[t] = m.Cz @ Pf @ m.Cz.T
        Xf[t], Ks[t] = xf, K
        if not np.all(np.isfinite(x)):
            raise StabilityError("%s, t %d: plant state not finite" % (where, t))
        x = m.A @ x + m.Bu @ u[t] + m.Br @ r[t] + m.G @ w
        xp = m.A @ xf + m.Bu @ u[t] + m.Br @ r[t]
        P = m.A @ Pf @ m.A.T + GQG
    return {"z": Z, "zhat": Zhat, "Sigma_e": Sig, "xf": Xf, "K": Ks}


def build_T_lti(m, N):
    """Lifted map du -> dz of (A, Bu, Cz, Dzu): block (t, j) = Dzu if t == j,
    Cz A^(t-j-1) Bu if t > j.  Column by column by impulse propagation."""
    nz, nu = m.nz, m.nu
    T = np.zeros((N * nz, N * nu))
    for j in range(N):
        for i in range(nu):
            col = j * nu + i
            T[j * nz:(j + 1) * nz, col] = m.Dzu[:, i]
            xi = m.Bu[:, i]
            for t in range(j + 1, N):
                T[t * nz:(t + 1) * nz, col] = m.Cz @ xi
                xi = m.A @ xi
    return T


# --------------------------------------------------------------------------------------------
# §3 Weights and the norm-optimal update (33).
# --------------------------------------------------------------------------------------------

def weights(Sigma_e, case):
    """Per-sample weight blocks W(t) (N x nz x nz): Sigma_e(t)^-1, or I for identity weighting.
    With scale_weights the blocks are divided by the scalar tr(W(0))/nz (= w(0) for nz = 1)."""
    S = np.asarray(Sigma_e, dtype=float)
    if S.ndim == 1:
        S = S[:, None, None]
    N, nz = S.shape[0], S.shape[1]
    if case["weighting"] == "identity":
        return np.broadcast_to(np.eye(nz), (N, nz, nz)).copy()
    if case["weighting"] != "covariance":
        raise KeyError("weighting %r" % case["weighting"])
    W = np.array([chol_solve(S[t], np.eye(nz)) for t in range(N)])
    if case["scale_weights"]:
        W = W / (np.trace(W[0]) / nz)
    return W


def ilc_update(T, W, ebar, u, Wu, lam, timing):
    """u_{k+1} = H^-1 [(lambda I + T'WT) u_k + T'W e_bar],  H = T'WT + (Wu + lambda) I."""
    t0 = time.perf_counter()
    N, nz = W.shape[0], W.shape[1]
    if nz == 1:
        TtW = T.T * W[:, 0, 0]                                   # T'W, W diagonal
    else:                                                        # W block diagonal, symmetric
        TtW = np.einsum("taj,tab->jtb", T.reshape(N, nz, -1), W).reshape(T.shape[1], -1)
    TWT = TtW @ T
    I = np.eye(T.shape[1])
    Hs = TWT + (Wu + lam) * I
    rhs = (lam * I + TWT) @ u + TtW @ ebar
    t1 = time.perf_counter()
    L = np.linalg.cholesky(Hs)                                    # dpotrf
    u_next = np.linalg.solve(L.T, np.linalg.solve(L, rhs))        # dpotrs: two triangular solves
    t2 = time.perf_counter()
    timing["H"] = t1 - t0
    timing["solve"] = t2 - t1
    return u_next


# --------------------------------------------------------------------------------------------
# Experiment loops: case, run, iteration.
# --------------------------------------------------------------------------------------------

def run_experiment(cfg, time_log=None, check_separation=False):
    """Yield rows (case, run, iteration, rho, rmse, rmse_est)."""
    N = int(cfg["sampling"]["N"])
    Ts = float(cfg["sampling"]["Ts"])
    K_iter = int(cfg["ilc"]["iterations"])
    runs, seed = int(cfg["montecarlo"]["runs"]), int(cfg["montecarlo"]["seed"])
    ref = cfg["reference"]
    lti = cfg["plant"]["type"] == "lti"
    if lti:
        model = LtiModel(cfg["plant"], cfg["estimator"])
        amps = np.broadcast_to(np.asarray(ref["amplitude"], dtype=float), (model.nz,))
        r = np.column_stack([make_reference(a, ref["fir_length"], ref["fir_passes"], N)
                             for a in amps])
        nu = model.nu
    else:
        model = FlexibleJoint(cfg["plant"], cfg["controller"]["kp"], Ts)
        r = make_reference(ref["amplitude"], ref["fir_length"], ref["fir_passes"], N)
        nu = 1

    for case in cfg["cases"]:
        Wu, lam = float(case["Wu"]), float(case["lambda"])
        for m in range(runs):
            u = np.zeros(N * nu)                                  # u_0 = 0
            sum0 = None
            for k in range(K_iter + 1):
                where = "case %r, run %d, iteration %d" % (case["name"], m, k)
                rng = np.random.default_rng([seed, m, k])         # one stream per (m, k)
                timing = {}
                t0 = time.perf_counter()
                if lti:
                    tr = run_trial_lti(model, r, u.reshape(N, nu), rng, where)
                    eps = (r - tr["z"]).reshape(N, -1)
                    ebar = (r - tr["zhat"]).reshape(N, -1)
                else:
                    tr = run_trial_joint(model, cfg, r, u, rng, where)
                    eps = (r - tr["z"])[:, None]                  # (15)
                    ebar = (r - tr["zhat"])[:, None]              # (14), (19b)
                timing["trial"] = time.perf_counter() - t0

                # §4 performance measure over t = 1..N-1
                sum_eps = float(np.sum(eps[1:] ** 2))
                sum_est = float(np.sum(ebar[1:] ** 2))
                if k == 0:
                    sum0 = sum_eps
                    rho = 100.0
                else:
                    rho = 100.0 * math.sqrt(sum_eps) / math.sqrt(sum0)
                rmse = math.sqrt(sum_eps / (N - 1))
                rmse_est = math.sqrt(sum_est / (N - 1))

                if k < K_iter:
                    t1 = time.perf_counter()
                    T = build_T_lti(model, N) if lti else build_T_joint(model, tr)
                    timing["T"] = time.perf_counter() - t1
                    if check_separation and not lti:
                        T8 = build_T_joint_8state(model, tr)
                        dev = np.max(np.abs(T8 - T)) / np.max(np.abs(T))
                        print("separation: %s: max|T8 - T4| / max|T4| = %.3g"
                              % (where, dev), file=sys.stderr)
                    W = weights(tr["Sigma_e"], case)
                    try:
                        u = ilc_update(T, W, ebar.reshape(-1), u, Wu, lam, timing)
                    except np.linalg.LinAlgError as exc:
                        raise RuntimeError("%s: Cholesky factorisation of H failed: %s"
                                           % (where, exc))
                if time_log is not None:
                    time_log.append((case["name"], m, k, timing))
                yield case["name"], m, k, rho, rmse, rmse_est


def format_row(row):
    name, m, k, rho, rmse, rmse_est = row
    rho_s = "100" if k == 0 else "%.17g" % rho
    return [name, str(m), str(k), rho_s, "%.17g" % rmse, "%.17g" % rmse_est]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config")
    ap.add_argument("-o", "--output", default="-", help="CSV file to write ('-': stdout)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a config key, e.g. sampling.N=200 or cases[1].Wu=0.5")
    ap.add_argument("--time", action="store_true",
                    help="print per-iteration timings (trial, T, H, solve) to stderr")
    ap.add_argument("--check-separation", action="store_true",
                    help="also build T on the 8-state loop and print its deviation")
    args = ap.parse_args(argv)

    cfg = load_config(args.config, args.set)
    time_log = [] if args.time else None
    out = sys.stdout if args.output == "-" else open(args.output, "w", newline="")
    try:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(["case", "run", "iteration", "rho", "rmse", "rmse_est"])
        try:
            for row in run_experiment(cfg, time_log, args.check_separation):
                writer.writerow(format_row(row))
                out.flush()
                if time_log:
                    name, m, k, t = time_log[-1]
                    print("eilc_ref time: case=%s run=%d iteration=%d trial=%.6f T=%s H=%s "
                          "solve=%s [s]" % (json.dumps(name), m, k, t["trial"],
                        *("%.6f" % t[key] if key in t else "-" for key in ("T", "H", "solve"))),
                        file=sys.stderr)
        except (StabilityError, RuntimeError) as exc:
            print("eilc_ref: error: %s" % exc, file=sys.stderr)
            return 1
    finally:
        if out is not sys.stdout:
            out.close()
    if time_log:
        for key in ("trial", "T", "H", "solve"):
            vals = [t[key] for *_, t in time_log if key in t]
            if vals:
                print("eilc_ref time: mean %-5s %.6f s over %d iterations"
                      % (key, sum(vals) / len(vals), len(vals)), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Independent numpy reference implementation of eilc (docs/definition.md).

Written from the project's definition of the computation (today §1-§5 of docs/definition.md;
for what they do not cover, the semantics in tests/reference/README.md), as directly as
possible, to check the C tool on deterministic configurations and to serve as the "what a
researcher would write" baseline of the benchmark. It follows the definition's order of
operations literally:

  §1  flexible-joint plant (explicit Euler, motor-side angles, friction, cubic spring),
      measurements y = (qm, l/n * qa''), P controller on the measured motor angle;
  §2  one trial: measure, EKF measurement update (Joseph form, Cholesky solve for the gain),
      control, plant step, EKF time update with analytic Jacobians;
  §3  linearisation at (x_hat(t|t), tau(t)), lifted T built column by column by impulse
      propagation on the 4-state loop of plant and P controller, weights 1/P11(t|t),
      u_{k+1} = H^-1 [(lambda I + T'WT) u_k + T'W e_bar_k], H = T'WT + Wu_blockdiag + lambda I,
      by Cholesky and two triangular solves;
  §4  rho_k, rmse, rmse_est.

Beyond §1-§5 (tests/reference/README.md, "eilc_ref.py"): `plant.type: lti` with the estimators kf,
stationary_kf (gain from the filter DARE, doubling algorithm) and none; the joint's estimators
oracle and motor_only; a `model:` section (model mismatch); matrix weights Wu and We; a
per-component or file reference; the learning laws pd and gradient and the Q filter (§13); the
constrained update (§14) as a dense QP solved by Clarabel, imported only for a configuration with
bounds.

Usage:
    /usr/bin/python3 tests/reference/eilc_ref.py CONFIG.yaml -o OUT.csv [--set key=value]...
                     [--time] [--check-separation]

Only the standard library, numpy and PyYAML are used, and for `ilc.constraints` Clarabel and
scipy.sparse (PyPI: the virtual environment of tools/pyenv.sh; see check_constrained.sh). Noise
streams are numpy.random.default_rng([seed, run, iteration]); they do not match the C tool's
generator, so only deterministic configurations (zero plant noise) can be compared with it.
"""

import argparse
import copy
import csv
import json
import math
import os
import sys
import time

import numpy as np
import yaml

import ref_rts                  # estimator.smoother: rts (the RTS smoother, ref_rts.py)
import ref_filters   # the ukf and the pf (issue 11): ref_ukf.py, ref_pf.py


class ConfigError(ValueError):
    """A configuration that cannot be run (reported before any output is written)."""


# --------------------------------------------------------------------------------------------
# Configuration: the YAML schema of the C tool, every key optional, docs/definition.md §1 defaults.
# --------------------------------------------------------------------------------------------

JOINT_DEFAULTS = {
    "type": "flexible_joint",
    "Jm": 5.0e-3, "Ja": 0.042, "k1": 16.7, "k3": 1.5e4, "d": 0.1, "fv": 6.0e-3,
    "fc": 0.01, "mu_k": 0.5, "alpha": 100.0, "beta": 10.0,
    "arm_length": 1.53, "gear_ratio": 220.0,
    "process_noise_var": 1.0e-6, "measurement_noise_var": [1.0e-4, 1.0e-4],
    "x0": [0.0, 0.0, 0.0, 0.0],
}
JOINT_MODEL_KEYS = ("Jm", "Ja", "k1", "k3", "d", "fv", "fc", "mu_k", "alpha", "beta",
                    "arm_length", "gear_ratio")
JOINT_ESTIMATOR_DEFAULTS = {
    "type": "ekf", "Q": 1.0e-6, "R": [1.0e-4, 1.0e-4],
    "P0": [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4], "x0": [0.0, 0.0, 0.0, 0.0],
}
JOINT_ESTIMATORS = ("ekf", "oracle", "motor_only", "ukf", "pf")

LTI_PLANT_KEYS = ("type", "A", "Bu", "Br", "G", "Cy", "Dyu", "Dyr", "Cz", "Dzu", "Dzr",
                  "process_noise_cov", "measurement_noise_cov", "x0")
LTI_MODEL_KEYS = ("A", "Bu", "Br", "G", "Cy", "Dyu", "Dyr", "Cz", "Dzu", "Dzr")
LTI_ESTIMATORS = ("kf", "stationary_kf", "none", "ukf", "pf")
ESTIMATOR_KEYS = ("type", "Q", "R", "P0", "x0", "smoother", *ref_filters.KEYS)
SMOOTHER_ESTIMATORS = ("ekf", "kf")                      # estimator.smoother: rts
COVARIANCE_ESTIMATORS = ("ekf", "kf", "stationary_kf", "ukf", "pf")   # deliver Sigma_e

SECTION_DEFAULTS = {
    "controller": {"kp": 1.0},
    "sampling": {"Ts": 1.0e-3, "N": 1000},
    "reference": {"amplitude": 0.25, "fir_length": 100, "fir_passes": 4},
    "ilc": {"iterations": 100, "Wu": 0.1, "We": 1.0, "lambda": 1.0, "weighting": "covariance",
            "scale_weights": True, "solver": "lifted", "weight_floor": 0.0,
            # the learning laws and the constrained update (docs/definition.md §13, §14);
            # beta None: required with law gradient; q_filter, constraints None: absent
            "law": "norm_optimal", "kp": 0.0, "kd": 0.0, "lead": 1, "beta": None,
            "q_filter": None, "constraints": None},
    "montecarlo": {"runs": 100, "seed": 1},
    "output": {"csv": "results/paper.csv", "trajectories": None},
}

# The learning laws and the laws each key of the ilc section and of a case belongs to
# (docs/definition.md §13.2, §13.5): a mapping may give only keys of its own law.
LAWS = ("norm_optimal", "pd", "gradient")
_NO, _PD, _GR = LAWS
LAW_OF_KEY = {
    "Wu": (_NO,), "lambda": (_NO,), "constraints": (_NO,),
    "weighting": (_NO, _GR), "scale_weights": (_NO, _GR), "weight_floor": (_NO, _GR), "We": (_NO, _GR), "solver": (_NO, _GR),
    "kp": (_PD,), "kd": (_PD,), "lead": (_PD,), "beta": (_GR,),
    "law": LAWS, "q_filter": LAWS,
}
CASE_KEYS = tuple(LAW_OF_KEY)
Q_FILTER_KEYS = ("cutoff",)
BOUND_KEYS = ("u_min", "u_max", "du_max", "z_min", "z_max")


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


def check_keys(section, given, allowed):
    """Unknown keys are errors (a typo must not fall back to a default silently)."""
    unknown = set(given) - set(allowed)
    if unknown:
        raise KeyError("%s: unknown key(s) %s" % (section, ", ".join(sorted(map(str, unknown)))))


def check_law_keys(where, given, law):
    """A mapping (the ilc section or a case) is read with its law: a key it gives that belongs
    only to other laws is a configuration error (docs/definition.md §13.5)."""
    if law not in LAWS:
        raise ConfigError("%s.law %r: one of %s" % (where, law, ", ".join(LAWS)))
    for key in given:
        if key in LAW_OF_KEY and law not in LAW_OF_KEY[key]:
            raise ConfigError("%s.%s: a key of law %s, not used with law %s"
                              % (where, key, " or ".join(LAW_OF_KEY[key]), law))


def q_filter_of(value, where):
    """`q_filter: {cutoff: f_c}`; absent or an empty mapping: no filter (None)."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ConfigError("%s.q_filter: a mapping (cutoff)" % where)
    check_keys(where + ".q_filter", value, Q_FILTER_KEYS)
    if not value:
        return None
    if "cutoff" not in value:
        raise ConfigError("%s.q_filter.cutoff: required in a q_filter" % where)
    fc = float(value["cutoff"])
    if not (math.isfinite(fc) and fc > 0.0):
        raise ConfigError("%s.q_filter.cutoff = %r: must be > 0 and finite" % (where, fc))
    return {"cutoff": fc}


def load_config(path, sets=()):
    """Read the YAML file, apply --set overrides, fill in defaults; return a plain dict."""
    with open(path) as fh:
        doc = yaml.safe_load(fh) or {}
    for s in sets:
        apply_set(doc, s)

    check_keys("top level", doc, ["plant", "model", "estimator", "cases", *SECTION_DEFAULTS])
    cfg = {}
    plant_in = dict(doc.get("plant") or {})
    model_in = dict(doc.get("model") or {})
    est_in = doc.get("estimator") or {}
    ptype = plant_in.get("type", "flexible_joint")
    check_keys("estimator", est_in, ESTIMATOR_KEYS)
    if ptype == "flexible_joint":
        check_keys("plant", plant_in, JOINT_DEFAULTS)
        check_keys("model", model_in, JOINT_MODEL_KEYS)
        cfg["plant"] = {**JOINT_DEFAULTS, **plant_in}
        cfg["model"] = {**cfg["plant"], **model_in}     # missing model keys: the plant's value
        cfg["estimator"] = {**JOINT_ESTIMATOR_DEFAULTS, **est_in}
        estimators = JOINT_ESTIMATORS
    elif ptype == "lti":
        check_keys("plant", plant_in, LTI_PLANT_KEYS)
        check_keys("model", model_in, LTI_MODEL_KEYS)
        cfg["plant"] = plant_in                         # completed by LtiPlant
        cfg["model"] = {**{k: plant_in[k] for k in LTI_MODEL_KEYS if k in plant_in}, **model_in}
        cfg["estimator"] = {"type": "kf", **est_in}     # completed by LtiEstimator
        estimators = LTI_ESTIMATORS
    else:
        raise KeyError("plant.type %r" % ptype)
    if cfg["estimator"]["type"] not in estimators:
        raise ConfigError("estimator.type %r: with plant.type %s it must be one of %s"
                          % (cfg["estimator"]["type"], ptype, ", ".join(estimators)))
    smoother = cfg["estimator"].setdefault("smoother", "none")
    if smoother not in ("none", "rts") or \
            (smoother == "rts" and cfg["estimator"]["type"] not in SMOOTHER_ESTIMATORS):
        raise ConfigError("estimator.smoother %r with estimator.type %s (rts needs %s)"
                          % (smoother, cfg["estimator"]["type"], " or ".join(SMOOTHER_ESTIMATORS)))
    for sec, defaults in SECTION_DEFAULTS.items():
        given = doc.get(sec) or {}
        if sec == "reference":
            check_keys(sec, given, [*defaults, "file"])
            if "file" in given:
                clash = sorted(set(given) & set(defaults))
                if clash:
                    raise ConfigError("reference: %s not allowed together with reference.file"
                                      % ", ".join(clash))
                folder = os.path.dirname(os.path.abspath(path))   # relative to the config file
                cfg[sec] = {"file": os.path.join(folder, str(given["file"]))}
                continue
        check_keys(sec, given, defaults)
        cfg[sec] = {**defaults, **given}

    ilc = cfg["ilc"]
    check_law_keys("ilc", doc.get("ilc") or {}, ilc["law"])
    cases_in = doc.get("cases")
    if not cases_in:
        cases_in = [{"name": "default"}]
    cfg["cases"] = []
    for i, c in enumerate(cases_in):
        check_keys("cases[%d]" % i, c, ("name",) + CASE_KEYS)
        # what the case leaves out comes from ilc (its law too); keys of other laws taken from
        # ilc have no effect; q_filter and constraints are taken whole (docs/definition.md §13.5)
        check_law_keys("cases[%d]" % i, c, c.get("law", ilc["law"]))
        case = {"name": str(c.get("name", "case%d" % i))}
        for key in CASE_KEYS:
            case[key] = c.get(key, ilc[key])
        case["q_filter"] = q_filter_of(case["q_filter"], "cases[%d]" % i if "q_filter" in c
                                       else "ilc")
        if case["law"] == _GR and case["beta"] is None:
            raise ConfigError("case %r: beta is required with law gradient" % case["name"])
        if case["weighting"] not in ("covariance", "identity"):
            raise ConfigError("case %r: weighting %r (covariance or identity)"
                              % (case["name"], case["weighting"]))
        if case["law"] != _PD and case["weighting"] == "covariance" and \
                cfg["estimator"]["type"] not in COVARIANCE_ESTIMATORS:
            raise ConfigError("case %r: weighting covariance needs an estimator with a "
                              "covariance; estimator.type %s allows only weighting: identity"
                              % (case["name"], cfg["estimator"]["type"]))
        cfg["cases"].append(case)
    return cfg


# --------------------------------------------------------------------------------------------
# Reference signal (docs/definition.md §1): step of height `amplitude` at t = 0, filtered `passes`
# times by a causal moving average of length L with zero initial state; per component of z, or read
# from a CSV file (one row per sample, one column per component, optional header line).
# --------------------------------------------------------------------------------------------

def make_reference(amplitude, fir_length, fir_passes, N):
    r = np.full(N, float(amplitude))
    h = np.full(int(fir_length), 1.0 / fir_length)
    for _ in range(int(fir_passes)):
        r = np.convolve(r, h)[:N]
    return r


def read_reference_file(path, N, nz):
    """N x nz from a CSV file: exactly N rows of nz numbers, an optional first line of names.
    Blank lines are skipped."""
    try:
        with open(path, newline="") as fh:
            lines = [(i + 1, row) for i, row in enumerate(csv.reader(fh))
                     if any(field.strip() for field in row)]
    except OSError as exc:
        raise ConfigError("reference.file: %s" % exc)

    def numbers(row):
        return [float(field) for field in row]

    if lines:
        try:
            numbers(lines[0][1])
        except ValueError:
            lines = lines[1:]                       # the first line holds column names
    rows = []
    for lineno, row in lines:
        if len(row) != nz:
            raise ConfigError("%s:%d: %d columns, expected one per component of z (%d)"
                              % (path, lineno, len(row), nz))
        try:
            vals = numbers(row)
        except ValueError as exc:
            raise ConfigError("%s:%d: %s" % (path, lineno, exc))
        if not all(math.isfinite(v) for v in vals):
            raise ConfigError("%s:%d: not a finite number" % (path, lineno))
        rows.append(vals)
    if len(rows) != N:
        raise ConfigError("%s: %d samples, expected sampling.N = %d" % (path, len(rows), N))
    return np.array(rows, dtype=float).reshape(N, nz)


def reference_signal(ref, N, nz):
    """r as an N x nz array."""
    if "file" in ref:
        return read_reference_file(ref["file"], N, nz)
    amps = np.asarray(ref["amplitude"], dtype=float)
    if amps.ndim == 0:
        amps = np.full(nz, float(amps))
    elif amps.shape != (nz,):
        raise ConfigError("reference.amplitude: %d entries, expected 1 or nz = %d"
                          % (amps.size, nz))
    return np.column_stack([make_reference(a, ref["fir_length"], ref["fir_passes"], N)
                            for a in amps])


# --------------------------------------------------------------------------------------------
# §1 The flexible joint: f, its Jacobian, h, its Jacobian.  x = (qa, qm, qa', qm').
# --------------------------------------------------------------------------------------------

class StabilityError(RuntimeError):
    """Explicit Euler left its stability region (or the state is not finite), definition §1."""


def sech(v, cosh=math.cosh):
    return 0.0 if abs(v) > 700.0 else 1.0 / cosh(v)


class FlexibleJoint:
    nx = 4
    cosh, tanh = staticmethod(math.cosh), staticmethod(math.tanh)   # the friction's

    def with_functions(self, cosh, tanh):
        """A copy whose friction takes these cosh and tanh (the particle filter's, §8.2)."""
        other = copy.copy(self)
        other.cosh, other.tanh = cosh, tanh
        return other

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
        return self.fv * v + self.fc * (self.mu_k + (1.0 - self.mu_k)
                                        * sech(self.beta * v, self.cosh)) * self.tanh(self.alpha * v)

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


def weight_matrix(value, n, name):
    """An ILC weight: a scalar (times I) or an n x n symmetric positive semidefinite matrix
    given as a list of rows."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        M = float(a) * np.eye(n)
    elif a.shape == (n, n):
        M = a
    else:
        raise ConfigError("%s: expected a scalar or a %dx%d matrix (list of rows), got shape %s"
                          % (name, n, n, "x".join(map(str, a.shape))))
    if not np.all(np.isfinite(M)) or np.any(M != M.T):
        raise ConfigError("%s: not a finite symmetric matrix" % name)
    if np.linalg.eigvalsh(M)[0] < -1e-12 * max(1.0, np.max(np.abs(M))):
        raise ConfigError("%s: not positive semidefinite" % name)
    return M


# --------------------------------------------------------------------------------------------
# §2 One trial of the flexible joint. The true plant runs with `plant`'s parameters, the EKF
# with `model`'s (they are the same object's values unless the config has a `model:` section).
# --------------------------------------------------------------------------------------------

def run_trial_joint(plant, model, cfg, r, u, rng, where, flt=None):
    p, est = cfg["plant"], cfg["estimator"]
    etype = est["type"]
    N = len(r)
    R_plant = np.asarray(p["measurement_noise_var"], dtype=float)
    q_plant = float(p["process_noise_var"])
    R = as_cov(est["R"], 2)
    GQG = np.outer(model.G, model.G) * float(est["Q"])
    I4 = np.eye(4)
    d_over_Ts = plant.d / plant.Ts

    x = np.array(p["x0"], dtype=float)                 # x(0) = x0
    xp = np.array(est["x0"], dtype=float)              # x_hat(0|-1)
    P = as_cov(est["P0"], 4)                           # P(0|-1)
    X = np.zeros((N, 4)); Y = np.zeros((N, 2))
    Xf = np.zeros((N, 4)); Pf_all = np.zeros((N, 4, 4))
    K_all = np.zeros((N, 4, 2)); tau_all = np.zeros(N)
    hist = ref_rts.History(N, 4) if est.get("smoother") == "rts" else None

    for t in range(N):
        # 1. noise and measurement (drawn for every estimator type: same noise for all)
        v = rng.standard_normal(2) * np.sqrt(R_plant)
        w = rng.standard_normal() * math.sqrt(q_plant)
        y = plant.h(x) + v
        # 2. EKF measurement update at x_hat(t|t-1), Joseph form
        if etype == "ekf":
            Hm = model.H(xp)
            S = Hm @ P @ Hm.T + R
            K = chol_solve(S, Hm @ P).T                # K = P H' S^-1
            xf = xp + K @ (y - model.h(xp))
            IKH = I4 - K @ Hm
            Pf = IKH @ P @ IKH.T + K @ R @ K.T
            Pf = 0.5 * (Pf + Pf.T)
            Xf[t], Pf_all[t], K_all[t] = xf, Pf, K
            if hist:
                hist.filtered(t, xf, Pf)
        elif flt is not None:                          # ukf, pf (ref_filters.py)
            xf, Pf = flt.update(y, None)
            Xf[t], Pf_all[t] = xf, Pf
        # 3. P controller on the measured motor angle
        tau = plant.kp * (r[t] + u[t] - y[0])
        X[t], Y[t], tau_all[t] = x, y, tau
        # 4. plant step, after the explicit-Euler validity check
        kt = plant.tangent_stiffness(x)
        if not np.all(np.isfinite(x)) or not kt < d_over_Ts:
            raise StabilityError(
                "%s, t %d: explicit Euler unstable: tangent stiffness %.6g >= d/Ts = %.6g "
                "(deflection %.6g rad)" % (where, t, kt, d_over_Ts, x[1] - x[0]))
        x = plant.f(x, tau + w)
        # 5. EKF time update
        if etype == "ekf":
            Fm = model.F(xf)
            xp = model.f(xf, tau)
            P = Fm @ Pf @ Fm.T + GQG
            if hist:
                hist.predicted(t, Fm, xp, P)
        elif flt is not None:
            flt.predict(tau)

    if hist:                    # the ILC sees x_hat(t|N-1), P(t|N-1); T along x_hat(t|N-1)
        Xf, Pf_all = ref_rts.smooth(hist)
    trial = {"x": X, "y": Y, "xf": Xf, "Pf": Pf_all, "K": K_all, "tau": tau_all, "z": X[:, 0]}
    if etype in ("ekf", "ukf", "pf"):   # e_bar = r - qa_hat(t|t); T along x_hat(t|t), output qa
        trial.update(zhat=Xf[:, 0], Sigma_e=Pf_all[:, 0, 0], x_lin=Xf, out=0)
    elif etype == "oracle":     # e_bar = r - qa (true, noise-free); T along x(t), output qa
        trial.update(zhat=X[:, 0], Sigma_e=None, x_lin=X, out=0)
    else:                       # motor_only: e_bar = r - y1; T along x(t), output qm
        trial.update(zhat=Y[:, 0], Sigma_e=None, x_lin=X, out=1)
    return trial


# --------------------------------------------------------------------------------------------
# §3 Lifted matrix T of the flexible joint, column by column by impulse propagation on the
# 4-state loop dx(t+1) = (A(t) - Kp B e2') dx(t) + Kp B du(t), dz = e_out' dx, with A(t) the
# model's Jacobian at the trial's linearisation points x_lin(t).
# --------------------------------------------------------------------------------------------

def build_T_joint(model, x_lin, out=0):
    N = len(x_lin)
    Kp, B = model.kp, model.B
    Abar = np.array([model.F(x_lin[t]) - Kp * np.outer(B, [0.0, 1.0, 0.0, 0.0])
                     for t in range(N)])
    b = Kp * B
    T = np.zeros((N, N))
    for j in range(N):                      # impulse du(j) = 1
        xi = b                              # xi(j+1) = b
        for t in range(j + 1, N):
            T[t, j] = xi[out]               # T(t, j) = e_out' Abar(t-1)...Abar(j+1) b
            xi = Abar[t] @ xi
    return T


def build_T_joint_8state(model, trial):
    """The 8-state loop of plant, P controller and EKF (definition §3), for the separation check."""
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
# plant.type: lti. The system (A, Bu, Br, G, Cy, Dyu, Dyr, Cz, Dzu, Dzr) exists twice: the
# plant's (simulated) and the model's (used by the estimator and for T).
# --------------------------------------------------------------------------------------------

def matrix(value, name, shape):
    """A matrix given as a list of rows (a flat list is one row); shape entries None = any."""
    try:
        a = np.atleast_2d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ConfigError("%s: not a matrix of numbers (list of rows of equal length)" % name)
    if a.ndim != 2 or any(want is not None and got != want for got, want in zip(a.shape, shape)):
        raise ConfigError("%s is %s, expected %s" % (
            name, "x".join(map(str, a.shape)),
            "x".join("?" if s is None else str(s) for s in shape)))
    return a


def vector(value, name, n):
    a = np.asarray(value, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ConfigError("%s has %d entries, expected %d" % (name, a.size, n))
    return a


def covariance(value, name, n):
    """as_cov with a size check."""
    C = np.atleast_2d(as_cov(value, n))
    if C.shape != (n, n):
        raise ConfigError("%s is %s, expected %dx%d" % (name, "x".join(map(str, C.shape)), n, n))
    return C


class LtiSystem:
    def __init__(self, p, what, need_cy=True):
        self.A = matrix(p["A"], what + ".A", (None, None)); nx = self.nx = self.A.shape[0]
        if self.A.shape != (nx, nx):
            raise ConfigError("%s.A is %dx%d, expected square" % ((what,) + self.A.shape))
        self.Bu = matrix(p["Bu"], what + ".Bu", (nx, None)); nu = self.nu = self.Bu.shape[1]
        self.Cz = matrix(p["Cz"], what + ".Cz", (None, nx)); nz = self.nz = self.Cz.shape[0]
        if "Cy" in p:
            self.Cy = matrix(p["Cy"], what + ".Cy", (None, nx))
        elif need_cy:
            raise ConfigError("%s.Cy is required (estimator.type is not none)" % what)
        else:
            self.Cy = np.zeros((0, nx))
        ny = self.ny = self.Cy.shape[0]
        opt = lambda key, shape: matrix(p[key], what + "." + key, shape) if key in p \
            else np.zeros(shape)
        self.Br = opt("Br", (nx, nz))
        self.Dyu = opt("Dyu", (ny, nu))
        self.Dyr = opt("Dyr", (ny, nz))
        self.Dzu = opt("Dzu", (nz, nu))
        self.Dzr = opt("Dzr", (nz, nz))
        self.G = matrix(p["G"], what + ".G", (nx, None)) if "G" in p else np.eye(nx)
        self.nw = self.G.shape[1]


class LtiPlant:
    """The simulated system and its noise: w ~ N(0, process_noise_cov) enters through G,
    v ~ N(0, measurement_noise_cov) is added to y (to z when estimator.type is none)."""

    def __init__(self, p, etype):
        s = self.sys = LtiSystem(p, "plant", need_cy=(etype != "none"))
        nv = s.nz if etype == "none" else s.ny
        self.Qp = covariance(p.get("process_noise_cov", 0.0), "plant.process_noise_cov", s.nw)
        self.Rp = covariance(p.get("measurement_noise_cov", 0.0),
                             "plant.measurement_noise_cov", nv)
        self.x0 = vector(p.get("x0", np.zeros(s.nx)), "plant.x0", s.nx)


def filter_riccati_map(A, C, GQG, R, P):
    """One step of the prediction Riccati recursion A P A' - A P C'(C P C' + R)^-1 C P A' + GQG'."""
    S = C @ P @ C.T + R
    return A @ P @ A.T - A @ P @ C.T @ chol_solve(S, C @ P @ A.T) + GQG


def solve_filter_dare(A, C, GQG, R, where="estimator"):
    """Stabilising solution P of P = A P A' - A P C'(C P C' + R)^-1 C P A' + GQG' by the
    structure-preserving doubling algorithm (the dual of the control DARE: A -> A', B -> C'):
        A0 = A', G0 = C' R^-1 C, H0 = G Q G';  W = I + Gk Hk,
        A+ = Ak W^-1 Ak,  G+ = Gk + Ak W^-1 Gk Ak',  H+ = Hk + Ak' Hk W^-1 Ak;   Hk -> P.
    The result is checked by the relative residual of the DARE."""
    n = A.shape[0]
    I = np.eye(n)
    try:
        CRC = C.T @ chol_solve(R, C)
    except np.linalg.LinAlgError:
        raise ConfigError("%s: stationary_kf needs a positive definite R" % where)
    Ak, Gk, Hk = A.T.copy(), CRC, GQG.copy()
    with np.errstate(all="ignore"):                 # divergence is caught by the checks below
        for _ in range(200):
            W = I + Gk @ Hk
            WiA, WiG = np.linalg.solve(W, Ak), np.linalg.solve(W, Gk)
            H_next = Hk + Ak.T @ Hk @ WiA
            Gk = Gk + Ak @ WiG @ Ak.T
            Ak = Ak @ WiA
            Gk, H_next = 0.5 * (Gk + Gk.T), 0.5 * (H_next + H_next.T)
            change = np.max(np.abs(H_next - Hk))
            Hk = H_next
            if not np.all(np.isfinite(Hk)) or change <= 1e-15 * np.max(np.abs(Hk)):
                break
    P = Hk
    residual, radius = float("inf"), float("inf")
    if np.all(np.isfinite(P)):
        scale = max(np.max(np.abs(P)), np.max(np.abs(GQG)), np.finfo(float).tiny)
        residual = np.max(np.abs(filter_riccati_map(A, C, GQG, R, P) - P)) / scale
        K = chol_solve(C @ P @ C.T + R, C @ P).T
        radius = max(abs(np.linalg.eigvals(A - A @ K @ C)))    # the predictor's error dynamics
    if not (residual < 1e-10 and radius < 1.0):
        raise ConfigError("%s: no stabilising solution of the filter DARE (relative residual "
                          "%.3g, spectral radius of A(I - K Cy) %.6g): is (A, Cy) detectable and "
                          "(A, G Q^1/2) stabilisable?" % (where, residual, radius))
    return P, residual


class LtiEstimator:
    """kf: time-varying Kalman filter from P0; stationary_kf: constant gain from the DARE;
    none: no estimator. Defaults Q = plant.process_noise_cov, R = plant.measurement_noise_cov,
    P0 = I, x0 = 0."""

    def __init__(self, est, model, plant_cfg):
        self.type = est["type"]
        self.smoother = est.get("smoother", "none")
        if self.type == "none":
            return
        m = model
        self.Q = covariance(est.get("Q", plant_cfg.get("process_noise_cov", 0.0)),
                            "estimator.Q", m.nw)
        self.R = covariance(est.get("R", plant_cfg.get("measurement_noise_cov", 0.0)),
                            "estimator.R", m.ny)
        self.P0 = covariance(est.get("P0", 1.0), "estimator.P0", m.nx)
        self.xhat0 = vector(est.get("x0", np.zeros(m.nx)), "estimator.x0", m.nx)
        self.GQG = m.G @ self.Q @ m.G.T
        if self.type == "stationary_kf":
            P, self.dare_residual = solve_filter_dare(m.A, m.Cy, self.GQG, self.R)
            S = m.Cy @ P @ m.Cy.T + self.R
            K = chol_solve(S, m.Cy @ P).T                       # K = P Cy' S^-1
            IKC = np.eye(m.nx) - K @ m.Cy
            Pf = IKC @ P @ IKC.T + K @ self.R @ K.T             # P(t|t), constant
            self.P_pred, self.K, self.Pf = P, K, 0.5 * (Pf + Pf.T)


def run_trial_lti(plant, model, est, r, u, rng, where, flt=None):
    """r: N x nz, u: N x nu. definition §2 order: measure, update, z_hat, plant step, predict."""
    N = r.shape[0]
    s, m = plant.sys, model
    sq_R, sq_Q = cov_sqrt(plant.Rp), cov_sqrt(plant.Qp)
    nv = plant.Rp.shape[0]
    x = plant.x0.copy()
    if est.type != "none":
        I = np.eye(m.nx)
        xp, P = est.xhat0.copy(), est.P0.copy()
    Z = np.zeros((N, m.nz)); Zhat = np.zeros((N, m.nz))
    Sig = np.zeros((N, m.nz, m.nz)); Xf = np.zeros((N, m.nx)); Ks = np.zeros((N, m.nx, m.ny))
    hist = ref_rts.History(N, m.nx) if getattr(est, "smoother", "none") == "rts" else None
    for t in range(N):
        v = sq_R @ rng.standard_normal(nv)
        w = sq_Q @ rng.standard_normal(s.nw)
        Z[t] = s.Cz @ x + s.Dzu @ u[t] + s.Dzr @ r[t]
        if est.type == "none":                           # z measured directly
            Zhat[t] = Z[t] + v
        else:
            y = s.Cy @ x + s.Dyu @ u[t] + s.Dyr @ r[t] + v
            if flt is not None:                          # ukf, pf (ref_filters.py)
                xf, Pf = flt.update(y, (u[t], r[t]))
                K = np.zeros((m.nx, m.ny))
            elif est.type == "kf":
                S = m.Cy @ P @ m.Cy.T + est.R
                K = chol_solve(S, m.Cy @ P).T
                IKC = I - K @ m.Cy
                Pf = IKC @ P @ IKC.T + K @ est.R @ K.T
                Pf = 0.5 * (Pf + Pf.T)
            else:                                        # stationary_kf
                K, Pf = est.K, est.Pf
            if flt is None:
                xf = xp + K @ (y - m.Cy @ xp - m.Dyu @ u[t] - m.Dyr @ r[t])
            Zhat[t] = m.Cz @ xf + m.Dzu @ u[t] + m.Dzr @ r[t]
            Sig[t] = m.Cz @ Pf @ m.Cz.T
            Xf[t], Ks[t] = xf, K
            if hist:
                hist.filtered(t, xf, Pf)
        if not np.all(np.isfinite(x)):
            raise StabilityError("%s, t %d: plant state not finite" % (where, t))
        x = s.A @ x + s.Bu @ u[t] + s.Br @ r[t] + s.G @ w
        if flt is not None:
            flt.predict((u[t], r[t]))
        elif est.type != "none":
            xp = m.A @ xf + m.Bu @ u[t] + m.Br @ r[t]
            if est.type == "kf":
                P = m.A @ Pf @ m.A.T + est.GQG
            if hist:
                hist.predicted(t, m.A, xp, P)
    if hist:                    # z_hat = Cz x_hat(t|N-1) + Dzu u + Dzr r, Sigma_e = Cz P(t|N-1) Cz'
        Xf, Ps = ref_rts.smooth(hist)
        for t in range(N):
            Zhat[t] = m.Cz @ Xf[t] + m.Dzu @ u[t] + m.Dzr @ r[t]
            Sig[t] = m.Cz @ Ps[t] @ m.Cz.T
    return {"z": Z, "zhat": Zhat, "Sigma_e": None if est.type == "none" else Sig,
            "xf": Xf, "K": Ks}


def build_T_lti(m, N):
    """Lifted map du -> dz of the model's (A, Bu, Cz, Dzu): block (t, j) = Dzu if t == j,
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

def weights(Sigma_e, case, N, nz):
    """Per-sample weight blocks W(t) (N x nz x nz).
    identity:   W(t) = We (scale_weights has no effect).
    covariance: W(t) = Sigma_e(t)^-1, with scale_weights divided by w(0) (nz = 1) or by
                ||Sigma_e(0)^-1||_2 = 1 / lambda_min(Sigma_e(0)) (nz > 1)."""
    if case["weighting"] == "identity":
        return np.broadcast_to(case["We_matrix"], (N, nz, nz)).copy()
    S = np.asarray(Sigma_e, dtype=float)
    if S.ndim == 1:
        S = S[:, None, None]
    phi = float(case["weight_floor"])
    if phi > 0.0:
        # docs/definition.md §3.4: every eigenvalue of Sigma_e(t) raised to at least
        # phi * lambda_max(Sigma_e(0)), Sigma_e(0) included, before the inversion
        if not np.all(np.isfinite(S)):
            raise RuntimeError("weight_floor: a Sigma_e(t) is not finite")
        floor = phi * np.linalg.eigvalsh(S[0])[-1]
        if not floor > 0.0:
            raise RuntimeError("weight_floor: lambda_max(Sigma_e(0)) <= 0")
        floored = []
        for t in range(N):
            lam, V = np.linalg.eigh(S[t])
            floored.append((V * np.maximum(lam, floor)) @ V.T)
        S = np.array(floored)
    W = np.array([chol_solve(S[t], np.eye(nz)) for t in range(N)])
    if case["scale_weights"]:
        if nz == 1:
            W = W / W[0, 0, 0]
        else:
            W = W / np.linalg.norm(W[0], 2)
    return W


def weighted_transpose(T, W):
    """T'W for W = blockdiag(W(0), ..., W(N-1)) (N x nz x nz, symmetric blocks)."""
    N, nz = W.shape[0], W.shape[1]
    if nz == 1:
        return T.T * W[:, 0, 0]                                  # T'W, W diagonal
    return np.einsum("taj,tab->jtb", T.reshape(N, nz, -1), W).reshape(T.shape[1], -1)


def ilc_update(T, W, ebar, u, Wu, lam, timing):
    """u_{k+1} = H^-1 [(lambda I + T'WT) u_k + T'W e_bar],  H = T'WT + blockdiag(Wu) + lambda I,
    W = blockdiag(W(0), ..., W(N-1)), Wu an nu x nu block repeated N times."""
    t0 = time.perf_counter()
    N = W.shape[0]
    TtW = weighted_transpose(T, W)
    TWT = TtW @ T
    I = np.eye(T.shape[1])
    Hs = TWT + (np.kron(np.eye(N), Wu) + lam * I)
    rhs = (lam * I + TWT) @ u + TtW @ ebar
    t1 = time.perf_counter()
    L = np.linalg.cholesky(Hs)                                    # dpotrf
    u_next = np.linalg.solve(L.T, np.linalg.solve(L, rhs))        # dpotrs: two triangular solves
    t2 = time.perf_counter()
    timing["H"] = t1 - t0
    timing["solve"] = t2 - t1
    return u_next


# --------------------------------------------------------------------------------------------
# §13 The learning laws and the Q filter, §14 the constrained update (docs/definition.md).
# --------------------------------------------------------------------------------------------

def gain_matrix(value, nr, nc, name):
    """A gain of a law: a number g (g I, which needs nr = nc) or an nr x nc matrix (list of
    rows), finite."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        if nr != nc:
            raise ConfigError("%s: a number needs a square gain (here %d x %d): give a matrix"
                              % (name, nr, nc))
        M = float(a) * np.eye(nr)
    elif a.shape == (nr, nc):
        M = a.copy()
    else:
        raise ConfigError("%s: expected a number or a %dx%d matrix (list of rows), got shape %s"
                          % (name, nr, nc, "x".join(map(str, a.shape))))
    if not np.all(np.isfinite(M)):
        raise ConfigError("%s: not finite" % name)
    return M


def bounds_of(value, nu, nz, where):
    """ilc.constraints (docs/definition.md §14.1) as per-component arrays, -inf/+inf where a side
    is absent; None without any bound (absent, or an empty mapping)."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ConfigError("%s: constraints: a mapping (%s)" % (where, ", ".join(BOUND_KEYS)))
    check_keys(where + ".constraints", value, BOUND_KEYS)
    if not value:
        return None
    out = {}
    for key, n, absent in (("u_min", nu, -np.inf), ("u_max", nu, np.inf), ("du_max", nu, np.inf),
                           ("z_min", nz, -np.inf), ("z_max", nz, np.inf)):
        if key not in value:
            out[key] = np.full(n, absent)
            continue
        a = np.asarray(value[key], dtype=float)
        if a.ndim == 0:
            a = np.full(n, float(a))                  # a number: every component
        elif a.shape != (n,):
            raise ConfigError("%s.constraints.%s: a number or a list of %d" % (where, key, n))
        if not np.all(np.isfinite(a)):
            raise ConfigError("%s.constraints.%s: not finite" % (where, key))
        if key == "du_max" and not np.all(a > 0.0):
            raise ConfigError("%s.constraints.du_max: must be > 0" % where)
        out[key] = a
    for lo, hi in (("u_min", "u_max"), ("z_min", "z_max")):
        if np.any(out[lo] > out[hi]):
            raise ConfigError("%s.constraints: %s above %s" % (where, lo, hi))
    return out


def pd_update(e, u, Kp, Kd, d):
    """§13.2 pd: u_{k+1}(t) = u_k(t) + Kp e(t+d) + Kd (e(t+d) - e(t+d-1)), e = 0 outside
    t = 0..N-1. e: N x nz, u: N x nu; explicit loop over t."""
    N, nz = e.shape
    zero = np.zeros(nz)

    def at(s):
        return e[s] if 0 <= s < N else zero

    out = np.empty_like(u)
    for t in range(N):
        e1, e0 = at(t + d), at(t + d - 1)
        out[t] = u[t] + Kp @ e1 + Kd @ (e1 - e0)
    return out


def q_filter(x, a):
    """§13.3 the zero-phase Q filter on x (N x nu, every component separately): forward
    y(0) = x(0), y(t) = a y(t-1) + (1-a) x(t); backward over y, q(N-1) = y(N-1),
    q(t) = a q(t+1) + (1-a) y(t)."""
    N = x.shape[0]
    b = 1.0 - a
    y = np.empty_like(x)
    y[0] = x[0]
    for t in range(1, N):
        y[t] = a * y[t - 1] + b * x[t]
    q = np.empty_like(y)
    q[N - 1] = y[N - 1]
    for t in range(N - 2, -1, -1):
        q[t] = a * q[t + 1] + b * y[t]
    return q


def _qp_modules():
    """Clarabel (and scipy.sparse for its matrices), imported only for a configuration with
    bounds: the rest of this script needs only numpy and PyYAML."""
    try:
        import clarabel
        import scipy.sparse
    except ImportError as exc:
        raise ConfigError("ilc.constraints need the Python packages clarabel and scipy (%s): run "
                          "this script with the interpreter of tools/pyenv.sh" % exc)
    return clarabel, scipy.sparse


# Clarabel's stopping tolerances for the constrained update (gap absolute and relative,
# feasibility, KT ratio; its defaults are 1e-8). 1e-12: every QP of the reference configurations
# ends Solved at 1e-13 as well and not at 1e-14 (AlmostSolved), and the rows' distance to eilc's
# shrinks with it (2.7e-8 at 1e-10, 3.6e-10 at 1e-12, 7.6e-11 at 1e-13): the interior point's
# stopping error (tests/reference/README.md).
QP_TOL = 1e-12
QP_ACTIVE = 1e-7        # a row is active within QP_ACTIVE x its kind's scale of a bound


def constrained_update(T, TtW, ebar, u, zhat, case, N, nu, nz, Ts):
    """§14.2: u_{k+1} = u_k + du, du the minimiser of J/2 = 1/2 du'H du + q'du (+ const),
    H = T'WT + blockdiag(Wu) + lambda I, q = -(T'W e - blockdiag(Wu) u_k), under the input, rate
    and output rows, as one dense QP solved by Clarabel (interior point). Returns u_{k+1} and a
    dict of what the solve did (status, iterations, active rows per kind, largest violation)."""
    clarabel, sparse = _qp_modules()
    bnd = case["bounds"]
    Wu_bd = np.kron(np.eye(N), case["Wu_matrix"])
    H = TtW @ T + Wu_bd + float(case["lambda"]) * np.eye(N * nu)
    H = 0.5 * (H + H.T)
    q = -(TtW @ ebar - Wu_bd @ u)
    Z = zhat.reshape(N, nz)
    # the rows lo <= G du <= hi of each kind (docs/definition.md §14.2), shifted by u_k, z_hat_k;
    # their samples t (for the first sample where infeasible bounds fail)
    D = np.zeros(((N - 1) * nu, N * nu))                  # (u(t) - u(t-1)), t = 1..N-1
    for t in range(1, N):
        for l in range(nu):
            D[(t - 1) * nu + l, t * nu + l] = 1.0
            D[(t - 1) * nu + l, (t - 1) * nu + l] = -1.0
    rate = bnd["du_max"] * Ts
    kinds = [("u", np.eye(N * nu), np.tile(bnd["u_min"], N) - u, np.tile(bnd["u_max"], N) - u,
              u, np.repeat(np.arange(N), nu)),
             ("du", D, -np.tile(rate, N - 1) - D @ u, np.tile(rate, N - 1) - D @ u, D @ u,
              np.repeat(np.arange(1, N), nu)),
             ("z", T[nz:, :], np.tile(bnd["z_min"], N - 1) - Z[1:].reshape(-1),
              np.tile(bnd["z_max"], N - 1) - Z[1:].reshape(-1), Z[1:].reshape(-1),
              np.repeat(np.arange(1, N), nz))]
    A_rows, b_rows, t_rows = [], [], []
    for _, G, lo, hi, _, ts in kinds:            # G du <= hi, -G du <= -lo where the side exists
        up, dn = np.isfinite(hi), np.isfinite(lo)
        A_rows += [G[up], -G[dn]]
        b_rows += [hi[up], -lo[dn]]
        t_rows += [ts[up], ts[dn]]
    A, b, t_of_row = np.vstack(A_rows), np.concatenate(b_rows), np.concatenate(t_rows)
    P = sparse.csc_matrix(np.triu(H))

    def solve(rows):
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = QP_TOL
        settings.tol_ktratio = QP_TOL
        settings.max_iter = 400
        solver = clarabel.DefaultSolver(P, q, sparse.csc_matrix(A[rows]), b[rows],
                                        [clarabel.NonnegativeConeT(int(np.count_nonzero(rows)))],
                                        settings)
        sol = solver.solve()
        return sol, str(sol.status).split(".")[-1]

    infeasible = ("PrimalInfeasible", "AlmostPrimalInfeasible")
    sol, status = solve(np.ones(len(b), dtype=bool))
    if status in infeasible:
        # the first sample t at which the bounds of the samples 0..t cannot all be met, by
        # bisection over the horizon (the rows of samples <= t involve u(0..t) only)
        lo_t, hi_t = 0, N - 1
        while hi_t - lo_t > 1:
            mid = (lo_t + hi_t) // 2
            if solve(t_of_row <= mid)[1] in infeasible:
                hi_t = mid
            else:
                lo_t = mid
        raise RuntimeError("the bounds cannot all be met: t = %d is the first sample where they "
                           "fail (Clarabel: %s)" % (hi_t, status))
    if status != "Solved":
        raise RuntimeError("Clarabel did not solve the constrained update: %s" % status)
    du = np.asarray(sol.x, dtype=float)
    info = {"status": status, "iterations": int(sol.iterations), "violation": 0.0}
    for name, G, lo, hi, offset, _ in kinds:
        c = G @ du
        scale = max([np.max(np.abs(v[np.isfinite(v)]), initial=0.0)
                     for v in (lo + offset, hi + offset, c + offset)])
        scale = scale if scale > 0.0 else 1.0
        dist = np.minimum(c - lo, hi - c)               # > 0 inside; -inf: no bound at all
        has = np.isfinite(lo) | np.isfinite(hi)
        info["active_" + name] = int(np.count_nonzero(has & (dist <= QP_ACTIVE * scale)))
        if np.any(has):
            info["violation"] = max(info["violation"], float(np.max(-dist[has])) / scale)
    return u + du, info


def learn(case, T, W, ebar, u, zhat, N, nu, nz, Ts, where, timing):
    """One update (docs/definition.md §13.4): the case's law, then its Q filter on every input
    component, then the check that u_{k+1} is finite."""
    law = case["law"]
    if law == _PD:
        u_next = pd_update(ebar.reshape(N, nz), u.reshape(N, nu), case["Kp"], case["Kd"],
                           case["lead"]).reshape(-1)
    elif law == _GR:                          # u_k(t) + beta g(t), g = T'W e
        g = weighted_transpose(T, W) @ ebar.reshape(-1)
        u_next = (u.reshape(N, nu) + g.reshape(N, nu) @ case["Beta"].T).reshape(-1)
    elif case["bounds"] is not None:
        try:
            u_next, info = constrained_update(T, weighted_transpose(T, W), ebar.reshape(-1), u,
                                              zhat, case, N, nu, nz, Ts)
        except RuntimeError as exc:
            raise RuntimeError("%s: %s" % (where, exc))
        print("eilc_ref qp: %s: %s in %d Clarabel iterations, active rows u %d, du %d, z %d, "
              "largest violation %.2g of the scale" % (where, info["status"], info["iterations"],
              info["active_u"], info["active_du"], info["active_z"], info["violation"]),
              file=sys.stderr)
    else:
        try:
            u_next = ilc_update(T, W, ebar.reshape(-1), u, case["Wu_matrix"],
                                float(case["lambda"]), timing)
        except np.linalg.LinAlgError as exc:
            raise RuntimeError("%s: Cholesky factorisation of H failed: %s" % (where, exc))
    if case["qf_pole"] is not None:
        u_next = q_filter(u_next.reshape(N, nu), case["qf_pole"]).reshape(-1)
    bad = np.flatnonzero(~np.isfinite(u_next))
    if bad.size:
        i = int(bad[0])
        raise RuntimeError("%s: the %s law produced a non-finite u_{k+1} (%g at t = %d, input %d)"
                           % (where, law, u_next[i], i // nu, i % nu + 1))
    return u_next


# --------------------------------------------------------------------------------------------
# Experiment loops: case, run, iteration.
# --------------------------------------------------------------------------------------------

def prepare(cfg):
    """Build the plant, model, estimator, reference and the case weights; every config error
    is raised here, before any output."""
    N = int(cfg["sampling"]["N"])
    Ts = float(cfg["sampling"]["Ts"])
    lti = cfg["plant"]["type"] == "lti"
    exp = {"N": N, "lti": lti}
    if lti:
        etype = cfg["estimator"]["type"]
        exp["plant"] = LtiPlant(cfg["plant"], etype)
        model = exp["model"] = LtiSystem(cfg["model"], "model", need_cy=(etype != "none"))
        s = exp["plant"].sys
        for dim in ("nu", "nz", "ny"):
            if getattr(model, dim) != getattr(s, dim) and not (dim == "ny" and etype == "none"):
                raise ConfigError("model and plant differ in %s (%d vs %d)"
                                  % (dim, getattr(model, dim), getattr(s, dim)))
        exp["est"] = LtiEstimator(cfg["estimator"], model, cfg["plant"])
        nu, nz = model.nu, model.nz
    else:
        kp = cfg["controller"]["kp"]
        exp["plant"] = FlexibleJoint(cfg["plant"], kp, Ts)
        exp["model"] = FlexibleJoint(cfg["model"], kp, Ts)
        nu, nz = 1, 1
    exp["nu"], exp["nz"] = nu, nz
    exp["r"] = reference_signal(cfg["reference"], N, nz)
    ilc = cfg["ilc"]
    q_filter_of(ilc["q_filter"], "ilc")                 # the section's own mappings are checked
    bounds_of(ilc["constraints"], nu, nz, "ilc")        # even where every case replaces them
    for i, case in enumerate(cfg["cases"]):
        case["Wu_matrix"] = weight_matrix(case["Wu"], nu, "case %r: Wu" % case["name"])
        case["We_matrix"] = weight_matrix(case["We"], nz, "case %r: We" % case["name"])
        if not float(case["lambda"]) >= 0.0:
            raise ConfigError("case %r: lambda must be >= 0" % case["name"])
        floor = case["weight_floor"]
        if isinstance(floor, bool) or not isinstance(floor, (int, float)) or \
                not 0.0 <= float(floor) <= 1.0:
            raise ConfigError("case %r: weight_floor = %r: a number in [0, 1]"
                              % (case["name"], floor))
        where = "case %r" % case["name"]
        if case["law"] == _PD:
            case["Kp"] = gain_matrix(case["kp"], nu, nz, where + ": kp")
            case["Kd"] = gain_matrix(case["kd"], nu, nz, where + ": kd")
            lead = case["lead"]
            if not (isinstance(lead, int) and not isinstance(lead, bool) and 0 <= lead < N):
                raise ConfigError("%s: lead = %r: an integer 0 <= lead < N = %d"
                                  % (where, lead, N))
        elif case["law"] == _GR:
            case["Beta"] = gain_matrix(case["beta"], nu, nu, where + ": beta")
        case["bounds"] = bounds_of(case["constraints"], nu, nz, where) \
            if case["law"] == _NO else None
        qf = case["q_filter"]
        case["qf_pole"] = None if qf is None else math.exp(-2.0 * math.pi * qf["cutoff"] * Ts)
    if any(case["bounds"] is not None for case in cfg["cases"]):
        _qp_modules()                                   # Clarabel is there, before any output
    return exp


def run_experiment(cfg, exp, time_log=None, check_separation=False):
    """Yield rows (case, run, iteration, rho, rmse, rmse_est)."""
    N, lti, nu, nz = exp["N"], exp["lti"], exp["nu"], exp["nz"]
    Ts = float(cfg["sampling"]["Ts"])
    K_iter = int(cfg["ilc"]["iterations"])
    runs, seed = int(cfg["montecarlo"]["runs"]), int(cfg["montecarlo"]["seed"])
    plant, model, r = exp["plant"], exp["model"], exp["r"]
    T_lti = None                        # for an LTI plant T is the same in every iteration

    for case in cfg["cases"]:
        for m in range(runs):
            u = np.zeros(N * nu)                                  # u_0 = 0
            sum0 = None
            for k in range(K_iter + 1):
                where = "case %r, run %d, iteration %d" % (case["name"], m, k)
                rng = np.random.default_rng([seed, m, k])         # one stream per (m, k)
                timing = {}
                t0 = time.perf_counter()
                flt = ref_filters.make(cfg, exp, seed, m, k)    # ukf, pf; None otherwise
                try:
                    if lti:
                        tr = run_trial_lti(plant, model, exp["est"], r, u.reshape(N, nu), rng,
                                           where, flt)
                    else:
                        tr = run_trial_joint(plant, model, cfg, r[:, 0], u, rng, where, flt)
                except np.linalg.LinAlgError as exc:
                    raise RuntimeError("%s: the estimator's innovation covariance S is not "
                                       "positive definite: %s" % (where, exc))
                eps = (r - tr["z"].reshape(N, nz))                # (15)
                ebar = (r - tr["zhat"].reshape(N, nz))            # (14), (19b)
                timing["trial"] = time.perf_counter() - t0

                # §4 performance measure over t = 1..N-1 (squares summed over components)
                sum_eps = float(np.sum(eps[1:] ** 2))
                sum_est = float(np.sum(ebar[1:] ** 2))
                if k == 0:
                    sum0 = sum_eps
                    rho = 100.0
                else:
                    rho = 100.0 * math.sqrt(sum_eps) / math.sqrt(sum0)
                rmse = math.sqrt(sum_eps / (N - 1))
                rmse_est = math.sqrt(sum_est / (N - 1))

                if k < K_iter and case["law"] == _PD:       # pd uses neither T nor W
                    u = learn(case, None, None, ebar, u, None, N, nu, nz, Ts, where, timing)
                elif k < K_iter:
                    t1 = time.perf_counter()
                    if lti:
                        if T_lti is None:
                            T_lti = build_T_lti(model, N)
                            timing["T"] = time.perf_counter() - t1
                        T = T_lti
                    else:
                        T = build_T_joint(model, tr["x_lin"], tr["out"])
                        timing["T"] = time.perf_counter() - t1
                    if check_separation and not lti and cfg["estimator"]["type"] == "ekf":
                        T8 = build_T_joint_8state(model, tr)
                        dev = np.max(np.abs(T8 - T)) / np.max(np.abs(T))
                        print("separation: %s: max|T8 - T4| / max|T4| = %.3g"
                              % (where, dev), file=sys.stderr)
                    try:
                        W = weights(tr["Sigma_e"], case, N, nz)
                    except np.linalg.LinAlgError as exc:
                        raise RuntimeError("%s: Sigma_e(t) is not positive definite: %s"
                                           % (where, exc))
                    zhat = tr["zhat"].reshape(N, nz)
                    u = learn(case, T, W, ebar, u, zhat, N, nu, nz, Ts, where, timing)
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

    try:
        cfg = load_config(args.config, args.set)
        exp = prepare(cfg)
    except (ConfigError, KeyError) as exc:
        print("eilc_ref: config error: %s" % (exc.args[0] if exc.args else exc), file=sys.stderr)
        return 2
    time_log = [] if args.time else None
    out = sys.stdout if args.output == "-" else open(args.output, "w", newline="")
    try:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(["case", "run", "iteration", "rho", "rmse", "rmse_est"])
        try:
            for row in run_experiment(cfg, exp, time_log, args.check_separation):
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

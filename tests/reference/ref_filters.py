"""The ukf and the pf (ref_ukf.py, ref_pf.py) on eilc_ref.py's models: the filter of one trial,
with the model's f, h and G and the estimator section's Q, R, P0, x0 (issue 11)."""
import numpy as np

from ref_pf import PF, EilcRng
from ref_vmath import vcosh, vtanh
from ref_ukf import UKF

KEYS = ("alpha", "beta", "kappa", "particles", "resampling", "ess_threshold")
EILC_STREAM_ESTIMATOR = 1      # the tag of an estimator's own stream


def _diag_or(value, n):
    a = np.atleast_1d(np.asarray(value, dtype=float))
    return np.diag(a) if a.ndim == 1 and a.size == n and n > 1 else np.atleast_2d(a)


def make(cfg, exp, seed, m, k):
    """The filter of trial k of run m (reset), or None for the other estimators."""
    est = cfg["estimator"]
    etype = est["type"]
    if etype not in ("ukf", "pf"):
        return None
    if exp["lti"]:
        md, e = exp["model"], exp["est"]
        f = lambda x, inp: md.A @ x + md.Bu @ inp[0] + md.Br @ inp[1]
        h = lambda x, inp: md.Cy @ x + md.Dyu @ inp[0] + md.Dyr @ inp[1]
        G, Q, R, P0, x0 = md.G, e.Q, e.R, e.P0, e.xhat0
    else:
        md = exp["model"]
        if etype == "pf":   # the pf's f: cosh and tanh of docs/definition.md §8.2
            md = md.with_functions(vcosh, vtanh)
        f = lambda x, tau: md.f(x, tau)
        h = lambda x, inp: md.h(x)
        G = md.G.reshape(4, 1)
        Q = np.array([[float(est["Q"])]])
        R, P0 = _diag_or(est["R"], 2), _diag_or(est["P0"], 4)
        x0 = np.asarray(est["x0"], dtype=float)
    if etype == "ukf":
        flt = UKF(f, h, G, Q, R, x0, P0, float(est.get("alpha", 1.0)),
                  float(est.get("beta", 2.0)), float(est.get("kappa", 0.0)))
        flt.reset()
    else:
        flt = PF(f, h, G, Q, R, x0, P0, int(est.get("particles", 1000)),
                 str(est.get("resampling", "systematic")), float(est.get("ess_threshold", 0.5)))
        flt.reset(EilcRng(seed, m, k, EILC_STREAM_ESTIMATOR))
    return flt

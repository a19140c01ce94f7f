"""The Rauch-Tung-Striebel smoother for the numpy reference (eilc_ref.py), written from the
definitions (Rauch, Tung & Striebel 1965; Sarkka, "Bayesian Filtering and Smoothing", 2013,
Thm. 8.2 for the linear and eq. 9.x for the extended smoother), not from the C code.

Given the filter's history over one trial, t = 0..N-1,

    xf[t] = x_hat(t|t),      Pf[t] = P(t|t)                     (after the measurement update)
    xp[t] = x_hat(t+1|t),    Pp[t] = P(t+1|t),  F[t] = df/dx at (x_hat(t|t), input(t))

the smoothed estimate runs backwards from x_hat(N-1|N-1), P(N-1|N-1):

    G(t)          = P(t|t) F(t)' P(t+1|t)^-1
    x_hat(t|N-1)  = x_hat(t|t) + G(t) (x_hat(t+1|N-1) - x_hat(t+1|t))
    P(t|N-1)      = P(t|t) + G(t) (P(t+1|N-1) - P(t+1|t)) G(t)'

For a linear model F(t) = A and this is the exact Gaussian posterior given all N
measurements; for the EKF it is the extended RTS smoother along the filtered trajectory.
"""

import numpy as np


class History:
    """What the filter records during a trial for the smoother (N samples of nx states)."""

    def __init__(self, N, nx):
        self.xf = np.zeros((N, nx))
        self.Pf = np.zeros((N, nx, nx))
        self.xp = np.zeros((N, nx))
        self.Pp = np.zeros((N, nx, nx))
        self.F = np.zeros((N, nx, nx))

    def filtered(self, t, x, P):
        self.xf[t], self.Pf[t] = x, P

    def predicted(self, t, F, x, P):
        self.F[t], self.xp[t], self.Pp[t] = F, x, P


def smoothing_gain(Pf, F, Pp):
    """G = Pf F' Pp^-1, from Pp G' = F Pf (Pp, Pf symmetric) by a Cholesky factor of Pp.
    numpy.linalg.LinAlgError when Pp is not positive definite."""
    L = np.linalg.cholesky(Pp)
    Gt = np.linalg.solve(L.T, np.linalg.solve(L, F @ Pf))
    return Gt.T


def smooth(h):
    """The backward pass: (xs, Ps), x_hat(t|N-1) (N x nx) and P(t|N-1) (N x nx x nx)."""
    N = h.xf.shape[0]
    xs, Ps = h.xf.copy(), h.Pf.copy()
    for t in range(N - 2, -1, -1):
        try:
            G = smoothing_gain(h.Pf[t], h.F[t], h.Pp[t])
        except np.linalg.LinAlgError as exc:
            raise np.linalg.LinAlgError("t = %d: P(t+1|t) is not positive definite (%s)"
                                        % (t, exc))
        xs[t] = h.xf[t] + G @ (xs[t + 1] - h.xp[t])
        P = h.Pf[t] + G @ (Ps[t + 1] - h.Pp[t]) @ G.T
        Ps[t] = 0.5 * (P + P.T)
    return xs, Ps

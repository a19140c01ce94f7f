"""The unscented Kalman filter of issue 11, written from its definition (then in the README's
"Estimators beyond the EKF", now docs/definition.md §7; Julier 2002, Wan & van der Merwe 2000),
for eilc_ref.py.

Scaled unscented transform with additive noise: lambda = alpha^2 (n + kappa) - n, 2n + 1 sigma
points x, x +- sqrt(n + lambda) L_i (L L' = P, L_i the columns), weights
Wm_0 = lambda / (n + lambda), Wc_0 = Wm_0 + 1 - alpha^2 + beta, W_i = 1 / (2 (n + lambda)).
update: y_hat = sum Wm h(X_i), S = R + sum Wc (h(X_i) - y_hat)(.)', Pxy = sum Wc (X_i - x)(.)',
K = Pxy S^-1, x += K (y - y_hat), P -= K S K'. predict: x = sum Wm f(X_i),
P = G Q G' + sum Wc (f(X_i) - x)(.)'."""
import numpy as np


class UKF:
    def __init__(self, f, h, G, Q, R, x0, P0, alpha=1.0, beta=2.0, kappa=0.0):
        self.f, self.h = f, h
        self.GQG = G @ Q @ G.T
        self.R = R
        self.x0, self.P0 = np.array(x0, dtype=float), np.array(P0, dtype=float)
        n = len(self.x0)
        nl = alpha * alpha * (n + kappa)
        if not nl > 0.0:
            raise ValueError("n + kappa must be > 0")
        lam = nl - n
        self.c = np.sqrt(nl)
        self.Wm = np.full(2 * n + 1, 0.5 / nl)
        self.Wc = self.Wm.copy()
        self.Wm[0] = lam / nl
        self.Wc[0] = self.Wm[0] + 1.0 - alpha * alpha + beta

    def reset(self, rng=None):
        self.x, self.P = self.x0.copy(), self.P0.copy()

    def sigma_points(self):
        L = np.linalg.cholesky(self.P)
        D = self.c * L
        return np.column_stack([self.x, self.x[:, None] + D, self.x[:, None] - D])

    def update(self, y, inp):
        X = self.sigma_points()
        Y = np.column_stack([self.h(X[:, i], inp) for i in range(X.shape[1])])
        yhat = Y @ self.Wm
        dY, dX = Y - yhat[:, None], X - self.x[:, None]
        S = self.R + (dY * self.Wc) @ dY.T
        Pxy = (dX * self.Wc) @ dY.T
        Ls = np.linalg.cholesky(0.5 * (S + S.T))
        K = np.linalg.solve(Ls.T, np.linalg.solve(Ls, Pxy.T)).T     # K = Pxy S^-1
        self.x = self.x + K @ (y - yhat)
        P = self.P - K @ Pxy.T
        self.P = 0.5 * (P + P.T)
        np.linalg.cholesky(self.P)            # P(t|t) must be positive definite (the C checks)
        return self.x.copy(), self.P.copy()

    def predict(self, inp):
        X = self.sigma_points()
        Z = np.column_stack([self.f(X[:, i], inp) for i in range(X.shape[1])])
        self.x = Z @ self.Wm
        dZ = Z - self.x[:, None]
        P = self.GQG + (dZ * self.Wc) @ dZ.T
        self.P = 0.5 * (P + P.T)

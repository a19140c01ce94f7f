/**
 * @file qp_riccati.h
 * @brief The constrained ILC update of qp.h in O(N) per Newton step: the interior-point
 *        method of qp_ipm.h whose Newton systems are finite-horizon LQ problems of the lifted
 *        system, solved by a Riccati recursion (factor once per iteration, solve twice).
 *
 * The Newton system (H + G' Sigma G) dv = -(T'a + b) is the LQ problem
 *   min sum_t 1/2 [x;v]'[Q S; S' R][x;v] + [q; s]'[x;v],  x(t+1) = Abar x + Bbar v, x(0) = 0,
 * with, per sample, M = W(t) + diag(Sigma_z(t)) and
 *   Q = C'MC,  S = C'MD,  R = D'MD + Wu + lambda I + diag(Sigma_u(t) + Sigma_du(t)),
 *   q = C'a(t), s = D'a(t) + b(t).
 * A rate bound couples v(t) and v(t-1): the state is then augmented by w(t) = v(t-1),
 *   x = [xi; w], Abar = [A 0; 0 0], Bbar = [B; I],
 * and 1/2 Sigma_du (v - w)^2 adds Sigma_du to Q_ww and R and -Sigma_du to S_w. Backward, P_N = 0:
 *   g = R + Bbar'P Bbar, L = g^-1 (Bbar'P Abar + S'), P_t = Q + Abar'P Abar - (Bbar'P Abar + S')'L
 * (factor: L_t and the Cholesky factor of g_t kept), then for each right-hand side, p_N = 0:
 *   l = g^-1 (Bbar'p + s),  p_t = q + Abar'p - L'(Bbar'p + s),
 * and forward, x(0) = 0: v = -L x - l, dz = C xi + D v, x(t+1) = Abar x + Bbar v.
 * No N x N matrix is formed; the workspace is sized once and no call allocates.
 */
#ifndef EILC_QP_RICCATI_H
#define EILC_QP_RICCATI_H

#include "ilc/qp.h"
#include "ilc/qp_ipm.h"

typedef struct {
    eilc_qp_ipm ipm; ///< the method's arrays; ipm.y holds the multipliers of the last answer
    long N;
    int n, nu, nz;
    int nx;          ///< state of the last factor: n, or n + nu with a rate bound
    double *L;       ///< N blocks nu x (n + nu): the gains
    double *G;       ///< N blocks nu x nu: Cholesky factors of g
    double *l;       ///< N nu: feedforward terms of a solve
    double *P, *Pn, *p, *pn, *tmp; ///< (n + nu)^2, (n + nu)^2, n + nu, n + nu, 4 (n + nu)^2
    double *block;
} eilc_qp_riccati_ws;

/** Bytes eilc_qp_riccati_ws_alloc takes (for the memory check before a run). */
size_t eilc_qp_riccati_ws_bytes(long N, int n, int nu, int nz);

/** Allocate for trials of up to N samples, state n, nu inputs, nz outputs (each <= 64 and
 *  n + nu <= 64). EILC_ERR_NOMEM or EILC_ERR_BUG (sizes). */
eilc_status eilc_qp_riccati_ws_alloc(eilc_qp_riccati_ws *ws, long N, int n, int nu, int nz);
void eilc_qp_riccati_ws_free(eilc_qp_riccati_ws *ws);

/**
 * The constrained update u_next (N nu, caller's memory, may not alias qp->u) of qp (qp.h), by
 * the interior-point method with Riccati Newton steps; info (may be NULL) gets the iterations,
 * active bounds and checked residuals; the multipliers are in ws->ipm.y (qp.h's layout) until
 * the next call. Returns EILC_OK (the answer passed eilc_qp_check), EILC_ERR_CONFIG (bounds),
 * EILC_STATUS_INFEASIBLE or EILC_STATUS_QP_NOT_CONVERGED (the bound, component and first t in
 * err), EILC_STATUS_NOT_PD, EILC_STATUS_NONFINITE.
 */
eilc_status eilc_qp_riccati_solve(eilc_qp_riccati_ws *ws, const eilc_qp_problem *qp,
                                  const eilc_qp_settings *set, double *u_next,
                                  eilc_qp_info *info, eilc_error *err);

#endif

/**
 * @file qp_ipm.h
 * @brief Private to src/ilc: the primal-dual interior-point method (Mehrotra predictor-corrector)
 *        for the QP of qp.h, written once for both solvers. A solver supplies its Newton system
 *        (the reduced Hessian H + G' Sigma G, factored once per iteration and solved twice) and
 *        the products with T and T'; the method works on the rows and the input only.
 *
 * Rows (qp.h): c = G du with, per row, lb <= c <= ub (the bounds shifted by u_k, its differences
 * and z_hat_k). With slacks s_l = c - lb, s_u = ub - c and multipliers z_l, z_u >= 0, the KKT
 * conditions of min J(du) s.t. the rows are
 *   grad J(du) + G'(z_u - z_l) = 0,   c - lb - s_l = 0,   ub - c - s_u = 0,   s z = 0 (s, z >= 0),
 * grad J(du) = T'W(T du - e) + Wu (u_k + du) + lambda du. The Newton step of the perturbed system
 * (s z = sigma mu), the slacks and multipliers eliminated, is the unconstrained update's
 * problem with extra curvature and gradient on the rows:
 *   (H + G' Sigma G) ddu = -(r_d - G' rho),   Sigma = z_l/s_l + z_u/s_u,
 *   rho = (rc_u + z_u r_u)/s_u - (rc_l + z_l r_l)/s_l,
 * r_l = c - lb - s_l, r_u = ub - c - s_u, rc = s z - sigma mu (+ the corrector's ds dz); then
 * ds_l = dc + r_l, ds_u = r_u - dc, dz = -(rc + z ds)/s with dc = G ddu. Written with the
 * output rows' part a (N nz, acting through T') and the input's part b (N nu), the right-hand
 * side is T'a + b: the form the Riccati recursion takes.
 */
#ifndef EILC_QP_IPM_H
#define EILC_QP_IPM_H

#include "ilc/qp.h"

/** A solver's Newton system and products, on the horizon qp->sys->N (which the infeasibility
 *  diagnosis shortens: a solver must accept any N up to the one it was set up for). The Sigma
 *  of a block is NULL when that block has no bounds. */
typedef struct {
    /** Factor H + G' diag(Sigma) G, H = T'WT + Wu + lambda I (the update's Hessian). */
    eilc_status (*factor)(void *ctx, const eilc_qp_problem *qp, const double *sig_u,
                          const double *sig_du, const double *sig_z, eilc_error *err);
    /** dv = -(H + G'Sigma G)^-1 (T'a + b) with the last factor; dz = T dv. a: N nz, b: N nu. */
    eilc_status (*solve)(void *ctx, const eilc_qp_problem *qp, const double *a, const double *b,
                         double *dv, double *dz, eilc_error *err);
    /** z = T v. */
    void (*forward)(void *ctx, const eilc_qp_problem *qp, const double *v, double *z);
    /** g = T'a. */
    void (*adjoint)(void *ctx, const eilc_qp_problem *qp, const double *a, double *g);
} eilc_qp_ops;

/** The method's arrays, sized once for N samples (rows of qp.h's layout). */
typedef struct {
    long N;
    int n, nu, nz;
    long nr;                       ///< rows, N (2 nu + nz)
    double *lb, *ub;               ///< shifted bounds per row (0 where there is none)
    double *hl, *hu;               ///< 1 where the row has a lower / upper bound, else 0
    double *c;                     ///< row values G du
    double *sl, *su, *zl, *zu;     ///< slacks and multipliers
    double *dsl, *dsu, *dzl, *dzu; ///< the step
    double *rcl, *rcu;             ///< complementarity right-hand sides
    double *dc, *sig, *w;          ///< G ddu; Sigma; y - rho
    double *y;                     ///< the answer's multipliers (qp.h), signed
    double *v, *dv, *bf, *bb, *g1, *g2, *rd; ///< N nu: du, its step, parts of the gradient
    double *vbest;                 ///< N nu: the best iterate within the check's tolerances
    double *vp;                    ///< N nu: the polished iterate
    double *tv, *af, *dz;          ///< N nz: T du, W (T du - e), T ddu
    double *check;                 ///< eilc_qp_check's work
    double *block;
} eilc_qp_ipm;

/** Doubles the method needs (for the solvers' *_bytes). */
size_t eilc_qp_ipm_doubles(long N, int n, int nu, int nz);

eilc_status eilc_qp_ipm_alloc(eilc_qp_ipm *ipm, long N, int n, int nu, int nz);
void eilc_qp_ipm_free(eilc_qp_ipm *ipm);

/**
 * Solve qp with the solver's ops: the bounds checked, the unconstrained update first (returned
 * when it meets every bound and set->unconstrained_first), else the interior-point iterations;
 * the answer is checked (eilc_qp_check) before it is written to u_next (N nu). An infeasible
 * problem is diagnosed by the shortest horizon whose bounds cannot be met. Returns EILC_OK,
 * EILC_ERR_CONFIG (bounds), EILC_STATUS_INFEASIBLE, EILC_STATUS_QP_NOT_CONVERGED, or the
 * solver's status (EILC_STATUS_NOT_PD, EILC_STATUS_NONFINITE).
 */
eilc_status eilc_qp_ipm_solve(eilc_qp_ipm *ipm, const eilc_qp_ops *ops, void *ctx,
                              const eilc_qp_problem *qp, const eilc_qp_settings *set,
                              double *u_next, eilc_qp_info *info, eilc_error *err);

/* Shared by the method and the check: out = W(t)(x(t) - e(t)) = U'U (x - e) per sample (U NULL:
 * the identity); and g = T'a by the adjoint recursion of sys (lam: 2 n doubles of work). */
void eilc_qp_weigh(const eilc_qp_problem *qp, long N, const double *x, double *out);
void eilc_qp_adjoint(const eilc_ltv *sys, const double *a, double *g, double *lam);

#endif

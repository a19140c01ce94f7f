/**
 * @file qp_lifted.h
 * @brief The constrained ILC update of qp.h on the dense lifted matrices, for cross-checking
 *        the Riccati solver (qp_riccati.h): the same interior-point method (qp_ipm.h) with the
 *        Newton matrix formed and factored by LAPACK. O((N nu)^3) per Newton step, O(N^2)
 *        memory: for tests and small N.
 *
 * T is built once per solve by eilc_lifted_build_transposed (Mt = T', unweighted). Each
 * iteration, with M(t) = W(t) + diag(Sigma_z(t)) = V(t)'V(t) (Cholesky, V upper triangular),
 *   Hs = (V T)'(V T) + blockdiag(Wu) + lambda I + diag(Sigma_u) + D'diag(Sigma_du) D
 * (D the rate rows' difference operator) by dsyrk, factored by dpotrf; a solve is
 * dv = -Hs^-1 (T'a + b) by dpotrs, refined once with the residual Hs dv + T'a + b formed from
 * its terms (T'(M (T dv)) + ...; near the end Sigma spans 15 decades and the one-shot solve
 * loses the digits the interior-point method needs), and dz = T dv; every product is dgemv
 * with Mt.
 */
#ifndef EILC_QP_LIFTED_H
#define EILC_QP_LIFTED_H

#include "ilc/qp.h"
#include "ilc/qp_ipm.h"

typedef struct {
    eilc_qp_ipm ipm; ///< the method's arrays; ipm.y holds the multipliers of the last answer
    long N;
    int n, nu, nz;
    long Nb;         ///< samples of the T last built (ld of Mt and X: Nb nu; of H: Nb nu)
    double *Mt;      ///< (N nu) x (N nz): T'
    double *X;       ///< (N nu) x (N nz): (V T)'
    double *H;       ///< (N nu) x (N nu): the Newton matrix, then its factor (upper)
    double *rhs;     ///< N nu: a solve's right-hand side and the refinement's residual
    double *zt;      ///< N nz: T dv for the refinement
    double *work;    ///< eilc_lifted_work_size
    const double *sig_u, *sig_du, *sig_z; ///< the Sigma of the last factor (the method's)
    double *block;
} eilc_qp_lifted_ws;

/** Bytes eilc_qp_lifted_ws_alloc takes. */
size_t eilc_qp_lifted_ws_bytes(long N, int n, int nu, int nz);

eilc_status eilc_qp_lifted_ws_alloc(eilc_qp_lifted_ws *ws, long N, int n, int nu, int nz);
void eilc_qp_lifted_ws_free(eilc_qp_lifted_ws *ws);

/** As eilc_qp_riccati_solve (qp_riccati.h), on the dense matrices. */
eilc_status eilc_qp_lifted_solve(eilc_qp_lifted_ws *ws, const eilc_qp_problem *qp,
                                 const eilc_qp_settings *set, double *u_next, eilc_qp_info *info,
                                 eilc_error *err);

#endif

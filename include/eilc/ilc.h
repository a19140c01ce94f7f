/**
 * @file ilc.h
 * @brief The estimation-based norm-optimal ILC update, paper eq. (33) / SPEC.md §3, solved on
 *        the lifted matrices with LAPACK Cholesky. Knows nothing of robots: it takes
 *        M = W^(1/2) T, the weighted estimated error, u_k and the weights Wu, lambda.
 *
 *   H = T' W T + Wu + lambda I,   u_{k+1} = H^-1 [ (lambda I + T' W T) u_k + T' W e_k ]
 *
 * computed as H = M' M + (Wu + lambda) I (dsyrk), rhs = lambda u_k + M' (M u_k + W^(1/2) e_k),
 * dpotrf + dpotrs. No inverse is formed.
 */
#ifndef EILC_ILC_H
#define EILC_ILC_H

#include <stdbool.h>
#include <stddef.h>

#include "eilc/config.h"
#include "eilc/error.h"

/**
 * Error weights of (20)/(22) for a scalar z, as square roots: wsqrt(t) = sqrt(w(t)) with
 * w(t) = 1/var(t) (covariance weighting) or 1 (identity), divided by w(0) when scale is set.
 * var: the estimator's variance of z(t|t), N entries. Returns EILC_STATUS_NOT_PD if a variance
 * is not positive.
 */
eilc_status eilc_ilc_weights(eilc_weighting weighting, bool scale, long N, const double *var,
                             double *wsqrt);

/** Workspace of the lifted update for n unknowns (n = N nu) and m weighted errors (N nz). */
typedef struct {
    long n, m;
    double *H; ///< n x n: the Hessian, then its Cholesky factor
    double *v; ///< m: M u_k + W^(1/2) e_k
} eilc_ilc_ws;

/** Bytes the workspace needs (for the memory check before a run). */
size_t eilc_ilc_ws_bytes(long n, long m);
eilc_status eilc_ilc_ws_alloc(eilc_ilc_ws *ws, long n, long m);
void eilc_ilc_ws_free(eilc_ilc_ws *ws);

/**
 * The lifted update. M: m x n (ld ldm) = W^(1/2) T; we: W^(1/2) e_k (m); u: u_k (n);
 * Wu: nu x nu input weight (applied to every sample's block); u_next: n (may not alias u).
 * Returns EILC_STATUS_NOT_PD (H not positive definite, with the failing pivot in err) or
 * EILC_OK.
 */
eilc_status eilc_ilc_update_lifted(eilc_ilc_ws *ws, const double *M, size_t ldm, const double *we,
                                   const double *u, int nu, const double *Wu, double lambda,
                                   double *u_next, eilc_error *err);

#endif

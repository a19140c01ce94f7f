/**
 * @file dare.h
 * @brief Stationary Kalman filter: the filter discrete algebraic Riccati equation (DARE), solved
 *        by the structured doubling algorithm (estimator.type: stationary_kf).
 *
 * Plant x(t+1) = A x + Bu u + Br r + G w, y = C x + D.. + v, cov(w) = Q (nw x nw, PSD),
 * cov(v) = R (ny x ny, PD). The stationary one-step prediction covariance P solves
 *   P = A P A' - A P C' (C P C' + R)^-1 C P A' + G Q G'                          (DARE)
 * with gain K = P C' (C P C' + R)^-1 and filtered covariance Pf = (I - K C) P (I - K C)' + K R K'.
 */
#ifndef EILC_DARE_H
#define EILC_DARE_H

#include "eilc/error.h"

/** What eilc_dare_kf found (also filled, as far as computed, when it fails). */
typedef struct {
    double residual;        ///< ||P - rhs(P)||_F / max(1, ||P||_F), rhs = right side of (DARE)
    double spectral_radius; ///< max |eig(A (I - K C))|, < 1 for the stabilising solution
    int iterations;         ///< doubling steps taken (each doubles the horizon)
} eilc_dare_info;

/**
 * Solve (DARE) for the stabilising P by the structured doubling algorithm (SDA; Chu, Fan & Lin
 * 2005; Anderson 1978) applied to the dual control DARE (A -> A', C -> C'). All solves are LU
 * (dgesv) or Cholesky (dpotrf/dpotrs); nothing is inverted. Then K by a Cholesky solve and Pf in
 * Joseph form. P and Pf are exactly symmetric.
 *
 * The result is verified: relative residual <= 1e-9 and spectral radius of A (I - K C) < 1. If the
 * SDA residual exceeds 1e-12, up to two fixed-point steps P <- rhs(P) polish it first (the map
 * contracts at the stabilising solution, by about radius^2 per step).
 *
 * The SDA starts from the Riccati recursion at P = 0, so it finds the stabilising solution when
 * (A, C) is detectable and (A, G Q^1/2) is stabilisable. An unstable mode of A that the noise does
 * not excite (e.g. Q = 0, |a| > 1) leaves it at a non-stabilising solution (P = 0 on that mode);
 * then the Kalman filter's own covariance recursion is run from P = I to its limit (linear
 * convergence, at most 200000 steps) and verified the same way. Only if that fails too is it an
 * error.
 *
 * All matrices column-major, packed (ld = rows): A nx x nx, C ny x nx, G nx x nw, Q nw x nw,
 * R ny x ny (Q and R symmetric; both triangles are read).
 * Outputs, caller-owned: P, Pf nx x nx, K nx x ny; on an error their contents are unspecified.
 * info may be NULL. Scratch is one block allocated and freed inside the call.
 *
 * Returns EILC_OK, or
 *  - EILC_ERR_BUG: a size < 1 or a NULL matrix;
 *  - EILC_ERR_NOMEM: the scratch block could not be allocated;
 *  - EILC_STATUS_NOT_PD: R (or C P C' + R) not positive definite;
 *  - EILC_STATUS_NONFINITE: a non-finite input;
 *  - EILC_STATUS_NO_SOLUTION: no stabilising solution: the doubling diverged (an unstable mode
 *    not detectable from C), did not converge in 60 doublings (a mode on the unit circle not
 *    detectable or not stabilisable), or the result failed the residual or spectral-radius
 *    check, and so did the fallback recursion. The message says which, with the residual and
 *    radius found;
 *  - EILC_STATUS_NOT_CONVERGED: LAPACK's eigenvalue routine failed on A (I - K C).
 */
eilc_status eilc_dare_kf(int nx, int ny, int nw, const double *A, const double *C, const double *G,
                         const double *Q, const double *R, double *P, double *K, double *Pf,
                         eilc_dare_info *info, eilc_error *err);

#endif

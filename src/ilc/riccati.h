/**
 * @file riccati.h
 * @brief The same ILC update as ilc.h in O(N n^3): a finite-horizon LQ tracking problem solved
 *        by a backward Riccati recursion with an affine term and a forward pass (docs/definition.md
 *        §3, Amann, Owens & Rogers 1996).
 *
 * u_{k+1} = u_k + du minimises  sum_t |e_k(t) - dz(t)|^2_W(t) + |u_k(t) + du(t)|^2_Wu
 *                               + lambda |du(t)|^2
 * subject to xi(t+1) = A xi + B du, dz = C xi + D du, xi(0) = 0 — the lifted problem written
 * in time. With W(t) = U(t)'U(t), stage cost xi'Q xi + 2 xi'S du + du'R du + 2 q'xi + 2 s'du:
 *   Q = (UC)'(UC), S = (UC)'(UD), R = (UD)'(UD) + Wu + lambda I,
 *   q = -(UC)'(U e), s = Wu u_k - (UD)'(U e).
 * Backward, P_N = 0, p_N = 0:
 *   g = R + B'P B,  L = g^-1 (B'P A + S'),  l = g^-1 (B'p + s),
 *   P_t = Q + A'P A - (B'PA + S')' L,  p_t = q + A'p - (B'PA + S')' l
 * Forward, xi(0) = 0:  du(t) = -L_t xi(t) - l_t,  xi(t+1) = A xi + B du.
 * g is factored by Cholesky (never inverted); P is kept symmetric.
 */
#ifndef EILC_RICCATI_H
#define EILC_RICCATI_H

#include "eilc/error.h"
#include "ilc/lifted.h"

typedef struct {
    long N;
    int n, nu, nz;
    double *L;     ///< feedback gains, nu x n per sample
    double *l;     ///< feedforward terms, nu per sample
    double *block; ///< all storage, one allocation
    double *P, *Pn, *p, *pn, *UC, *UD, *Ue, *PA, *PB, *g, *Lnum, *rhs, *tmp, *xi, *xn, *du;
} eilc_riccati_ws;

/** Bytes eilc_riccati_ws_alloc takes (for the memory check). */
size_t eilc_riccati_ws_bytes(long N, int n, int nu, int nz);

eilc_status eilc_riccati_ws_alloc(eilc_riccati_ws *ws, long N, int n, int nu, int nz);
void eilc_riccati_ws_free(eilc_riccati_ws *ws);

/**
 * Solve for u_next (N nu) given the system, weight factors U (nz x nz upper triangular per
 * sample; NULL = identity), the estimated error e (N nz), u_k (N nu), Wu (nu x nu) and lambda.
 * Returns EILC_STATUS_NOT_PD if g is not positive definite (with t in err).
 */
eilc_status eilc_riccati_update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                const double *e, const double *u, const double *Wu, double lambda,
                                double *u_next, eilc_error *err);

#endif

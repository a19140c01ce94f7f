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
 *
 * A small residual does not make an accurate answer: over a trial whose weights span many
 * decades the errors of p_t grow backward through the closed loop (A - B L)' faster than p_t
 * itself, even when H scaled to a unit diagonal is well conditioned, and u_{k+1} can be wrong
 * in every digit while it satisfies the optimality condition to rounding. So the update
 * estimates its own rounding error: the recursion is run once more with everything it carries
 * from one sample to the next (P_t, p_t, L_t, l_t; xi and du forward) perturbed by one
 * rounding error's size, and max|u_pert - u_next| / max|u_next| is compared with
 * EILC_RICCATI_ERROR_MAX (the lifted path's bound cond eps at its threshold). The perturbation
 * is pseudo-random with a fixed seed (a table of factors made once, taken in turn): the
 * verdict is reproducible and the same for every worker. The perturbed recursion runs beside
 * the update as the second lane of pairs of doubles (the same operations on both lanes, lane
 * 0's to the bit the plain recursion's), so it costs little more than the update alone.
 *
 * The recursion is also a factorisation of H = T'WT + Wu + lambda I (the pivots g in reverse
 * time order), so the same factors solve H x = b for any b in O(N): the backward pass with
 * q = 0, s_t = -b_t, then the forward pass. With that and the product H x through the system,
 * eilc_riccati_rcond estimates the 1-norm condition number of H, or of H scaled to a unit
 * diagonal, by Hager-Higham (math/normest.h), with no N x N matrix; a refusal reports it.
 */
#ifndef EILC_RICCATI_H
#define EILC_RICCATI_H

#include <stdbool.h>
#include <stdint.h>

#include "eilc/error.h"
#include "ilc/ilc.h"
#include "ilc/lifted.h"

typedef struct {
    long N;
    int n, nu, nz;
    double *L;     ///< feedback gains, nu x n per sample
    double *l;     ///< feedforward terms, nu per sample
    double *block; ///< all storage, one allocation
    double *P, *Pn, *p, *pn, *UC, *UD, *Ue, *PA, *PB, *g, *Lnum, *rhs, *tmp, *xi, *xn, *du;
    double *G;     ///< Cholesky factors of g, nu x nu per sample (lower triangle)
    /* made by eilc_riccati_rcond for its estimate, NULL otherwise: */
    double *hd;    ///< diag(H)^-1/2, N nu
    double *Tx;    ///< N nz: T x in a product with H
    double *cwork; ///< 3 N nu: the condition estimate's vectors
    double *mu;    ///< n: the adjoint state of a product with H
    float *dL;       ///< the perturbed recursion's gains less L, l: nu (n + 1) per sample, scaled
    int16_t *dE;     ///< by 2^dE: the exponents of L's and of l's differences, two per sample
    double *ptab;    ///< EILC_RICCATI_PERTURBATIONS pairs (1, 1 + eps xi): the perturbation
    void *pairs;     ///< the scratch of the two recursions run as one (riccati.c)
    double error_estimate; ///< max|u_pert - u_next| / max|u_next| of the last update
    /** The joint's loop (eilc_ltv_joint_pattern) runs its backward and forward passes as AVX2
     *  kernels (two pairs a register) rather than the portable ones, to the same bits: set by
     *  eilc_riccati_ws_alloc when the processor has AVX2; a test may clear it. */
    bool avx2;
} eilc_riccati_ws;

/** The largest relative rounding error of u_next the update accepts: the bound cond(H) eps at
 *  the lifted path's smallest reciprocal condition number (ilc.h). */
#define EILC_RICCATI_ERROR_MAX (2.220446049250313e-16 / EILC_RCOND_MIN)

/** The perturbation's factors, taken in turn (a power of 2). */
#define EILC_RICCATI_PERTURBATIONS 4096

/** Bytes eilc_riccati_ws_alloc takes (for the memory check). */
size_t eilc_riccati_ws_bytes(long N, int n, int nu, int nz);

eilc_status eilc_riccati_ws_alloc(eilc_riccati_ws *ws, long N, int n, int nu, int nz);
void eilc_riccati_ws_free(eilc_riccati_ws *ws);

/**
 * Solve for u_next (N nu) given the system, weight factors U (nz x nz upper triangular per
 * sample; NULL = identity), the estimated error e (N nz), u_k (N nu), Wu (nu x nu) and lambda.
 * Then its rounding error is estimated by the perturbed recursion (file comment; into
 * ws->error_estimate): above EILC_RICCATI_ERROR_MAX the update is refused. ws keeps the
 * factors of u_next (for eilc_riccati_rcond). Returns EILC_STATUS_NOT_PD if g is not positive
 * definite (with t in err), EILC_STATUS_NONFINITE, EILC_STATUS_ILL_CONDITIONED (with the error
 * estimate, the condition estimate of H and what to do), or EILC_OK.
 */
eilc_status eilc_riccati_update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                const double *e, const double *u, const double *Wu, double lambda,
                                double *u_next, eilc_error *err);

/**
 * The reciprocal 1-norm condition number of H = T'WT + Wu + lambda I (scaled false) or of
 * D H D, D = diag(H)^-1/2 (scaled true), estimated by Hager-Higham from products with H (by
 * simulating sys and its adjoint) and solves with the factors the last eilc_riccati_update on
 * the same sys, U, Wu and lambda left in ws. No N x N matrix is formed: each pass is O(N n^2),
 * at most 11 for each norm, and one O(N n^3) pass for diag(H) when scaled. Since both norms
 * are estimated from below, so is the condition number (rcond from above). *rcond: 0 when a
 * norm or diag(H) is not finite. *passes (may be NULL): the passes taken. Overwrites the
 * recursion's P, p and the other per-sample scratch, not L, G or u_next. Its own 4 N nu + N nz
 * doubles of scratch it allocates and frees (EILC_ERR_NOMEM): an update that is accepted never
 * needs them, so the workspace does not hold them.
 */
eilc_status eilc_riccati_rcond(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                               const double *Wu, double lambda, bool scaled, double *rcond,
                               int *passes);

#endif

/**
 * @file lti.h
 * @brief A user-defined linear system, the system S of the paper's Fig. 1 and eq. (23)-(24):
 *        its matrices, the filter's view of it and its lifted system.
 *
 *   x(t+1) = A x + Bu u + Br r + G w,   y = Cy x + Dyu u + Dyr r + v,
 *   z(t)   = Cz x + Dzu u + Dzr r.
 */
#ifndef EILC_LTI_H
#define EILC_LTI_H

#include "ilc/lifted.h"
#include "estimators/model.h"

/**
 * The linear system S of the paper's eq. (23)-(24), Fig. 1:
 *   x(t+1) = A x + Bu u + Br r + G w,  y = Cy x + Dyu u + Dyr r + v,  z = Cz x + Dzu u + Dzr r.
 * Matrices column-major (EILC_AT), each its own allocation owned by the config; omitted Br and
 * D matrices are zero-filled, an omitted G is the identity (nw = nx). Cy/Dyu/Dyr may be NULL
 * with ny = 0 when the estimator is `none` (z is measured directly).
 */
typedef struct {
    int nx, nu, ny, nz, nw;
    double *A;   ///< nx x nx
    double *Bu;  ///< nx x nu
    double *Br;  ///< nx x nz
    double *G;   ///< nx x nw
    double *Cy;  ///< ny x nx
    double *Dyu; ///< ny x nu
    double *Dyr; ///< ny x nz
    double *Cz;  ///< nz x nx
    double *Dzu; ///< nz x nu
    double *Dzr; ///< nz x nz
} eilc_lti_matrices;

/** x_next = A x + Bu u + Br r, with the known input in = (u, r) (nu + nz entries). */
void eilc_lti_next(const eilc_lti_matrices *m, const double *x, const double *in, double *x_next);

/** y = C x + Du u + Dr r for (C, Du, Dr) with `rows` outputs, state nx, u of nu and r of nz
 *  entries (the measurement with Cy, Dyu, Dyr; the controlled output with Cz, Dzu, Dzr). */
void eilc_lti_output(int rows, int nx, int nu, int nz, const double *C, const double *Du,
                     const double *Dr, const double *x, const double *u, const double *r,
                     double *y);

/** The filter's view of a linear model: f = A x + Bu u + Br r, h = Cy x + Dyu u + Dyr r with
 *  the known input in = (u, r) (nu + nz entries). m must outlive the result. */
eilc_model eilc_lti_model(const eilc_lti_matrices *m);

/** The lifted system of the ILC for an LTI model: the constant (A, Bu, Cz, Dzu) — the map
 *  u -> z_hat of plant and filter, equal to u -> z by the separation lemma (Theorem 2). D is
 *  NULL when Dzu is zero (strictly causal T). */
void eilc_lti_lifted_system(const eilc_lti_matrices *model, long N, eilc_ltv *sys);

#endif

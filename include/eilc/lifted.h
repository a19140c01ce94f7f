/**
 * @file lifted.h
 * @brief Linear time-varying systems and their lifted (batch) matrix T (SPEC.md §3, paper
 *        Appendix A).
 *
 * The system xi(t+1) = A(t) xi(t) + B(t) du(t), dz(t) = C(t) xi(t) + D(t) du(t), xi(0) = 0,
 * t = 0..N-1, maps the super-vector du (N nu) to dz (N nz): dz = T du with block
 * T(t, j) = C(t) A(t-1) ... A(j+1) B(j) for t > j, D(t) for t = j, 0 for t < j. T is built
 * column by column by propagating impulses, O(N^2 n^2), never from N n x N n batch matrices.
 */
#ifndef EILC_LIFTED_H
#define EILC_LIFTED_H

#include <stddef.h>

#include "eilc/error.h"

/** A linear time-varying system over a trial. Matrix X(t) is at X + t * sX (column-major,
 *  packed); a stride of 0 means constant over t. D may be NULL (zero). Memory is the owner's. */
typedef struct {
    long N; ///< samples
    int n;  ///< state dimension
    int nu; ///< input dimension
    int nz; ///< output dimension
    const double *A;
    size_t sA; ///< n x n
    const double *B;
    size_t sB; ///< n x nu
    const double *C;
    size_t sC; ///< nz x n
    const double *D;
    size_t sD; ///< nz x nu, or NULL
} eilc_ltv;

/**
 * Build M = U T, U = blockdiag(U(0), ..., U(N-1)) with U(t) nz x nz upper triangular at
 * U + t*nz*nz (W(t) = U(t)' U(t) is the error weight; U == NULL means U = I, i.e. M = T).
 * M is (N nz) x (N nu), column-major with leading dimension ldm >= N nz, caller's memory.
 * work must hold 2 n + nz doubles.
 */
void eilc_lifted_build(const eilc_ltv *sys, const double *U, double *M, size_t ldm, double *work);

/** dz = T du by simulating the system, O(N n^2); work must hold 2 n doubles. */
void eilc_ltv_simulate(const eilc_ltv *sys, const double *du, double *dz, double *work);

#endif

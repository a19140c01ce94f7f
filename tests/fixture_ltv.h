/* Test fixture: random time-varying linear systems and weight factors. Header-only. */
#ifndef EILC_FIXTURE_LTV_H
#define EILC_FIXTURE_LTV_H

#include "ilc/lifted.h"
#include "math/linalg.h"
#include "testutil.h"

/* Entries uniform in [-1, 1), A(t) scaled by a_scale (keep it near 1/n for a stable system).
 * Returns the storage the system points into (free with eilc_free). */
static inline double *fixture_random_ltv(uint64_t *s, long N, int n, int nu, int nz, int with_d,
                                         double a_scale, eilc_ltv *sys)
{
    size_t sA = (size_t)n * n, sB = (size_t)n * nu, sC = (size_t)nz * n, sD = (size_t)nz * nu;
    size_t total = (size_t)N * (sA + sB + sC + sD);
    double *p = eilc_alloc(total);
    for (size_t i = 0; i < total; i++)
        p[i] = tu_uniform(s);
    for (size_t i = 0; i < (size_t)N * sA; i++)
        p[i] *= a_scale;
    *sys = (eilc_ltv){.N = N,
                      .n = n,
                      .nu = nu,
                      .nz = nz,
                      .A = p,
                      .sA = sA,
                      .B = p + N * sA,
                      .sB = sB,
                      .C = p + N * (sA + sB),
                      .sC = sC,
                      .D = with_d ? p + N * (sA + sB + sC) : NULL,
                      .sD = with_d ? sD : 0};
    return p;
}

/* N upper-triangular nz x nz factors U(t) with a dominant diagonal in [diag - 1, diag + 1]. */
static inline double *fixture_random_weights(uint64_t *s, long N, int nz, double diag, double off)
{
    double *U = eilc_alloc((size_t)N * nz * nz);
    for (long t = 0; t < N; t++)
        for (int j = 0; j < nz; j++)
            for (int i = 0; i <= j; i++)
                EILC_AT(U + t * nz * nz, nz, i, j) =
                    i == j ? diag + tu_uniform(s) : off * tu_uniform(s);
    return U;
}

#endif

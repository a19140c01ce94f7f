/* Lifted matrix of a linear time-varying system by impulse propagation (lifted.h). */
#include "eilc/lifted.h"

#include <string.h>

#include "eilc/linalg.h"

#define SYS_A(s, t) ((s)->A + (size_t)(t) * (s)->sA)
#define SYS_B(s, t) ((s)->B + (size_t)(t) * (s)->sB)
#define SYS_C(s, t) ((s)->C + (size_t)(t) * (s)->sC)
#define SYS_D(s, t) ((s)->D + (size_t)(t) * (s)->sD)

/* out = U z (nz), U upper triangular nz x nz, or out = z when U is NULL */
static void apply_weight(int nz, const double *U, const double *z, double *out)
{
    if (!U) {
        memcpy(out, z, sizeof(double) * (size_t)nz);
        return;
    }
    for (int i = 0; i < nz; i++) {
        double s = 0.0;
        for (int k = i; k < nz; k++)
            s += EILC_AT(U, nz, i, k) * z[k];
        out[i] = s;
    }
}

void eilc_lifted_build(const eilc_ltv *sys, const double *U, double *M, size_t ldm, double *work)
{
    const long N = sys->N;
    const int n = sys->n, nu = sys->nu, nz = sys->nz;
    const size_t snz = (size_t)nz * (size_t)nz;
    double *xi = work, *xn = work + n, *z = work + 2 * n;

    for (long j = 0; j < N; j++) {
        for (int l = 0; l < nu; l++) {
            double *col = M + ((size_t)j * (size_t)nu + (size_t)l) * ldm;
            const double *Ut;
            /* rows t < j: T(t, j) = 0 (causality) */
            memset(col, 0, sizeof(double) * (size_t)j * (size_t)nz);
            /* row t = j: direct feedthrough D(j) */
            Ut = U ? U + (size_t)j * snz : NULL;
            for (int i = 0; i < nz; i++)
                z[i] = sys->D ? EILC_AT(SYS_D(sys, j), nz, i, l) : 0.0;
            apply_weight(nz, Ut, z, col + (size_t)j * (size_t)nz);
            /* impulse response: xi(j+1) = B(j) e_l, then T(t, j) = C(t) xi(t),
             * xi(t+1) = A(t) xi(t) */
            memcpy(xi, SYS_B(sys, j) + (size_t)l * (size_t)n, sizeof(double) * (size_t)n);
            for (long t = j + 1; t < N; t++) {
                eilc_small_mul(nz, n, 1, SYS_C(sys, t), xi, z);
                Ut = U ? U + (size_t)t * snz : NULL;
                apply_weight(nz, Ut, z, col + (size_t)t * (size_t)nz);
                if (t + 1 < N) {
                    eilc_small_mul(n, n, 1, SYS_A(sys, t), xi, xn);
                    memcpy(xi, xn, sizeof(double) * (size_t)n);
                }
            }
        }
    }
}

void eilc_ltv_simulate(const eilc_ltv *sys, const double *du, double *dz, double *work)
{
    const int n = sys->n, nu = sys->nu, nz = sys->nz;
    double *xi = work, *xn = work + n;
    memset(xi, 0, sizeof(double) * (size_t)n);
    for (long t = 0; t < sys->N; t++) {
        const double *ut = du + (size_t)t * (size_t)nu;
        double *zt = dz + (size_t)t * (size_t)nz;
        eilc_small_mul(nz, n, 1, SYS_C(sys, t), xi, zt);
        if (sys->D)
            for (int i = 0; i < nz; i++)
                for (int l = 0; l < nu; l++)
                    zt[i] += EILC_AT(SYS_D(sys, t), nz, i, l) * ut[l];
        eilc_small_mul(n, n, 1, SYS_A(sys, t), xi, xn);
        for (int i = 0; i < n; i++)
            for (int l = 0; l < nu; l++)
                xn[i] += EILC_AT(SYS_B(sys, t), n, i, l) * ut[l];
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
}

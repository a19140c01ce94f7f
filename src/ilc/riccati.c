/* Norm-optimal ILC update as LQ tracking: backward Riccati recursion + forward pass (riccati.h). */
#include "ilc/riccati.h"

#include <math.h>
#include <string.h>

#include "math/linalg.h"

enum { NPARTS = 18 };

/* The doubles of each array, in the order of the struct. */
static void part_sizes(long N, int n, int nu, int nz, size_t sizes[NPARTS])
{
    size_t sn = (size_t)n, su = (size_t)nu, sz = (size_t)nz, sN = (size_t)N;
    const size_t s[NPARTS] = {
        su * sn * sN, su * sN,              /* L, l */
        sn * sn,      sn * sn, sn,      sn, /* P, Pn, p, pn */
        sz * sn,      sz * su, sz,          /* UC, UD, Ue */
        sn * sn,      sn * su, su * su,     /* PA, PB, g */
        su * sn,      su,      sn * sn,     /* Lnum, rhs, tmp */
        sn,           sn,      su,          /* xi, xn, du */
    };
    memcpy(sizes, s, sizeof s);
}

size_t eilc_riccati_ws_bytes(long N, int n, int nu, int nz)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(N, n, nu, nz, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total;
}

eilc_status eilc_riccati_ws_alloc(eilc_riccati_ws *ws, long N, int n, int nu, int nz)
{
    memset(ws, 0, sizeof *ws);
    if (n > EILC_SMALL_MAX || nu > EILC_SMALL_MAX || nz > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    size_t sizes[NPARTS];
    part_sizes(N, n, nu, nz, sizes);
    double **const parts[NPARTS] = {&ws->L,    &ws->l,   &ws->P,   &ws->Pn, &ws->p,  &ws->pn,
                                    &ws->UC,   &ws->UD,  &ws->Ue,  &ws->PA, &ws->PB, &ws->g,
                                    &ws->Lnum, &ws->rhs, &ws->tmp, &ws->xi, &ws->xn, &ws->du};
    ws->block = eilc_alloc_parts(NPARTS, sizes, parts);
    if (!ws->block)
        return EILC_ERR_NOMEM;
    ws->N = N;
    ws->n = n;
    ws->nu = nu;
    ws->nz = nz;
    return EILC_OK;
}

void eilc_riccati_ws_free(eilc_riccati_ws *ws)
{
    eilc_free(ws->block);
    memset(ws, 0, sizeof *ws);
}

/* The body takes the dimensions as arguments and is inlined into the dispatcher below, so that
 * the common sizes (the joint's 4- and 8-state loops, scalar input and output) are unrolled. */
EILC_SMALL_INLINE eilc_status update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                     const double *e, const double *u, const double *Wu,
                                     double lambda, double *u_next, eilc_error *err, const int n,
                                     const int nu, const int nz)
{
    const long N = sys->N;
    const size_t snz = (size_t)nz * (size_t)nz;
    double *P = ws->P, *Pn = ws->Pn, *p = ws->p, *pn = ws->pn;
    double *UC = ws->UC, *UD = ws->UD, *Ue = ws->Ue, *PA = ws->PA, *PB = ws->PB, *g = ws->g;
    double *Lnum = ws->Lnum, *rhs = ws->rhs, *tmp = ws->tmp;

    /* P_N = 0, p_N = 0 */
    memset(Pn, 0, sizeof(double) * (size_t)n * (size_t)n);
    memset(pn, 0, sizeof(double) * (size_t)n);

    for (long t = N - 1; t >= 0; t--) {
        const double *A = sys->A + (size_t)t * sys->sA;
        const double *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *Ut = U ? U + (size_t)t * snz : NULL;
        const double *ut = u + (size_t)t * (size_t)nu;
        double *Lt = ws->L + (size_t)t * (size_t)nu * (size_t)n;
        double *lt = ws->l + (size_t)t * (size_t)nu;

        /* weighted output map: UC = U C, UD = U D, Ue = U e(t) */
        eilc_small_upper_mul(nz, n, Ut, C, UC);
        eilc_small_upper_mul(nz, 1, Ut, e + (size_t)t * (size_t)nz, Ue);
        if (D)
            eilc_small_upper_mul(nz, nu, Ut, D, UD);

        /* g = R + B'P B, R = (UD)'(UD) + Wu + lambda I */
        eilc_small_mul(n, n, nu, Pn, B, PB);
        eilc_small_mul_tn(nu, n, nu, B, PB, g);
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++) {
                double r = EILC_AT(Wu, nu, i, j) + (i == j ? lambda : 0.0);
                if (D)
                    for (int k = 0; k < nz; k++)
                        r += EILC_AT(UD, nz, k, i) * EILC_AT(UD, nz, k, j);
                EILC_AT(g, nu, i, j) += r;
            }
        eilc_small_symmetrize(nu, g);

        /* Lnum = B'P A + S', S' = (UD)'(UC); rhs = B'p + s, s = Wu u - (UD)'(Ue) */
        eilc_small_mul(n, n, n, Pn, A, PA);
        eilc_small_mul_tn(nu, n, n, B, PA, Lnum);
        for (int i = 0; i < nu; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(B, n, k, i) * pn[k];
            for (int k = 0; k < nu; k++)
                s += EILC_AT(Wu, nu, i, k) * ut[k];
            if (D) {
                for (int k = 0; k < nz; k++)
                    s -= EILC_AT(UD, nz, k, i) * Ue[k];
                for (int j = 0; j < n; j++)
                    for (int k = 0; k < nz; k++)
                        EILC_AT(Lnum, nu, i, j) += EILC_AT(UD, nz, k, i) * EILC_AT(UC, nz, k, j);
            }
            rhs[i] = s;
        }

        /* L = g^-1 Lnum, l = g^-1 rhs (Cholesky of g) */
        if (!eilc_all_finite(g, nu * nu))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "Riccati recursion: g = R + B'PB is not finite at t = %ld (P "
                                  "overflowed: an unstable model over a long trial?)",
                                  t);
        if (eilc_small_chol(nu, g) != EILC_OK)
            return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                  "Riccati recursion: g = R + B'PB is not positive definite at "
                                  "t = %ld (Wu + lambda must be > 0)",
                                  t);
        memcpy(Lt, Lnum, sizeof(double) * (size_t)nu * (size_t)n);
        eilc_small_chol_solve(nu, g, n, Lt);
        memcpy(lt, rhs, sizeof(double) * (size_t)nu);
        eilc_small_chol_solve(nu, g, 1, lt);

        /* P_t = (UC)'(UC) + A'P A - Lnum' L */
        eilc_small_mul_tn(n, n, n, A, PA, P);
        eilc_small_mul_tn(n, nz, n, UC, UC, tmp);
        for (int i = 0; i < n * n; i++)
            P[i] += tmp[i];
        eilc_small_mul_tn(n, nu, n, Lnum, Lt, tmp);
        for (int i = 0; i < n * n; i++)
            P[i] -= tmp[i];
        eilc_small_symmetrize(n, P);

        /* p_t = -(UC)'(Ue) + A'p - Lnum' l */
        for (int i = 0; i < n; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, k, i) * pn[k];
            for (int k = 0; k < nz; k++)
                s -= EILC_AT(UC, nz, k, i) * Ue[k];
            for (int k = 0; k < nu; k++)
                s -= EILC_AT(Lnum, nu, k, i) * lt[k];
            p[i] = s;
        }
        /* the recursion must stay finite (it grows like the system over the trial: an unstable
         * model over a long trial overflows) */
        if (!eilc_all_finite(P, n * n) || !eilc_all_finite(p, n) || !eilc_all_finite(Lt, nu * n) ||
            !eilc_all_finite(lt, nu))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "Riccati recursion: P_t is not finite at t = %ld (it grows with "
                                  "the lifted system over the trial: an unstable model over a "
                                  "long trial?)",
                                  t);

        /* swap P_{t+1} <- P_t */
        double *sw = Pn;
        Pn = P;
        P = sw;
        sw = pn;
        pn = p;
        p = sw;
    }

    /* forward pass: du(t) = -L_t xi(t) - l_t, xi(t+1) = A xi + B du */
    double *xi = ws->xi, *xn = ws->xn, *du = ws->du;
    memset(xi, 0, sizeof(double) * (size_t)n);
    for (long t = 0; t < N; t++) {
        const double *A = sys->A + (size_t)t * sys->sA;
        const double *B = sys->B + (size_t)t * sys->sB;
        const double *Lt = ws->L + (size_t)t * (size_t)nu * (size_t)n;
        const double *lt = ws->l + (size_t)t * (size_t)nu;
        for (int i = 0; i < nu; i++) {
            double s = -lt[i];
            for (int k = 0; k < n; k++)
                s -= EILC_AT(Lt, nu, i, k) * xi[k];
            du[i] = s;
            u_next[(size_t)t * (size_t)nu + (size_t)i] = u[(size_t)t * (size_t)nu + (size_t)i] + s;
        }
        eilc_small_mul(n, n, 1, A, xi, xn);
        for (int i = 0; i < n; i++)
            for (int k = 0; k < nu; k++)
                xn[i] += EILC_AT(B, n, i, k) * du[k];
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
    for (long i = 0; i < N * nu; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the Riccati update produced a non-finite u(%ld)", i);
    return EILC_OK;
}

eilc_status eilc_riccati_update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                const double *e, const double *u, const double *Wu, double lambda,
                                double *u_next, eilc_error *err)
{
    if (sys->nu == 1 && sys->nz == 1 && sys->n == 4)
        return update(ws, sys, U, e, u, Wu, lambda, u_next, err, 4, 1, 1);
    if (sys->nu == 1 && sys->nz == 1 && sys->n == 8)
        return update(ws, sys, U, e, u, Wu, lambda, u_next, err, 8, 1, 1);
    return update(ws, sys, U, e, u, Wu, lambda, u_next, err, sys->n, sys->nu, sys->nz);
}

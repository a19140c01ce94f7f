/* The Rauch–Tung–Striebel smoother (rts.h): the history a filter records during a trial and
 * the backward pass over it. */
#include "estimators/rts.h"

#include <string.h>

#include "math/linalg.h"

const char *const eilc_smoother_names[EILC_SMOOTHER_COUNT] = {"none", "rts"};

const char *eilc_smoother_name(eilc_smoother s)
{
    return (unsigned)s < EILC_SMOOTHER_COUNT ? eilc_smoother_names[s] : "unknown";
}

enum { NPARTS = 9 };

/* x | P | xp | Pp | F (N samples each) | L | M | D | dx */
static void part_sizes(int nx, long N, size_t sizes[NPARTS])
{
    const size_t n = (size_t)nx, n2 = n * n, t = (size_t)N;
    const size_t s[NPARTS] = {t * n, t * n2, t * n, t * n2, t * n2, n2, n2, n2, n};
    memcpy(sizes, s, sizeof s);
}

size_t eilc_rts_bytes(int nx, long N)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(nx, N, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total;
}

eilc_status eilc_rts_alloc(eilc_rts *r, int nx, long N)
{
    memset(r, 0, sizeof *r);
    r->nx = nx;
    r->N = N;
    size_t sizes[NPARTS];
    part_sizes(nx, N, sizes);
    double **const parts[NPARTS] = {&r->x, &r->P, &r->xp, &r->Pp, &r->F,
                                    &r->L, &r->M, &r->D,  &r->dx};
    r->block = eilc_alloc_parts(NPARTS, sizes, parts);
    return r->block ? EILC_OK : EILC_ERR_NOMEM;
}

void eilc_rts_free(eilc_rts *r)
{
    eilc_free(r->block);
    memset(r, 0, sizeof *r);
}

void eilc_rts_filtered(eilc_rts *r, long t, const double *x, const double *P)
{
    if (t < 0 || t >= r->N)
        return;
    const size_t n = (size_t)r->nx;
    memcpy(r->x + (size_t)t * n, x, sizeof(double) * n);
    memcpy(r->P + (size_t)t * n * n, P, sizeof(double) * n * n);
}

void eilc_rts_predicted(eilc_rts *r, long t, const double *F, const double *x, const double *P)
{
    if (t < 0 || t >= r->N)
        return;
    const size_t n = (size_t)r->nx;
    memcpy(r->F + (size_t)t * n * n, F, sizeof(double) * n * n);
    memcpy(r->xp + (size_t)t * n, x, sizeof(double) * n);
    memcpy(r->Pp + (size_t)t * n * n, P, sizeof(double) * n * n);
}

/* Solve (L L') X = B in place (B: n x n, packed) with L from eilc_small_chol and rd the
 * reciprocals of its diagonal: multiplications instead of divisions (their latency dominated
 * the backward pass). */
EILC_SMALL_INLINE void chol_rd_solve(const int n, const double *L, const double *rd, double *B)
{
    for (int c = 0; c < n; c++) {
        double *b = B + (size_t)c * (size_t)n;
        for (int i = 0; i < n; i++) { /* L y = b */
            double s = b[i];
            for (int k = 0; k < i; k++)
                s -= EILC_AT(L, n, i, k) * b[k];
            b[i] = s * rd[i];
        }
        for (int i = n - 1; i >= 0; i--) { /* L' x = y */
            double s = b[i];
            for (int k = i + 1; k < n; k++)
                s -= EILC_AT(L, n, k, i) * b[k];
            b[i] = s * rd[i];
        }
    }
}

/* One backward step at t (rts.h), the dimension an argument so that nx = 4 is unrolled. */
EILC_SMALL_INLINE eilc_status step(eilc_rts *r, long t, const int nx)
{
    const size_t n = (size_t)nx, n2 = n * n;
    double *L = r->L, *M = r->M, *D = r->D, *dx = r->dx;
    double *xs = r->x + (size_t)t * n, *Ps = r->P + (size_t)t * n2;
    const double *xs1 = xs + n, *Ps1 = Ps + n2; /* x_hat(t+1|N-1), P(t+1|N-1) */
    const double *xp = r->xp + (size_t)t * n, *Pp = r->Pp + (size_t)t * n2;
    const double *F = r->F + (size_t)t * n2;

    /* C(t)' = P(t+1|t)^-1 F(t) P(t|t): factor P(t+1|t) = L L', solve L L' X = F P(t|t) */
    memcpy(L, Pp, sizeof(double) * n2);
    if (eilc_small_chol(nx, L) != EILC_OK)
        return EILC_STATUS_NOT_PD;
    for (int i = 0; i < nx; i++) /* dx: the reciprocals of L's diagonal, for now */
        dx[i] = 1.0 / EILC_AT(L, nx, i, i);
    eilc_small_mul(nx, nx, nx, F, Ps, M);
    chol_rd_solve(nx, L, dx, M); /* M = C(t)' */

    /* x_hat(t|N-1) = x_hat(t|t) + C (x_hat(t+1|N-1) - x_hat(t+1|t)) */
    for (int i = 0; i < nx; i++)
        dx[i] = xs1[i] - xp[i];
    for (int i = 0; i < nx; i++) {
        double s = 0.0;
        for (int k = 0; k < nx; k++)
            s += EILC_AT(M, nx, k, i) * dx[k];
        xs[i] += s;
    }

    /* P(t|N-1) = P(t|t) + C (P(t+1|N-1) - P(t+1|t)) C' */
    for (size_t i = 0; i < n2; i++)
        D[i] = Ps1[i] - Pp[i];
    eilc_small_mul(nx, nx, nx, D, M, L); /* L = D C' */
    for (int j = 0; j < nx; j++) /* the lower triangle of C D C', mirrored: exactly symmetric */
        for (int i = j; i < nx; i++) {
            double s = 0.0;
            for (int k = 0; k < nx; k++)
                s += EILC_AT(M, nx, k, i) * EILC_AT(L, nx, k, j); /* (C D C')(i, j) */
            const double p = 0.5 * (EILC_AT(Ps, nx, i, j) + EILC_AT(Ps, nx, j, i)) + s;
            EILC_AT(Ps, nx, i, j) = p;
            EILC_AT(Ps, nx, j, i) = p;
        }
    if (!eilc_all_finite(xs, nx) || !eilc_all_finite(Ps, nx * nx))
        return EILC_STATUS_NONFINITE;
    return EILC_OK;
}

eilc_status eilc_rts_smooth(eilc_rts *r, long N, long *t_fail)
{
    if (N > r->N)
        N = r->N;
    for (long t = N - 2; t >= 0; t--) {
        eilc_status st = r->nx == 4 ? step(r, t, 4) : step(r, t, r->nx);
        if (st != EILC_OK) {
            *t_fail = t;
            return st;
        }
    }
    return EILC_OK;
}

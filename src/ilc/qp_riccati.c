/* The constrained ILC update with Riccati Newton steps (qp_riccati.h). */
#include "ilc/qp_riccati.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "math/linalg.h"

enum { NPARTS = 8 };

/* Scratch of one stage: Abar, PA, P products (nx^2 each), Bbar, PB, S, Lnum (nx nu), M, MC,
 * MD, R, g (small). */
static size_t tmp_size(int n, int nu, int nz)
{
    const size_t nx = (size_t)n + (size_t)nu, su = (size_t)nu, sz = (size_t)nz;
    return 6 * nx * nx + 4 * nx * su + sz * sz + sz * nx + sz * su + 2 * su * su + 4 * nx;
}

static void part_sizes(long N, int n, int nu, int nz, size_t s[NPARTS])
{
    const size_t nx = (size_t)n + (size_t)nu, su = (size_t)nu, sN = (size_t)N;
    const size_t v[NPARTS] = {sN * su * nx, sN * su * su, sN * su, nx * nx, nx * nx, nx, nx,
                              tmp_size(n, nu, nz)};
    memcpy(s, v, sizeof v);
}

size_t eilc_qp_riccati_ws_bytes(long N, int n, int nu, int nz)
{
    size_t s[NPARTS], total = eilc_qp_ipm_doubles(N, n, nu, nz);
    part_sizes(N, n, nu, nz, s);
    for (int i = 0; i < NPARTS; i++)
        total += s[i];
    return sizeof(double) * total;
}

eilc_status eilc_qp_riccati_ws_alloc(eilc_qp_riccati_ws *ws, long N, int n, int nu, int nz)
{
    memset(ws, 0, sizeof *ws);
    if (n + nu > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    eilc_status st = eilc_qp_ipm_alloc(&ws->ipm, N, n, nu, nz);
    if (st != EILC_OK)
        return st;
    size_t s[NPARTS];
    part_sizes(N, n, nu, nz, s);
    double **const parts[NPARTS] = {&ws->L, &ws->G, &ws->l, &ws->P, &ws->Pn, &ws->p, &ws->pn,
                                    &ws->tmp};
    ws->block = eilc_alloc_parts(NPARTS, s, parts);
    if (!ws->block) {
        eilc_qp_ipm_free(&ws->ipm);
        return EILC_ERR_NOMEM;
    }
    ws->N = N;
    ws->n = n;
    ws->nu = nu;
    ws->nz = nz;
    return EILC_OK;
}

void eilc_qp_riccati_ws_free(eilc_qp_riccati_ws *ws)
{
    eilc_qp_ipm_free(&ws->ipm);
    eilc_free(ws->block);
    memset(ws, 0, sizeof *ws);
}

/* ------------------------------------------------------------------------------------------ */
/* Factor: the backward recursion of P with the stage costs of the Newton system               */

EILC_SMALL_INLINE eilc_status factor_body(eilc_qp_riccati_ws *ws, const eilc_qp_problem *qp,
                                          const double *sig_u, const double *sig_du,
                                          const double *sig_z, eilc_error *err, const int n,
                                          const int nu, const int nz, const int nx)
{
    /* With P = [Pxx Pxw; Pwx Pww] (blocks n, nu) and Abar = [A 0; 0 0], Bbar = [B; I], the
     * products of qp_riccati.h need only the blocks:
     *   K = Pxx B + Pxw,  g = R + B'K + Pwx B + Pww,
     *   Lnum = [K'A + D'MC,  -diag(Sigma_du)],
     *   P+ = [C'MC + A'Pxx A, 0; 0, diag(Sigma_du)] - Lnum'L
     * (without a rate bound, nx = n: the w blocks vanish). */
    const eilc_ltv *sys = qp->sys;
    const long N = sys->N;
    const size_t snz = (size_t)nz * (size_t)nz;
    const bool aug = nx > n;
    double *P = ws->P, *Pn = ws->Pn;
    double *restrict PA = ws->tmp, *restrict K = PA + n * n, *restrict Lnum = K + n * nu;
    double *restrict M = Lnum + nu * nx, *restrict MC = M + nz * nz, *restrict MD = MC + nz * n;
    double *restrict g = MD + nz * nu;

    memset(Pn, 0, sizeof(double) * (size_t)(nx * nx));
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = N - 1; t >= 0; t--) {
        const double *restrict A = eilc_ltv_A(sys, t, &Ab);
        const double *restrict B = sys->B + (size_t)t * sys->sB;
        const double *restrict C = sys->C + (size_t)t * sys->sC;
        const double *restrict D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *restrict Ut = qp->U ? qp->U + (size_t)t * snz : NULL;
        const double *restrict Pp = Pn;
        double *restrict Pt = P;

        /* M = W(t) + diag(Sigma_z(t)), W = U'U; MC = M C, MD = M D */
        for (int j = 0; j < nz; j++)
            for (int i = 0; i < nz; i++) {
                double s = 0.0;
                if (Ut) {
                    for (int k = 0; k <= (i < j ? i : j); k++)
                        s += EILC_AT(Ut, nz, k, i) * EILC_AT(Ut, nz, k, j);
                } else {
                    s = i == j ? 1.0 : 0.0;
                }
                if (sig_z && i == j)
                    s += sig_z[t * nz + i];
                EILC_AT(M, nz, i, j) = s;
            }
        eilc_small_mul(nz, nz, n, M, C, MC);
        if (D)
            eilc_small_mul(nz, nz, nu, M, D, MD);

        /* K = Pxx B + Pxw */
        for (int l = 0; l < nu; l++)
            for (int i = 0; i < n; i++) {
                double s = aug ? EILC_AT(Pp, nx, i, n + l) : 0.0;
                for (int k = 0; k < n; k++)
                    s += EILC_AT(Pp, nx, i, k) * EILC_AT(B, n, k, l);
                EILC_AT(K, n, i, l) = s;
            }
        /* g = Wu + lambda I + diag(Sigma_u + Sigma_du) + D'MD + B'K + Pwx B + Pww */
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++) {
                double r = EILC_AT(qp->Wu, nu, i, j);
                for (int k = 0; k < n; k++)
                    r += EILC_AT(B, n, k, i) * EILC_AT(K, n, k, j);
                if (aug) {
                    r += EILC_AT(Pp, nx, n + i, n + j);
                    for (int k = 0; k < n; k++)
                        r += EILC_AT(Pp, nx, n + i, k) * EILC_AT(B, n, k, j);
                }
                if (D)
                    for (int k = 0; k < nz; k++)
                        r += EILC_AT(D, nz, k, i) * EILC_AT(MD, nz, k, j);
                if (i == j)
                    r += qp->lambda + (sig_u ? sig_u[t * nu + i] : 0.0) +
                         (sig_du ? sig_du[t * nu + i] : 0.0);
                EILC_AT(g, nu, i, j) = r;
            }
        eilc_small_symmetrize(nu, g);

        /* Lnum = [K'A + D'MC, -diag(Sigma_du)] */
        for (int j = 0; j < n; j++)
            for (int l = 0; l < nu; l++) {
                double s = 0.0;
                for (int k = 0; k < n; k++)
                    s += EILC_AT(K, n, k, l) * EILC_AT(A, n, k, j);
                if (D)
                    for (int k = 0; k < nz; k++)
                        s += EILC_AT(D, nz, k, l) * EILC_AT(MC, nz, k, j);
                EILC_AT(Lnum, nu, l, j) = s;
            }
        if (aug)
            for (int j = 0; j < nu; j++)
                for (int l = 0; l < nu; l++)
                    EILC_AT(Lnum, nu, l, n + j) = l == j && sig_du ? -sig_du[t * nu + l] : 0.0;

        /* L = g^-1 Lnum by Cholesky (g kept factored for the solves) */
        double *restrict Gt = ws->G + (size_t)t * (size_t)(nu * nu);
        double *restrict Lt = ws->L + (size_t)t * (size_t)(nu * nx);
        if (!eilc_all_finite(g, nu * nu))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "constrained update, Riccati recursion: g is not finite at t = "
                                  "%ld (P overflowed: an unstable model over a long trial?)",
                                  t);
        memcpy(Gt, g, sizeof(double) * (size_t)(nu * nu));
        if (eilc_small_chol(nu, Gt) != EILC_OK)
            return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                  "constrained update, Riccati recursion: g = R + B'PB is not "
                                  "positive definite at t = %ld (Wu + lambda must be > 0)",
                                  t);
        memcpy(Lt, Lnum, sizeof(double) * (size_t)(nu * nx));
        eilc_small_chol_solve(nu, Gt, nx, Lt);

        /* P+ = [C'MC + A'Pxx A, 0; 0, diag(Sigma_du)] - Lnum'L (upper triangle, mirrored) */
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double s = 0.0;
                for (int k = 0; k < n; k++)
                    s += EILC_AT(Pp, nx, i, k) * EILC_AT(A, n, k, j);
                EILC_AT(PA, n, i, j) = s;
            }
        for (int j = 0; j < nx; j++)
            for (int i = 0; i <= j; i++) {
                double s = 0.0;
                if (j < n) {
                    for (int k = 0; k < n; k++)
                        s += EILC_AT(A, n, k, i) * EILC_AT(PA, n, k, j);
                    for (int k = 0; k < nz; k++)
                        s += EILC_AT(C, nz, k, i) * EILC_AT(MC, nz, k, j);
                } else if (i == j && sig_du) {
                    s = sig_du[t * nu + (j - n)];
                }
                for (int l = 0; l < nu; l++)
                    s -= EILC_AT(Lnum, nu, l, i) * EILC_AT(Lt, nu, l, j);
                EILC_AT(Pt, nx, i, j) = s;
                EILC_AT(Pt, nx, j, i) = s;
            }
        if (!eilc_all_finite(P, nx * nx) || !eilc_all_finite(Lt, nu * nx))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "constrained update, Riccati recursion: P_t is not finite at t "
                                  "= %ld (an unstable model over a long trial?)",
                                  t);
        double *sw = Pn;
        Pn = P;
        P = sw;
    }
    return EILC_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Solve: the affine term backwards, then the forward pass                                     */

EILC_SMALL_INLINE void solve_body(eilc_qp_riccati_ws *ws, const eilc_qp_problem *qp,
                                  const double *a, const double *b, double *dv, double *dz,
                                  const int n, const int nu, const int nz, const int nx)
{
    const eilc_ltv *sys = qp->sys;
    const long N = sys->N;
    double *p = ws->p, *pn = ws->pn, rhs[EILC_SMALL_MAX], x[EILC_SMALL_MAX], xn[EILC_SMALL_MAX];
    memset(pn, 0, sizeof(double) * (size_t)nx);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = N - 1; t >= 0; t--) {
        const double *restrict A = eilc_ltv_A(sys, t, &Ab);
        const double *restrict B = sys->B + (size_t)t * sys->sB;
        const double *restrict C = sys->C + (size_t)t * sys->sC;
        const double *restrict D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *restrict at = a + t * nz, *restrict bt = b + t * nu;
        const double *restrict Gt = ws->G + (size_t)t * (size_t)(nu * nu);
        const double *restrict Lt = ws->L + (size_t)t * (size_t)(nu * nx);
        double *restrict lt = ws->l + (size_t)t * (size_t)nu;
        const double *restrict pp = pn;
        double *restrict pt = p;
        /* rhs = Bbar'p + s, s = D'a + b; l = g^-1 rhs */
        for (int j = 0; j < nu; j++) {
            double s = bt[j] + (nx > n ? pp[n + j] : 0.0);
            for (int k = 0; k < n; k++)
                s += EILC_AT(B, n, k, j) * pp[k];
            if (D)
                for (int k = 0; k < nz; k++)
                    s += EILC_AT(D, nz, k, j) * at[k];
            rhs[j] = s;
            lt[j] = s;
        }
        eilc_small_chol_solve(nu, Gt, 1, lt);
        /* p_t = q + Abar'p - L'rhs, q = [C'a; 0] */
        for (int i = 0; i < nx; i++) {
            double s = 0.0;
            if (i < n) {
                for (int k = 0; k < n; k++)
                    s += EILC_AT(A, n, k, i) * pp[k];
                for (int k = 0; k < nz; k++)
                    s += EILC_AT(C, nz, k, i) * at[k];
            }
            for (int j = 0; j < nu; j++)
                s -= EILC_AT(Lt, nu, j, i) * rhs[j];
            pt[i] = s;
        }
        double *sw = pn;
        pn = p;
        p = sw;
    }
    /* forward: v = -L x - l, dz = C xi + D v, xi+ = A xi + B v, w+ = v */
    memset(x, 0, sizeof(double) * (size_t)nx);
    for (long t = 0; t < N; t++) {
        const double *restrict A = eilc_ltv_A(sys, t, &Ab);
        const double *restrict B = sys->B + (size_t)t * sys->sB;
        const double *restrict C = sys->C + (size_t)t * sys->sC;
        const double *restrict D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *restrict Lt = ws->L + (size_t)t * (size_t)(nu * nx);
        const double *restrict lt = ws->l + (size_t)t * (size_t)nu;
        double *restrict vt = dv + t * nu, *restrict zt = dz + t * nz;
        for (int j = 0; j < nu; j++) {
            double s = -lt[j];
            for (int k = 0; k < nx; k++)
                s -= EILC_AT(Lt, nu, j, k) * x[k];
            vt[j] = s;
        }
        for (int i = 0; i < nz; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(C, nz, i, k) * x[k];
            if (D)
                for (int j = 0; j < nu; j++)
                    s += EILC_AT(D, nz, i, j) * vt[j];
            zt[i] = s;
        }
        for (int i = 0; i < n; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, i, k) * x[k];
            for (int j = 0; j < nu; j++)
                s += EILC_AT(B, n, i, j) * vt[j];
            xn[i] = s;
        }
        for (int j = n; j < nx; j++)
            xn[j] = vt[j - n];
        memcpy(x, xn, sizeof(double) * (size_t)nx);
    }
}

/* z = T v and g = T'a by the system's recursions (lifted.h, qp_ipm.h) */
EILC_SMALL_INLINE void forward_body(const eilc_ltv *sys, const double *v, double *z, const int n,
                                    const int nu, const int nz)
{
    double x[EILC_SMALL_MAX], xn[EILC_SMALL_MAX];
    memset(x, 0, sizeof(double) * (size_t)n);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < sys->N; t++) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *vt = v + t * nu;
        double *zt = z + t * nz;
        for (int i = 0; i < nz; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(C, nz, i, k) * x[k];
            if (sys->D)
                for (int j = 0; j < nu; j++)
                    s += EILC_AT(sys->D + (size_t)t * sys->sD, nz, i, j) * vt[j];
            zt[i] = s;
        }
        for (int i = 0; i < n; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, i, k) * x[k];
            for (int j = 0; j < nu; j++)
                s += EILC_AT(B, n, i, j) * vt[j];
            xn[i] = s;
        }
        memcpy(x, xn, sizeof(double) * (size_t)n);
    }
}

EILC_SMALL_INLINE void adjoint_body(const eilc_ltv *sys, const double *a, double *g, const int n,
                                    const int nu, const int nz)
{
    double lam[EILC_SMALL_MAX], ln[EILC_SMALL_MAX];
    memset(ln, 0, sizeof(double) * (size_t)n);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *at = a + t * nz;
        double *gt = g + t * nu;
        for (int j = 0; j < nu; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(B, n, k, j) * ln[k];
            if (sys->D)
                for (int i = 0; i < nz; i++)
                    s += EILC_AT(sys->D + (size_t)t * sys->sD, nz, i, j) * at[i];
            gt[j] = s;
        }
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, k, j) * ln[k];
            for (int i = 0; i < nz; i++)
                s += EILC_AT(C, nz, i, j) * at[i];
            lam[j] = s;
        }
        memcpy(ln, lam, sizeof(double) * (size_t)n);
    }
}

/* The joint's 4-state loop (scalar input and output) is unrolled; anything else is general. */
#define JOINT(sys) ((sys)->n == 4 && (sys)->nu == 1 && (sys)->nz == 1)

static eilc_status op_factor(void *ctx, const eilc_qp_problem *qp, const double *sig_u,
                             const double *sig_du, const double *sig_z, eilc_error *err)
{
    eilc_qp_riccati_ws *ws = ctx;
    const eilc_ltv *s = qp->sys;
    ws->nx = s->n + (sig_du ? s->nu : 0);
    if (JOINT(s))
        return sig_du ? factor_body(ws, qp, sig_u, sig_du, sig_z, err, 4, 1, 1, 5)
                      : factor_body(ws, qp, sig_u, sig_du, sig_z, err, 4, 1, 1, 4);
    return factor_body(ws, qp, sig_u, sig_du, sig_z, err, s->n, s->nu, s->nz, ws->nx);
}

static eilc_status op_solve(void *ctx, const eilc_qp_problem *qp, const double *a,
                            const double *b, double *dv, double *dz, eilc_error *err)
{
    eilc_qp_riccati_ws *ws = ctx;
    const eilc_ltv *s = qp->sys;
    if (JOINT(s)) {
        if (ws->nx == 5)
            solve_body(ws, qp, a, b, dv, dz, 4, 1, 1, 5);
        else
            solve_body(ws, qp, a, b, dv, dz, 4, 1, 1, 4);
    } else {
        solve_body(ws, qp, a, b, dv, dz, s->n, s->nu, s->nz, ws->nx);
    }
    for (long i = 0; i < s->N * s->nu; i++)
        if (!isfinite(dv[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "constrained update, Riccati solve: a non-finite step at t = %ld",
                                  i / s->nu);
    return EILC_OK;
}

static void op_forward(void *ctx, const eilc_qp_problem *qp, const double *v, double *z)
{
    (void)ctx;
    const eilc_ltv *s = qp->sys;
    if (JOINT(s))
        forward_body(s, v, z, 4, 1, 1);
    else
        forward_body(s, v, z, s->n, s->nu, s->nz);
}

static void op_adjoint(void *ctx, const eilc_qp_problem *qp, const double *a, double *g)
{
    (void)ctx;
    const eilc_ltv *s = qp->sys;
    if (JOINT(s))
        adjoint_body(s, a, g, 4, 1, 1);
    else
        adjoint_body(s, a, g, s->n, s->nu, s->nz);
}

static const eilc_qp_ops riccati_ops = {op_factor, op_solve, op_forward, op_adjoint};

eilc_status eilc_qp_riccati_solve(eilc_qp_riccati_ws *ws, const eilc_qp_problem *qp,
                                  const eilc_qp_settings *set, double *u_next,
                                  eilc_qp_info *info, eilc_error *err)
{
    return eilc_qp_ipm_solve(&ws->ipm, &riccati_ops, ws, qp, set, u_next, info, err);
}

/* The constrained ILC update on the dense lifted matrices (qp_lifted.h). */
#include "ilc/qp_lifted.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

#include "math/linalg.h"

enum { NPARTS = 6 };

static void part_sizes(long N, int n, int nu, int nz, size_t s[NPARTS])
{
    const size_t Nu = (size_t)N * (size_t)nu, Nz = (size_t)N * (size_t)nz;
    const eilc_ltv shape = {.N = N, .n = n, .nu = nu, .nz = nz};
    const size_t v[NPARTS] = {Nu * Nz, Nu * Nz, Nu * Nu, Nu, Nz, eilc_lifted_work_size(&shape)};
    memcpy(s, v, sizeof v);
}

size_t eilc_qp_lifted_ws_bytes(long N, int n, int nu, int nz)
{
    size_t s[NPARTS], total = eilc_qp_ipm_doubles(N, n, nu, nz);
    part_sizes(N, n, nu, nz, s);
    for (int i = 0; i < NPARTS; i++)
        total += s[i];
    return sizeof(double) * total;
}

eilc_status eilc_qp_lifted_ws_alloc(eilc_qp_lifted_ws *ws, long N, int n, int nu, int nz)
{
    memset(ws, 0, sizeof *ws);
    eilc_status st = eilc_qp_ipm_alloc(&ws->ipm, N, n, nu, nz);
    if (st != EILC_OK)
        return st;
    size_t s[NPARTS];
    part_sizes(N, n, nu, nz, s);
    double **const parts[NPARTS] = {&ws->Mt, &ws->X, &ws->H, &ws->rhs, &ws->zt, &ws->work};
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

void eilc_qp_lifted_ws_free(eilc_qp_lifted_ws *ws)
{
    eilc_qp_ipm_free(&ws->ipm);
    eilc_free(ws->block);
    memset(ws, 0, sizeof *ws);
}

/* The horizon of the call (the leading blocks of the T built: the diagnosis shortens it). */
static int rows_u(const eilc_qp_problem *qp)
{
    return (int)(qp->sys->N * qp->sys->nu);
}

static int rows_z(const eilc_qp_problem *qp)
{
    return (int)(qp->sys->N * qp->sys->nz);
}

static eilc_status op_factor(void *ctx, const eilc_qp_problem *qp, const double *sig_u,
                             const double *sig_du, const double *sig_z, eilc_error *err)
{
    eilc_qp_lifted_ws *ws = ctx;
    const int nu = qp->sys->nu, nz = qp->sys->nz, m = rows_u(qp), k = rows_z(qp);
    const int ld = (int)(ws->Nb * nu);
    const long N = qp->sys->N;
    const size_t snz = (size_t)nz * (size_t)nz;
    double M[EILC_SMALL_MAX * EILC_SMALL_MAX];
    ws->sig_u = sig_u;
    ws->sig_du = sig_du;
    ws->sig_z = sig_z;
    /* X = (V T)' = T'V' block column by block column, M(t) = W(t) + diag(Sigma_z) = V'V */
    for (long t = 0; t < N; t++) {
        const double *Ut = qp->U ? qp->U + (size_t)t * snz : NULL;
        for (int j = 0; j < nz; j++)
            for (int i = 0; i < nz; i++) {
                double s = 0.0;
                if (Ut)
                    for (int q = 0; q <= (i < j ? i : j); q++)
                        s += EILC_AT(Ut, nz, q, i) * EILC_AT(Ut, nz, q, j);
                else
                    s = i == j ? 1.0 : 0.0;
                if (sig_z && i == j)
                    s += sig_z[t * nz + i];
                EILC_AT(M, nz, i, j) = s;
            }
        if (eilc_small_chol(nz, M) != EILC_OK) /* M = L L', V = L' */
            return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                  "constrained update (lifted): W(t) + Sigma_z is not positive "
                                  "definite at t = %ld",
                                  t);
        for (int i = 0; i < nz; i++) {
            double *xc = ws->X + (size_t)(t * nz + i) * (size_t)ld;
            for (int r = 0; r < m; r++) {
                double s = 0.0;
                for (int q = i; q < nz; q++) /* V(i, q) = L(q, i) */
                    s += EILC_AT(M, nz, q, i) * ws->Mt[(size_t)(t * nz + q) * (size_t)ld + (size_t)r];
                xc[r] = s;
            }
        }
    }
    /* Hs = X X' + blockdiag(Wu) + lambda I + diag(Sigma_u) + D'diag(Sigma_du) D (upper) */
    cblas_dsyrk(CblasColMajor, CblasUpper, CblasNoTrans, m, k, 1.0, ws->X, ld, 0.0, ws->H, ld);
    for (int b = 0; b < m; b += nu)
        for (int j = 0; j < nu; j++)
            for (int i = 0; i <= j; i++)
                EILC_AT(ws->H, ld, b + i, b + j) += EILC_AT(qp->Wu, nu, i, j);
    for (int i = 0; i < m; i++) {
        EILC_AT(ws->H, ld, i, i) += qp->lambda + (sig_u ? sig_u[i] : 0.0);
        if (sig_du && i >= nu) { /* row (t, l): (du(t) - du(t-1)) */
            const double s = sig_du[i];
            EILC_AT(ws->H, ld, i, i) += s;
            EILC_AT(ws->H, ld, i - nu, i - nu) += s;
            EILC_AT(ws->H, ld, i - nu, i) -= s;
        }
    }
    int pivot = 0;
    eilc_status st = eilc_dpotrf('U', m, ws->H, ld, &pivot);
    if (st == EILC_STATUS_NOT_PD)
        return eilc_error_set(err, st,
                              "constrained update (lifted): the Newton matrix is not positive "
                              "definite (dpotrf: leading minor %d)",
                              pivot);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrf rejected its arguments (n = %d)", m);
    return EILC_OK;
}

static eilc_status op_solve(void *ctx, const eilc_qp_problem *qp, const double *a,
                            const double *b, double *dv, double *dz, eilc_error *err)
{
    eilc_qp_lifted_ws *ws = ctx;
    const int m = rows_u(qp), k = rows_z(qp), ld = (int)(ws->Nb * qp->sys->nu);
    /* dv = -Hs^-1 (T'a + b), T' = Mt */
    for (int i = 0; i < m; i++)
        dv[i] = -b[i];
    cblas_dgemv(CblasColMajor, CblasNoTrans, m, k, -1.0, ws->Mt, ld, a, 1, 1.0, dv, 1);
    eilc_status st = eilc_dpotrs('U', m, 1, ws->H, ld, dv, m);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrs rejected its arguments (n = %d)", m);
    /* one step of iterative refinement: rhs = Hs dv + T'a + b from the terms of Hs,
     *   Hs dv = T'(M (T dv)) + Wu dv + (lambda + Sigma_u) dv + D'Sigma_du D dv,
     * then dv -= Hs^-1 rhs */
    const int nu = qp->sys->nu, nz = qp->sys->nz;
    const size_t snz = (size_t)nz * (size_t)nz;
    cblas_dgemv(CblasColMajor, CblasTrans, m, k, 1.0, ws->Mt, ld, dv, 1, 0.0, ws->zt, 1);
    for (long t = 0; t < qp->sys->N; t++) {
        double x[EILC_SMALL_MAX], *zt = ws->zt + t * nz;
        memcpy(x, zt, sizeof(double) * (size_t)nz);
        const double *Ut = qp->U ? qp->U + (size_t)t * snz : NULL;
        double ux[EILC_SMALL_MAX];
        eilc_small_upper_mul(nz, 1, Ut, x, ux);
        for (int j = 0; j < nz; j++) { /* (U'U + diag Sigma_z) x */
            double s = ws->sig_z ? ws->sig_z[t * nz + j] * x[j] : 0.0;
            if (Ut)
                for (int q = 0; q <= j; q++)
                    s += EILC_AT(Ut, nz, q, j) * ux[q];
            else
                s += x[j];
            zt[j] = s + a[t * nz + j];
        }
    }
    cblas_dgemv(CblasColMajor, CblasNoTrans, m, k, 1.0, ws->Mt, ld, ws->zt, 1, 0.0, ws->rhs, 1);
    for (int i = 0; i < m; i++) {
        const int t = i / nu, l = i % nu;
        double s = b[i] + (qp->lambda + (ws->sig_u ? ws->sig_u[i] : 0.0)) * dv[i];
        for (int q = 0; q < nu; q++)
            s += EILC_AT(qp->Wu, nu, l, q) * dv[t * nu + q];
        if (ws->sig_du) { /* rows (t, l): dv(t) - dv(t-1), for t >= 1 */
            if (i >= nu)
                s += ws->sig_du[i] * (dv[i] - dv[i - nu]);
            if (i + nu < m)
                s -= ws->sig_du[i + nu] * (dv[i + nu] - dv[i]);
        }
        ws->rhs[i] += s;
    }
    st = eilc_dpotrs('U', m, 1, ws->H, ld, ws->rhs, m);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrs rejected its arguments (n = %d)", m);
    for (int i = 0; i < m; i++)
        dv[i] -= ws->rhs[i];
    cblas_dgemv(CblasColMajor, CblasTrans, m, k, 1.0, ws->Mt, ld, dv, 1, 0.0, dz, 1);
    for (int i = 0; i < m; i++)
        if (!isfinite(dv[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "constrained update (lifted): a non-finite step at t = %d",
                                  i / qp->sys->nu);
    return EILC_OK;
}

static void op_forward(void *ctx, const eilc_qp_problem *qp, const double *v, double *z)
{
    eilc_qp_lifted_ws *ws = ctx;
    const int ld = (int)(ws->Nb * qp->sys->nu);
    cblas_dgemv(CblasColMajor, CblasTrans, rows_u(qp), rows_z(qp), 1.0, ws->Mt, ld, v, 1, 0.0, z,
                1);
}

static void op_adjoint(void *ctx, const eilc_qp_problem *qp, const double *a, double *g)
{
    eilc_qp_lifted_ws *ws = ctx;
    const int ld = (int)(ws->Nb * qp->sys->nu);
    cblas_dgemv(CblasColMajor, CblasNoTrans, rows_u(qp), rows_z(qp), 1.0, ws->Mt, ld, a, 1, 0.0, g,
                1);
}

static const eilc_qp_ops lifted_ops = {op_factor, op_solve, op_forward, op_adjoint};

eilc_status eilc_qp_lifted_solve(eilc_qp_lifted_ws *ws, const eilc_qp_problem *qp,
                                 const eilc_qp_settings *set, double *u_next, eilc_qp_info *info,
                                 eilc_error *err)
{
    const eilc_ltv *sys = qp->sys;
    if (sys->N > ws->N || sys->n != ws->n || sys->nu != ws->nu || sys->nz != ws->nz)
        return eilc_error_set(err, EILC_ERR_BUG,
                              "constrained update (lifted): a workspace for N = %ld used for N = "
                              "%ld",
                              ws->N, sys->N);
    /* T' once (unweighted), ld = N nu of this problem */
    ws->Nb = sys->N;
    eilc_lifted_build_transposed(sys, NULL, ws->Mt, (size_t)(sys->N * sys->nu), ws->work);
    return eilc_qp_ipm_solve(&ws->ipm, &lifted_ops, ws, qp, set, u_next, info, err);
}

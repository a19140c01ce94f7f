/* Norm-optimal ILC update on the lifted matrices, paper (33), SPEC.md §3 (ilc.h). */
#include "eilc/ilc.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

#include "eilc/linalg.h"

eilc_status eilc_ilc_weights(eilc_weighting weighting, bool scale, long N, const double *var,
                             double *wsqrt)
{
    if (weighting == EILC_WEIGHTING_IDENTITY) {
        for (long t = 0; t < N; t++)
            wsqrt[t] = 1.0;
        return EILC_OK;
    }
    for (long t = 0; t < N; t++)
        if (!(var[t] > 0.0) || !isfinite(var[t]))
            return EILC_STATUS_NOT_PD;
    /* w(t) = Sigma_e(t)^-1 (20); scaled: w(t)/w(0) = var(0)/var(t) (Section 6) */
    for (long t = 0; t < N; t++) {
        double w = scale ? var[0] / var[t] : 1.0 / var[t];
        wsqrt[t] = sqrt(w);
    }
    return EILC_OK;
}

/* Upper-triangular R with S = R R' (the "reversed" Cholesky factor), by the Cholesky factor of
 * the flipped matrix: J S J = L L' gives S = (J L J)(J L J)', J L J upper triangular. */
static eilc_status reverse_cholesky(int n, const double *S, double *R)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            EILC_AT(R, n, i, j) = EILC_AT(S, n, n - 1 - i, n - 1 - j);
    if (eilc_small_chol(n, R) != EILC_OK)
        return EILC_STATUS_NOT_PD;
    for (int j = 0; j < n; j++) /* flip back: R(i, j) = L(n-1-i, n-1-j), in place */
        for (int i = 0; i < n; i++) {
            int a = n - 1 - i, b = n - 1 - j;
            if (j * n + i < b * n + a) {
                double tmp = EILC_AT(R, n, i, j);
                EILC_AT(R, n, i, j) = EILC_AT(R, n, a, b);
                EILC_AT(R, n, a, b) = tmp;
            }
        }
    return EILC_OK;
}

/* X = R^-1 (n x n, upper triangular) by back substitution on R X = I, column by column */
static void upper_solve_identity(int n, const double *R, double *X)
{
    for (int c = 0; c < n; c++)
        for (int i = n - 1; i >= 0; i--) {
            double s = i == c ? 1.0 : 0.0;
            for (int k = i + 1; k < n; k++)
                s -= EILC_AT(R, n, i, k) * EILC_AT(X, n, k, c);
            EILC_AT(X, n, i, c) = s / EILC_AT(R, n, i, i);
        }
}

eilc_status eilc_ilc_weight_factors(eilc_weighting weighting, bool scale, long N, int nz,
                                    const double *Sigma, const double *We, double *U, long *bad_t)
{
    const size_t b = (size_t)nz * (size_t)nz;
    if (bad_t)
        *bad_t = 0;
    if (nz > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    double R[EILC_SMALL_MAX * EILC_SMALL_MAX];
    if (weighting == EILC_WEIGHTING_IDENTITY) {
        /* W = We = U'U: U is the transpose of the lower Cholesky factor L of We = L L' */
        if (We) {
            memcpy(R, We, sizeof(double) * b);
            if (eilc_small_chol(nz, R) != EILC_OK)
                return EILC_STATUS_NOT_PD;
        }
        for (long t = 0; t < N; t++) {
            double *Ut = U + (size_t)t * b;
            for (int j = 0; j < nz; j++)
                for (int i = 0; i < nz; i++)
                    EILC_AT(Ut, nz, i, j) = We ? EILC_AT(R, nz, j, i) : (i == j ? 1.0 : 0.0);
        }
        return EILC_OK;
    }
    if (nz == 1) {
        eilc_status st = eilc_ilc_weights(weighting, scale, N, Sigma, U);
        if (st != EILC_OK && bad_t)
            for (long t = 0; t < N; t++)
                if (!(Sigma[t] > 0.0) || !isfinite(Sigma[t])) {
                    *bad_t = t;
                    break;
                }
        return st;
    }
    /* ||Sigma_e(0)^-1||_2 = 1 / lambda_min(Sigma_e(0)) */
    double f = 1.0;
    if (scale) {
        double ev[EILC_SMALL_MAX], work[3 * EILC_SMALL_MAX];
        memcpy(R, Sigma, sizeof(double) * b); /* no allocation: this runs every iteration */
        eilc_status st = eilc_sym_eigenvalues_work(nz, R, ev, work, 3 * EILC_SMALL_MAX);
        if (st != EILC_OK)
            return st;
        if (!(ev[0] > 0.0))
            return EILC_STATUS_NOT_PD;
        f = sqrt(ev[0]);
    }
    for (long t = 0; t < N; t++) {
        double *Ut = U + (size_t)t * b;
        if (reverse_cholesky(nz, Sigma + (size_t)t * b, R) != EILC_OK) {
            if (bad_t)
                *bad_t = t;
            return EILC_STATUS_NOT_PD;
        }
        upper_solve_identity(nz, R, Ut);
        for (size_t i = 0; i < b; i++)
            Ut[i] *= f;
    }
    return EILC_OK;
}

size_t eilc_ilc_ws_bytes(long n, long m, bool triangular)
{
    size_t sn = (size_t)n, sm = (size_t)m;
    return sizeof(double) * (sn * sn + (triangular ? 0 : sn * sm) + sm + sn);
}

eilc_status eilc_ilc_ws_alloc(eilc_ilc_ws *ws, long n, long m, bool triangular)
{
    memset(ws, 0, sizeof *ws);
    if (triangular && m != n)
        return EILC_ERR_BUG;
    size_t sn = (size_t)n, sm = (size_t)m;
    ws->H = eilc_alloc(sn * sn);
    ws->Mt = triangular ? ws->H : eilc_alloc(sn * sm);
    ws->v = eilc_alloc(sm);
    ws->w = eilc_alloc(sn);
    if (!ws->H || !ws->Mt || !ws->v || !ws->w) {
        eilc_ilc_ws_free(ws);
        return EILC_ERR_NOMEM;
    }
    ws->n = n;
    ws->m = m;
    ws->triangular = triangular;
    return EILC_OK;
}

void eilc_ilc_ws_free(eilc_ilc_ws *ws)
{
    if (ws->Mt != ws->H)
        eilc_free(ws->Mt);
    eilc_free(ws->H);
    eilc_free(ws->v);
    eilc_free(ws->w);
    memset(ws, 0, sizeof *ws);
}

eilc_status eilc_ilc_update_lifted(eilc_ilc_ws *ws, const double *we, const double *u, int nu,
                                   const double *Wu, double lambda, double *u_next, eilc_error *err)
{
    const int n = (int)ws->n, m = (int)ws->m;
    double *H = ws->H, *Mt = ws->Mt, *v = ws->v, *w = ws->w;
    eilc_status st;

    /* rhs = (lambda I + T'WT) u_k + T'W e_k = lambda u_k + Mt (Mt' u_k + W^(1/2) e_k) */
    if (ws->triangular) {
        memcpy(v, u, sizeof(double) * (size_t)n);
        cblas_dtrmv(CblasColMajor, CblasUpper, CblasTrans, CblasNonUnit, n, Mt, n, v, 1);
        for (int i = 0; i < m; i++)
            v[i] += we[i];
        memcpy(w, v, sizeof(double) * (size_t)n);
        cblas_dtrmv(CblasColMajor, CblasUpper, CblasNoTrans, CblasNonUnit, n, Mt, n, w, 1);
    } else {
        memcpy(v, we, sizeof(double) * (size_t)m);
        cblas_dgemv(CblasColMajor, CblasTrans, n, m, 1.0, Mt, n, u, 1, 1.0, v, 1);
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, m, 1.0, Mt, n, v, 1, 0.0, w, 1);
    }
    for (int i = 0; i < n; i++)
        u_next[i] = lambda * u[i] + w[i];
    if (ws->reuse && ws->factored)
        goto solve;

    /* H = Mt Mt' = T'WT (upper triangle): in place for a triangular Mt, else a rank-m update */
    if (ws->triangular) {
        st = eilc_dlauum('U', n, H, n);
        if (st != EILC_OK)
            return eilc_error_set(err, st, "dlauum rejected its arguments (n = %d)", n);
    } else {
        cblas_dsyrk(CblasColMajor, CblasUpper, CblasNoTrans, n, m, 1.0, Mt, n, 0.0, H, n);
    }
    /* + blockdiag(Wu) + lambda I */
    for (int b = 0; b < n; b += nu)
        for (int j = 0; j < nu; j++)
            for (int i = 0; i <= j; i++)
                EILC_AT(H, n, b + i, b + j) += EILC_AT(Wu, nu, i, j);
    for (int i = 0; i < n; i++)
        EILC_AT(H, n, i, i) += lambda;

    /* u_{k+1} = H^-1 rhs by Cholesky, H = R'R */
    int pivot = 0;
    st = eilc_dpotrf('U', n, H, n, &pivot);
    if (st == EILC_STATUS_NOT_PD)
        return eilc_error_set(err, st,
                              "the ILC Hessian H = T'WT + Wu + lambda I is not positive definite "
                              "(dpotrf: leading minor %d); Wu + lambda must be > 0",
                              pivot);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrf rejected its arguments (n = %d)", n);
    ws->factored = ws->reuse && !ws->triangular;
solve:
    st = eilc_dpotrs('U', n, 1, H, n, u_next, n);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrs rejected its arguments (n = %d)", n);
    for (int i = 0; i < n; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the ILC update produced a non-finite u(%d)", i);
    return EILC_OK;
}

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
    st = eilc_dpotrs('U', n, 1, H, n, u_next, n);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrs rejected its arguments (n = %d)", n);
    for (int i = 0; i < n; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the ILC update produced a non-finite u(%d)", i);
    return EILC_OK;
}

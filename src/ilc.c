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

size_t eilc_ilc_ws_bytes(long n, long m)
{
    return sizeof(double) * ((size_t)n * (size_t)n + (size_t)m);
}

eilc_status eilc_ilc_ws_alloc(eilc_ilc_ws *ws, long n, long m)
{
    memset(ws, 0, sizeof *ws);
    ws->H = eilc_alloc((size_t)n * (size_t)n);
    ws->v = eilc_alloc((size_t)m);
    if (!ws->H || !ws->v) {
        eilc_ilc_ws_free(ws);
        return EILC_ERR_NOMEM;
    }
    ws->n = n;
    ws->m = m;
    return EILC_OK;
}

void eilc_ilc_ws_free(eilc_ilc_ws *ws)
{
    eilc_free(ws->H);
    eilc_free(ws->v);
    memset(ws, 0, sizeof *ws);
}

eilc_status eilc_ilc_update_lifted(eilc_ilc_ws *ws, const double *M, size_t ldm, const double *we,
                                   const double *u, int nu, const double *Wu, double lambda,
                                   double *u_next, eilc_error *err)
{
    const int n = (int)ws->n, m = (int)ws->m, ld = (int)ldm;
    double *H = ws->H, *v = ws->v;

    /* H = M'M + blockdiag(Wu) + lambda I = T'WT + Wu + lambda I (lower triangle) */
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, n, m, 1.0, M, ld, 0.0, H, n);
    for (int b = 0; b < n; b += nu)
        for (int j = 0; j < nu; j++)
            for (int i = j; i < nu; i++)
                EILC_AT(H, n, b + i, b + j) += EILC_AT(Wu, nu, i, j);
    for (int i = 0; i < n; i++)
        EILC_AT(H, n, i, i) += lambda;

    /* rhs = (lambda I + T'WT) u_k + T'W e_k = lambda u_k + M' (M u_k + W^(1/2) e_k) */
    memcpy(v, we, sizeof(double) * (size_t)m);
    cblas_dgemv(CblasColMajor, CblasNoTrans, m, n, 1.0, M, ld, u, 1, 1.0, v, 1);
    for (int i = 0; i < n; i++)
        u_next[i] = lambda * u[i];
    cblas_dgemv(CblasColMajor, CblasTrans, m, n, 1.0, M, ld, v, 1, 1.0, u_next, 1);

    /* u_{k+1} = H^-1 rhs by Cholesky */
    int pivot = 0;
    eilc_status st = eilc_dpotrf_l(n, H, n, &pivot);
    if (st == EILC_STATUS_NOT_PD)
        return eilc_error_set(err, st,
                              "the ILC Hessian H = T'WT + Wu + lambda I is not positive definite "
                              "(dpotrf: leading minor %d); Wu + lambda must be > 0",
                              pivot);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrf rejected its arguments (n = %d)", n);
    st = eilc_dpotrs_l(n, 1, H, n, u_next, n);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrs rejected its arguments (n = %d)", n);
    for (int i = 0; i < n; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the ILC update produced a non-finite u(%d)", i);
    return EILC_OK;
}

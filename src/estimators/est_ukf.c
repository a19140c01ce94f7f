/* The unscented Kalman filter as an estimator (estimator.h): `ukf`, for the flexible joint and
 * LTI plants. The scaled unscented transform (Julier 2002; Wan & van der Merwe 2000) with
 * additive noise: 2n + 1 sigma points x, x +- c L_i from the Cholesky factor P = L L' (LAPACK
 * dpotrf, info checked), c = sqrt(n + lambda), lambda = alpha^2 (n + kappa) - n, weights
 *   Wm_0 = lambda / (n + lambda), Wc_0 = Wm_0 + 1 - alpha^2 + beta, Wm_i = Wc_i = 1 / (2 (n + lambda)).
 * Measurement update at t: sigma points of x_hat(t|t-1), P(t|t-1); y_i = h(X_i); y_hat = sum Wm y_i;
 * S = R + sum Wc (y_i - y_hat)(.)'; Pxy = sum Wc (X_i - x)(y_i - y_hat)'; K = Pxy S^-1 by a
 * Cholesky solve of S (no inverse); x += K (y - y_hat); P -= K Pxy', symmetrised; then P(t|t) is
 * factored for the time update (so a P(t|t) that is not positive definite is reported at t).
 * Time update: X_i from x_hat(t|t) and that factor; x = sum Wm f(X_i); P = G Q G' +
 * sum Wc (f(X_i) - x)(.)'. On a linear model every step is exact: the filter is the Kalman
 * filter (tests/test_ukf.c). */
#include "estimators/est_ukf.h"
#include "estimators/estimator.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

typedef struct {
    const eilc_est_settings *s;
    int nx, ny, nw, ns;    /* ns = 2 nx + 1 sigma points */
    double c;              /* sqrt(n + lambda) */
    double *Wm, *Wc;       /* ns weights */
    double *x, *P, *L;     /* estimate, covariance, its lower Cholesky factor */
    double *X, *Z;         /* sigma points (nx x ns), their images (nx x ns or ny x ns) */
    double *yhat, *S, *Pxy, *K, *KT, *GQG, *e;
    double *block;
} ukf;

enum { UKF_NPARTS = 14 };

static void part_sizes(const eilc_model *m, size_t sizes[UKF_NPARTS])
{
    const size_t nx = (size_t)m->nx, ny = (size_t)m->ny, ns = 2 * nx + 1;
    const size_t big = nx > ny ? nx : ny;
    const size_t s[UKF_NPARTS] = {ns, ns,      nx,      nx * nx, nx * nx, nx * ns, big * ns,
                                  ny, ny * ny, nx * ny, nx * ny, ny * nx, nx * nx, big};
    memcpy(sizes, s, sizeof s);
}

static size_t ukf_bytes(const eilc_est_settings *s)
{
    size_t sizes[UKF_NPARTS], total = 0;
    part_sizes(&s->model, sizes);
    for (int i = 0; i < UKF_NPARTS; i++)
        total += sizes[i];
    return sizeof(ukf) + sizeof(double) * total;
}

/* n + lambda = alpha^2 (n + kappa) must be positive: a property of the configuration */
static eilc_status ukf_prepare(const eilc_est_settings *s, void **shared, eilc_error *err)
{
    (void)shared;
    const eilc_ukf_settings *p = s->own;
    const double n = s->model.nx, nl = p->alpha * p->alpha * (n + p->kappa);
    if (!(nl > 0.0) || !isfinite(nl))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "estimator.kappa: %.17g: the unscented transform needs n + kappa > 0 "
                              "(n = %d states), so that n + lambda = alpha^2 (n + kappa) > 0",
                              p->kappa, s->model.nx);
    return EILC_OK;
}

static void ukf_destroy(void *st)
{
    ukf *u = st;
    if (!u)
        return;
    eilc_free(u->block);
    free(u);
}

static eilc_status ukf_create(const eilc_est_settings *s, const void *shared, void **st)
{
    (void)shared;
    ukf *u = calloc(1, sizeof *u);
    if (!u)
        return EILC_ERR_NOMEM;
    const eilc_model *m = &s->model;
    size_t sizes[UKF_NPARTS];
    part_sizes(m, sizes);
    double **const parts[UKF_NPARTS] = {&u->Wm, &u->Wc,  &u->x,   &u->P,   &u->L,
                                        &u->X,  &u->Z,   &u->yhat, &u->S,  &u->Pxy,
                                        &u->K,  &u->KT,  &u->GQG, &u->e};
    if (!(u->block = eilc_alloc_parts(UKF_NPARTS, sizes, parts))) {
        free(u);
        return EILC_ERR_NOMEM;
    }
    u->s = s;
    u->nx = m->nx;
    u->ny = m->ny;
    u->nw = m->nw;
    u->ns = 2 * m->nx + 1;
    const eilc_ukf_settings *p = s->own;
    const double n = m->nx, nl = p->alpha * p->alpha * (n + p->kappa), lambda = nl - n;
    u->c = sqrt(nl);
    u->Wm[0] = lambda / nl;
    u->Wc[0] = u->Wm[0] + 1.0 - p->alpha * p->alpha + p->beta;
    for (int i = 1; i < u->ns; i++)
        u->Wm[i] = u->Wc[i] = 0.5 / nl;
    /* G Q G', once */
    const int nx = u->nx, nw = u->nw;
    for (int j = 0; j < nx; j++)
        for (int i = 0; i < nx; i++) {
            double v = 0.0;
            for (int a = 0; a < nw; a++)
                for (int b = 0; b < nw; b++)
                    v += EILC_AT(m->G, nx, i, a) * EILC_AT(s->Q, nw, a, b) * EILC_AT(m->G, nx, j, b);
            EILC_AT(u->GQG, nx, i, j) = v;
        }
    eilc_small_symmetrize(nx, u->GQG);
    *st = u;
    return EILC_OK;
}

static eilc_status factor(ukf *u);

/* x_hat(0|-1), P(0|-1), and the factor of P0 (positive definite by the configuration's rules),
 * so that a time update may also follow the reset directly (the tests of the transform) */
static void ukf_reset(void *st, eilc_rng *g)
{
    (void)g;
    ukf *u = st;
    memcpy(u->x, u->s->x0, sizeof(double) * (size_t)u->nx);
    memcpy(u->P, u->s->P0, sizeof(double) * (size_t)u->nx * (size_t)u->nx);
    (void)factor(u);
}

/* L = chol(P), lower, the strict upper triangle zeroed */
static eilc_status factor(ukf *u)
{
    const int n = u->nx;
    memcpy(u->L, u->P, sizeof(double) * (size_t)n * (size_t)n);
    eilc_status st = eilc_dpotrf('L', n, u->L, n, NULL);
    for (int j = 1; j < n; j++)
        for (int i = 0; i < j; i++)
            EILC_AT(u->L, n, i, j) = 0.0;
    return st;
}

/* X_0 = x, X_i = x + c L_i, X_{n+i} = x - c L_i (L_i: column i) */
static void sigma_points(ukf *u)
{
    const int n = u->nx;
    for (int i = 0; i < n; i++)
        u->X[i] = u->x[i];
    for (int k = 0; k < n; k++)
        for (int i = 0; i < n; i++) {
            double d = u->c * EILC_AT(u->L, n, i, k);
            EILC_AT(u->X, n, i, 1 + k) = u->x[i] + d;
            EILC_AT(u->X, n, i, 1 + n + k) = u->x[i] - d;
        }
}

/* mean = sum Wm Z_i (rows x ns) */
static void weighted_mean(const ukf *u, int rows, const double *Z, double *mean)
{
    for (int i = 0; i < rows; i++) {
        double v = 0.0;
        for (int k = 0; k < u->ns; k++)
            v += u->Wm[k] * EILC_AT(Z, rows, i, k);
        mean[i] = v;
    }
}

static eilc_status ukf_update(void *st, const eilc_est_sample *smp, long t, eilc_error *err)
{
    ukf *u = st;
    const eilc_model *m = &u->s->model;
    const int nx = u->nx, ny = u->ny, ns = u->ns;
    if (factor(u) != EILC_OK)
        return eilc_error_set(err, EILC_STATUS_NOT_PD,
                              "t = %ld: the UKF's covariance P(t|t-1) is not positive definite "
                              "(LAPACK dpotrf), so it has no sigma points (check estimator.Q, "
                              "estimator.P0 and the UKF's alpha, beta, kappa)",
                              t);
    sigma_points(u);
    for (int k = 0; k < ns; k++)
        m->h(m->ctx, u->X + (size_t)k * (size_t)nx, smp->in, u->Z + (size_t)k * (size_t)ny);
    weighted_mean(u, ny, u->Z, u->yhat);

    /* S = R + sum Wc dy dy', Pxy = sum Wc dx dy' */
    memcpy(u->S, u->s->R, sizeof(double) * (size_t)ny * (size_t)ny);
    memset(u->Pxy, 0, sizeof(double) * (size_t)nx * (size_t)ny);
    for (int k = 0; k < ns; k++) {
        const double wc = u->Wc[k];
        double *dy = u->e;
        for (int i = 0; i < ny; i++)
            dy[i] = EILC_AT(u->Z, ny, i, k) - u->yhat[i];
        for (int j = 0; j < ny; j++) {
            const double wd = wc * dy[j];
            for (int i = 0; i < ny; i++)
                EILC_AT(u->S, ny, i, j) += wd * dy[i];
            for (int i = 0; i < nx; i++)
                EILC_AT(u->Pxy, nx, i, j) += wd * (EILC_AT(u->X, nx, i, k) - u->x[i]);
        }
    }
    eilc_small_symmetrize(ny, u->S);

    /* K = Pxy S^-1: S K' = Pxy' by Cholesky */
    if (eilc_dpotrf('L', ny, u->S, ny, NULL) != EILC_OK)
        return eilc_error_set(err, EILC_STATUS_NOT_PD,
                              "t = %ld: the UKF's innovation covariance S is not positive definite "
                              "(check estimator.R and estimator.P0)",
                              t);
    for (int i = 0; i < ny; i++)
        for (int j = 0; j < nx; j++)
            EILC_AT(u->KT, ny, i, j) = EILC_AT(u->Pxy, nx, j, i);
    if (eilc_dpotrs('L', ny, nx, u->S, ny, u->KT, ny) != EILC_OK)
        return eilc_error_set(err, EILC_ERR_BUG, "t = %ld: LAPACK dpotrs refused its arguments", t);
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            EILC_AT(u->K, nx, i, j) = EILC_AT(u->KT, ny, j, i);

    /* x += K (y - y_hat); P -= K Pxy' (= K S K') */
    for (int j = 0; j < ny; j++) {
        const double innov = smp->y[j] - u->yhat[j];
        for (int i = 0; i < nx; i++)
            u->x[i] += EILC_AT(u->K, nx, i, j) * innov;
    }
    for (int j = 0; j < nx; j++)
        for (int i = 0; i < nx; i++) {
            double v = 0.0;
            for (int a = 0; a < ny; a++)
                v += EILC_AT(u->K, nx, i, a) * EILC_AT(u->Pxy, nx, j, a);
            EILC_AT(u->P, nx, i, j) -= v;
        }
    eilc_small_symmetrize(nx, u->P);
    if (!eilc_all_finite(u->x, nx) || !eilc_all_finite(u->P, nx * nx))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the UKF's estimate is not finite (the filter diverged)", t);
    if (factor(u) != EILC_OK)
        return eilc_error_set(err, EILC_STATUS_NOT_PD,
                              "t = %ld: the UKF's covariance P(t|t) is not positive definite "
                              "(LAPACK dpotrf; rounding in P - K S K', or alpha, beta, kappa "
                              "that give a negative weight)",
                              t);
    return EILC_OK;
}

static void ukf_predict(void *st, const double *in)
{
    ukf *u = st;
    const eilc_model *m = &u->s->model;
    const int nx = u->nx, ns = u->ns;
    sigma_points(u); /* from x_hat(t|t) and the factor made at the end of the update */
    for (int k = 0; k < ns; k++)
        m->f(m->ctx, u->X + (size_t)k * (size_t)nx, in, u->Z + (size_t)k * (size_t)nx);
    weighted_mean(u, nx, u->Z, u->x);
    memcpy(u->P, u->GQG, sizeof(double) * (size_t)nx * (size_t)nx);
    for (int k = 0; k < ns; k++) {
        const double wc = u->Wc[k];
        double *d = u->e;
        for (int i = 0; i < nx; i++)
            d[i] = EILC_AT(u->Z, nx, i, k) - u->x[i];
        for (int j = 0; j < nx; j++) {
            const double wd = wc * d[j];
            for (int i = 0; i < nx; i++)
                EILC_AT(u->P, nx, i, j) += wd * d[i];
        }
    }
    eilc_small_symmetrize(nx, u->P);
}

static const double *ukf_mean(const void *st)
{
    return ((const ukf *)st)->x;
}

static const double *ukf_covariance(const void *st)
{
    return ((const ukf *)st)->P;
}

static const double *ukf_gain(const void *st)
{
    return ((const ukf *)st)->K;
}

/* After update: y_hat(t|t-1), the sigma points' mean of h, and S = L L' (u->S holds L after
 * dpotrf: the NIS of eilc step). */
static const double *ukf_innovation(const void *st, const double **L)
{
    const ukf *u = st;
    *L = u->S;
    return u->yhat;
}

/* The spread n + lambda = alpha^2 (n + kappa) relative to n that the transform can use in
 * double precision: the weights 1 / (2 (n + lambda)) and lambda / (n + lambda) of points
 * sqrt(n + lambda) apart cancel to about eps n / (n + lambda) in the mean (1e-10 of n: ~2e-6
 * relative, alpha ~ 1e-5 with kappa = 0), and a spread beyond 1e10 n puts the points 1e5
 * standard deviations out. */
#define UKF_SPREAD_MIN 1e-10
#define UKF_SPREAD_MAX 1e10

/* n + kappa > 0, so that n + lambda = alpha^2 (n + kappa) > 0, and that spread within what
 * double precision can use (the configuration's rules; the prepare step checks the product
 * itself) */
static const char *ukf_check(const void *own, int nx, char *why, size_t cap)
{
    const eilc_ukf_settings *p = own;
    if (nx <= 0)
        return NULL;
    const double n = (double)nx;
    if (!(n + p->kappa > 0.0)) {
        snprintf(why, cap,
                 "the unscented transform needs n + kappa > 0 with n = %d, the model's states (n + "
                 "lambda = alpha^2 (n + kappa) spreads the sigma points)",
                 nx);
        return "kappa";
    }
    /* log10 of alpha^2 (n + kappa) / n, without forming alpha^2 (which over- or underflows) */
    const double lg = 2.0 * log10(p->alpha) + log10((n + p->kappa) / n);
    if (lg >= log10(UKF_SPREAD_MIN) && lg <= log10(UKF_SPREAD_MAX))
        return NULL;
    snprintf(why, cap,
             "the sigma points' spread n + lambda = alpha^2 (n + kappa) is 10^%.1f times n (n = %d "
             "states, kappa = %g), but must be within %.0e and %.0e times n for the unscented "
             "transform to mean something in double precision (its weights 1 / (2 (n + lambda)) "
             "cancel to about eps n / (n + lambda)); alpha about 1e-3 to 1 is usual",
             lg, nx, p->kappa, UKF_SPREAD_MIN, UKF_SPREAD_MAX);
    return "alpha";
}

/* Its own keys, estimator.alpha, beta, kappa (docs/estimators.md). */
#define UKF_KEY(k, ...)                                                                            \
    {.key = k, .section = CFG_S_ESTIMATOR, .base = CFG_IN_EST_OWN,                                 \
     .estimators = 1u << EILC_ESTIMATOR_UKF, __VA_ARGS__},
static const cfg_key ukf_keys[] = {
    UKF_KEY("alpha", .type = CFG_DOUBLE, .offset = offsetof(eilc_ukf_settings, alpha),
            .range = R_POSITIVE, .def = "1",
            .help = "`ukf`: spread α of the sigma points, λ = α²(n + κ) − n")
    UKF_KEY("beta", .type = CFG_DOUBLE, .offset = offsetof(eilc_ukf_settings, beta),
            .range = R_NONNEGATIVE, .def = "2",
            .help = "`ukf`: β of the covariance weight of the centre point (2: Gaussian prior)")
    UKF_KEY("kappa", .type = CFG_DOUBLE, .offset = offsetof(eilc_ukf_settings, kappa),
            .range = R_ANY, .def = "0", .allowed = "n + κ > 0 (n: the model's states)",
            .help = "`ukf`: κ of the scaled unscented transform")
};

const eilc_estimator_ops eilc_est_ukf_ops = {
    .keys = ukf_keys,
    .nkeys = sizeof ukf_keys / sizeof ukf_keys[0],
    .own_size = sizeof(eilc_ukf_settings),
    .check = ukf_check,
    .prepare = ukf_prepare,
    .bytes = ukf_bytes,
    .create = ukf_create,
    .destroy = ukf_destroy,
    .reset = ukf_reset,
    .update = ukf_update,
    .predict = ukf_predict,
    .mean = ukf_mean,
    .covariance = ukf_covariance,
    .gain = ukf_gain,
    .innovation = ukf_innovation,
};

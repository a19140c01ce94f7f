/* The stationary Kalman filter as an estimator (estimator.h, `stationary_kf`): the constant gain
 * of the filter DARE (dare.h), solved once per experiment in prepare and shared by every worker;
 * P(t|t) is the DARE's filtered covariance, the same at every t. For a linear model only: A and
 * Cy are the model's Jacobians, which do not depend on where they are taken. */
#include "math/dare.h"
#include "estimators/estimator.h"

#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

/* What every worker shares: the gain and the filtered covariance. */
typedef struct {
    double *K;  /* nx x ny */
    double *Pf; /* nx x nx, P(t|t) */
    double *L;  /* ny x ny, the Cholesky factor of the innovation covariance Cy P Cy' + R */
    double *block;
} stationary_shared;

typedef struct {
    const eilc_est_settings *s;
    const stationary_shared *sh;
    double *xprior; /* x_hat(t|t-1) */
    double *xh;     /* x_hat(t|t) */
    double *yhat;   /* h(x_hat(t|t-1)) */
    double *block;
} stationary;

static void stationary_release(void *p)
{
    stationary_shared *sh = p;
    if (!sh)
        return;
    eilc_free(sh->block);
    free(sh);
}

/* The filter DARE of (A, Cy, G, Q, R): P = A P A' - A P Cy'(Cy P Cy' + R)^-1 Cy P A' + G Q G',
 * K = P Cy' (Cy P Cy' + R)^-1, P(t|t) = (I - K Cy) P (I - K Cy)' + K R K'. No stabilising
 * solution is a property of the configuration. */
static eilc_status stationary_prepare(const eilc_est_settings *s, void **shared, eilc_error *err)
{
    const eilc_model *m = &s->model;
    const size_t nx = (size_t)m->nx, ny = (size_t)m->ny;
    stationary_shared *sh = calloc(1, sizeof *sh);
    if (!sh)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the stationary filter");
    double *A = NULL, *C = NULL, *P = NULL, *x0 = NULL;
    double *CP = NULL;
    const size_t sizes[] = {nx * ny, nx * nx, nx * nx, ny * nx, nx * nx, nx + (size_t)m->nin,
                            ny * ny, ny * nx};
    double **const parts[] = {&sh->K, &sh->Pf, &A, &C, &P, &x0, &sh->L, &CP};
    if (!(sh->block = eilc_alloc_parts(8, sizes, parts))) {
        free(sh);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the stationary filter");
    }
    double *in = x0 + nx; /* zeros: the Jacobians of a linear model take any point */
    m->jac_f(m->ctx, x0, in, A);
    m->jac_h(m->ctx, x0, in, C);
    eilc_error why = EILC_ERROR_INIT;
    eilc_dare_info info;
    eilc_status st = eilc_dare_kf(m->nx, m->ny, m->nw, A, C, m->G, s->Q, s->R, P, sh->K, sh->Pf,
                                  &info, &why);
    if (st == EILC_ERR_NOMEM) {
        eilc_error_set(err, st, "%s", eilc_error_text(&why));
    } else if (st != EILC_OK) {
        const char *reason = eilc_error_text(&why);
        if (strncmp(reason, "eilc_dare_kf: ", 14) == 0)
            reason += 14;
        st = eilc_error_set(err, EILC_ERR_CONFIG,
                            "the model has no stationary Kalman filter (%s); use estimator.type kf",
                            reason);
    }
    eilc_error_free(&why);
    if (st == EILC_OK) {
        /* the innovation covariance S = Cy P Cy' + R of the DARE's predicted P, factored (for
         * the NIS; the gain above does not use it) */
        eilc_small_mul(m->ny, m->nx, m->nx, C, P, CP);
        eilc_small_mul_nt(m->ny, m->nx, m->ny, CP, C, sh->L);
        for (size_t i = 0; i < ny * ny; i++)
            sh->L[i] += s->R[i];
        eilc_small_symmetrize(m->ny, sh->L);
        if (eilc_small_chol(m->ny, sh->L) != EILC_OK)
            st = eilc_error_set(err, EILC_STATUS_NOT_PD,
                                "the stationary filter's innovation covariance Cy P Cy' + R is not "
                                "positive definite");
    }
    if (st != EILC_OK) {
        stationary_release(sh);
        return st;
    }
    *shared = sh;
    return EILC_OK;
}

static size_t stationary_bytes(const eilc_est_settings *s)
{
    return sizeof(stationary) + sizeof(double) * (2 * (size_t)s->model.nx + (size_t)s->model.ny);
}

static eilc_status stationary_create(const eilc_est_settings *s, const void *shared, void **st)
{
    stationary *f = calloc(1, sizeof *f);
    if (!f)
        return EILC_ERR_NOMEM;
    const size_t nx = (size_t)s->model.nx, ny = (size_t)s->model.ny;
    const size_t sizes[] = {nx, nx, ny};
    double **const parts[] = {&f->xprior, &f->xh, &f->yhat};
    if (!(f->block = eilc_alloc_parts(3, sizes, parts))) {
        free(f);
        return EILC_ERR_NOMEM;
    }
    f->s = s;
    f->sh = shared;
    *st = f;
    return EILC_OK;
}

static void stationary_destroy(void *st)
{
    stationary *f = st;
    if (!f)
        return;
    eilc_free(f->block);
    free(f);
}

static void stationary_reset(void *st, eilc_rng *g)
{
    (void)g;
    stationary *f = st;
    memcpy(f->xprior, f->s->x0, sizeof(double) * (size_t)f->s->model.nx);
}

/* x_hat(t|t) = x_hat(t|t-1) + K (y - h(x_hat(t|t-1))) */
static eilc_status stationary_update(void *st, const eilc_est_sample *s, long t, eilc_error *err)
{
    stationary *f = st;
    const eilc_model *m = &f->s->model;
    const int nx = m->nx, ny = m->ny;
    m->h(m->ctx, f->xprior, s->in, f->yhat);
    memcpy(f->xh, f->xprior, sizeof(double) * (size_t)nx);
    for (int j = 0; j < ny; j++) {
        double innov = s->y[j] - f->yhat[j];
        for (int i = 0; i < nx; i++)
            f->xh[i] += EILC_AT(f->sh->K, nx, i, j) * innov;
    }
    if (!eilc_all_finite(f->xh, nx))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the Kalman filter's estimate is not finite (an unstable "
                              "model or filter)",
                              t);
    return EILC_OK;
}

/* x_hat(t+1|t) = f(x_hat(t|t), in) */
static void stationary_predict(void *st, const double *in)
{
    stationary *f = st;
    f->s->model.f(f->s->model.ctx, f->xh, in, f->xprior);
}

static const double *stationary_mean(const void *st)
{
    return ((const stationary *)st)->xh;
}

static const double *stationary_covariance(const void *st)
{
    return ((const stationary *)st)->sh->Pf;
}

static const double *stationary_gain(const void *st)
{
    return ((const stationary *)st)->sh->K;
}

static const double *stationary_innovation(const void *st, const double **L)
{
    const stationary *f = st;
    *L = f->sh->L;
    return f->yhat;
}

const eilc_estimator_ops eilc_est_stationary_ops = {
    .prepare = stationary_prepare,
    .release = stationary_release,
    .bytes = stationary_bytes,
    .create = stationary_create,
    .destroy = stationary_destroy,
    .reset = stationary_reset,
    .update = stationary_update,
    .predict = stationary_predict,
    .mean = stationary_mean,
    .covariance = stationary_covariance,
    .gain = stationary_gain,
    .innovation = stationary_innovation,
};

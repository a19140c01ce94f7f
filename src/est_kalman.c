/* The extended Kalman filter as an estimator (estimator.h): `ekf` for the flexible joint and,
 * the same filter on a linear model, `kf` (the time-varying Kalman filter) for an LTI plant.
 * The filter itself is ekf.c (SPEC.md §2 steps 2 and 5: Cholesky gain, Joseph form). The two
 * tables differ only in how their faults are worded. */
#include "eilc/ekf.h"
#include "eilc/estimator.h"

#include <stdlib.h>
#include <string.h>

#include "eilc/linalg.h"

typedef struct {
    eilc_ekf ekf;
    const eilc_est_settings *s;
} kalman;

/* How a fault is worded: the joint's EKF, or an LTI plant's Kalman filter. */
typedef struct {
    const char *not_pd;    /* S not positive definite, with %ld for t */
    const char *nonfinite; /* the estimate not finite, with %ld for t */
} wording;

static const wording ekf_words = {
    "t = %ld: EKF innovation covariance S = H P H' + R is not positive definite (check "
    "estimator.R and estimator.P0)",
    "t = %ld: the EKF estimate is not finite (the filter diverged)"};
static const wording kf_words = {
    "t = %ld: the Kalman filter's innovation covariance S = Cy P Cy' + R is not positive "
    "definite (check estimator.R and estimator.P0)",
    "t = %ld: the Kalman filter's estimate is not finite (an unstable model or filter)"};

static size_t kalman_bytes(const eilc_est_settings *s)
{
    return sizeof(kalman) + eilc_ekf_bytes(&s->model);
}

static eilc_status kalman_create(const eilc_est_settings *s, const void *shared, void **st)
{
    (void)shared;
    kalman *k = calloc(1, sizeof *k);
    if (!k)
        return EILC_ERR_NOMEM;
    if (eilc_ekf_alloc(&k->ekf, &s->model) != EILC_OK) {
        free(k);
        return EILC_ERR_NOMEM;
    }
    const eilc_model *m = &s->model;
    memcpy(k->ekf.Q, s->Q, sizeof(double) * (size_t)m->nw * (size_t)m->nw);
    memcpy(k->ekf.R, s->R, sizeof(double) * (size_t)m->ny * (size_t)m->ny);
    k->s = s;
    *st = k;
    return EILC_OK;
}

static void kalman_destroy(void *st)
{
    kalman *k = st;
    if (!k)
        return;
    eilc_ekf_free(&k->ekf);
    free(k);
}

static void kalman_reset(void *st, eilc_rng *g)
{
    (void)g;
    kalman *k = st;
    eilc_ekf_reset(&k->ekf, k->s->x0, k->s->P0);
}

static eilc_status measure(kalman *k, const eilc_est_sample *s, long t, const wording *w,
                           eilc_error *err)
{
    if (eilc_ekf_measure(&k->ekf, s->y, s->in) != EILC_OK)
        return eilc_error_set(err, EILC_STATUS_NOT_PD, w->not_pd, t);
    const int nx = k->ekf.nx;
    if (!eilc_all_finite(k->ekf.x, nx) || !eilc_all_finite(k->ekf.P, nx * nx))
        return eilc_error_set(err, EILC_STATUS_NONFINITE, w->nonfinite, t);
    return EILC_OK;
}

static eilc_status ekf_update(void *st, const eilc_est_sample *s, long t, eilc_error *err)
{
    return measure(st, s, t, &ekf_words, err);
}

static eilc_status kf_update(void *st, const eilc_est_sample *s, long t, eilc_error *err)
{
    return measure(st, s, t, &kf_words, err);
}

static void kalman_predict(void *st, const double *in)
{
    eilc_ekf_predict(&((kalman *)st)->ekf, in);
}

static const double *kalman_mean(const void *st)
{
    return ((const kalman *)st)->ekf.x;
}

static const double *kalman_covariance(const void *st)
{
    return ((const kalman *)st)->ekf.P;
}

static const double *kalman_gain(const void *st)
{
    return ((const kalman *)st)->ekf.K;
}

/* after eilc_ekf_measure: yhat = h(x_hat(t|t-1)) and S's Cholesky factor, in place of S */
static const double *kalman_innovation(const void *st, const double **L)
{
    const kalman *k = st;
    *L = k->ekf.S;
    return k->ekf.yhat;
}

const eilc_estimator_ops eilc_est_ekf_ops = {
    .bytes = kalman_bytes,
    .create = kalman_create,
    .destroy = kalman_destroy,
    .reset = kalman_reset,
    .update = ekf_update,
    .predict = kalman_predict,
    .mean = kalman_mean,
    .covariance = kalman_covariance,
    .gain = kalman_gain,
    .innovation = kalman_innovation,
};

const eilc_estimator_ops eilc_est_kf_ops = {
    .bytes = kalman_bytes,
    .create = kalman_create,
    .destroy = kalman_destroy,
    .reset = kalman_reset,
    .update = kf_update,
    .predict = kalman_predict,
    .mean = kalman_mean,
    .covariance = kalman_covariance,
    .gain = kalman_gain,
    .innovation = kalman_innovation,
};

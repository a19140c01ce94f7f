/* The extended Kalman filter as an estimator (estimator.h): `ekf` for the flexible joint and,
 * the same filter on a linear model, `kf` (the time-varying Kalman filter) for an LTI plant.
 * The filter itself is ekf.c (docs/definition.md §2 steps 2 and 5: Cholesky gain, Joseph form). The
 * two tables differ only in how their faults are worded. With `estimator.smoother: rts` the filter
 * records its trial and the RTS smoother (rts.h) runs over it afterwards: for the EKF that is
 * the extended RTS smoother, with the Jacobians F(t) the filter used along its trajectory. */
#include "estimators/ekf.h"
#include "estimators/estimator.h"

#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

typedef struct {
    eilc_ekf ekf;
    const eilc_est_settings *s;
    eilc_rts rts; /* the trial's history (block NULL without the smoother) */
    long t;       /* the sample of the last measurement update */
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

static bool smoothing(const eilc_est_settings *s)
{
    return s->smoother == EILC_SMOOTHER_RTS;
}

static size_t kalman_bytes(const eilc_est_settings *s)
{
    return sizeof(kalman) + eilc_ekf_bytes(&s->model) +
           (smoothing(s) ? eilc_rts_bytes(s->model.nx, s->N) : 0);
}

static eilc_status kalman_create(const eilc_est_settings *s, const void *shared, void **st)
{
    (void)shared;
    kalman *k = calloc(1, sizeof *k);
    if (!k)
        return EILC_ERR_NOMEM;
    if (eilc_ekf_alloc(&k->ekf, &s->model) != EILC_OK ||
        (smoothing(s) && eilc_rts_alloc(&k->rts, s->model.nx, s->N) != EILC_OK)) {
        eilc_ekf_free(&k->ekf);
        eilc_rts_free(&k->rts);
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
    eilc_rts_free(&k->rts);
    free(k);
}

static void kalman_reset(void *st, eilc_rng *g)
{
    (void)g;
    kalman *k = st;
    eilc_ekf_reset(&k->ekf, k->s->x0, k->s->P0);
    k->t = 0;
}

static eilc_status measure(kalman *k, const eilc_est_sample *s, long t, const wording *w,
                           eilc_error *err)
{
    if (eilc_ekf_measure(&k->ekf, s->y, s->in) != EILC_OK)
        return eilc_error_set(err, EILC_STATUS_NOT_PD, w->not_pd, t);
    const int nx = k->ekf.nx;
    if (!eilc_all_finite(k->ekf.x, nx) || !eilc_all_finite(k->ekf.P, nx * nx))
        return eilc_error_set(err, EILC_STATUS_NONFINITE, w->nonfinite, t);
    k->t = t;
    if (k->rts.block) /* x_hat(t|t), P(t|t) */
        eilc_rts_filtered(&k->rts, t, k->ekf.x, k->ekf.P);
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
    kalman *k = st;
    eilc_ekf_predict(&k->ekf, in);
    if (k->rts.block) /* F(t) at (x_hat(t|t), in), x_hat(t+1|t), P(t+1|t) */
        eilc_rts_predicted(&k->rts, k->t, k->ekf.F, k->ekf.x, k->ekf.P);
}

static eilc_status kalman_smooth(void *st, long N, eilc_error *err)
{
    kalman *k = st;
    if (!k->rts.block)
        return eilc_error_set(err, EILC_ERR_BUG, "the smoother was not allocated");
    long t = 0;
    switch (eilc_rts_smooth(&k->rts, N, &t)) {
    case EILC_OK:
        return EILC_OK;
    case EILC_STATUS_NOT_PD:
        return eilc_error_set(err, EILC_STATUS_NOT_PD,
                              "t = %ld: the RTS smoother's predicted covariance P(t+1|t) is not "
                              "positive definite (Cholesky failed; check estimator.Q and "
                              "estimator.P0)",
                              t);
    default:
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the RTS smoother's estimate is not finite", t);
    }
}

static const double *kalman_smoothed_mean(const void *st, long t)
{
    return eilc_rts_mean(&((const kalman *)st)->rts, t);
}

static const double *kalman_smoothed_covariance(const void *st, long t)
{
    return eilc_rts_covariance(&((const kalman *)st)->rts, t);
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
static const double *kalman_jacobian(const void *st)
{
    return ((const kalman *)st)->ekf.F;
}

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
    .jacobian = kalman_jacobian,
    .smooth = kalman_smooth,
    .smoothed_mean = kalman_smoothed_mean,
    .smoothed_covariance = kalman_smoothed_covariance,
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
    .smooth = kalman_smooth,
    .smoothed_mean = kalman_smoothed_mean,
    .smoothed_covariance = kalman_smoothed_covariance,
    .innovation = kalman_innovation,
};

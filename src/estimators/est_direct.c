/* Estimators that do not estimate (estimator.h): the truth — `oracle` (the ILC sees the true
 * arm angle) and `motor_only` (it sees the measured motor angle; the plant reads the
 * measurement, EILC_EST_MEASURED): both linearise along the simulated state, which is their
 * "estimate" — and `none` (an LTI plant's z measured directly: no state at all). */
#include "estimators/estimator.h"

#include <stdlib.h>
#include <string.h>

typedef struct {
    int nx;
    double x[]; /* the simulated state of the last update */
} truth;

static size_t truth_bytes(const eilc_est_settings *s)
{
    return sizeof(truth) + sizeof(double) * (size_t)s->nx_true;
}

static eilc_status truth_create(const eilc_est_settings *s, const void *shared, void **st)
{
    (void)shared;
    truth *e = calloc(1, truth_bytes(s));
    if (!e)
        return EILC_ERR_NOMEM;
    e->nx = s->nx_true;
    *st = e;
    return EILC_OK;
}

static void destroy(void *st)
{
    free(st);
}

static void reset(void *st, eilc_rng *g)
{
    (void)st;
    (void)g;
}

static eilc_status truth_update(void *st, const eilc_est_sample *s, long t, eilc_error *err)
{
    (void)t;
    (void)err;
    truth *e = st;
    memcpy(e->x, s->x, sizeof(double) * (size_t)e->nx);
    return EILC_OK;
}

static void predict(void *st, const double *in)
{
    (void)st;
    (void)in;
}

static const double *truth_mean(const void *st)
{
    return ((const truth *)st)->x;
}

static const double *nothing(const void *st)
{
    (void)st;
    return NULL;
}

const eilc_estimator_ops eilc_est_truth_ops = {
    .bytes = truth_bytes,
    .create = truth_create,
    .destroy = destroy,
    .reset = reset,
    .update = truth_update,
    .predict = predict,
    .mean = truth_mean,
    .covariance = nothing,
    .gain = nothing,
};

static size_t none_bytes(const eilc_est_settings *s)
{
    (void)s;
    return 0;
}

static eilc_status none_create(const eilc_est_settings *s, const void *shared, void **st)
{
    (void)s;
    (void)shared;
    *st = NULL;
    return EILC_OK;
}

static eilc_status none_update(void *st, const eilc_est_sample *s, long t, eilc_error *err)
{
    (void)st;
    (void)s;
    (void)t;
    (void)err;
    return EILC_OK;
}

const eilc_estimator_ops eilc_est_none_ops = {
    .bytes = none_bytes,
    .create = none_create,
    .destroy = destroy,
    .reset = reset,
    .update = none_update,
    .predict = predict,
    .mean = nothing,
    .covariance = nothing,
    .gain = nothing,
};

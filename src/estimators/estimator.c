/* The registry of estimators and their preparation (estimator.h). */
#include "estimators/estimator.h"

#include <math.h>
#include <string.h>

static const eilc_estimator_info registry[] = {
#define EILC_X_EST_INFO(id, nm, pl, fl, op) {.name = nm, .plants = pl, .flags = fl, .ops = op},
    EILC_ESTIMATOR_LIST(EILC_X_EST_INFO)
#undef EILC_X_EST_INFO
};

const eilc_estimator_info *eilc_estimator_get(eilc_estimator_type t)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT ? &registry[t] : NULL;
}

const char *eilc_estimator_name(eilc_estimator_type t)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT ? registry[t].name : "unknown";
}

bool eilc_estimator_has(eilc_estimator_type t, unsigned flag)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT && (registry[t].flags & flag) == flag;
}

bool eilc_estimator_fits(eilc_estimator_type t, eilc_plant_type p)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT && (unsigned)p < EILC_PLANT_COUNT &&
           (registry[t].plants & (1u << p)) != 0;
}

int eilc_estimators_of(eilc_plant_type p, eilc_estimator_type *out, int max)
{
    int n = 0;
    for (int t = 0; t < EILC_ESTIMATOR_COUNT && n < max; t++)
        if (eilc_estimator_fits((eilc_estimator_type)t, p))
            out[n++] = (eilc_estimator_type)t;
    return n;
}

eilc_status eilc_est_prepare(eilc_est_prepared *p, eilc_estimator_type t,
                             const eilc_est_settings *s, eilc_error *err)
{
    memset(p, 0, sizeof *p);
    p->info = eilc_estimator_get(t);
    if (!p->info)
        return eilc_error_set(err, EILC_ERR_BUG, "unknown estimator %d", (int)t);
    p->type = t;
    p->settings = *s;
    return p->info->ops->prepare ? p->info->ops->prepare(&p->settings, &p->shared, err) : EILC_OK;
}

void eilc_est_release(eilc_est_prepared *p)
{
    if (p->info && p->info->ops->release && p->shared)
        p->info->ops->release(p->shared);
    memset(p, 0, sizeof *p);
}

double eilc_est_nis(const eilc_estimator_ops *ops, const void *st, const double *y, int ny)
{
    enum { NY_MAX = 64 };
    if (!ops->innovation || ny > NY_MAX)
        return NAN;
    const double *L = NULL;
    const double *yhat = ops->innovation(st, &L);
    if (!yhat || !L)
        return NAN;
    /* forward substitution L a = y - y_hat; NIS = a'a */
    double a[NY_MAX], s = 0.0;
    for (int i = 0; i < ny; i++) {
        double v = y[i] - yhat[i];
        for (int k = 0; k < i; k++)
            v -= L[(size_t)k * (size_t)ny + (size_t)i] * a[k];
        a[i] = v / L[(size_t)i * (size_t)ny + (size_t)i];
        s += a[i] * a[i];
    }
    return s;
}

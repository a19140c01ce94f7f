/* The registry of estimators and their preparation (estimator.h). */
#include "estimators/estimator.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "schema/cfg_rows.h"

static const eilc_estimator_info registry[] = {
#define EILC_X_EST_INFO(id, nm, nd, fl, op) {.name = nm, .needs = nd, .flags = fl, .ops = op},
    EILC_ESTIMATOR_LIST(EILC_X_EST_INFO)
#undef EILC_X_EST_INFO
};

const char *const eilc_estimator_names[EILC_ESTIMATOR_COUNT] = {
#define EILC_X_EST_NAME(id, nm, nd, fl, op) nm,
    EILC_ESTIMATOR_LIST(EILC_X_EST_NAME)
#undef EILC_X_EST_NAME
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

bool eilc_estimator_fits(eilc_estimator_type t, unsigned offers)
{
    return (unsigned)t < EILC_ESTIMATOR_COUNT && (registry[t].needs & offers) == registry[t].needs;
}

int eilc_estimators_of(unsigned offers, eilc_estimator_type *out, int max)
{
    int n = 0;
    for (int t = 0; t < EILC_ESTIMATOR_COUNT && n < max; t++)
        if (eilc_estimator_fits((eilc_estimator_type)t, offers))
            out[n++] = (eilc_estimator_type)t;
    return n;
}

eilc_status eilc_estimator_spec_init(eilc_estimator_spec *s, eilc_estimator_type t)
{
    memset(s, 0, sizeof *s);
    s->type = (int)t;
    s->smoother = EILC_SMOOTHER_NONE;
    const eilc_estimator_ops *ops = (unsigned)t < EILC_ESTIMATOR_COUNT ? registry[t].ops : NULL;
    if (!ops || ops->own_size > sizeof s->own)
        return EILC_ERR_BUG;
    for (size_t i = 0; i < ops->nkeys; i++)
        if (!cfg_store_default(&ops->keys[i], s->own.bytes + ops->keys[i].offset))
            return EILC_ERR_BUG;
    return EILC_OK;
}

eilc_status eilc_filter_spec_alloc(eilc_filter_spec *f, int nx, int nw, int ny)
{
    f->nx = nx;
    f->nw = nw;
    f->ny = ny;
    f->Q = calloc((size_t)nw * (size_t)nw, sizeof *f->Q);
    f->R = calloc((size_t)ny * (size_t)ny, sizeof *f->R);
    f->P0 = calloc((size_t)nx * (size_t)nx, sizeof *f->P0);
    f->x0 = calloc((size_t)nx, sizeof *f->x0);
    return f->Q && f->R && f->P0 && f->x0 ? EILC_OK : EILC_ERR_NOMEM;
}

size_t eilc_estimator_spec_bytes(const eilc_estimator_spec *spec, int nx, int nw, int ny,
                                 int nx_true, long N)
{
    const eilc_estimator_info *info = eilc_estimator_get((eilc_estimator_type)spec->type);
    if (!info)
        return 0;
    const eilc_est_settings s = {.model = {.nx = nx, .ny = ny, .nw = nw},
                                 .nx_true = nx_true,
                                 .smoother = spec->smoother,
                                 .N = N,
                                 .own = spec->own.bytes};
    return info->ops->bytes(&s);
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

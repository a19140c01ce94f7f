/* The registry of plants, the trial record and what every plant shares (plant.h). */
#include "plants/plant.h"

#include <stdio.h>
#include <string.h>

#include "math/linalg.h"

static const eilc_plant_class *const registry[] = {
#define EILC_X_PLANT_ENTRY(id, name, cls) &cls,
    EILC_PLANT_LIST(EILC_X_PLANT_ENTRY)
#undef EILC_X_PLANT_ENTRY
};

const char *const eilc_plant_type_names[EILC_PLANT_COUNT] = {
#define EILC_X_PLANT_NAME(id, name, cls) name,
    EILC_PLANT_LIST(EILC_X_PLANT_NAME)
#undef EILC_X_PLANT_NAME
};

const eilc_plant_class *eilc_plant_class_of(int t)
{
    return (unsigned)t < EILC_PLANT_COUNT ? registry[t] : NULL;
}

const char *eilc_plant_type_name(int t)
{
    return (unsigned)t < EILC_PLANT_COUNT ? eilc_plant_type_names[t] : "unknown";
}

const eilc_plant_ops *eilc_plant_ops_of(int t)
{
    return (unsigned)t < EILC_PLANT_COUNT ? registry[t]->ops : NULL;
}

int eilc_plant_estimators(int t, eilc_estimator_type *out, int max)
{
    return (unsigned)t < EILC_PLANT_COUNT ? eilc_estimators_of(registry[t]->offers, out, max) : 0;
}

bool eilc_plant_fits(int t, eilc_estimator_type e)
{
    return (unsigned)t < EILC_PLANT_COUNT && eilc_estimator_fits(e, registry[t]->offers);
}

bool eilc_plant_direct(eilc_estimator_type t)
{
    return eilc_estimator_has(t, EILC_EST_MEASURED) && !eilc_estimator_has(t, EILC_EST_TRUTH);
}

void eilc_plant_dims_of(const eilc_plant_sizes *s, const eilc_estimator_spec *est,
                        eilc_plant_dims *d)
{
    const eilc_estimator_type t = (eilc_estimator_type)est->type;
    const bool cov = eilc_estimator_has(t, EILC_EST_COVARIANCE);
    const bool direct = eilc_plant_direct(t);
    *d = (eilc_plant_dims){
        .nu = s->nu,
        .nz = s->nz,
        .nx = s->nx,
        /* the estimate: the model's states for a filter, the true state for the truth */
        .nxh = eilc_estimator_has(t, EILC_EST_FILTER) ? s->nxm
               : eilc_estimator_has(t, EILC_EST_TRUTH) ? s->nx
                                                       : 0,
        .ny = s->ny,
        .n = s->n,
        .has_d = s->has_d,
        .covariance = cov,
        /* T is the model's; Sigma_e is data-independent for a Kalman filter (and so is its
         * smoothed P(t|N-1)), absent without a covariance */
        .constant = s->linear && (!cov || eilc_estimator_has(t, EILC_EST_FIXED_COVARIANCE)),
        .covariance_name =
            est->smoother == EILC_SMOOTHER_RTS ? s->smoothed_covariance_name : s->covariance_name,
        .nmeas = direct ? s->nz : s->ny};
}

eilc_status eilc_plant_prepare(int t, const eilc_plant_config *pc, bool direct, eilc_plant *p,
                               eilc_error *err)
{
    memset(p, 0, sizeof *p);
    p->ops = eilc_plant_ops_of(t);
    if (!p->ops)
        return eilc_error_set(err, EILC_ERR_BUG, "unknown plant type %d", t);
    p->ops->sizes(pc, direct, &p->sizes);
    p->direct = direct;
    return p->ops->prepare(pc, direct, &p->setup, err);
}

void eilc_plant_release(eilc_plant *p)
{
    if (p->ops && p->setup)
        p->ops->release(p->setup);
    memset(p, 0, sizeof *p);
}

/* The record's arrays, in the order of eilc_trial_record. */
enum { RECORD_NPARTS = 6 };

static void record_sizes(const eilc_plant_dims *d, long N, unsigned parts,
                         size_t sizes[RECORD_NPARTS])
{
    const size_t n = (size_t)N, nz = (size_t)d->nz;
    sizes[0] = n * (size_t)d->nxh;
    sizes[1] = n * nz;
    sizes[2] = n * nz;
    sizes[3] = d->covariance ? n * nz * nz : 0;
    sizes[4] = (parts & EILC_RECORD_GAIN) ? n * (size_t)d->nxh * (size_t)d->ny : 0;
    sizes[5] = (parts & EILC_RECORD_MEASUREMENTS) ? n * (size_t)d->nmeas : 0;
}

size_t eilc_trial_record_bytes(const eilc_plant_dims *d, long N, unsigned parts)
{
    size_t sizes[RECORD_NPARTS], total = 0;
    record_sizes(d, N, parts, sizes);
    for (int i = 0; i < RECORD_NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total;
}

eilc_status eilc_trial_record_alloc(eilc_trial_record *rec, const eilc_plant_dims *d, long N,
                                    unsigned parts)
{
    memset(rec, 0, sizeof *rec);
    size_t sizes[RECORD_NPARTS];
    record_sizes(d, N, parts, sizes);
    double **const ptrs[RECORD_NPARTS] = {&rec->xhat,  &rec->z, &rec->zhat,
                                          &rec->Sigma, &rec->K, &rec->y};
    rec->block = eilc_alloc_parts(RECORD_NPARTS, sizes, ptrs);
    if (!rec->block)
        return EILC_ERR_NOMEM;
    /* the arrays a plant does not fill are absent, not empty */
    for (int i = 0; i < RECORD_NPARTS; i++)
        if (sizes[i] == 0)
            *ptrs[i] = NULL;
    rec->N = N;
    return EILC_OK;
}

void eilc_trial_record_free(eilc_trial_record *rec)
{
    eilc_free(rec->block);
    memset(rec, 0, sizeof *rec);
}

void eilc_plant_trace_columns(int nu, int nz, char *buf, size_t cap)
{
    if (nu == 1 && nz == 1) {
        snprintf(buf, cap, ",r,u,z,z_hat,var_z");
        return;
    }
    const char *names[] = {"r", "u", "z", "z_hat", "var_z"};
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < 5; k++)
        for (int i = 0; i < (k == 1 ? nu : nz) && o < cap; i++)
            o += (size_t)snprintf(buf + o, cap - o, ",%s%d", names[k], i + 1);
}

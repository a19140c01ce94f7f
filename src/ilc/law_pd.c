/* The PD law with a lead (law.h): u_{k+1}(t) = u_k(t) + kp e(t+d) + kd (e(t+d) - e(t+d-1)), with
 * e = 0 outside t = 0..N-1. It needs no workspace and does not look at T or W. */
#include "ilc/law.h"

#include <string.h>

static size_t pd_bytes(const eilc_law_dims *d)
{
    (void)d;
    return 0;
}

static eilc_status pd_create(const eilc_law_dims *d, void **ws)
{
    (void)d;
    *ws = NULL;
    return EILC_OK;
}

static void pd_destroy(void *ws)
{
    (void)ws;
}

/* Does gain g map nz errors to nu inputs? */
static bool fits(const eilc_law_gain *g, int nu, int nz)
{
    return g->rows == 0 ? nu == nz : g->rows == nu && g->cols == nz;
}

static eilc_status pd_update(void *ws, const eilc_law_settings *s, const eilc_law_problem *p,
                             double *u_next, eilc_error *err)
{
    (void)ws;
    const eilc_law_pd_settings *pd = &s->pd;
    const long N = p->sys->N, d = pd->lead;
    const int nu = p->sys->nu, nz = p->sys->nz;
    if (!fits(&pd->kp, nu, nz) || !fits(&pd->kd, nu, nz) || d < 0 || nz > EILC_LAW_SIZE_MAX)
        return eilc_error_set(err, EILC_ERR_BUG, "pd: gains or lead that do not fit the plant");
    const double zero[EILC_LAW_SIZE_MAX] = {0};
    double de[EILC_LAW_SIZE_MAX];
    for (long t = 0; t < N; t++) {
        /* e(t+d) and e(t+d-1), 0 outside the trial */
        const long s1 = t + d, s0 = t + d - 1;
        const double *e1 = s1 < N ? p->e + (size_t)s1 * (size_t)nz : zero;
        const double *e0 = s0 >= 0 && s0 < N ? p->e + (size_t)s0 * (size_t)nz : zero;
        for (int i = 0; i < nz; i++)
            de[i] = e1[i] - e0[i];
        double *ut = u_next + (size_t)t * (size_t)nu;
        memcpy(ut, p->u + (size_t)t * (size_t)nu, sizeof(double) * (size_t)nu);
        eilc_law_gain_apply(&pd->kp, nu, nz, e1, ut, true);
        eilc_law_gain_apply(&pd->kd, nu, nz, de, ut, true);
    }
    return EILC_OK;
}

const eilc_law_ops eilc_law_pd_ops = {
    .workspace_bytes = pd_bytes,
    .create = pd_create,
    .destroy = pd_destroy,
    .update = pd_update,
};

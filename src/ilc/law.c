/* The registry of learning laws, their settings' rules and the update every law goes through
 * (law.h). */
#include "ilc/law.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/qfilter.h"
#include "math/linalg.h"

const char *const eilc_law_names[EILC_LAW_COUNT] = {
#define EILC_X_LAW_NAME(id, name, ops) name,
    EILC_LAW_LIST(EILC_X_LAW_NAME)
#undef EILC_X_LAW_NAME
};

static const eilc_law_ops *const law_ops[EILC_LAW_COUNT] = {
#define EILC_X_LAW_OPS(id, name, ops) ops,
    EILC_LAW_LIST(EILC_X_LAW_OPS)
#undef EILC_X_LAW_OPS
};

const char *eilc_law_name(eilc_law_type t)
{
    return (unsigned)t < EILC_LAW_COUNT ? eilc_law_names[t] : "unknown";
}

const eilc_law_ops *eilc_law_ops_of(eilc_law_type t)
{
    return (unsigned)t < EILC_LAW_COUNT ? law_ops[t] : NULL;
}

eilc_law_gain eilc_law_gain_scalar(double value)
{
    eilc_law_gain g;
    memset(&g, 0, sizeof g);
    g.value = value;
    return g;
}

double eilc_law_gain_at(const eilc_law_gain *g, int i, int j)
{
    if (g->rows == 0)
        return i == j ? g->value : 0.0;
    return EILC_AT(g->M, g->rows, i, j);
}

void eilc_law_gain_apply(const eilc_law_gain *g, int nr, int nc, const double *x, double *out,
                         bool add)
{
    if (g->rows == 0) { /* a scalar times the identity (nr = nc) */
        for (int i = 0; i < nr; i++)
            out[i] = (add ? out[i] : 0.0) + g->value * x[i];
        return;
    }
    for (int i = 0; i < nr; i++) {
        double s = add ? out[i] : 0.0;
        for (int j = 0; j < nc; j++)
            s += EILC_AT(g->M, nr, i, j) * x[j];
        out[i] = s;
    }
}

void eilc_law_defaults(eilc_law_settings *s, int nu, double *Wu)
{
    memset(s, 0, sizeof *s);
    s->type = EILC_LAW_NORM_OPTIMAL;
    s->solver = EILC_SOLVER_LIFTED;
    memset(Wu, 0, sizeof(double) * (size_t)nu * (size_t)nu);
    for (int i = 0; i < nu; i++)
        EILC_AT(Wu, nu, i, i) = 0.1;
    s->norm_optimal.Wu = Wu;
    s->norm_optimal.lambda = 1.0;
    s->pd.kp = eilc_law_gain_scalar(0.0);
    s->pd.kd = eilc_law_gain_scalar(0.0);
    s->pd.lead = 1;
    s->gradient.beta = eilc_law_gain_scalar(0.0);
    s->q_filter.enabled = false;
    s->q_filter.cutoff = 0.0;
}

/* A gain's rules: its size (a scalar needs a square map, nr = nc) and finite entries. */
static int check_gain(const eilc_law_gain *g, const char *law, const char *key, int nr, int nc,
                      const char *rname, const char *cname, eilc_error *err)
{
    int bad = 0;
    if (g->rows == 0) {
        if (nr != nc) {
            eilc_error_set(err, EILC_ERR_CONFIG,
                           "%s.%s: a scalar gain needs %s = %s (here %s = %d, %s = %d): give a "
                           "%d x %d matrix",
                           law, key, rname, cname, rname, nr, cname, nc, nr, nc);
            bad++;
        }
        if (!isfinite(g->value)) {
            eilc_error_set(err, EILC_ERR_CONFIG, "%s.%s = %g is not finite", law, key, g->value);
            bad++;
        }
        return bad;
    }
    if (g->rows != nr || g->cols != nc) {
        eilc_error_set(err, EILC_ERR_CONFIG,
                       "%s.%s is %d x %d, but must be a scalar or %s x %s = %d x %d", law, key,
                       g->rows, g->cols, rname, cname, nr, nc);
        return bad + 1;
    }
    for (int i = 0; i < nr * nc; i++)
        if (!isfinite(g->M[i])) {
            eilc_error_set(err, EILC_ERR_CONFIG, "%s.%s[%d][%d] = %g is not finite", law, key,
                           i % nr, i / nr, g->M[i]);
            return bad + 1;
        }
    return bad;
}

eilc_status eilc_law_check(const eilc_law_settings *s, int nu, int nz, eilc_error *err)
{
    int bad = 0;
    const char *name = eilc_law_name(s->type);
    if ((unsigned)s->type >= EILC_LAW_COUNT)
        return eilc_error_set(err, EILC_ERR_CONFIG, "unknown learning law %d", (int)s->type);
    if ((unsigned)s->solver >= EILC_SOLVER_COUNT) {
        eilc_error_set(err, EILC_ERR_CONFIG, "unknown solver %d", (int)s->solver);
        bad++;
    }
    if (nu < 1 || nz < 1 || nu > EILC_LAW_SIZE_MAX || nz > EILC_LAW_SIZE_MAX)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "the learning laws take 1 to %d inputs and outputs (here nu = %d, "
                              "nz = %d)",
                              EILC_LAW_SIZE_MAX, nu, nz);
    switch (s->type) {
    case EILC_LAW_NORM_OPTIMAL: {
        const eilc_law_norm_optimal_settings *no = &s->norm_optimal;
        if (!(no->lambda >= 0.0) || !isfinite(no->lambda)) {
            eilc_error_set(err, EILC_ERR_CONFIG, "%s.lambda = %g: must be >= 0 and finite", name,
                           no->lambda);
            bad++;
            break;
        }
        /* Wu + lambda I > 0 (the Hessian's and the Riccati recursion's g's floor) */
        double *R = no->Wu ? malloc(sizeof(double) * (size_t)nu * (size_t)nu) : NULL;
        if (!R) {
            eilc_error_set(err, no->Wu ? EILC_ERR_NOMEM : EILC_ERR_CONFIG,
                           no->Wu ? "out of memory" : "%s: no Wu", name);
            bad++;
            break;
        }
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++)
                EILC_AT(R, nu, i, j) = EILC_AT(no->Wu, nu, i, j) + (i == j ? no->lambda : 0.0);
        const bool pd = eilc_small_chol(nu, R) == EILC_OK;
        free(R);
        if (!pd) {
            eilc_error_set(err, EILC_ERR_CONFIG,
                           "%s: Wu + lambda I is not positive definite (lambda = %g): lambda > 0 "
                           "or a positive definite Wu is needed",
                           name, no->lambda);
            bad++;
        }
        break;
    }
    case EILC_LAW_PD:
        bad += check_gain(&s->pd.kp, name, "kp", nu, nz, "nu", "nz", err);
        bad += check_gain(&s->pd.kd, name, "kd", nu, nz, "nu", "nz", err);
        if (s->pd.lead < 0) {
            eilc_error_set(err, EILC_ERR_CONFIG, "%s.lead = %ld: must be >= 0 (samples)", name,
                           s->pd.lead);
            bad++;
        }
        break;
    case EILC_LAW_GRADIENT:
        bad += check_gain(&s->gradient.beta, name, "beta", nu, nu, "nu", "nu", err);
        break;
    default:
        break;
    }
    if (s->q_filter.enabled && (!(s->q_filter.cutoff > 0.0) || !isfinite(s->q_filter.cutoff))) {
        eilc_error_set(err, EILC_ERR_CONFIG, "q_filter.cutoff = %g Hz: must be > 0 and finite",
                       s->q_filter.cutoff);
        bad++;
    }
    return bad ? EILC_ERR_CONFIG : EILC_OK;
}

eilc_status eilc_law_update(void *ws, const eilc_law_settings *s, const eilc_law_problem *p,
                            double *u_next, eilc_error *err)
{
    const eilc_law_ops *ops = eilc_law_ops_of(s->type);
    if (!ops)
        return eilc_error_set(err, EILC_ERR_BUG, "unknown learning law %d", (int)s->type);
    const long N = p->sys->N;
    const int nu = p->sys->nu;
    eilc_status st = ops->update(ws, s, p, u_next, err);
    if (st != EILC_OK)
        return st;
    /* u_{k+1} <- Qf[u_{k+1}] (qfilter.h), every input component over the trial */
    if (s->q_filter.enabled)
        eilc_qfilter_apply(eilc_qfilter_pole(s->q_filter.cutoff, p->Ts), N, nu, u_next);
    /* a law that diverges grows until it overflows: the number that leaves is finite */
    for (long i = 0; i < N * nu; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the %s law produced a non-finite u_{k+1} (%g at t = %ld, input "
                                  "%ld): the learning diverged (a gain too large for the plant?)",
                                  eilc_law_name(s->type), u_next[i], i / nu, i % nu + 1);
    return EILC_OK;
}

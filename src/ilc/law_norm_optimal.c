/* The norm-optimal law (law.h): the update (33) as ilc.c (lifted) and riccati.c (O(N)) solve it,
 * unchanged, followed by the check that the solution satisfies its optimality condition; with
 * bounds, the constrained optimum of the same objective (qp.h) by the interior-point method of
 * qp_riccati.c or qp_lifted.c, whose answer passes eilc_qp_check. */
#include "ilc/law.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/qp_lifted.h"
#include "ilc/qp_riccati.h"
#include "ilc/riccati.h"
#include "math/linalg.h"

/* Samples of the optimality condition checked after every update. */
enum { CHECK_SAMPLES = 4 };

typedef struct {
    bool has_lifted, has_riccati, has_qp;
    eilc_ilc_ws ilc;          ///< the lifted solver's (has_lifted)
    eilc_riccati_ws ric;      ///< the Riccati solver's (has_riccati)
    eilc_qp_lifted_ws qpl;    ///< the constrained update's, dense (has_qp and has_lifted)
    eilc_qp_riccati_ws qpr;   ///< the constrained update's, O(N) (has_qp and has_riccati)
    double *block;       ///< we, work
    double *we;          ///< U e, N nz (the lifted solver's right-hand side)
    double *work;        ///< T's impulses, then the check of the solution (never both at once)
    int factored_tag;    ///< the tag whose H factor ilc holds, or -1
} no_ws;

/* Doubles of we and of work: we and T's impulses only for the lifted solver; the check of the
 * solution for either. */
static void sizes_of(const eilc_law_dims *d, size_t sizes[2])
{
    const eilc_ltv sys = {.N = d->N, .n = d->n, .nu = d->nu, .nz = d->nz};
    sizes[0] = d->lifted ? (size_t)d->N * (size_t)d->nz : 0;
    sizes[1] = d->lifted ? eilc_lifted_work_size(&sys) : 0;
    if (eilc_ilc_check_work_size(&sys) > sizes[1])
        sizes[1] = eilc_ilc_check_work_size(&sys);
}

/* (U T)' is built in H's storage when it is square upper triangular — unless the factor of H is
 * kept across updates (a constant T and W), which needs it apart. */
static bool in_place(const eilc_law_dims *d)
{
    return eilc_lifted_shape_is_triangular(d->nu, d->nz, d->has_d) && !d->constant;
}

static size_t no_bytes(const eilc_law_dims *d)
{
    size_t sizes[2];
    sizes_of(d, sizes);
    size_t bytes = sizeof(no_ws) + sizeof(double) * (sizes[0] + sizes[1]);
    if (d->lifted)
        bytes += eilc_ilc_ws_bytes(d->N * d->nu, d->N * d->nz, in_place(d));
    if (d->riccati)
        bytes += eilc_riccati_ws_bytes(d->N, d->n, d->nu, d->nz);
    if (d->constrained && d->lifted)
        bytes += eilc_qp_lifted_ws_bytes(d->N, d->n, d->nu, d->nz);
    if (d->constrained && d->riccati)
        bytes += eilc_qp_riccati_ws_bytes(d->N, d->n, d->nu, d->nz);
    return bytes;
}

static void no_destroy(void *p)
{
    no_ws *ws = p;
    if (!ws)
        return;
    if (ws->has_lifted)
        eilc_ilc_ws_free(&ws->ilc);
    if (ws->has_riccati)
        eilc_riccati_ws_free(&ws->ric);
    if (ws->has_qp && ws->has_lifted)
        eilc_qp_lifted_ws_free(&ws->qpl);
    if (ws->has_qp && ws->has_riccati)
        eilc_qp_riccati_ws_free(&ws->qpr);
    eilc_free(ws->block);
    free(ws);
}

static eilc_status no_create(const eilc_law_dims *d, void **out)
{
    *out = NULL;
    no_ws *ws = calloc(1, sizeof *ws);
    if (!ws)
        return EILC_ERR_NOMEM;
    ws->factored_tag = -1;
    size_t sizes[2];
    sizes_of(d, sizes);
    double **const parts[2] = {&ws->we, &ws->work};
    eilc_status st = (ws->block = eilc_alloc_parts(2, sizes, parts)) ? EILC_OK : EILC_ERR_NOMEM;
    if (st == EILC_OK && d->lifted) {
        st = eilc_ilc_ws_alloc(&ws->ilc, d->N * d->nu, d->N * d->nz, in_place(d));
        ws->has_lifted = st == EILC_OK;
    }
    if (st == EILC_OK && d->riccati) {
        st = eilc_riccati_ws_alloc(&ws->ric, d->N, d->n, d->nu, d->nz);
        ws->has_riccati = st == EILC_OK;
    }
    if (st == EILC_OK && d->constrained) {
        if (d->lifted)
            st = eilc_qp_lifted_ws_alloc(&ws->qpl, d->N, d->n, d->nu, d->nz);
        if (st == EILC_OK && d->riccati)
            st = eilc_qp_riccati_ws_alloc(&ws->qpr, d->N, d->n, d->nu, d->nz);
        ws->has_qp = true; /* the frees are safe on what was not allocated */
    }
    if (st != EILC_OK) {
        no_destroy(ws);
        return st;
    }
    *out = ws;
    return EILC_OK;
}

/* The constrained optimum (qp.h) of the objective of (33) with the settings' bounds; its answer
 * is checked by the solver (eilc_qp_check) before it is returned. */
static eilc_status constrained(no_ws *ws, const eilc_law_settings *s, const eilc_law_problem *pr,
                               double *u_next, eilc_qp_info *info, eilc_error *err)
{
    const eilc_law_norm_optimal_settings *no = &s->norm_optimal;
    eilc_qp_problem qp = {.sys = pr->sys,
                          .U = pr->U,
                          .e = pr->e,
                          .zhat = pr->zhat,
                          .u = pr->u,
                          .Wu = no->Wu,
                          .lambda = no->lambda,
                          .bounds = no->bounds};
    qp.bounds.Ts = pr->Ts;
    if ((no->bounds.z_min || no->bounds.z_max) && !pr->zhat)
        return eilc_error_set(err, EILC_ERR_BUG, "norm_optimal: output bounds without z_hat");
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    if (s->solver == EILC_SOLVER_RICCATI) {
        if (!ws->has_qp || !ws->has_riccati)
            return eilc_error_set(err, EILC_ERR_BUG, "norm_optimal: no constrained workspace");
        return eilc_qp_riccati_solve(&ws->qpr, &qp, &set, u_next, info, err);
    }
    if (!ws->has_qp || !ws->has_lifted)
        return eilc_error_set(err, EILC_ERR_BUG, "norm_optimal: no constrained workspace");
    return eilc_qp_lifted_solve(&ws->qpl, &qp, &set, u_next, info, err);
}

/* The clipping baseline: u_next, the unconstrained update, clipped sample by sample from t = 0
 * to the input bounds and to the rate bound from the clipped u_next(t-1) (the rate first, then
 * the input bounds: since u_next(t-1) meets both, so does the result); the rows it moved are
 * counted as active. */
static void clip(const eilc_qp_bounds *b, long N, int nu, double *u_next, eilc_qp_info *info)
{
    long moved_u = 0, moved_du = 0, first_u = -1, first_du = -1;
    for (long t = 0; t < N; t++)
        for (int l = 0; l < nu; l++) {
            double *v = &u_next[t * nu + l];
            const double was = *v;
            if (t > 0 && b->du_max) {
                const double prev = u_next[(t - 1) * nu + l], d = b->du_max[l] * b->Ts;
                *v = fmin(fmax(*v, prev - d), prev + d);
                if (*v != was && moved_du++ == 0)
                    first_du = t;
            }
            const double after = *v;
            if (b->u_min)
                *v = fmax(*v, b->u_min[l]);
            if (b->u_max)
                *v = fmin(*v, b->u_max[l]);
            if (*v != after && moved_u++ == 0)
                first_u = t;
        }
    *info = (eilc_qp_info){.active = moved_u + moved_du,
                           .active_u = moved_u,
                           .active_du = moved_du,
                           .first_u = first_u,
                           .first_du = first_du,
                           .first_z = -1};
}

static eilc_status no_update(void *p, const eilc_law_settings *s, const eilc_law_problem *pr,
                             double *u_next, eilc_error *err)
{
    no_ws *ws = p;
    const eilc_ltv *sys = pr->sys;
    const eilc_law_norm_optimal_settings *no = &s->norm_optimal;
    const long N = sys->N;
    const int nu = sys->nu, nz = sys->nz;
    eilc_qp_info none = {0};
    if (pr->qp)
        *pr->qp = none;
    const bool bounded = eilc_qp_bounds_any(&no->bounds, nu, nz);
    if (bounded && !no->clip)
        return constrained(ws, s, pr, u_next, pr->qp ? pr->qp : &none, err);
    eilc_status st;
    if (s->solver == EILC_SOLVER_RICCATI) {
        if (!ws->has_riccati)
            return eilc_error_set(err, EILC_ERR_BUG, "norm_optimal: no Riccati workspace");
        st = eilc_riccati_update(&ws->ric, sys, pr->U, pr->e, pr->u, no->Wu, no->lambda, u_next,
                                 err);
    } else {
        if (!ws->has_lifted)
            return eilc_error_set(err, EILC_ERR_BUG, "norm_optimal: no lifted workspace");
        /* we = U e, the weighted estimated error */
        const size_t b = (size_t)nz * (size_t)nz;
        for (long t = 0; t < N; t++)
            eilc_small_upper_mul(nz, 1, pr->U ? pr->U + (size_t)t * b : NULL,
                                 pr->e + (size_t)t * (size_t)nz, ws->we + (size_t)t * (size_t)nz);
        /* Mt = (U T)', kept with H's factor while T and W stay those of this tag's last update
         * (only when Mt has its own storage) */
        ws->ilc.reuse = pr->constant && !ws->ilc.triangular;
        if (!ws->ilc.reuse || ws->factored_tag != pr->tag) {
            ws->ilc.factored = false;
            eilc_lifted_build_transposed(sys, pr->U, ws->ilc.Mt, (size_t)(N * nu), ws->work);
            ws->factored_tag = ws->ilc.reuse ? pr->tag : -1;
        }
        st = eilc_ilc_update_lifted(&ws->ilc, ws->we, pr->u, nu, no->Wu, no->lambda, u_next, err);
    }
    if (st != EILC_OK)
        return st;
    /* whichever solver: does u_{k+1} satisfy the optimality condition of (33)? */
    long at = 0;
    double ratio = eilc_ilc_check_optimality(sys, pr->U, pr->e, pr->u, u_next, no->Wu, no->lambda,
                                             CHECK_SAMPLES, &at, ws->work);
    if (isinf(ratio))
        return eilc_error_set(err, EILC_STATUS_ILL_CONDITIONED,
                              "u_{k+1} from the %s solver cannot be checked: the lifted system's "
                              "response to it is not finite near sample %ld (a system that grows "
                              "too fast over the trial: an unstable model?)",
                              eilc_solver_name(s->solver), at);
    if (!(ratio <= EILC_OPTIMALITY_RATIO_MAX))
        return eilc_error_set(err, EILC_STATUS_ILL_CONDITIONED,
                              "u_{k+1} from the %s solver does not solve the ILC problem: its "
                              "optimality condition at sample %ld is off by %.3g times the "
                              "rounding of its terms (up to %.0e is accepted)",
                              eilc_solver_name(s->solver), at, ratio, EILC_OPTIMALITY_RATIO_MAX);
    if (bounded) { /* the clipping baseline */
        eilc_qp_bounds b = no->bounds;
        b.Ts = pr->Ts;
        clip(&b, N, nu, u_next, pr->qp ? pr->qp : &none);
    }
    return EILC_OK;
}

const eilc_law_ops eilc_law_norm_optimal_ops = {
    .workspace_bytes = no_bytes,
    .create = no_create,
    .destroy = no_destroy,
    .update = no_update,
};

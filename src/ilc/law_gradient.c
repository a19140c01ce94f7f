/* The gradient law (law.h): u_{k+1} = u_k + beta T'W e, the steepest-descent step on
 * |e - T du|^2_W at du = 0, with T and W = blockdiag(U(t)'U(t)) those of the norm-optimal update.
 *
 * T'W e is formed in one of two ways, by the case's solver:
 *   lifted   g = (U T)' (U e), with (U T)' built as lifted.h builds it (O(N^2 n), N^2 nu nz
 *            doubles; kept while T and W are constant);
 *   riccati  the adjoint of the lifted system, backward in time, O(N n^2): with
 *            v(t) = U(t)'U(t) e(t),
 *              g(t) = D(t)'v(t) + B(t)'mu(t+1),  mu(t) = C(t)'v(t) + A(t)'mu(t+1),  mu(N) = 0,
 *            since (T'v)(j) = D(j)'v(j) + sum_{t>j} B(j)'A(j+1)'...A(t-1)'C(t)'v(t).
 */
#include "ilc/law.h"

#include <cblas.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

typedef struct {
    double *block;  ///< everything below, one allocation
    double *Mt;     ///< (U T)', N nu x N nz (ld N nu): lifted only
    double *work;   ///< T's impulses: lifted only
    double *we;     ///< U e, N nz: lifted only
    double *g;      ///< T'W e, N nu
    double *mu, *mn; ///< the adjoint state mu(t+1), mu(t): n each
    double *v;      ///< U'U e(t), nz
    bool lifted;    ///< Mt, work and we exist
    int kept_tag;   ///< the tag whose (U T)' Mt holds, or -1
} grad_ws;

enum { NPARTS = 7 };

static void part_sizes(const eilc_law_dims *d, size_t sizes[NPARTS])
{
    const eilc_ltv sys = {.N = d->N, .n = d->n, .nu = d->nu, .nz = d->nz};
    const size_t Nu = (size_t)d->N * (size_t)d->nu, Nz = (size_t)d->N * (size_t)d->nz;
    sizes[0] = d->lifted ? Nu * Nz : 0;
    sizes[1] = d->lifted ? eilc_lifted_work_size(&sys) : 0;
    sizes[2] = d->lifted ? Nz : 0;
    sizes[3] = Nu;
    sizes[4] = (size_t)d->n;
    sizes[5] = (size_t)d->n;
    sizes[6] = (size_t)d->nz;
}

static size_t grad_bytes(const eilc_law_dims *d)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(d, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(grad_ws) + sizeof(double) * total;
}

static void grad_destroy(void *p)
{
    grad_ws *ws = p;
    if (!ws)
        return;
    eilc_free(ws->block);
    free(ws);
}

static eilc_status grad_create(const eilc_law_dims *d, void **out)
{
    *out = NULL;
    grad_ws *ws = calloc(1, sizeof *ws);
    if (!ws)
        return EILC_ERR_NOMEM;
    size_t sizes[NPARTS];
    part_sizes(d, sizes);
    double **const parts[NPARTS] = {&ws->Mt, &ws->work, &ws->we, &ws->g, &ws->mu, &ws->mn, &ws->v};
    if (!(ws->block = eilc_alloc_parts(NPARTS, sizes, parts))) {
        grad_destroy(ws);
        return EILC_ERR_NOMEM;
    }
    ws->lifted = d->lifted;
    ws->kept_tag = -1;
    *out = ws;
    return EILC_OK;
}

/* g = T'W e by the adjoint recursion (file comment), O(N n^2). */
static void adjoint(grad_ws *ws, const eilc_ltv *sys, const double *U, const double *e)
{
    const int n = sys->n, nu = sys->nu, nz = sys->nz;
    const size_t b = (size_t)nz * (size_t)nz;
    double *mu = ws->mu, *mn = ws->mn, *v = ws->v;
    memset(mu, 0, sizeof(double) * (size_t)n); /* mu(N) = 0 */
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *Ut = U ? U + (size_t)t * b : NULL;
        const double *et = e + (size_t)t * (size_t)nz;
        /* v = U'(U e(t)): U upper triangular, (U'x)_i = sum_{k <= i} U(k, i) x_k */
        double Ue[EILC_LAW_SIZE_MAX];
        eilc_small_upper_mul(nz, 1, Ut, et, Ue);
        for (int i = 0; i < nz; i++) {
            double s = Ut ? 0.0 : Ue[i];
            if (Ut)
                for (int k = 0; k <= i; k++)
                    s += EILC_AT(Ut, nz, k, i) * Ue[k];
            v[i] = s;
        }
        /* g(t) = D'v + B'mu(t+1) */
        double *gt = ws->g + (size_t)t * (size_t)nu;
        for (int l = 0; l < nu; l++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(B, n, k, l) * mu[k];
            if (D)
                for (int i = 0; i < nz; i++)
                    s += EILC_AT(D, nz, i, l) * v[i];
            gt[l] = s;
        }
        /* mu(t) = C'v + A'mu(t+1) */
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, k, j) * mu[k];
            for (int i = 0; i < nz; i++)
                s += EILC_AT(C, nz, i, j) * v[i];
            mn[j] = s;
        }
        double *sw = mu;
        mu = mn;
        mn = sw;
    }
}

static eilc_status grad_update(void *p, const eilc_law_settings *s, const eilc_law_problem *pr,
                               double *u_next, eilc_error *err)
{
    grad_ws *ws = p;
    const eilc_ltv *sys = pr->sys;
    const long N = sys->N;
    const int nu = sys->nu, nz = sys->nz;
    const eilc_law_gain *beta = &s->gradient.beta;
    if (nz > EILC_LAW_SIZE_MAX || (beta->rows != 0 && (beta->rows != nu || beta->cols != nu)))
        return eilc_error_set(err, EILC_ERR_BUG, "gradient: a beta that does not fit the plant");
    if (s->solver == EILC_SOLVER_RICCATI) {
        adjoint(ws, sys, pr->U, pr->e);
    } else {
        if (!ws->lifted)
            return eilc_error_set(err, EILC_ERR_BUG, "gradient: no lifted workspace");
        const size_t b = (size_t)nz * (size_t)nz, ld = (size_t)N * (size_t)nu;
        if (!pr->constant || ws->kept_tag != pr->tag) {
            eilc_lifted_build_transposed(sys, pr->U, ws->Mt, ld, ws->work);
            ws->kept_tag = pr->constant ? pr->tag : -1;
        }
        /* g = (U T)' (U e) */
        for (long t = 0; t < N; t++)
            eilc_small_upper_mul(nz, 1, pr->U ? pr->U + (size_t)t * b : NULL,
                                 pr->e + (size_t)t * (size_t)nz, ws->we + (size_t)t * (size_t)nz);
        cblas_dgemv(CblasColMajor, CblasNoTrans, (int)ld, (int)(N * nz), 1.0, ws->Mt, (int)ld,
                    ws->we, 1, 0.0, ws->g, 1);
    }
    /* u_{k+1}(t) = u_k(t) + beta g(t) */
    for (long t = 0; t < N; t++) {
        double *ut = u_next + (size_t)t * (size_t)nu;
        memcpy(ut, pr->u + (size_t)t * (size_t)nu, sizeof(double) * (size_t)nu);
        eilc_law_gain_apply(beta, nu, nu, ws->g + (size_t)t * (size_t)nu, ut, true);
    }
    return EILC_OK;
}

const eilc_law_ops eilc_law_gradient_ops = {
    .workspace_bytes = grad_bytes,
    .create = grad_create,
    .destroy = grad_destroy,
    .update = grad_update,
};

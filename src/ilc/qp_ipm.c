/* Primal-dual interior-point method (Mehrotra predictor-corrector) for the constrained ILC
 * update, written once for both solvers (qp_ipm.h). */
#include "ilc/qp_ipm.h"

#include <math.h>
#include <string.h>

#include "math/linalg.h"

enum { NROW = 19, NU_ = 9, NZ_ = 4 };

size_t eilc_qp_ipm_doubles(long N, int n, int nu, int nz)
{
    const size_t nr = (size_t)eilc_qp_rows(N, nu, nz);
    return NROW * nr + NU_ * (size_t)N * (size_t)nu + NZ_ * (size_t)N * (size_t)nz +
           eilc_qp_check_work_size(N, n, nu, nz);
}

eilc_status eilc_qp_ipm_alloc(eilc_qp_ipm *m, long N, int n, int nu, int nz)
{
    memset(m, 0, sizeof *m);
    if (N < 1 || n < 1 || nu < 1 || nz < 1 || n > EILC_SMALL_MAX || nu > EILC_SMALL_MAX ||
        nz > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    const size_t nr = (size_t)eilc_qp_rows(N, nu, nz), su = (size_t)N * (size_t)nu,
                 sz = (size_t)N * (size_t)nz;
    enum { PARTS = NROW + NU_ + NZ_ + 1 };
    const size_t sizes[PARTS] = {nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr, nr,
                                 su, su, su, su, su, su, su, su, su, sz, sz, sz, sz,
                                 eilc_qp_check_work_size(N, n, nu, nz)};
    double *aa = NULL;
    double **const parts[PARTS] = {&m->lb,  &m->ub, &m->hl, &m->hu,  &m->c,   &m->sl,  &m->su, &m->zl,
                                   &m->zu,  &m->dsl, &m->dsu, &m->dzl, &m->dzu, &m->rcl,
                                   &m->rcu, &m->dc,  &m->sig, &m->w,   &m->y,  &m->v,
                                   &m->dv,  &m->bf,  &m->bb,  &m->g1,  &m->g2, &m->rd, &m->vbest, &m->vp,
                                   &m->tv,  &m->af,  &m->dz,  &aa,     &m->check};
    m->block = eilc_alloc_parts(PARTS, sizes, parts);
    if (!m->block)
        return EILC_ERR_NOMEM;
    m->N = N;
    m->n = n;
    m->nu = nu;
    m->nz = nz;
    m->nr = (long)nr;
    return EILC_OK;
}

void eilc_qp_ipm_free(eilc_qp_ipm *m)
{
    eilc_free(m->block);
    memset(m, 0, sizeof *m);
}

/* The Newton right-hand side's output part a lives after dz (the fourth N nz array). */
static double *rhs_a(eilc_qp_ipm *m)
{
    return m->dz + (size_t)m->N * (size_t)m->nz;
}

/* ------------------------------------------------------------------------------------------ */
/* Rows (qp.h): input c = du(t), rate c = du(t) - du(t-1), output c = (T du)(t), with the bounds
 * shifted by u_k, its differences and z_hat_k                                                  */

typedef struct {
    long N, nr, o[4]; /* the blocks [o[k], o[k+1]) of kinds 0 input, 1 rate, 2 output */
    int nu, nz;
    bool has[3];      /* the block has a finite bound */
} rows;

static void rows_setup(eilc_qp_ipm *m, const eilc_qp_problem *qp, rows *R)
{
    const eilc_qp_bounds *b = &qp->bounds;
    const long N = qp->sys->N;
    const int nu = qp->sys->nu, nz = qp->sys->nz;
    R->N = N;
    R->nu = nu;
    R->nz = nz;
    R->nr = eilc_qp_rows(N, nu, nz);
    R->o[0] = 0;
    R->o[1] = N * nu;
    R->o[2] = 2 * N * nu;
    R->o[3] = R->nr;
    R->has[0] = R->has[1] = R->has[2] = false;
    double *lb = m->lb, *ub = m->ub;
    for (long t = 0; t < N; t++)
        for (int l = 0; l < nu; l++) {
            const long i = t * nu + l;
            const double u = qp->u[i];
            /* input: u_min - u_k <= du <= u_max - u_k */
            lb[i] = b->u_min ? b->u_min[l] - u : -INFINITY;
            ub[i] = b->u_max ? b->u_max[l] - u : INFINITY;
            /* rate, t >= 1: |u_k(t) - u_k(t-1) + du(t) - du(t-1)| <= du_max Ts */
            const long j = R->o[1] + i;
            if (t > 0 && b->du_max && isfinite(b->du_max[l])) {
                const double r = b->du_max[l] * b->Ts, d = u - qp->u[i - nu];
                lb[j] = -r - d;
                ub[j] = r - d;
            } else {
                lb[j] = -INFINITY;
                ub[j] = INFINITY;
            }
        }
    for (long t = 0; t < N; t++)
        for (int k = 0; k < nz; k++) {
            /* output, t >= 1: z_min - z_hat <= T du <= z_max - z_hat */
            const long j = R->o[2] + t * nz + k;
            const double zh = qp->zhat ? qp->zhat[t * nz + k] : 0.0;
            lb[j] = t > 0 && b->z_min ? b->z_min[k] - zh : -INFINITY;
            ub[j] = t > 0 && b->z_max ? b->z_max[k] - zh : INFINITY;
        }
    /* masks h = 1 where a side has a bound, 0 where not (its bound stored as 0), so that the
     * iterations' loops run without branches over the blocks that have bounds */
    for (int k = 0; k < 3; k++)
        for (long r = R->o[k]; r < R->o[k + 1]; r++) {
            m->hl[r] = isfinite(lb[r]) ? 1.0 : 0.0;
            m->hu[r] = isfinite(ub[r]) ? 1.0 : 0.0;
            if (!isfinite(lb[r]))
                lb[r] = 0.0;
            if (!isfinite(ub[r]))
                ub[r] = 0.0;
            R->has[k] = R->has[k] || m->hl[r] != 0.0 || m->hu[r] != 0.0;
        }
}

/* The rows of the blocks that have bounds (r; kind k_). */
#define FOR_BOUNDED(R, r)                                                                          \
    for (int k_ = 0; k_ < 3; k_++)                                                                 \
        if ((R)->has[k_])                                                                          \
            for (long r = (R)->o[k_]; r < (R)->o[k_ + 1]; r++)

static inline double dmax(double a, double b)
{
    return a > b ? a : b;
}

/* c = G v: v (N nu) and T v (N nz) */
static void rows_value(const rows *R, const double *v, const double *tv, double *c)
{
    const long Nu = R->N * R->nu;
    memcpy(c, v, sizeof(double) * (size_t)Nu);
    double *cr = c + R->o[1];
    for (int l = 0; l < R->nu; l++)
        cr[l] = 0.0;
    for (long i = R->nu; i < Nu; i++)
        cr[i] = v[i] - v[i - R->nu];
    memcpy(c + R->o[2], tv, sizeof(double) * (size_t)(R->N * R->nz));
}

/* b += w_u + D'w_du ((D'w)(t) = w(t) - w(t+1)), a += w_z: G'w = T'a + b */
static void rows_transpose(const rows *R, const double *w, double *b, double *a)
{
    const long Nu = R->N * R->nu, Nz = R->N * R->nz;
    const double *wr = w + R->o[1], *wz = w + R->o[2];
    for (long i = 0; i < Nu; i++)
        b[i] += w[i] + wr[i] - (i + R->nu < Nu ? wr[i + R->nu] : 0.0);
    for (long i = 0; i < Nz; i++)
        a[i] += wz[i];
}

static double norm_inf(const double *x, long n)
{
    double s = 0.0;
    for (long i = 0; i < n; i++)
        s = fmax(s, fabs(x[i]));
    return s;
}

/* ------------------------------------------------------------------------------------------ */
/* The iterations                                                                              */

typedef enum { RUN_CONVERGED, RUN_POLISHED, RUN_INFEASIBLE, RUN_STALLED } run_outcome;

/* The residuals of an iterate, relative (as the check's, qp.h), and where they are worst. */
typedef struct {
    double feas, stat, gap, mu, Gamma, gy1, vmax, D;
    double R[3];
} residuals;

/* b = Wu (u_k + v) + lambda v */
static void input_gradient(const eilc_qp_problem *qp, long N, const double *v, double *b)
{
    const int nu = qp->sys->nu;
    for (long t = 0; t < N; t++)
        for (int j = 0; j < nu; j++) {
            const size_t i = (size_t)t * (size_t)nu + (size_t)j;
            double s = qp->lambda * v[i];
            for (int l = 0; l < nu; l++) {
                const size_t k = (size_t)t * (size_t)nu + (size_t)l;
                s += EILC_AT(qp->Wu, nu, j, l) * (qp->u[k] + v[k]);
            }
            b[i] = s;
        }
}

/* J(v) = 1/2 sum |U(e - T v)|^2 + 1/2 |u + v|^2_Wu + 1/2 lambda |v|^2, from af = W(Tv - e)
 * (so that 1/2 (Tv - e)'W(Tv - e) = 1/2 (Tv - e)'af) and bf = Wu(u + v) + lambda v. */
static double objective(const eilc_qp_problem *qp, long N, const double *v, const double *tv,
                        const double *af)
{
    const int nu = qp->sys->nu, nz = qp->sys->nz;
    double J = 0.0;
    for (long i = 0; i < N * nz; i++)
        J += 0.5 * (tv[i] - qp->e[i]) * af[i];
    for (long t = 0; t < N; t++)
        for (int j = 0; j < nu; j++) {
            const size_t i = (size_t)t * (size_t)nu + (size_t)j;
            double s = 0.0;
            for (int l = 0; l < nu; l++) {
                const size_t k = (size_t)t * (size_t)nu + (size_t)l;
                s += EILC_AT(qp->Wu, nu, j, l) * (qp->u[k] + v[k]);
            }
            J += 0.5 * (qp->u[i] + v[i]) * s + 0.5 * qp->lambda * v[i] * v[i];
        }
    return J;
}

/* The residuals of the KKT system at (v, s, z): m->tv, m->c, m->af, m->bf, m->g1 (T'af), m->rd
 * and m->w (= y) are left as computed. */
static void compute_residuals(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                              const eilc_qp_problem *qp, const rows *R, residuals *res)
{
    const long N = R->N, Nu = N * R->nu, Nz = N * R->nz, nr = R->nr;
    ops->forward(ctx, qp, m->v, m->tv);
    rows_value(R, m->v, m->tv, m->c);
    eilc_qp_weigh(qp, N, m->tv, m->af);
    ops->adjoint(ctx, qp, m->af, m->g1);
    input_gradient(qp, N, m->v, m->bf);

    /* y = z_u - z_l; G'y = T'y_z + y_u + D'y_du */
    double *a = rhs_a(m);
    memset(a, 0, sizeof(double) * (size_t)Nz);
    memset(m->bb, 0, sizeof(double) * (size_t)Nu);
    for (long r = 0; r < nr; r++)
        m->w[r] = m->zu[r] - m->zl[r];
    rows_transpose(R, m->w, m->bb, a);
    if (R->has[2])
        ops->adjoint(ctx, qp, a, m->g2);
    else
        memset(m->g2, 0, sizeof(double) * (size_t)Nu);
    double sg = 0.0, sb = 0.0, sy = 0.0, gy1 = 0.0, rmax = 0.0;
    for (long i = 0; i < Nu; i++) {
        const double gy = m->g2[i] + m->bb[i];
        sg = dmax(sg, fabs(m->g1[i]));
        sb = dmax(sb, fabs(m->bf[i]));
        sy = dmax(sy, fabs(gy));
        gy1 += fabs(gy);
        m->rd[i] = m->g1[i] + m->bf[i] + gy;
        rmax = dmax(rmax, fabs(m->rd[i]));
    }
    const double D = dmax(dmax(sg, sb), sy);
    res->D = D;
    res->stat = D > 0.0 ? rmax / D : (rmax == 0.0 ? 0.0 : INFINITY);
    res->gy1 = gy1;
    res->vmax = norm_inf(m->v, Nu);

    /* row scales (|c|, |lb|, |ub| of the rows with a bound), primal residuals
     * r_l = c - lb - s_l, r_u = ub - c - s_u, the gap sum s z, Gamma (qp_ipm.h) */
    for (int k = 0; k < 3; k++)
        res->R[k] = 0.0;
    FOR_BOUNDED(R, r)
    {
        const double h = dmax(m->hl[r], m->hu[r]);
        res->R[k_] = dmax(res->R[k_], h * dmax(fabs(m->c[r]), dmax(fabs(m->lb[r]), fabs(m->ub[r]))));
    }
    /* and the unshifted values: |u_k + du| for the input and rate rows (a rate is the
     * difference of two inputs, rounded as they are), |z_hat + T du| for the output rows */
    double su = 0.0, sz2 = 0.0;
    for (long i = 0; i < Nu; i++)
        su = dmax(su, fabs(qp->u[i] + m->v[i]));
    if (R->has[2] && qp->zhat)
        for (long i = 0; i < Nz; i++)
            sz2 = dmax(sz2, fabs(qp->zhat[i] + m->tv[i]));
    res->R[0] = dmax(res->R[0], su);
    res->R[1] = dmax(res->R[1], su);
    res->R[2] = dmax(res->R[2], sz2);
    for (int k = 0; k < 3; k++)
        if (!(res->R[k] > 0.0))
            res->R[k] = 1.0;
    double feas = 0.0, sz = 0.0, Gamma = 0.0, count = 0.0;
    FOR_BOUNDED(R, r)
    {
        const double rl = m->hl[r] * fabs(m->c[r] - m->lb[r] - m->sl[r]);
        const double ru = m->hu[r] * fabs(m->ub[r] - m->c[r] - m->su[r]);
        feas = dmax(feas, dmax(rl, ru) / res->R[k_]);
        sz += m->sl[r] * m->zl[r] + m->su[r] * m->zu[r]; /* z = 0 on a side without a bound */
        Gamma += m->ub[r] * m->zu[r] - m->lb[r] * m->zl[r];
        count += m->hl[r] + m->hu[r];
    }
    const double J = objective(qp, N, m->v, m->tv, m->af);
    res->feas = feas;
    res->mu = count > 0.0 ? sz / count : 0.0;
    res->gap = J > 0.0 ? sz / J : (sz == 0.0 ? 0.0 : INFINITY);
    res->Gamma = Gamma;
}

/* The largest step in (0, 1] that keeps s and z non-negative (a side without a bound has a
 * zero step). */
static double max_step(const eilc_qp_ipm *m, const rows *R)
{
    double a = 1.0;
    FOR_BOUNDED(R, r)
    {
        const double x1 = m->dsl[r] < 0.0 ? -m->sl[r] / m->dsl[r] : 1.0;
        const double x2 = m->dzl[r] < 0.0 ? -m->zl[r] / m->dzl[r] : 1.0;
        const double x3 = m->dsu[r] < 0.0 ? -m->su[r] / m->dsu[r] : 1.0;
        const double x4 = m->dzu[r] < 0.0 ? -m->zu[r] / m->dzu[r] : 1.0;
        const double x = x1 < x2 ? x1 : x2, y = x3 < x4 ? x3 : x4;
        const double b = x < y ? x : y;
        a = b < a ? b : a;
    }
    return a;
}

/* One Newton solve with the complementarity right-hand sides rcl, rcu already set:
 *   rho = (rc_u + z_u r_u)/s_u - (rc_l + z_l r_l)/s_l,  w = y - rho,
 *   (H + G'Sigma G) dv = -(T'(af + w_z) + bf + w_u + D'w_du),
 * then dc = G dv, ds and dz from the eliminated equations. */
static eilc_status newton(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                          const eilc_qp_problem *qp, const rows *R, eilc_error *err)
{
    const long N = R->N, Nu = N * R->nu, Nz = N * R->nz;
    memset(m->w, 0, sizeof(double) * (size_t)R->nr);
    FOR_BOUNDED(R, r)
    { /* rc = 0 and z = 0 on a side without a bound, s = 1 */
        const double rho = (m->rcu[r] + m->zu[r] * (m->ub[r] - m->c[r] - m->su[r])) / m->su[r] -
                           (m->rcl[r] + m->zl[r] * (m->c[r] - m->lb[r] - m->sl[r])) / m->sl[r];
        m->w[r] = m->zu[r] - m->zl[r] - rho;
    }
    double *a = rhs_a(m);
    memcpy(a, m->af, sizeof(double) * (size_t)Nz);
    memcpy(m->bb, m->bf, sizeof(double) * (size_t)Nu);
    rows_transpose(R, m->w, m->bb, a);
    eilc_status st = ops->solve(ctx, qp, a, m->bb, m->dv, m->dz, err);
    if (st != EILC_OK)
        return st;
    rows_value(R, m->dv, m->dz, m->dc);
    FOR_BOUNDED(R, r)
    {
        m->dsl[r] = m->hl[r] * (m->dc[r] + (m->c[r] - m->lb[r] - m->sl[r]));
        m->dzl[r] = -(m->rcl[r] + m->zl[r] * m->dsl[r]) / m->sl[r];
        m->dsu[r] = m->hu[r] * ((m->ub[r] - m->c[r] - m->su[r]) - m->dc[r]);
        m->dzu[r] = -(m->rcu[r] + m->zu[r] * m->dsu[r]) / m->su[r];
    }
    return EILC_OK;
}

/* The unconstrained update (no Sigma, y = 0): v = -H^-1 (T'(-We) + Wu u_k), T v into m->tv. */
static eilc_status unconstrained(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                                 const eilc_qp_problem *qp, eilc_error *err)
{
    const long N = qp->sys->N;
    double *a = rhs_a(m);
    memset(m->v, 0, sizeof(double) * (size_t)(N * qp->sys->nu));
    memset(m->tv, 0, sizeof(double) * (size_t)(N * qp->sys->nz));
    eilc_qp_weigh(qp, N, m->tv, a); /* W(0 - e) */
    input_gradient(qp, N, m->v, m->bb);
    eilc_status st = ops->factor(ctx, qp, NULL, NULL, NULL, err);
    if (st != EILC_OK)
        return st;
    return ops->solve(ctx, qp, a, m->bb, m->v, m->tv, err);
}

/* The curvature scales of the initial point: h_u = max_l (|U T e_0l|^2 + Wu_ll) + lambda for
 * the input (and rate) rows, h_u / max_l |T e_0l|^2 for the output rows (the curvature along a
 * unit change of a row, with H ~ h_u I). Uses m->dv, m->dz, m->af. */
static void curvatures(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                       const eilc_qp_problem *qp, double h[3])
{
    const long N = qp->sys->N, Nu = N * qp->sys->nu, Nz = N * qp->sys->nz;
    const int nu = qp->sys->nu;
    double hu = 0.0, tau = 0.0;
    for (int l = 0; l < nu; l++) {
        memset(m->dv, 0, sizeof(double) * (size_t)Nu);
        m->dv[l] = 1.0;
        ops->forward(ctx, qp, m->dv, m->dz);
        /* |U T e|^2 = (T e)' W (T e): W(Te - e_k) - W(0 - e_k) = W T e; use the definition */
        double te = 0.0, wte = 0.0;
        for (long i = 0; i < Nz; i++)
            te += m->dz[i] * m->dz[i];
        eilc_qp_weigh(qp, N, m->dz, m->af);
        double *a = rhs_a(m);
        memset(m->dv, 0, sizeof(double) * (size_t)Nu);
        eilc_qp_weigh(qp, N, m->dv, a); /* N nz zeros -> -W e, the same shift */
        for (long i = 0; i < Nz; i++)
            wte += m->dz[i] * (m->af[i] - a[i]);
        hu = fmax(hu, wte + EILC_AT(qp->Wu, nu, l, l));
        tau = fmax(tau, te);
    }
    hu += qp->lambda;
    if (!(hu > 0.0))
        hu = 1.0;
    h[0] = h[1] = hu;
    h[2] = tau > 0.0 ? hu / tau : hu;
}

/* The initial slacks and multipliers: s = max(c - lb, 0) + theta, theta = max(the
 * largest violation, 0.01 x the rows' scale), z = h theta^2 / s (so that s z = h theta^2 is
 * the same for the rows of a kind, and z/s = h on the rows at the bound). */
static void initial_point(eilc_qp_ipm *m, const rows *R, const double h[3])
{
    for (int k = 0; k < 3; k++) {
        double viol = 0.0, scale = 0.0;
        for (long r = R->o[k]; r < R->o[k + 1]; r++) {
            if (m->hl[r] != 0.0) {
                viol = fmax(viol, m->lb[r] - m->c[r]);
                scale = fmax(scale, fabs(m->lb[r]));
            }
            if (m->hu[r] != 0.0) {
                viol = fmax(viol, m->c[r] - m->ub[r]);
                scale = fmax(scale, fabs(m->ub[r]));
            }
            if (m->hl[r] != 0.0 || m->hu[r] != 0.0)
                scale = fmax(scale, fabs(m->c[r]));
        }
        if (!(scale > 0.0))
            scale = 1.0;
        const double theta = fmax(viol, 1e-2 * scale), mu = h[k] * theta * theta;
        for (long r = R->o[k]; r < R->o[k + 1]; r++) {
            m->sl[r] = m->su[r] = 1.0;
            m->zl[r] = m->zu[r] = 0.0;
            if (m->hl[r] != 0.0) {
                m->sl[r] = fmax(m->c[r] - m->lb[r], 0.0) + theta;
                m->zl[r] = mu / m->sl[r];
            }
            if (m->hu[r] != 0.0) {
                m->su[r] = fmax(m->ub[r] - m->c[r], 0.0) + theta;
                m->zu[r] = mu / m->su[r];
            }
        }
    }
}

/* Farkas: for every v meeting the rows, Gamma = ub'z_u - lb'z_l >= (G'y)'v >= -|G'y|_1 |v|_inf.
 * The iterate is taken as a certificate of infeasibility when Gamma < 0 outweighs |G'y|_1 times
 * a generous bound on |v| many times over (the multipliers of an infeasible problem grow along
 * such a direction while the primal residual stays). */
static bool certificate(const residuals *res, const eilc_qp_settings *set)
{
    const double V = 10.0 * fmax(res->vmax, res->R[0]);
    return res->Gamma < 0.0 && res->gy1 * V < 1e-2 * -res->Gamma && res->feas > set->tol_feas;
}

/* Polish: the equality-constrained QP on the rows the iterate finds active (a side whose
 * multiplier outweighs its slack, z > s), solved by the method of multipliers with one factor:
 *   v+ = argmin J(v) + y'(G_A v - b_A) + rho/2 |G_A v - b_A|^2   (one Newton step: quadratic)
 *   y+ = y + rho (G_A v+ - b_A),
 * Newton matrix H + rho G_A'G_A (rho = 1e4 x the rows' curvature h: the multipliers' error
 * shrinks ~1e-4 a step, 3-4 steps, while the rounding of the solves, ~eps rho/h, stays far
 * below the check's tolerance), from the iterate's v and y. Its answer is exactly
 * complementary (y = 0 off A, the rows of A on their bounds). A row whose multiplier comes
 * out with the wrong sign leaves A, a row outside its bounds joins it, and the QP is solved
 * again (three sets at most); the answer is taken when it passes the check, else the
 * iterations go on. The iterate (v, s, z, and y, vbest) is left as it was. */
static eilc_status polish(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                          const eilc_qp_problem *qp, const eilc_qp_settings *set, const rows *R,
                          const double h[3], const residuals *res, bool *accepted,
                          eilc_qp_info *info)
{
    const long N = R->N, Nu = N * R->nu, nr = R->nr;
    double *tgt = m->rcl, *yA = m->rcu, *side = m->dzu, *vp = m->vp, *ucand = m->dsu;
    double *ycand = m->dzl, *a = rhs_a(m);
    bool any[3] = {false, false, false};
    *accepted = false;
    for (int k = 0; k < 3; k++)
        for (long r = R->o[k]; r < R->o[k + 1]; r++) {
            bool al = m->hl[r] != 0.0 && m->zl[r] > m->sl[r];
            bool au = m->hu[r] != 0.0 && m->zu[r] > m->su[r];
            if (al && au) { /* an equality row, or the side with the larger z/s */
                if (m->zl[r] * m->su[r] >= m->zu[r] * m->sl[r])
                    au = false;
                else
                    al = false;
            }
            m->sig[r] = yA[r] = tgt[r] = side[r] = 0.0;
            if (al || au) {
                m->sig[r] = 1e4 * h[k];
                tgt[r] = al ? m->lb[r] : m->ub[r];
                side[r] = al ? -1.0 : 1.0;
                yA[r] = m->zu[r] - m->zl[r];
                any[k] = true;
            }
        }
    eilc_error scratch = EILC_ERROR_INIT;
    memcpy(vp, m->v, sizeof(double) * (size_t)Nu);
    /* m->tv, m->c are those of v (compute_residuals) */
    /* up to three active sets: after each, a row whose multiplier has the wrong sign leaves it
     * and a row outside its bounds joins it (a primal-dual active-set step) */
    for (int round = 0; round < 3; round++) {
        eilc_status st = ops->factor(ctx, qp, any[0] ? m->sig : NULL,
                                     any[1] ? m->sig + R->o[1] : NULL,
                                     any[2] ? m->sig + R->o[2] : NULL, &scratch);
        if (st != EILC_OK) { /* no polish; the iterations go on */
            eilc_error_free(&scratch);
            return EILC_OK;
        }
        for (int it = 0; it < 8; it++) {
            /* the gradient of the augmented Lagrangian: T'(W(Tv - e) + w_z) + Wu(u + v) +
             * lambda v + w_u + D'w_du, w = y + rho (G v - b) on A */
            for (long r = 0; r < nr; r++)
                m->w[r] = m->sig[r] > 0.0 ? yA[r] + m->sig[r] * (m->c[r] - tgt[r]) : 0.0;
            eilc_qp_weigh(qp, N, m->tv, a);
            input_gradient(qp, N, vp, m->bb);
            rows_transpose(R, m->w, m->bb, a);
            st = ops->solve(ctx, qp, a, m->bb, m->dv, m->dz, &scratch);
            if (st != EILC_OK) {
                eilc_error_free(&scratch);
                return EILC_OK;
            }
            for (long i = 0; i < Nu; i++)
                vp[i] += m->dv[i];
            ops->forward(ctx, qp, vp, m->tv);
            rows_value(R, vp, m->tv, m->c);
            double viol = 0.0;
            for (int k = 0; k < 3; k++)
                for (long r = R->o[k]; r < R->o[k + 1]; r++)
                    if (m->sig[r] > 0.0) {
                        const double d = m->c[r] - tgt[r];
                        yA[r] += m->sig[r] * d;
                        viol = dmax(viol, fabs(d) / res->R[k]);
                    }
            double dvm = 0.0, vm = 0.0;
            for (long i = 0; i < Nu; i++) {
                dvm = dmax(dvm, fabs(m->dv[i]));
                vm = dmax(vm, fabs(vp[i]));
            }
            if (viol <= 1e-14 && dvm <= 1e-13 * vm) /* on the bounds, the step at rounding */
                break;
        }
        bool changed = false;
        FOR_BOUNDED(R, r)
        {
            if (m->sig[r] > 0.0) {
                if (side[r] * yA[r] < 0.0) { /* held from the wrong side: leaves */
                    m->sig[r] = yA[r] = side[r] = 0.0;
                    changed = true;
                }
            } else {
                const double tol = set->tol_feas * res->R[k_];
                const bool lo = m->hl[r] != 0.0 && m->c[r] < m->lb[r] - tol;
                const bool hi = m->hu[r] != 0.0 && m->c[r] > m->ub[r] + tol;
                if (lo || hi) { /* outside its bounds: joins */
                    m->sig[r] = 1e4 * h[k_];
                    tgt[r] = lo ? m->lb[r] : m->ub[r];
                    side[r] = lo ? -1.0 : 1.0;
                    yA[r] = 0.0;
                    any[k_] = true;
                    changed = true;
                }
            }
        }
        if (!changed)
            break;
    }
    eilc_error_free(&scratch);
    for (long i = 0; i < Nu; i++)
        ucand[i] = qp->u[i] + vp[i];
    for (long r = 0; r < nr; r++)
        ycand[r] = m->sig[r] > 0.0 ? yA[r] : 0.0;
    /* the check the answer must pass (its report kept: eilc_qp_ipm_solve returns it) */
    if (eilc_qp_check(qp, ucand, ycand, set, info, m->check, NULL) == EILC_OK) {
        memcpy(m->v, vp, sizeof(double) * (size_t)Nu);
        memcpy(m->y, ycand, sizeof(double) * (size_t)nr);
        *accepted = true;
    }
    return EILC_OK;
}

/* One run of the method on qp (the whole horizon, or a shortened one in the diagnosis). The
 * answer is left in m->v, m->y; RUN_POLISHED: checked already, its report in *checked. */
static eilc_status ipm_run(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                           const eilc_qp_problem *qp, const eilc_qp_settings *set, rows *R,
                           run_outcome *out, int *iters, residuals *res, eilc_qp_info *checked,
                           eilc_error *err)
{
    const long N = qp->sys->N, Nu = N * qp->sys->nu;
    eilc_status st;
    rows_setup(m, qp, R);
    *iters = 0;

    /* the unconstrained update: the answer when it meets every bound (y = 0) */
    if (set->unconstrained_first) {
        st = unconstrained(m, ops, ctx, qp, err);
        if (st != EILC_OK)
            return st;
        rows_value(R, m->v, m->tv, m->c);
        bool inside = true;
        for (long r = 0; r < R->nr && inside; r++)
            inside = (m->hl[r] == 0.0 || m->c[r] >= m->lb[r]) &&
                     (m->hu[r] == 0.0 || m->c[r] <= m->ub[r]);
        if (inside) {
            for (long r = 0; r < R->nr; r++) {
                m->zl[r] = m->zu[r] = m->y[r] = 0.0;
                m->sl[r] = m->su[r] = 1.0;
            }
            *out = RUN_CONVERGED;
            return EILC_OK;
        }
    } else {
        memset(m->v, 0, sizeof(double) * (size_t)Nu);
        ops->forward(ctx, qp, m->v, m->tv);
        rows_value(R, m->v, m->tv, m->c);
    }
    double h[3];
    curvatures(m, ops, ctx, qp, h);
    initial_point(m, R, h);

    /* the best iterate within the check's tolerances so far (its du in vbest, its multipliers
     * in y): the answer should the method run out of iterations or lose the positive
     * definiteness of its Newton matrix to rounding before it reaches tol (near the end the
     * barrier's curvature z/s grows without bound on the active rows) */
    double best = INFINITY, polished_at = INFINITY;
    const double tau = 0.995;
    for (;;) {
        compute_residuals(m, ops, ctx, qp, R, res);
        if (res->feas <= set->tol && res->stat <= set->tol && res->gap <= set->tol) {
            for (long r = 0; r < R->nr; r++)
                m->y[r] = m->zu[r] - m->zl[r];
            *out = RUN_CONVERGED;
            return EILC_OK;
        }
        /* polish once the iterate is within tol_polish, and again each time it has come 100
         * times closer */
        const double worst = fmax(fmax(res->feas, res->stat), res->gap);
        if (set->polish && worst <= set->tol_polish && worst <= 1e-2 * polished_at) {
            bool ok = false;
            polished_at = worst;
            st = polish(m, ops, ctx, qp, set, R, h, res, &ok, checked);
            if (st != EILC_OK)
                return st;
            if (ok) {
                *out = RUN_POLISHED;
                return EILC_OK;
            }
            compute_residuals(m, ops, ctx, qp, R, res); /* polish used the scratch arrays */
        }
        const double score = fmax(fmax(res->feas / set->tol_feas, res->stat / set->tol_stat),
                                  res->gap / set->tol_gap);
        if (score <= 1.0 && score < best) {
            best = score;
            memcpy(m->vbest, m->v, sizeof(double) * (size_t)Nu);
            for (long r = 0; r < R->nr; r++)
                m->y[r] = m->zu[r] - m->zl[r];
        }
        if (certificate(res, set)) {
            *out = RUN_INFEASIBLE;
            return EILC_OK;
        }
        if (*iters >= set->max_iter) {
            if (best <= 1.0)
                memcpy(m->v, m->vbest, sizeof(double) * (size_t)Nu);
            *out = best <= 1.0 ? RUN_CONVERGED : RUN_STALLED;
            return EILC_OK;
        }
        (*iters)++;

        /* Sigma = z_l/s_l + z_u/s_u; factor H + G'Sigma G */
        FOR_BOUNDED(R, r)
        m->sig[r] = m->zl[r] / m->sl[r] + m->zu[r] / m->su[r];
        eilc_error ferr = EILC_ERROR_INIT;
        st = ops->factor(ctx, qp, R->has[0] ? m->sig : NULL, R->has[1] ? m->sig + R->o[1] : NULL,
                         R->has[2] ? m->sig + R->o[2] : NULL, &ferr);
        if (st != EILC_OK) {
            if (best <= 1.0 && (st == EILC_STATUS_NOT_PD || st == EILC_STATUS_NONFINITE)) {
                eilc_error_free(&ferr);
                memcpy(m->v, m->vbest, sizeof(double) * (size_t)Nu);
                *out = RUN_CONVERGED;
                return EILC_OK;
            }
            st = eilc_error_set(err, st, "%s (interior-point iteration %d)",
                                eilc_error_text(&ferr), *iters);
            eilc_error_free(&ferr);
            return st;
        }

        /* predictor (affine scaling): rc = s z */
        FOR_BOUNDED(R, r)
        {
            m->rcl[r] = m->sl[r] * m->zl[r];
            m->rcu[r] = m->su[r] * m->zu[r];
        }
        st = newton(m, ops, ctx, qp, R, err);
        if (st != EILC_OK)
            return st;
        const double aa = max_step(m, R);
        double sz = 0.0, count = 0.0;
        FOR_BOUNDED(R, r)
        { /* z = 0, dz = 0 on a side without a bound */
            sz += (m->sl[r] + aa * m->dsl[r]) * (m->zl[r] + aa * m->dzl[r]) +
                  (m->su[r] + aa * m->dsu[r]) * (m->zu[r] + aa * m->dzu[r]);
            count += m->hl[r] + m->hu[r];
        }
        const double mu = res->mu, mu_aff = count > 0.0 ? sz / count : 0.0;
        const double ratio = mu > 0.0 ? mu_aff / mu : 0.0;
        const double sigma = fmin(1.0, ratio * ratio * ratio);

        /* corrector: rc = s z + ds_aff dz_aff - sigma mu */
        FOR_BOUNDED(R, r)
        {
            m->rcl[r] = m->hl[r] * (m->sl[r] * m->zl[r] + m->dsl[r] * m->dzl[r] - sigma * mu);
            m->rcu[r] = m->hu[r] * (m->su[r] * m->zu[r] + m->dsu[r] * m->dzu[r] - sigma * mu);
        }
        st = newton(m, ops, ctx, qp, R, err);
        if (st != EILC_OK)
            return st;
        const double alpha = fmin(1.0, tau * max_step(m, R));
        for (long i = 0; i < Nu; i++)
            m->v[i] += alpha * m->dv[i];
        FOR_BOUNDED(R, r)
        {
            m->sl[r] += alpha * m->dsl[r];
            m->zl[r] += alpha * m->dzl[r];
            m->su[r] += alpha * m->dsu[r];
            m->zu[r] += alpha * m->dzu[r];
        }
        for (long i = 0; i < Nu; i++)
            if (!isfinite(m->v[i]))
                return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                      "the constrained update's interior-point step is not "
                                      "finite at t = %ld (iteration %d)",
                                      i / qp->sys->nu, *iters);
    }
}

/* ------------------------------------------------------------------------------------------ */
/* The answer, or why there is none                                                            */

static void describe_row(const rows *R, long r, int *kind, long *t, int *comp)
{
    int k = r < R->o[1] ? 0 : r < R->o[2] ? 1 : 2;
    long i = r - R->o[k];
    int w = k == 2 ? R->nz : R->nu;
    *kind = k;
    *t = i / w;
    *comp = (int)(i % w);
}

static const char *side_name(int kind, bool upper)
{
    return kind == 0 ? eilc_qp_bound_names[upper ? 1 : 0]
                     : kind == 1 ? eilc_qp_bound_names[2] : eilc_qp_bound_names[upper ? 4 : 3];
}

/* The bound's own value (unshifted) for the message. */
static double bound_value(const eilc_qp_bounds *b, int kind, bool upper, int comp)
{
    if (kind == 0)
        return upper ? b->u_max[comp] : b->u_min[comp];
    if (kind == 1)
        return b->du_max[comp];
    return upper ? b->z_max[comp] : b->z_min[comp];
}

/* The infeasible problem: the shortest horizon N' = t0 + 1 whose bounds cannot be met, by
 * bisection (the rows up to t involve du(0..t) only, so the bounds up to t0 - 1 can be met
 * and those up to t0 cannot); the bound named is the row at t0 with the largest multiplier of
 * the certificate there. */
static eilc_status diagnose(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                            const eilc_qp_problem *qp, const eilc_qp_settings *set,
                            eilc_error *err)
{
    eilc_ltv sys = *qp->sys;
    eilc_qp_problem q = *qp;
    q.sys = &sys;
    eilc_qp_settings s = *set;
    s.unconstrained_first = true;
    long lo = 0, hi = qp->sys->N - 1; /* lo: can be met (inputs alone), hi: cannot */
    rows R;
    residuals res;
    run_outcome out;
    int it;
    eilc_error scratch = EILC_ERROR_INIT;
    while (hi - lo > 1) {
        long mid = lo + (hi - lo) / 2;
        sys.N = mid + 1;
        eilc_status st = ipm_run(m, ops, ctx, &q, &s, &R, &out, &it, &res, NULL, &scratch);
        eilc_error_clear(&scratch);
        if (st != EILC_OK) {
            eilc_error_free(&scratch);
            return st;
        }
        if (out == RUN_CONVERGED || out == RUN_POLISHED)
            lo = mid;
        else
            hi = mid;
    }
    eilc_error_free(&scratch);
    /* the certificate at horizon hi + 1: its largest multiplier at t = hi, and the kinds of
     * bound it holds on before */
    sys.N = hi + 1;
    eilc_status st = ipm_run(m, ops, ctx, &q, &s, &R, &out, &it, &res, NULL, NULL);
    if (st != EILC_OK)
        return st;
    double zmax = 0.0, best = -1.0;
    long best_row = -1;
    for (long r = 0; r < R.nr; r++)
        zmax = fmax(zmax, fmax(m->zl[r], m->zu[r]));
    bool before[5] = {false, false, false, false, false};
    for (long r = 0; r < R.nr; r++) {
        int kind, comp;
        long t;
        describe_row(&R, r, &kind, &t, &comp);
        for (int side = 0; side < 2; side++) {
            double z = side ? m->zu[r] : m->zl[r];
            if (!(side ? m->hu[r] != 0.0 : m->hl[r] != 0.0))
                continue;
            if (t == hi && z > best) {
                best = z;
                best_row = r * 2 + side;
            }
            if (t < hi && z > 1e-3 * zmax)
                before[kind == 0 ? side : kind == 1 ? 2 : 3 + side] = true;
        }
    }
    char others[64] = "";
    size_t len = 0;
    for (int k = 0; k < 5; k++)
        if (before[k]) {
            int w = snprintf(others + len, sizeof others - len, "%s%s", len ? ", " : "",
                             eilc_qp_bound_names[k]);
            if (w > 0 && (size_t)w < sizeof others - len)
                len += (size_t)w;
        }
    int kind = 2, comp = 0;
    long t = hi;
    bool upper = true;
    if (best_row >= 0) {
        describe_row(&R, best_row / 2, &kind, &t, &comp);
        upper = best_row % 2 == 1;
    }
    const char *name = side_name(kind, upper);
    double bv = bound_value(&qp->bounds, kind, upper, comp);
    if (out != RUN_INFEASIBLE)
        return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                              "the constrained update did not converge: t = %ld: %s[%d] = %g "
                              "(the interior-point method neither met the bounds up to t = %ld "
                              "nor proved them infeasible in %d iterations)",
                              hi, name, comp, bv, hi, it);
    if (len)
        return eilc_error_set(err, EILC_STATUS_INFEASIBLE,
                              "the bounds cannot all be met: t = %ld is the first sample where "
                              "they fail: %s[%d] = %g cannot be met there together with the "
                              "bounds before it (%s)",
                              hi, name, comp, bv, others);
    return eilc_error_set(err, EILC_STATUS_INFEASIBLE,
                          "the bounds cannot all be met: t = %ld is the first sample where they "
                          "fail: %s[%d] = %g cannot be met there (the change of the input cannot "
                          "move the predicted output there far enough)",
                          hi, name, comp, bv);
}

eilc_status eilc_qp_ipm_solve(eilc_qp_ipm *m, const eilc_qp_ops *ops, void *ctx,
                              const eilc_qp_problem *qp, const eilc_qp_settings *set,
                              double *u_next, eilc_qp_info *info, eilc_error *err)
{
    const eilc_ltv *sys = qp->sys;
    if (sys->N > m->N || sys->N < 1 || sys->n != m->n || sys->nu != m->nu || sys->nz != m->nz)
        return eilc_error_set(err, EILC_ERR_BUG,
                              "constrained update: a workspace for N = %ld, n = %d, nu = %d, nz = "
                              "%d used for N = %ld, n = %d, nu = %d, nz = %d",
                              m->N, m->n, m->nu, m->nz, sys->N, sys->n, sys->nu, sys->nz);
    eilc_status st = eilc_qp_bounds_check(&qp->bounds, sys->nu, sys->nz, err);
    if (st != EILC_OK)
        return st;
    if ((qp->bounds.z_min || qp->bounds.z_max) && !qp->zhat)
        return eilc_error_set(err, EILC_ERR_BUG, "constrained update: output bounds without z_hat");
    rows R;
    residuals res;
    run_outcome out;
    int iters = 0;
    eilc_qp_info local;
    if (!info)
        info = &local;
    memset(info, 0, sizeof *info);
    st = ipm_run(m, ops, ctx, qp, set, &R, &out, &iters, &res, info, err);
    if (st != EILC_OK)
        return st;
    if (out == RUN_INFEASIBLE)
        return diagnose(m, ops, ctx, qp, set, err);
    if (out == RUN_STALLED) {
        /* name the residual that is furthest from its tolerance, and where */
        int kind, comp;
        long t;
        double f = res.feas / set->tol, s = res.stat / set->tol, g = res.gap / set->tol;
        /* the row with the largest primal residual, and the one with the largest s z */
        long feas_row = -1, comp_row = -1;
        bool feas_upper = false, comp_upper = false;
        double fw = -1.0, cw = -1.0;
        FOR_BOUNDED(&R, r)
        {
            const double rl = m->hl[r] * fabs(m->c[r] - m->lb[r] - m->sl[r]) / res.R[k_];
            const double ru = m->hu[r] * fabs(m->ub[r] - m->c[r] - m->su[r]) / res.R[k_];
            if (dmax(rl, ru) > fw) {
                fw = dmax(rl, ru);
                feas_row = r;
                feas_upper = ru >= rl;
            }
            const double pl = m->sl[r] * m->zl[r], pu = m->su[r] * m->zu[r];
            if (dmax(pl, pu) > cw) {
                cw = dmax(pl, pu);
                comp_row = r;
                comp_upper = pu >= pl;
            }
        }
        if (f >= s && f >= g && feas_row >= 0) {
            describe_row(&R, feas_row, &kind, &t, &comp);
            return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                                  "the constrained update did not converge in %d interior-point "
                                  "iterations: t = %ld: %s[%d] is not yet met (residual %.3g of "
                                  "the rows' scale; stationarity %.3g, gap %.3g)",
                                  iters, t, side_name(kind, feas_upper), comp, res.feas, res.stat,
                                  res.gap);
        }
        if (g >= s && comp_row >= 0) {
            describe_row(&R, comp_row, &kind, &t, &comp);
            return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                                  "the constrained update did not converge in %d interior-point "
                                  "iterations: t = %ld: %s[%d] is neither active nor inactive yet "
                                  "(gap %.3g of the objective; feasibility %.3g, stationarity "
                                  "%.3g)",
                                  iters, t, side_name(kind, comp_upper), comp, res.gap, res.feas,
                                  res.stat);
        }
        long stat_t = 0;
        for (long i = 0; i < sys->N * sys->nu; i++)
            if (fabs(m->rd[i]) > fabs(m->rd[stat_t * sys->nu]))
                stat_t = i / sys->nu;
        return eilc_error_set(err, EILC_STATUS_QP_NOT_CONVERGED,
                              "the constrained update did not converge in %d interior-point "
                              "iterations: t = %ld: stationarity residual %.3g of its terms "
                              "(feasibility %.3g, gap %.3g)",
                              iters, stat_t, res.stat, res.feas, res.gap);
    }

    /* the answer: u_{k+1} = u_k + du with its multipliers y; checked before it is returned */
    for (long i = 0; i < sys->N * sys->nu; i++)
        u_next[i] = qp->u[i] + m->v[i];
    info->iterations = iters;
    if (out == RUN_POLISHED) /* checked in the polish, on this u_next and y */
        return EILC_OK;
    return eilc_qp_check(qp, u_next, m->y, set, info, m->check, err);
}

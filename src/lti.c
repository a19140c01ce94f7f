/* A user-defined linear plant and one trial with its estimator (lti.h). */
#include "eilc/lti_trial.h"

#include <math.h>
#include <string.h>

#include "eilc/dare.h"
#include "eilc/linalg.h"

/* ------------------------------------------------------------------------------------------ */
/* The filter's view: f = A x + Bu u + Br r, h = Cy x + Dyu u + Dyr r, in = (u, r)             */

static void lti_f(const void *ctx, const double *x, const double *in, double *xn)
{
    const eilc_lti_matrices *m = ctx;
    const double *u = in, *r = in + m->nu;
    eilc_small_mul(m->nx, m->nx, 1, m->A, x, xn);
    for (int i = 0; i < m->nx; i++) {
        double s = 0.0;
        for (int l = 0; l < m->nu; l++)
            s += EILC_AT(m->Bu, m->nx, i, l) * u[l];
        for (int l = 0; l < m->nz; l++)
            s += EILC_AT(m->Br, m->nx, i, l) * r[l];
        xn[i] += s;
    }
}

static void lti_jac_f(const void *ctx, const double *x, const double *in, double *F)
{
    (void)x;
    (void)in;
    const eilc_lti_matrices *m = ctx;
    memcpy(F, m->A, sizeof(double) * (size_t)m->nx * (size_t)m->nx);
}

/* y = C x + Du u + Dr r for (C, Du, Dr) with `rows` outputs */
static void output(int rows, int nx, int nu, int nz, const double *C, const double *Du,
                   const double *Dr, const double *x, const double *u, const double *r, double *y)
{
    for (int i = 0; i < rows; i++) {
        double s = 0.0;
        for (int k = 0; k < nx; k++)
            s += EILC_AT(C, rows, i, k) * x[k];
        for (int l = 0; l < nu; l++)
            s += EILC_AT(Du, rows, i, l) * u[l];
        for (int l = 0; l < nz; l++)
            s += EILC_AT(Dr, rows, i, l) * r[l];
        y[i] = s;
    }
}

static void lti_h(const void *ctx, const double *x, const double *in, double *y)
{
    const eilc_lti_matrices *m = ctx;
    output(m->ny, m->nx, m->nu, m->nz, m->Cy, m->Dyu, m->Dyr, x, in, in + m->nu, y);
}

static void lti_jac_h(const void *ctx, const double *x, const double *in, double *H)
{
    (void)x;
    (void)in;
    const eilc_lti_matrices *m = ctx;
    memcpy(H, m->Cy, sizeof(double) * (size_t)m->ny * (size_t)m->nx);
}

eilc_model eilc_lti_model(const eilc_lti_matrices *m)
{
    return (eilc_model){.nx = m->nx,
                        .ny = m->ny,
                        .nw = m->nw,
                        .nin = m->nu + m->nz,
                        .ctx = m,
                        .f = lti_f,
                        .jac_f = lti_jac_f,
                        .h = lti_h,
                        .jac_h = lti_jac_h,
                        .G = m->G};
}

/* ------------------------------------------------------------------------------------------ */
/* Setup                                                                                       */

eilc_status eilc_lti_setup_init(eilc_lti_setup *s, const eilc_config *cfg, eilc_error *err)
{
    memset(s, 0, sizeof *s);
    const eilc_lti_matrices *p = &cfg->lti, *m = &cfg->lti_model;
    s->plant = p;
    s->model = m;
    s->estimator = cfg->estimator_type;
    s->x0 = cfg->lti_x0;
    s->xhat0 = cfg->lti_xhat0;
    s->P0 = cfg->lti_P0;
    s->nv = s->estimator == EILC_ESTIMATOR_NONE ? p->nz : p->ny;
    size_t nw = (size_t)p->nw, nv = (size_t)s->nv, nx = (size_t)m->nx, ny = (size_t)m->ny;
    size_t sizes[] = {nw * nw, nv * nv, nx * ny, nx * nx, nx * nx};
    double *Pp = NULL;
    double **const parts[] = {&s->Lw, &s->Lv, &s->Kinf, &s->Pf, &Pp};
    s->block = eilc_alloc_parts(5, sizes, parts);
    if (!s->block)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the LTI plant's setup");

    /* noise factors: w = Lw n, v = Lv n with Lw Lw' = cov(w), Lv Lv' = cov(v) (PSD) */
    eilc_status st = eilc_sym_sqrt(p->nw, cfg->lti_process_cov, s->Lw);
    if (st == EILC_OK && s->nv > 0)
        st = eilc_sym_sqrt(s->nv, cfg->lti_meas_cov, s->Lv);
    if (st != EILC_OK) {
        eilc_lti_setup_free(s);
        return eilc_error_set(err, st,
                              "cannot factor the plant's noise covariances (LAPACK dsyev)");
    }

    /* stationary_kf: P = A P A' - A P Cy'(Cy P Cy' + R)^-1 Cy P A' + G Q G', K, P(t|t) */
    if (s->estimator == EILC_ESTIMATOR_STATIONARY_KF) {
        eilc_dare_info info;
        st = eilc_dare_kf(m->nx, m->ny, m->nw, m->A, m->Cy, m->G, cfg->lti_Q, cfg->lti_R, Pp,
                          s->Kinf, s->Pf, &info, err);
        if (st != EILC_OK) {
            eilc_lti_setup_free(s);
            return eilc_error_prefix(err, "estimator stationary_kf: ");
        }
        s->dare_residual = info.residual;
    }
    return EILC_OK;
}

void eilc_lti_setup_free(eilc_lti_setup *s)
{
    eilc_free(s->block);
    memset(s, 0, sizeof *s);
}

/* ------------------------------------------------------------------------------------------ */
/* The trial record                                                                            */

eilc_status eilc_lti_trial_alloc(eilc_lti_trial *tr, long N, const eilc_lti_matrices *plant,
                                 const eilc_lti_matrices *model)
{
    memset(tr, 0, sizeof *tr);
    size_t n = (size_t)N, nx = (size_t)plant->nx, nxm = (size_t)model->nx, nz = (size_t)plant->nz;
    size_t sizes[] = {nx * n, nxm * n, nz * n, nz * n, nz * nz * n};
    double **const parts[] = {&tr->x, &tr->xhat, &tr->z, &tr->zhat, &tr->Sigma};
    tr->block = eilc_alloc_parts(5, sizes, parts);
    if (!tr->block)
        return EILC_ERR_NOMEM;
    tr->N = N;
    tr->nx = plant->nx;
    tr->nxm = model->nx;
    tr->nz = plant->nz;
    return EILC_OK;
}

void eilc_lti_trial_free(eilc_lti_trial *tr)
{
    eilc_free(tr->block);
    memset(tr, 0, sizeof *tr);
}

/* Sigma = Cz P Cz' (nz x nz), exactly symmetric; work: nz x nx */
static void output_covariance(const eilc_lti_matrices *m, const double *P, double *work,
                              double *Sigma)
{
    eilc_small_mul(m->nz, m->nx, m->nx, m->Cz, P, work);
    eilc_small_mul_nt(m->nz, m->nx, m->nz, work, m->Cz, Sigma);
    eilc_small_symmetrize(m->nz, Sigma);
}

/* Scratch on the stack: the dimensions are limited by the configuration (<= 64). */
enum { LTI_DIM_MAX = 64 };

eilc_status eilc_lti_trial_run(const eilc_lti_setup *s, eilc_ekf *kf, const double *r,
                               const double *u, eilc_rng *g, eilc_lti_trial *out, eilc_error *err)
{
    const eilc_lti_matrices *p = s->plant, *m = s->model;
    const int nx = p->nx, nu = p->nu, nz = p->nz, ny = p->ny, nw = p->nw, nv = s->nv;
    const int nxm = m->nx;
    if (nx > LTI_DIM_MAX || nxm > LTI_DIM_MAX || ny > LTI_DIM_MAX || nw > LTI_DIM_MAX ||
        nz > LTI_DIM_MAX || nu > LTI_DIM_MAX)
        return eilc_error_set(err, EILC_ERR_BUG, "LTI dimensions above %d", LTI_DIM_MAX);
    double x[LTI_DIM_MAX], xn[LTI_DIM_MAX], y[LTI_DIM_MAX], v[LTI_DIM_MAX], w[LTI_DIM_MAX];
    double n[LTI_DIM_MAX], in[2 * LTI_DIM_MAX], yhat[LTI_DIM_MAX];
    double work[LTI_DIM_MAX * LTI_DIM_MAX];
    const bool filter = s->estimator != EILC_ESTIMATOR_NONE;
    const bool stationary = s->estimator == EILC_ESTIMATOR_STATIONARY_KF;
    double xprior[LTI_DIM_MAX]; /* the stationary filter's x_hat(t|t-1) */

    memcpy(x, s->x0, sizeof(double) * (size_t)nx);
    if (s->estimator == EILC_ESTIMATOR_KF)
        eilc_ekf_reset(kf, s->xhat0, s->P0);
    else if (stationary)
        memcpy(xprior, s->xhat0, sizeof(double) * (size_t)nxm);

    for (long t = 0; t < out->N; t++) {
        const double *ut = u + (size_t)t * (size_t)nu, *rt = r + (size_t)t * (size_t)nz;
        double *zt = out->z + (size_t)t * (size_t)nz, *zh = out->zhat + (size_t)t * (size_t)nz;
        double *xh = out->xhat + (size_t)t * (size_t)nxm;

        /* 1. noise: v(t) (nv normals) then w(t) (nw normals); v = Lv n, w = Lw n */
        for (int i = 0; i < nv; i++)
            n[i] = eilc_rng_normal(g);
        eilc_small_mul(nv, nv, 1, s->Lv, n, v);
        for (int i = 0; i < nw; i++)
            n[i] = eilc_rng_normal(g);
        eilc_small_mul(nw, nw, 1, s->Lw, n, w);

        /* true output z = Cz x + Dzu u + Dzr r (15) */
        output(nz, nx, nu, nz, p->Cz, p->Dzu, p->Dzr, x, ut, rt, zt);
        memcpy(in, ut, sizeof(double) * (size_t)nu);
        memcpy(in + nu, rt, sizeof(double) * (size_t)nz);

        if (filter) {
            /* 2. measurement y = Cy x + Dyu u + Dyr r + v; measurement update -> x_hat(t|t) */
            output(ny, nx, nu, nz, p->Cy, p->Dyu, p->Dyr, x, ut, rt, y);
            for (int i = 0; i < ny; i++)
                y[i] += v[i];
            const double *P;
            if (stationary) {
                /* x_hat(t|t) = x_hat(t|t-1) + K (y - Cy x_hat - Dyu u - Dyr r) */
                lti_h(m, xprior, in, yhat);
                memcpy(xh, xprior, sizeof(double) * (size_t)nxm);
                for (int j = 0; j < ny; j++) {
                    double innov = y[j] - yhat[j];
                    for (int i = 0; i < nxm; i++)
                        xh[i] += EILC_AT(s->Kinf, nxm, i, j) * innov;
                }
                P = s->Pf;
            } else {
                if (eilc_ekf_measure(kf, y, in) != EILC_OK)
                    return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                          "t = %ld: the Kalman filter's innovation covariance "
                                          "S = Cy P Cy' + R is not positive definite (check "
                                          "estimator.R and estimator.P0)",
                                          t);
                memcpy(xh, kf->x, sizeof(double) * (size_t)nxm);
                P = kf->P;
            }
            if (!eilc_all_finite(xh, nxm))
                return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                      "t = %ld: the Kalman filter's estimate is not finite (an "
                                      "unstable model or filter)",
                                      t);
            /* z_hat = Cz x_hat(t|t) + Dzu u + Dzr r, Sigma_e = Cz P(t|t) Cz' (18c)-(19c) */
            output(nz, nxm, nu, nz, m->Cz, m->Dzu, m->Dzr, xh, ut, rt, zh);
            output_covariance(m, P, work, out->Sigma + (size_t)t * (size_t)nz * (size_t)nz);
        } else {
            /* estimator none: z is measured, z + v */
            for (int i = 0; i < nz; i++)
                zh[i] = zt[i] + v[i];
        }
        memcpy(out->x + (size_t)t * (size_t)nx, x, sizeof(double) * (size_t)nx);
        if (!eilc_all_finite(x, nx))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "t = %ld: the plant's state is not finite (is A stable, or "
                                  "the ILC input too large?)",
                                  t);

        /* 4. plant: x(t+1) = A x + Bu u + Br r + G w */
        lti_f(p, x, in, xn);
        for (int i = 0; i < nx; i++) {
            double s_ = 0.0;
            for (int a = 0; a < nw; a++)
                s_ += EILC_AT(p->G, nx, i, a) * w[a];
            x[i] = xn[i] + s_;
        }

        /* 5. time update x_hat(t+1|t) = A x_hat(t|t) + Bu u + Br r (P(t+1|t) for kf) */
        if (s->estimator == EILC_ESTIMATOR_KF)
            eilc_ekf_predict(kf, in);
        else if (stationary)
            lti_f(m, xh, in, xprior);
    }
    return EILC_OK;
}

/* ------------------------------------------------------------------------------------------ */

void eilc_lti_lifted_system(const eilc_lti_matrices *model, long N, eilc_ltv *sys)
{
    bool d_zero = true;
    for (int i = 0; i < model->nz * model->nu; i++)
        if (model->Dzu[i] != 0.0)
            d_zero = false;
    *sys = (eilc_ltv){.N = N,
                      .n = model->nx,
                      .nu = model->nu,
                      .nz = model->nz,
                      .A = model->A,
                      .sA = 0,
                      .B = model->Bu,
                      .sB = 0,
                      .C = model->Cz,
                      .sC = 0,
                      .D = d_zero ? NULL : model->Dzu,
                      .sD = 0};
}

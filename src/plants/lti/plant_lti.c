/* A user-defined linear plant (plant.h): the system S of the paper's Fig. 1, eq. (23)-(24), a
 * system that contains its controller (the known input is (u, r)), and the model's constant
 * lifted system (lti.h). The trial loop that drives it is experiment/trial.c; the estimator
 * works on the model's matrices, the simulation on the plant's. */
#include "plants/lti/lti.h"
#include "plants/lti/lti_settings.h"
#include "plants/plant.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "math/linalg.h"

/* What every trial of the experiment shares. */
typedef struct {
    const eilc_lti_matrices *plant; /* the simulated system (the configuration's) */
    const eilc_lti_matrices *model; /* what the estimator and the ILC assume */
    const double *x0;               /* plant initial state (plant nx) */
    int nv;                         /* measurement-noise components: ny, or nz when z is measured */
    double *Lw;                     /* plant nw x nw, Lw Lw' = process_noise_cov */
    double *Lv;                     /* nv x nv, Lv Lv' = measurement_noise_cov */
    double *block;
    eilc_ltv lsys; /* the model's constant lifted system */
} lti_setup;

/* One worker's workspace: the model's output covariance's scratch (nz x nx). */
typedef struct {
    const lti_setup *s;
    double *work;
} lti_ws;

static bool feedthrough(const eilc_lti_matrices *m)
{
    for (int i = 0; i < m->nz * m->nu; i++)
        if (m->Dzu[i] != 0.0)
            return true;
    return false;
}

static void lti_sizes(const eilc_plant_config *pc, bool direct, eilc_plant_sizes *s)
{
    const eilc_lti_settings *ls = pc->settings;
    const eilc_lti_matrices *p = &ls->plant, *m = &ls->model;
    *s = (eilc_plant_sizes){.nu = m->nu,
                            .nz = m->nz,
                            .nx = p->nx,
                            .nxm = m->nx,
                            .ny = m->ny,
                            .nv = direct ? p->nz : p->ny,
                            .nw = p->nw,
                            .nin = m->nu + m->nz, /* (u, r) */
                            .n = m->nx,
                            .has_d = feedthrough(m),
                            .linear = true, /* T is the model's */
                            .covariance_name = "Sigma_e = Cz P(t|t) Cz'",
                            .smoothed_covariance_name = "Sigma_e = Cz P(t|N-1) Cz'"};
}

static size_t lti_workspace_bytes(const eilc_plant_config *pc, bool direct)
{
    eilc_plant_sizes s;
    lti_sizes(pc, direct, &s);
    return sizeof(lti_ws) + sizeof(double) * (size_t)s.nz * (size_t)s.nxm;
}

static void lti_release(void *p)
{
    lti_setup *s = p;
    if (!s)
        return;
    eilc_free(s->block);
    free(s);
}

static eilc_status lti_prepare(const eilc_plant_config *pc, bool direct, void **setup,
                               eilc_error *err)
{
    const eilc_lti_settings *ls = pc->settings;
    lti_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the LTI plant's setup");
    const eilc_lti_matrices *p = &ls->plant;
    s->plant = p;
    s->model = &ls->model;
    s->x0 = ls->x0;
    s->nv = direct ? p->nz : p->ny;
    const size_t nw = (size_t)p->nw, nv = (size_t)s->nv;
    const size_t sizes[] = {nw * nw, nv * nv};
    double **const parts[] = {&s->Lw, &s->Lv};
    if (!(s->block = eilc_alloc_parts(2, sizes, parts))) {
        free(s);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the LTI plant's setup");
    }
    /* noise factors: w = Lw n, v = Lv n with Lw Lw' = cov(w), Lv Lv' = cov(v) (PSD) */
    eilc_status st = eilc_sym_sqrt(p->nw, ls->process_cov, s->Lw);
    if (st == EILC_OK && s->nv > 0)
        st = eilc_sym_sqrt(s->nv, ls->meas_cov, s->Lv);
    if (st != EILC_OK) {
        lti_release(s);
        return eilc_error_set(err, st,
                              "cannot factor the plant's noise covariances (LAPACK dsyev: %s)",
                              eilc_strerror(st));
    }
    eilc_lti_lifted_system(s->model, pc->N, &s->lsys);
    *setup = s;
    return EILC_OK;
}

static eilc_model lti_model(const void *setup)
{
    return eilc_lti_model(((const lti_setup *)setup)->model);
}

static void lti_noise(const void *setup, const double **Lv, const double **Lw)
{
    const lti_setup *s = setup;
    *Lv = s->Lv;
    *Lw = s->Lw;
}

static void lti_destroy(void *p)
{
    lti_ws *w = p;
    if (!w)
        return;
    eilc_free(w->work);
    free(w);
}

static eilc_status lti_create(const void *setup, void **ws)
{
    const lti_setup *s = setup;
    lti_ws *w = calloc(1, sizeof *w);
    if (!w)
        return EILC_ERR_NOMEM;
    w->s = s;
    if (!(w->work = eilc_alloc((size_t)s->model->nz * (size_t)s->model->nx + 1))) {
        lti_destroy(w);
        return EILC_ERR_NOMEM;
    }
    *ws = w;
    return EILC_OK;
}

static void lti_start(void *ws, double *x)
{
    const lti_setup *s = ((const lti_ws *)ws)->s;
    if (x)
        memcpy(x, s->x0, sizeof(double) * (size_t)s->plant->nx);
}

/* y = Cy x + Dyu u + Dyr r (the noise is added by the loop) */
static eilc_status lti_measure(void *ws, const double *x, const double *u, const double *r,
                               long t, double *y, eilc_error *err)
{
    (void)t;
    (void)err;
    const eilc_lti_matrices *p = ((const lti_ws *)ws)->s->plant;
    eilc_lti_output(p->ny, p->nx, p->nu, p->nz, p->Cy, p->Dyu, p->Dyr, x, u, r, y);
    return EILC_OK;
}

/* The system contains its controller: the known input is (u, r) */
static void lti_control(void *ws, const double *r, const double *u, const double *y, long t,
                        double *in)
{
    (void)y;
    (void)t;
    const eilc_lti_matrices *p = ((const lti_ws *)ws)->s->plant;
    memcpy(in, u, sizeof(double) * (size_t)p->nu);
    memcpy(in + p->nu, r, sizeof(double) * (size_t)p->nz);
}

/* the true output z = Cz x + Dzu u + Dzr r (15) */
static eilc_status lti_output(void *ws, const double *x, const double *u, const double *r,
                              long t, double *z, eilc_error *err)
{
    (void)t;
    (void)err;
    const eilc_lti_matrices *p = ((const lti_ws *)ws)->s->plant;
    eilc_lti_output(p->nz, p->nx, p->nu, p->nz, p->Cz, p->Dzu, p->Dzr, x, u, r, z);
    return EILC_OK;
}

/* x(t+1) = A x + Bu u + Br r + G w, after the check that x(t) is finite */
static eilc_status lti_step(void *ws, const double *x, const double *in, const double *w,
                            long t, double *xn, eilc_error *err)
{
    const eilc_lti_matrices *p = ((const lti_ws *)ws)->s->plant;
    const int nx = p->nx, nw = p->nw;
    if (!eilc_all_finite(x, nx))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the plant's state is not finite (is A stable, or "
                              "the ILC input too large?)",
                              t);
    eilc_lti_next(p, x, in, xn);
    for (int i = 0; i < nx; i++) {
        double s_ = 0.0;
        for (int a = 0; a < nw; a++)
            s_ += EILC_AT(p->G, nx, i, a) * w[a];
        xn[i] += s_;
    }
    return EILC_OK;
}

/* z_hat = Cz x_hat + Dzu u + Dzr r and Sigma_e = Cz P Cz' (18c)-(19c), exactly symmetric */
static eilc_status lti_see(void *ws, const double *xh, const double *P, const double *u,
                           const double *r, long t, bool smoothed, double *zh, double *Sigma,
                           eilc_error *err)
{
    (void)t;
    (void)smoothed;
    (void)err;
    lti_ws *w = ws;
    const eilc_lti_matrices *m = w->s->model;
    eilc_lti_output(m->nz, m->nx, m->nu, m->nz, m->Cz, m->Dzu, m->Dzr, xh, u, r, zh);
    if (Sigma) {
        eilc_small_mul(m->nz, m->nx, m->nx, m->Cz, P, w->work);
        eilc_small_mul_nt(m->nz, m->nx, m->nz, w->work, m->Cz, Sigma);
        eilc_small_symmetrize(m->nz, Sigma);
    }
    return EILC_OK;
}

static void lti_measurement_names(const eilc_plant_config *pc, bool direct, char *buf,
                                  size_t cap)
{
    const eilc_lti_settings *ls = pc->settings;
    const int n = direct ? ls->model.nz : ls->model.ny;
    size_t o = 0;
    buf[0] = '\0';
    for (int i = 0; i < n && o < cap; i++)
        o += (size_t)snprintf(buf + o, cap - o, "%s%s%d", i ? "," : "", direct ? "z" : "y", i + 1);
}

static void lti_lifted(void *ws, const eilc_trial_record *rec, unsigned flags, eilc_ltv *sys)
{
    (void)rec;
    (void)flags;
    *sys = ((const lti_ws *)ws)->s->lsys;
}

static void lti_trace_columns(const eilc_plant_config *pc, char *buf, size_t cap)
{
    const eilc_lti_settings *ls = pc->settings;
    eilc_plant_trace_columns(ls->model.nu, ls->model.nz, buf, cap);
}

const eilc_plant_ops eilc_plant_lti_ops = {
    .sizes = lti_sizes,
    .workspace_bytes = lti_workspace_bytes,
    .prepare = lti_prepare,
    .release = lti_release,
    .model = lti_model,
    .noise = lti_noise,
    .create = lti_create,
    .destroy = lti_destroy,
    .start = lti_start,
    .measure = lti_measure,
    .control = lti_control,
    .output = lti_output,
    .step = lti_step,
    .see = lti_see,
    .lifted = lti_lifted,
    .trace_columns = lti_trace_columns,
    .measurement_names = lti_measurement_names,
};

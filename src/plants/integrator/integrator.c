/*
 * plant.type integrator: the smallest plant, a scalar discrete integrator driven by the ILC
 * input, measured with noise,
 *
 *     x(t+1) = x(t) + u(t) + w(t),   y(t) = x(t) + v(t),   z(t) = x(t),
 *
 * with w ~ N(0, process_noise_var), v ~ N(0, measurement_noise_var), x(0) = x0. Its lifted
 * system is constant (T(t, j) = 1 for t > j): a Kalman filter's covariance weights are the same
 * every trial. It exists for the tests (tests/test_integrator.c computes what eilc must give
 * for it independently) and as the example of a plant module: its settings, its keys, its
 * class and its operations in one file, and one line in plants/plant.h's EILC_PLANT_LIST.
 */
#include "plants/plant.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------------------------ */
/* Settings and keys                                                                           */

typedef struct {
    double process_noise_var;     ///< variance of w, >= 0
    double measurement_noise_var; ///< variance of v, >= 0
    double x0;                    ///< x(0)
} integrator_settings;

/* clang-format off */
#define AT(field) .base = CFG_IN_PLANT, .offset = offsetof(integrator_settings, field)
#define FILTER(field) .base = CFG_IN_FILTER, .offset = offsetof(eilc_filter_spec, field)
static const cfg_key integrator_keys[] = {
    {.key = "process_noise_var", .section = CFG_S_PLANT, AT(process_noise_var),
     .type = CFG_DOUBLE, .range = R_NONNEGATIVE, .def = "1.0e-4",
     .help = "variance of the process noise w: x(t+1) = x + u + w"},
    {.key = "measurement_noise_var", .section = CFG_S_PLANT, AT(measurement_noise_var),
     .type = CFG_DOUBLE, .range = R_NONNEGATIVE, .def = "1.0e-2",
     .help = "variance of the measurement noise v: y = x + v"},
    {.key = "x0", .section = CFG_S_PLANT, AT(x0), .type = CFG_DOUBLE, .range = R_ANY, .def = "0",
     .help = "initial state"},
    EILC_PLANT_ESTIMATOR_TYPE_KEY("kf", "`kf`, `stationary_kf`, `ukf`, `pf` on the integrator"),
    {.key = "Q", .section = CFG_S_ESTIMATOR, FILTER(Q), .type = CFG_DOUBLE,
     .flags = CFG_INDIRECT | CFG_FILTER_KEY, .range = R_NONNEGATIVE, .def = "1.0e-4",
     .help = "the process noise variance the filter assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, FILTER(R), .type = CFG_DOUBLE,
     .flags = CFG_INDIRECT | CFG_FILTER_KEY, .range = R_POSITIVE, .def = "1.0e-2",
     .help = "the measurement noise variance the filter assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, FILTER(P0), .type = CFG_DOUBLE,
     .flags = CFG_INDIRECT | CFG_FILTER_KEY, .range = R_POSITIVE, .def = "1",
     .help = "P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, FILTER(x0), .type = CFG_DOUBLE,
     .flags = CFG_INDIRECT | CFG_FILTER_KEY, .range = R_ANY, .def = "0", .help = "x̂(0\\|−1)"},
};
/* clang-format on */

/* The filter's block: one state, one noise, one measurement. */
static eilc_status integrator_init(const eilc_plant_config *pc)
{
    return eilc_filter_spec_alloc(pc->filter, 1, 1, 1);
}

static void integrator_read(const cfg_reading *r)
{
    cfg_values v;
    r->section(r, CFG_S_PLANT, NULL, &v);
    r->section(r, CFG_S_ESTIMATOR, NULL, &v);
    r->unused(r, CFG_S_CONTROLLER);
    r->unused(r, CFG_S_MODEL);
    r->x->nu = r->x->nz = 1;
    snprintf(r->x->nu_src, sizeof r->x->nu_src, "the integrator has one input (nu = 1)");
    snprintf(r->x->nz_src, sizeof r->x->nz_src, "the integrator has one output (nz = 1)");
}

static int integrator_key_dim(const eilc_plant_config *pc, const cfg_key *k, int d)
{
    (void)pc;
    (void)k;
    (void)d;
    return 0; /* no matrix keys */
}

/* ------------------------------------------------------------------------------------------ */
/* Operations                                                                                  */

typedef struct {
    double Lv, Lw, x0; /* the noises' standard deviations, x(0) */
    double one;        /* the lifted system's A = B = C = 1 */
    eilc_ltv lsys;
} integrator_setup;

static void integrator_sizes(const eilc_plant_config *pc, bool direct, eilc_plant_sizes *s)
{
    (void)pc;
    (void)direct;
    *s = (eilc_plant_sizes){.nu = 1,
                            .nz = 1,
                            .nx = 1,
                            .nxm = 1,
                            .ny = 1,
                            .nv = 1,
                            .nw = 1,
                            .nin = 1,
                            .n = 1,
                            .linear = true,
                            .covariance_name = "P(t|t)",
                            .smoothed_covariance_name = "P(t|N-1)"};
}

static size_t integrator_workspace_bytes(const eilc_plant_config *pc, bool direct)
{
    (void)pc;
    (void)direct;
    return sizeof(const integrator_setup *);
}

static eilc_status integrator_prepare(const eilc_plant_config *pc, bool direct, void **setup,
                                      eilc_error *err)
{
    (void)direct;
    const integrator_settings *is = pc->settings;
    integrator_setup *s = calloc(1, sizeof *s);
    if (!s)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the plant's setup");
    s->Lv = sqrt(is->measurement_noise_var);
    s->Lw = sqrt(is->process_noise_var);
    s->x0 = is->x0;
    s->one = 1.0;
    s->lsys = (eilc_ltv){.N = pc->N, .n = 1, .nu = 1, .nz = 1, .A = &s->one, .B = &s->one,
                         .C = &s->one};
    *setup = s;
    return EILC_OK;
}

static void integrator_release(void *setup)
{
    free(setup);
}

/* The filter's model: f(x, u) = x + u, h(x) = x, G = 1 */
static void model_f(const void *ctx, const double *x, const double *in, double *xn)
{
    (void)ctx;
    xn[0] = x[0] + in[0];
}

static void model_one(const void *ctx, const double *x, const double *in, double *J)
{
    (void)ctx;
    (void)x;
    (void)in;
    J[0] = 1.0;
}

static void model_h(const void *ctx, const double *x, const double *in, double *y)
{
    (void)ctx;
    (void)in;
    y[0] = x[0];
}

static eilc_model integrator_model(const void *setup)
{
    const integrator_setup *s = setup;
    return (eilc_model){.nx = 1,
                        .ny = 1,
                        .nw = 1,
                        .nin = 1,
                        .ctx = s,
                        .f = model_f,
                        .jac_f = model_one,
                        .h = model_h,
                        .jac_h = model_one,
                        .G = &s->one};
}

static void integrator_noise(const void *setup, const double **Lv, const double **Lw)
{
    const integrator_setup *s = setup;
    *Lv = &s->Lv;
    *Lw = &s->Lw;
}

static eilc_status integrator_create(const void *setup, void **ws)
{
    const integrator_setup **w = malloc(sizeof *w);
    if (!w)
        return EILC_ERR_NOMEM;
    *w = setup;
    *ws = w;
    return EILC_OK;
}

static void integrator_destroy(void *ws)
{
    free(ws);
}

static const integrator_setup *setup_of(const void *ws)
{
    return *(const integrator_setup *const *)ws;
}

static void integrator_start(void *ws, double *x)
{
    if (x)
        x[0] = setup_of(ws)->x0;
}

static eilc_status integrator_measure(void *ws, const double *x, const double *u,
                                      const double *r, long t, double *y, eilc_error *err)
{
    (void)ws;
    (void)u;
    (void)r;
    (void)t;
    (void)err;
    y[0] = x[0];
    return EILC_OK;
}

/* no controller: the ILC input drives the integrator */
static void integrator_control(void *ws, const double *r, const double *u, const double *y,
                               long t, double *in)
{
    (void)ws;
    (void)r;
    (void)y;
    (void)t;
    in[0] = u[0];
}

static eilc_status integrator_output(void *ws, const double *x, const double *u,
                                     const double *r, long t, double *z, eilc_error *err)
{
    (void)ws;
    (void)u;
    (void)r;
    (void)t;
    (void)err;
    z[0] = x[0];
    return EILC_OK;
}

static eilc_status integrator_step(void *ws, const double *x, const double *in, const double *w,
                                   long t, double *xn, eilc_error *err)
{
    (void)ws;
    if (!isfinite(x[0]) || !isfinite(in[0]))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the integrator's state or input is not finite (x = %g, "
                              "u = %g)",
                              t, x[0], in[0]);
    xn[0] = x[0] + in[0] + w[0];
    return EILC_OK;
}

static eilc_status integrator_see(void *ws, const double *xh, const double *P, const double *u,
                                  const double *r, long t, bool smoothed, double *zh,
                                  double *Sigma, eilc_error *err)
{
    (void)ws;
    (void)u;
    (void)r;
    (void)t;
    (void)smoothed;
    (void)err;
    zh[0] = xh[0];
    if (Sigma)
        Sigma[0] = P[0];
    return EILC_OK;
}

static void integrator_lifted(void *ws, const eilc_trial_record *rec, unsigned flags,
                              eilc_ltv *sys)
{
    (void)rec;
    (void)flags;
    *sys = setup_of(ws)->lsys;
}

static void integrator_trace_columns(const eilc_plant_config *pc, char *buf, size_t cap)
{
    (void)pc;
    eilc_plant_trace_columns(1, 1, buf, cap);
}

static void integrator_measurement_names(const eilc_plant_config *pc, bool direct, char *buf,
                                         size_t cap)
{
    (void)pc;
    (void)direct;
    snprintf(buf, cap, "y");
}

static const eilc_plant_ops integrator_ops = {
    .sizes = integrator_sizes,
    .workspace_bytes = integrator_workspace_bytes,
    .prepare = integrator_prepare,
    .release = integrator_release,
    .model = integrator_model,
    .noise = integrator_noise,
    .create = integrator_create,
    .destroy = integrator_destroy,
    .start = integrator_start,
    .measure = integrator_measure,
    .control = integrator_control,
    .output = integrator_output,
    .step = integrator_step,
    .see = integrator_see,
    .lifted = integrator_lifted,
    .trace_columns = integrator_trace_columns,
    .measurement_names = integrator_measurement_names,
};

const eilc_plant_class eilc_plant_integrator = {
    .offers = EILC_CAN_LINEAR,
    .keys = integrator_keys,
    .nkeys = sizeof integrator_keys / sizeof integrator_keys[0],
    .settings_size = sizeof(integrator_settings),
    .init = integrator_init,
    .read = integrator_read,
    .key_dim = integrator_key_dim,
    .ops = &integrator_ops,
};

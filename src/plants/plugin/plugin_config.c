/*
 * plant.type plugin: its class (plant.h) — its keys, rows into eilc_plugin_settings
 * (plugin_settings.h) and into the filter's block — and its reader. The library is loaded first
 * (its sizes decide every other key's shape); a library that cannot be loaded is one message
 * at plant.library and the rest of plant, model, controller and estimator is not read.
 */
#include "plants/plant.h"
#include "plants/plugin/plugin_load.h"
#include "plants/plugin/plugin_settings.h"

#include "schema/cfg_matrix.h"

#include <inttypes.h>
#include <stddef.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The table is laid out by hand, a key a few lines, rather than one field a line. */
/* clang-format off */
#define AT(field) .base = CFG_IN_PLANT, .offset = offsetof(eilc_plugin_settings, field)
#define FILTER(field) .base = CFG_IN_FILTER, .offset = offsetof(eilc_filter_spec, field)
static const cfg_key plugin_keys[] = {
    {.key = "library", .section = CFG_S_PLANT, AT(library), .type = CFG_CUSTOM,
     .def = "required",
     .allowed = "path of a shared library, resolved against the config file's folder",
     .help = "the plugin ([Plugin plants](#plugin-plants-planttype-plugin)): exactly this file "
             "is loaded, no directory is searched"},
    {.key = "params", .section = CFG_S_PLANT, AT(params), .type = CFG_CUSTOM,
     .def = "the plugin's defaults",
     .allowed = "mapping of the plugin's parameter names to numbers in their ranges",
     .help = "the simulated plant's parameters"},
    {.key = "process_noise_cov", .section = CFG_S_PLANT, AT(process_cov), .type = CFG_SYMMETRIC,
     .range = R_NONNEGATIVE, .rdim = CFG_D_NW, .def = "0",
     .help = "covariance of the process noise w, an argument of f"},
    {.key = "measurement_noise_cov", .section = CFG_S_PLANT, AT(meas_cov),
     .type = CFG_SYMMETRIC, .range = R_NONNEGATIVE, .rdim = CFG_D_NY, .def = "0",
     .help = "covariance of the measurement noise v, y = h(x) + v"},
    {.key = "x0", .section = CFG_S_PLANT, AT(x0), .type = CFG_VECTOR, .rdim = CFG_D_NX,
     .def = "0", .help = "initial state"},

    {.key = "Cy", .section = CFG_S_CONTROLLER, AT(Cy), .type = CFG_MATRIX, .rdim = CFG_D_NZ,
     .cdim = CFG_D_NY, .def = "required",
     .help = "the measurements compared with the reference: e = r + u − Cy y"},
    {.key = "Kp", .section = CFG_S_CONTROLLER, AT(Kp), .type = CFG_MATRIX, .rdim = CFG_D_NU,
     .cdim = CFG_D_NZ, .def = "required", .allowed = "ntau×nz matrix",
     .help = "proportional gain: τ = Kp e + …"},
    {.key = "Ki", .section = CFG_S_CONTROLLER, AT(Ki), .type = CFG_MATRIX, .rdim = CFG_D_NU,
     .cdim = CFG_D_NZ, .def = "0", .allowed = "ntau×nz matrix",
     .help = "integral gain: + Ki s, s(t) = s(t−1) + Ts e(t)"},
    {.key = "Kd", .section = CFG_S_CONTROLLER, AT(Kd), .type = CFG_MATRIX, .rdim = CFG_D_NU,
     .cdim = CFG_D_NZ, .def = "0", .allowed = "ntau×nz matrix",
     .help = "derivative gain: + Kd (e(t) − e(t−1))/Ts, e(−1) = 0"},
    {.key = "injection", .section = CFG_S_CONTROLLER, AT(injection), .type = CFG_ENUM,
     .names = eilc_injection_names, .nnames = EILC_INJECTION_COUNT, .def = "reference",
     .help = "where the ILC signal u enters: added to the loop's reference (nu = nz) or to the "
             "plant input τ (nu = ntau)"},

    EILC_PLANT_ESTIMATOR_TYPE_KEY(
        "ekf",
        "`ekf` (the EKF on the plugin's model, linearised along the estimate), "
        "`oracle` (the true state; needs `weighting: identity`); `ukf`, `pf`: "
        "[Estimators beyond the EKF](#estimators-beyond-the-ekf-ukf-pf) on the "
        "plugin's model"),
    {.key = "Q", .section = CFG_S_ESTIMATOR, FILTER(Q), .type = CFG_SYMMETRIC,
     .flags = CFG_FILTER_KEY, .range = R_NONNEGATIVE, .rdim = CFG_D_NW,
     .def = "`plant.process_noise_cov`", .help = "the process noise covariance the EKF assumes"},
    {.key = "R", .section = CFG_S_ESTIMATOR, FILTER(R), .type = CFG_SYMMETRIC,
     .flags = CFG_FILTER_KEY, .range = R_POSITIVE, .rdim = CFG_D_NY,
     .def = "`plant.measurement_noise_cov`",
     .help = "the measurement noise covariance the EKF assumes"},
    {.key = "P0", .section = CFG_S_ESTIMATOR, FILTER(P0), .type = CFG_SYMMETRIC,
     .flags = CFG_FILTER_KEY, .range = R_POSITIVE, .rdim = CFG_D_NX, .def = "identity",
     .help = "P(0\\|−1)"},
    {.key = "x0", .section = CFG_S_ESTIMATOR, FILTER(x0), .type = CFG_VECTOR,
     .flags = CFG_FILTER_KEY, .rdim = CFG_D_NX, .def = "0", .help = "x̂(0\\|−1)"},

    {.key = "params", .section = CFG_S_MODEL, AT(model_params), .type = CFG_CUSTOM,
     .def = "the plant's", .allowed = "as `plant.params`",
     .help = "the parameters the EKF, the linearisation and T assume (model mismatch)"},
};
/* clang-format on */

static double *zeros(cfg_ctx *x, int n)
{
    double *v = calloc((size_t)(n > 0 ? n : 1), sizeof *v);
    if (!v)
        x->nomem = true;
    return v;
}

/* plant.params or model.params: a mapping of the descriptor's parameter names to numbers in
 * their ranges, over the values already in p. */
static void read_params(cfg_ctx *x, const yt_node *n, const char *path, const eilc_plugin *d,
                        double *p)
{
    if (!n || yt_is_null(n))
        return;
    const char *names[EILC_PLUGIN_PARAM_MAX];
    for (int i = 0; i < d->np; i++)
        names[i] = d->params[i].name;
    if (n->kind != YT_MAPPING) {
        char list[1024];
        cfg_join_words(list, sizeof list, names, (size_t)d->np);
        cfg_report_value(x, n, path, "expected a mapping of parameter names to numbers (%s), "
                                     "got %s",
                         d->np ? list : "the plugin has none", cfg_kind_desc(n));
        return;
    }
    const yt_node *values[EILC_PLUGIN_PARAM_MAX];
    char where[128];
    snprintf(where, sizeof where, "%s (the parameters of plugin '%s')", path, d->name);
    cfg_check_keys(x, n, path, where, names, (size_t)d->np, values, NULL);
    for (int i = 0; i < d->np; i++) {
        if (!values[i])
            continue;
        const eilc_plugin_param *pp = &d->params[i];
        char kpath[PATH_CAP];
        cfg_child_path(kpath, path, pp->name);
        cfg_record_origin(x, kpath, values[i]);
        double v;
        if (!cfg_read_double(x, values[i], kpath, R_ANY, &v))
            continue;
        if (!(v >= pp->lo && v <= pp->hi)) {
            cfg_report_value(x, values[i], kpath, "out of range: the plugin allows %s ≤ %s ≤ %s%s%s",
                             cfg_num(pp->lo), pp->name, cfg_num(pp->hi),
                             pp->unit && pp->unit[0] ? " " : "", pp->unit ? pp->unit : "");
            continue;
        }
        p[i] = v;
    }
}

/* A matrix key of fixed size rows x cols (NULL node: *out = zeros, or reported when required). */
static void read_fixed(cfg_ctx *x, const yt_node *n, const yt_node *section, const char *path,
                       int rows, int cols, bool required, const char *why, double **out)
{
    if (!n) {
        if (required)
            cfg_report_mark(x, section->mark, path, NULL, "required with plant.type plugin (%s)",
                            why);
        else
            *out = zeros(x, rows * cols);
        return;
    }
    cfg_mat m;
    memset(&m, 0, sizeof m);
    if (!cfg_read_matrix(x, n, path, &m))
        return;
    if (m.rows != rows || m.cols != cols) {
        cfg_report_flow(x, n, path, "is %d x %d; %s, so it must be %d x %d", m.rows, m.cols, why,
                        rows, cols);
        free(m.v);
        return;
    }
    *out = m.v;
}

static double *copy_of(cfg_ctx *x, const double *v, int n)
{
    double *d = zeros(x, n);
    if (d && v)
        memcpy(d, v, sizeof *d * (size_t)n);
    return d;
}

/* A symmetric dim x dim key; not given (n NULL): a copy of fallback (zeros when NULL). */
static void read_symmetric(cfg_ctx *x, const yt_node *n, const char *path, int dim,
                           const char *why, cfg_definite def, const double *fallback,
                           double **out)
{
    if (!n) {
        *out = copy_of(x, fallback, dim * dim);
        return;
    }
    double *a = NULL;
    int got;
    if (cfg_read_sym(x, n, path, dim, why, def, &a, &got))
        *out = a;
}

static void read_vec(cfg_ctx *x, const yt_node *n, const char *path, int dim, const char *why,
                     double **out)
{
    if (!n) {
        *out = zeros(x, dim);
        return;
    }
    double *a = NULL;
    int got;
    if (cfg_read_vector(x, n, path, dim, why, &a, &got))
        *out = a;
}

/* Load plant.library; false (reported) when it cannot be used. */
static bool load_library(cfg_ctx *x, const cfg_values *v, const yt_node *plant,
                         eilc_plugin_settings *ps, const char *file)
{
    const cfg_value *lib = cfg_value_of(v, "library");
    if (!lib->node) {
        cfg_report_mark(x, plant->mark, "plant.library", NULL,
                         "required with plant.type plugin: the path of the plugin's shared "
                         "library (include/eilc/plugin.h)");
        return false;
    }
    char *given = NULL;
    if (!cfg_read_string(x, lib->node, "plant.library", CFG_STR_PATH, &given))
        return false;
    char *path = cfg_resolve_input(x, file, given);
    free(given);
    if (!path)
        return false;
    ps->lib = calloc(1, sizeof *ps->lib);
    if (!ps->lib) {
        free(path);
        x->nomem = true;
        return false;
    }
    char why[512];
    if (!eilc_plugin_open(path, ps->lib, why, sizeof why)) {
        cfg_report_value(x, lib->node, "plant.library", "%s: %s", path, why);
        free(path);
        free(ps->lib);
        ps->lib = NULL;
        return false;
    }
    ps->library = path;
    return true;
}

static void plugin_read(const cfg_reading *r)
{
    cfg_ctx *x = r->x;
    const yt_node *const *sec = r->sec;
    eilc_plugin_settings *ps = r->pc->settings;
    eilc_filter_spec *f = r->pc->filter;
    cfg_values v, m, ctl, est;
    /* the controller's required keys are reported at the plant section when it is absent */
    const yt_node *ctl_at = sec[CFG_S_CONTROLLER] ? sec[CFG_S_CONTROLLER] : sec[CFG_S_PLANT];
    r->section(r, CFG_S_PLANT, NULL, &v);
    if (!load_library(x, &v, sec[CFG_S_PLANT], ps, r->file))
        return;
    const eilc_plugin *d = ps->lib->d;
    char why[256];

    /* parameters: the plugin's defaults, plant.params; the model's: the plant's, model.params */
    if (!(ps->params = zeros(x, d->np)) || !(ps->model_params = zeros(x, d->np)))
        return;
    for (int i = 0; i < d->np; i++)
        ps->params[i] = d->params[i].def;
    read_params(x, cfg_value_of(&v, "params")->node, "plant.params", d, ps->params);
    memcpy(ps->model_params, ps->params, sizeof(double) * (size_t)d->np);
    r->section(r, CFG_S_MODEL, NULL, &m);
    read_params(x, cfg_value_of(&m, "params")->node, "model.params", d, ps->model_params);

    /* the plant's initial state and noise */
    snprintf(why, sizeof why, "the plugin '%s' has nx = %d states", d->name, d->nx);
    read_vec(x, cfg_value_of(&v, "x0")->node, "plant.x0", d->nx, why, &ps->x0);
    const cfg_value *pw = cfg_value_of(&v, "process_noise_cov");
    const cfg_value *pv = cfg_value_of(&v, "measurement_noise_cov");
    snprintf(why, sizeof why, "the plugin '%s' has nw = %d noise inputs", d->name, d->nw);
    read_symmetric(x, pw->node, "plant.process_noise_cov", d->nw, why, CFG_PSD, NULL,
                   &ps->process_cov);
    snprintf(why, sizeof why, "the plugin '%s' has ny = %d measurements", d->name, d->ny);
    read_symmetric(x, pv->node, "plant.measurement_noise_cov", d->ny, why, CFG_PSD, NULL,
                   &ps->meas_cov);

    /* the controller: injection first (it decides nu) */
    r->section(r, CFG_S_CONTROLLER, NULL, &ctl);
    snprintf(why, sizeof why, "the plugin '%s' has nz = %d outputs and ny = %d measurements",
             d->name, d->nz, d->ny);
    read_fixed(x, cfg_value_of(&ctl, "Cy")->node, ctl_at, "controller.Cy", d->nz,
               d->ny, true, why, &ps->Cy);
    snprintf(why, sizeof why, "the plugin '%s' has ntau = %d inputs and nz = %d outputs",
             d->name, d->ntau, d->nz);
    const char *gains[] = {"Kp", "Ki", "Kd"};
    double **gain_out[] = {&ps->Kp, &ps->Ki, &ps->Kd};
    for (int i = 0; i < 3; i++) {
        char path[64];
        snprintf(path, sizeof path, "controller.%s", gains[i]);
        read_fixed(x, cfg_value_of(&ctl, gains[i])->node, ctl_at, path, d->ntau,
                   d->nz, i == 0, why, gain_out[i]);
    }
    x->nz = d->nz;
    x->nu = ps->injection == EILC_INJECT_INPUT ? d->ntau : d->nz;
    snprintf(x->nz_src, sizeof x->nz_src, "the plugin '%s' has nz = %d outputs", d->name, d->nz);
    snprintf(x->nu_src, sizeof x->nu_src, "with controller.injection %s, nu = %d",
             eilc_injection_names[ps->injection], x->nu);

    /* the estimator: Q, R default to the plant's noise, P0 = I, x_hat(0|-1) = 0 */
    r->section(r, CFG_S_ESTIMATOR, NULL, &est);
    const cfg_value *q = cfg_value_of(&est, "Q"), *er = cfg_value_of(&est, "R"),
                    *p0 = cfg_value_of(&est, "P0");
    snprintf(why, sizeof why, "the plugin '%s' has nw = %d noise inputs", d->name, d->nw);
    read_symmetric(x, q->node, "estimator.Q", d->nw, why, CFG_PSD, ps->process_cov,
                   &f->Q);
    snprintf(why, sizeof why, "the plugin '%s' has ny = %d measurements", d->name, d->ny);
    if (er->node) {
        read_symmetric(x, er->node, "estimator.R", d->ny, why, CFG_PD, NULL, &f->R);
    } else if (ps->meas_cov) {
        f->R = copy_of(x, ps->meas_cov, d->ny * d->ny);
        if (f->R && eilc_estimator_has((eilc_estimator_type)r->pc->estimator, EILC_EST_FILTER) &&
            !cfg_is_positive_definite(x, d->ny, f->R, NULL))
            cfg_report_mark(x, sec[CFG_S_PLANT]->mark, "estimator.R", NULL,
                             "not given, and plant.measurement_noise_cov (its default) is not "
                             "positive definite: give estimator.R (ny x ny, PD)");
    }
    snprintf(why, sizeof why, "the plugin '%s' has nx = %d states", d->name, d->nx);
    if (p0->node) {
        read_symmetric(x, p0->node, "estimator.P0", d->nx, why, CFG_PD, NULL, &f->P0);
    } else if ((f->P0 = zeros(x, d->nx * d->nx))) {
        for (int i = 0; i < d->nx; i++)
            f->P0[i * d->nx + i] = 1.0;
    }
    read_vec(x, cfg_value_of(&est, "x0")->node, "estimator.x0", d->nx, why, &f->x0);
    f->nx = d->nx;
    f->nw = d->nw;
    f->ny = d->ny;
}

/* The sizes of its keys: the plugin's (the controller's gains are ntau x nz: CFG_D_NU). */
static int plugin_key_dim(const eilc_plant_config *pc, const cfg_key *k, int d)
{
    (void)k;
    const eilc_plugin_settings *ps = pc->settings;
    const eilc_plugin *p = ps->lib ? ps->lib->d : NULL;
    if (!p)
        return 0;
    switch (d) {
    case CFG_D_NX:
        return p->nx;
    case CFG_D_NU:
        return p->ntau;
    case CFG_D_NZ:
        return p->nz;
    case CFG_D_NW:
        return p->nw;
    default: /* CFG_D_NY, CFG_D_NV */
        return p->ny;
    }
}

/* The custom rows: plant.library and the parameters (plant.params, model.params). */
static bool is_library(const cfg_key *k)
{
    return k->offset == offsetof(eilc_plugin_settings, library);
}

static bool plugin_key_written(const eilc_plant_config *pc, const cfg_key *k)
{
    const eilc_plugin_settings *ps = pc->settings;
    if (is_library(k))
        return ps->library != NULL;
    return ps->lib && ps->lib->d->np > 0 &&
           *(double *const *)((const char *)ps + k->offset) != NULL;
}

/* A plugin's library file, for the canonical text: its size and hash (a rebuilt plugin is
 * another experiment). */
static void put_library_data(cfg_writer *w, const char *path)
{
    uint64_t h = CFG_FNV_OFFSET;
    size_t n = 0;
    FILE *fl = fopen(path, "rb");
    if (fl) {
        char buf[4096];
        size_t got;
        while ((got = fread(buf, 1, sizeof buf, fl)) > 0) {
            h = cfg_fnv1a(h, buf, got);
            n += got;
        }
        fclose(fl);
    }
    cfg_put(w, "  library-data: %zu bytes, fnv1a %016" PRIx64 "\n", n, h);
}

static void plugin_put_key(cfg_writer *w, const eilc_plant_config *pc, const cfg_key *k,
                           const char *lead, const char *indent, bool canonical)
{
    const eilc_plugin_settings *ps = pc->settings;
    if (is_library(k)) {
        cfg_put(w, "%s%s: ", lead, k->key);
        cfg_put_string(w, ps->library);
        cfg_put(w, "\n");
        if (canonical) /* what the library is, not only where */
            put_library_data(w, ps->library);
        return;
    }
    const eilc_plugin *d = ps->lib->d;
    const double *v = *(double *const *)((const char *)ps + k->offset);
    cfg_put(w, "%s%s:\n", lead, k->key);
    for (int i = 0; i < d->np; i++)
        cfg_put(w, "%s  %s: %s\n", indent, d->params[i].name, cfg_num(v[i]));
}

/* The library closed, and what the custom rows own. */
static void plugin_free(void *settings)
{
    eilc_plugin_settings *ps = settings;
    if (ps->lib) {
        eilc_plugin_close(ps->lib);
        free(ps->lib);
        ps->lib = NULL;
    }
    free(ps->library);
    free(ps->params);
    free(ps->model_params);
    ps->library = NULL;
    ps->params = ps->model_params = NULL;
}

/* The library is an input: no output may replace it. */
static int plugin_inputs(const eilc_plant_config *pc, eilc_input_file *out, int max)
{
    const eilc_plugin_settings *ps = pc->settings;
    if (!ps->library || max < 1)
        return 0;
    out[0] = (eilc_input_file){ps->library, "plant.library"};
    return 1;
}

extern const eilc_plant_ops eilc_plant_plugin_ops;

const eilc_plant_class eilc_plant_plugin = {
    .offers = EILC_CAN_NONLINEAR | EILC_CAN_TRUTH,
    .keys = plugin_keys,
    .nkeys = sizeof plugin_keys / sizeof plugin_keys[0],
    .settings_size = sizeof(eilc_plugin_settings),
    .read = plugin_read,
    .free = plugin_free,
    .key_dim = plugin_key_dim,
    .key_written = plugin_key_written,
    .put_key = plugin_put_key,
    .inputs = plugin_inputs,
    .ops = &eilc_plant_plugin_ops,
};

/*
 * plant.type plugin (cfg_plugin.h). The library is loaded first (its sizes decide every other
 * key's shape); a library that cannot be loaded is one message at plant.library and the rest
 * of plant, model, controller and estimator is not read.
 */
#include "config/cfg_plugin.h"

#include "config/cfg_matrix.h"
#include "plants/plugin_load.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
static bool load_library(cfg_ctx *x, const cfg_values *v, const yt_node *plant, eilc_config *c,
                         const char *file)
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
    c->plugin = calloc(1, sizeof *c->plugin);
    if (!c->plugin) {
        free(path);
        x->nomem = true;
        return false;
    }
    char why[512];
    if (!eilc_plugin_open(path, c->plugin, why, sizeof why)) {
        cfg_report_value(x, lib->node, "plant.library", "%s: %s", path, why);
        free(path);
        free(c->plugin);
        c->plugin = NULL;
        return false;
    }
    c->plugin_library = path;
    return true;
}

void cfg_read_plugin(cfg_ctx *x, const yt_node *const *sec, eilc_config *c, const char *file)
{
    const eilc_plant_type plugin = EILC_PLANT_PLUGIN;
    cfg_values v, m, ctl, est;
    /* the controller's required keys are reported at the plant section when it is absent */
    const yt_node *ctl_at = sec[CFG_S_CONTROLLER] ? sec[CFG_S_CONTROLLER] : sec[CFG_S_PLANT];
    cfg_read_section(x, sec[CFG_S_PLANT], CFG_S_PLANT, plugin, "plant", c, NULL, NULL, &v);
    if (!load_library(x, &v, sec[CFG_S_PLANT], c, file))
        return;
    const eilc_plugin *d = c->plugin->d;
    char why[256];

    /* parameters: the plugin's defaults, plant.params; the model's: the plant's, model.params */
    if (!(c->plugin_params = zeros(x, d->np)) || !(c->plugin_model_params = zeros(x, d->np)))
        return;
    for (int i = 0; i < d->np; i++)
        c->plugin_params[i] = d->params[i].def;
    read_params(x, cfg_value_of(&v, "params")->node, "plant.params", d, c->plugin_params);
    memcpy(c->plugin_model_params, c->plugin_params, sizeof(double) * (size_t)d->np);
    cfg_read_section(x, sec[CFG_S_MODEL], CFG_S_MODEL, plugin, "model", c, NULL, NULL, &m);
    read_params(x, cfg_value_of(&m, "params")->node, "model.params", d, c->plugin_model_params);

    /* the plant's initial state and noise */
    snprintf(why, sizeof why, "the plugin '%s' has nx = %d states", d->name, d->nx);
    read_vec(x, cfg_value_of(&v, "x0")->node, "plant.x0", d->nx, why, &c->plugin_x0);
    const cfg_value *pw = cfg_value_of(&v, "process_noise_cov");
    const cfg_value *pv = cfg_value_of(&v, "measurement_noise_cov");
    snprintf(why, sizeof why, "the plugin '%s' has nw = %d noise inputs", d->name, d->nw);
    read_symmetric(x, pw->node, "plant.process_noise_cov", d->nw, why, CFG_PSD, NULL,
                   &c->plugin_process_cov);
    snprintf(why, sizeof why, "the plugin '%s' has ny = %d measurements", d->name, d->ny);
    read_symmetric(x, pv->node, "plant.measurement_noise_cov", d->ny, why, CFG_PSD, NULL,
                   &c->plugin_meas_cov);

    /* the controller: injection first (it decides nu) */
    cfg_read_section(x, sec[CFG_S_CONTROLLER], CFG_S_CONTROLLER, plugin, "controller", c, NULL,
                     NULL, &ctl);
    snprintf(why, sizeof why, "the plugin '%s' has nz = %d outputs and ny = %d measurements",
             d->name, d->nz, d->ny);
    read_fixed(x, cfg_value_of(&ctl, "Cy")->node, ctl_at, "controller.Cy", d->nz,
               d->ny, true, why, &c->ctrl_Cy);
    snprintf(why, sizeof why, "the plugin '%s' has ntau = %d inputs and nz = %d outputs",
             d->name, d->ntau, d->nz);
    const char *gains[] = {"Kp", "Ki", "Kd"};
    double **gain_out[] = {&c->ctrl_Kp, &c->ctrl_Ki, &c->ctrl_Kd};
    for (int i = 0; i < 3; i++) {
        char path[64];
        snprintf(path, sizeof path, "controller.%s", gains[i]);
        read_fixed(x, cfg_value_of(&ctl, gains[i])->node, ctl_at, path, d->ntau,
                   d->nz, i == 0, why, gain_out[i]);
    }
    x->nz = d->nz;
    x->nu = c->injection == EILC_INJECT_INPUT ? d->ntau : d->nz;
    snprintf(x->nz_src, sizeof x->nz_src, "the plugin '%s' has nz = %d outputs", d->name, d->nz);
    snprintf(x->nu_src, sizeof x->nu_src, "with controller.injection %s, nu = %d",
             eilc_injection_names[c->injection], x->nu);

    /* the estimator: Q, R default to the plant's noise, P0 = I, x_hat(0|-1) = 0 */
    cfg_read_section(x, sec[CFG_S_ESTIMATOR], CFG_S_ESTIMATOR, plugin, "estimator", c, NULL,
                     NULL, &est);
    const cfg_value *q = cfg_value_of(&est, "Q"), *r = cfg_value_of(&est, "R"),
                    *p0 = cfg_value_of(&est, "P0");
    snprintf(why, sizeof why, "the plugin '%s' has nw = %d noise inputs", d->name, d->nw);
    read_symmetric(x, q->node, "estimator.Q", d->nw, why, CFG_PSD, c->plugin_process_cov,
                   &c->plugin_Q);
    snprintf(why, sizeof why, "the plugin '%s' has ny = %d measurements", d->name, d->ny);
    if (r->node) {
        read_symmetric(x, r->node, "estimator.R", d->ny, why, CFG_PD, NULL, &c->plugin_R);
    } else if (c->plugin_meas_cov) {
        c->plugin_R = copy_of(x, c->plugin_meas_cov, d->ny * d->ny);
        if (c->plugin_R && eilc_estimator_has(c->estimator_type, EILC_EST_FILTER) &&
            !cfg_is_positive_definite(x, d->ny, c->plugin_R, NULL))
            cfg_report_mark(x, sec[CFG_S_PLANT]->mark, "estimator.R", NULL,
                             "not given, and plant.measurement_noise_cov (its default) is not "
                             "positive definite: give estimator.R (ny x ny, PD)");
    }
    snprintf(why, sizeof why, "the plugin '%s' has nx = %d states", d->name, d->nx);
    if (p0->node) {
        read_symmetric(x, p0->node, "estimator.P0", d->nx, why, CFG_PD, NULL, &c->plugin_P0);
    } else if ((c->plugin_P0 = zeros(x, d->nx * d->nx))) {
        for (int i = 0; i < d->nx; i++)
            c->plugin_P0[i * d->nx + i] = 1.0;
    }
    read_vec(x, cfg_value_of(&est, "x0")->node, "estimator.x0", d->nx, why, &c->plugin_xhat0);
}

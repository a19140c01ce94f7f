/* The library's public API (include/eilc/eilc.h): opaque handles over the configuration, the
 * prepared experiment and the results table. */
#include "eilc/eilc.h"

#include <math.h>
#include <stdlib.h>

#include "config/config.h"
#include "experiment/experiment.h"
#include "experiment/results.h"

struct eilc_experiment_config {
    eilc_config cfg;
};

struct eilc_rho_table {
    eilc_results res;
};

eilc_status eilc_open(const char *path, const char *const *overrides, int noverrides,
                      eilc_experiment_config **out, eilc_error *err)
{
    *out = NULL;
    eilc_experiment_config *c = calloc(1, sizeof *c);
    if (!c)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for a configuration");
    eilc_status st = eilc_config_load(&c->cfg, path, overrides, noverrides, err);
    if (st != EILC_OK) {
        free(c);
        return st;
    }
    *out = c;
    return EILC_OK;
}

void eilc_close(eilc_experiment_config *c)
{
    if (!c)
        return;
    eilc_config_free(&c->cfg);
    free(c);
}

eilc_status eilc_write_config(const eilc_experiment_config *c, FILE *out)
{
    return eilc_config_write_effective(&c->cfg, out);
}

uint64_t eilc_config_digest(const eilc_experiment_config *c)
{
    return eilc_config_hash(&c->cfg);
}

int eilc_cases(const eilc_experiment_config *c)
{
    return c->cfg.ncases;
}

const char *eilc_case_name(const eilc_experiment_config *c, int i)
{
    return i >= 0 && i < c->cfg.ncases ? c->cfg.cases[i].name : NULL;
}

long eilc_iterations(const eilc_experiment_config *c)
{
    return c->cfg.iterations;
}

long eilc_runs(const eilc_experiment_config *c)
{
    return c->cfg.runs;
}

eilc_status eilc_run(const eilc_experiment_config *c, const eilc_run_options *o,
                     eilc_rho_table **out, eilc_error *err)
{
    *out = NULL;
    const eilc_run_options none = {0};
    if (!o)
        o = &none;
    long run0 = o->run0, run_end = o->run_end;
    if (run0 == 0 && run_end == 0)
        run_end = c->cfg.runs;
    if (run0 < 0 || run_end <= run0)
        return eilc_error_set(err, EILC_ERR_USAGE, "runs %ld:%ld: an empty range", run0,
                              run_end);
    eilc_rho_table *t = calloc(1, sizeof *t);
    eilc_prepared *p = NULL;
    eilc_status st = t ? eilc_experiment_prepare(&c->cfg, &p, err)
                       : eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    if (st == EILC_OK && (st = eilc_results_alloc(&t->res, &c->cfg, run0, run_end)) != EILC_OK)
        eilc_error_set(err, st, "out of memory for the results of %ld runs", run_end - run0);
    if (st == EILC_OK) {
        const eilc_experiment_opts opts = {.jobs = o->jobs};
        st = eilc_experiment_run(p, &opts, &t->res, err);
    }
    eilc_experiment_prepared_free(p);
    if (st != EILC_OK) {
        eilc_table_free(t);
        return st;
    }
    *out = t;
    return EILC_OK;
}

/* The index of (c, m, k) in t, or -1 outside it. */
static long cell(const eilc_rho_table *t, int c, long m, long k)
{
    const eilc_results *r = &t->res;
    if (c < 0 || c >= r->ncases || m < r->run0 || m >= r->run0 + r->runs || k < 0 ||
        k >= r->iterations)
        return -1;
    return (long)eilc_results_index(r, c, m, k);
}

double eilc_table_rho(const eilc_rho_table *t, int c, long m, long k)
{
    const long i = cell(t, c, m, k);
    return i < 0 ? NAN : t->res.rho[i];
}

double eilc_table_rmse(const eilc_rho_table *t, int c, long m, long k)
{
    const long i = cell(t, c, m, k);
    return i < 0 ? NAN : t->res.rmse[i];
}

double eilc_table_rmse_est(const eilc_rho_table *t, int c, long m, long k)
{
    const long i = cell(t, c, m, k);
    return i < 0 ? NAN : t->res.rmse_est[i];
}

void eilc_table_free(eilc_rho_table *t)
{
    if (!t)
        return;
    eilc_results_free(&t->res);
    free(t);
}

/* ILC on a real system (offline.h): step, simulate, evaluate — the logs read by triallog.c, the
 * trial replayed through the plant interface, the update of `eilc run` (worker.h). */
#include "offline/offline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "math/chi2.h"
#include "base/csv.h"
#include "estimators/estimator.h"
#include "math/linalg.h"
#include "offline/triallog.h"
#include "experiment/worker.h"

/* ---- the columns ------------------------------------------------------------------------------ */

/* A log's columns: t, u (or u1..), the measurements, r (or r1..; optional when reading). Returns
 * the count; *iu, *iy, *ir the first of each group. */
static int log_columns(const eilc_prepared *p, eilc_log_column *cols, bool r_required, int *iu,
                       int *iy, int *ir)
{
    const eilc_plant_dims *d = &p->plant.dims;
    char names[EILC_LOG_COLUMNS_MAX * 8];
    p->plant.ops->measurement_names(p->cfg, names, sizeof names);
    int n = 0;
    eilc_log_columns_add(cols, &n, "t", 1, false, true);
    *iu = n;
    eilc_log_columns_add(cols, &n, "u", d->nu, false, true);
    *iy = n;
    eilc_log_columns_add_list(cols, &n, names, true);
    *ir = n;
    eilc_log_columns_add(cols, &n, "r", d->nz, false, r_required);
    return n;
}

/* The measurement names of a log must be columns of their own: a plugin names them (its
 * descriptor), so one may equal t, u.., r.. or another, or not fit a column's name; that is a
 * property of the configuration's plant.library, said before anything is read or written. */
static eilc_status check_log_names(const eilc_prepared *p, eilc_error *err)
{
    char names[EILC_LOG_COLUMNS_MAX * 8];
    p->plant.ops->measurement_names(p->cfg, names, sizeof names);
    const size_t cap = sizeof(((eilc_log_column *)0)->name);
    for (const char *q = names; *q;) {
        const size_t len = strcspn(q, ",");
        if (len >= cap) {
            const char *at = eilc_config_origin(p->cfg, "plant.library");
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s: the measurement name '%.*s' is longer than the %zu "
                                  "characters of a log's column name",
                                  at ? at : "plant.library", (int)len, q, cap - 1);
        }
        q += len + (q[len] == ',');
    }
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    int iu, iy, ir;
    const int n = log_columns(p, cols, true, &iu, &iy, &ir);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (strcmp(cols[i].name, cols[j].name) == 0) {
                const char *at = eilc_config_origin(p->cfg, "plant.library");
                return eilc_error_set(err, EILC_ERR_CONFIG,
                                      "%s: the measurement '%s' has the name of another column "
                                      "of the log (t, u, the measurements, r): a log cannot "
                                      "tell them apart; rename it in the plugin",
                                      at ? at : "plant.library", cols[j].name);
            }
    return EILC_OK;
}

eilc_status eilc_offline_check(const eilc_prepared *p, int c, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const bool own = c >= 0 && cfg->cases[c].has_estimator;
    const eilc_estimator_type e = own ? cfg->cases[c].estimator_type : cfg->estimator_type;
    char key[64];
    if (own)
        snprintf(key, sizeof key, "cases[%d].estimator.type", c);
    else
        snprintf(key, sizeof key, "estimator.type");
    const char *at = eilc_config_origin(cfg, key);
    if (eilc_estimator_has(e, EILC_EST_TRUTH)) {
        if (at)
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s: an estimator that sees the simulated state, which a log "
                                  "does not have, cannot run on a logged trial (use a filter, "
                                  "e.g. %s)",
                                  at, cfg->plant_type == EILC_PLANT_LTI ? "kf" : "ekf");
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s: %s: an estimator that sees the simulated state, "
                              "which a log does not have, cannot run on a logged trial (use a "
                              "filter, e.g. %s)",
                              key, eilc_estimator_name(e),
                              cfg->plant_type == EILC_PLANT_LTI ? "kf" : "ekf");
    }
    if (!p->plant.ops->replay || p->plant.dims.nmeas <= 0)
        return eilc_error_set(err, EILC_ERR_CONFIG, "plant.type %s cannot run on a log",
                              eilc_plant_type_name(cfg->plant_type));
    const eilc_plant_dims *d = &p->plant.dims;
    if (1 + d->nu + d->nmeas + d->nz > EILC_LOG_COLUMNS_MAX)
        return eilc_error_set(err, EILC_ERR_CONFIG, "a log of more than %d columns",
                              EILC_LOG_COLUMNS_MAX);
    return check_log_names(p, err);
}

/* ---- reading ---------------------------------------------------------------------------------- */

/* A log read: its columns and rows. */
typedef struct {
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    int ncols, iu, iy, ir;
    double *data; /* N x ncols */
    bool has_r;
} trial_log;

static eilc_status read_trial(const eilc_prepared *p, const char *path, trial_log *lg,
                              eilc_error *err)
{
    memset(lg, 0, sizeof *lg);
    lg->ncols = log_columns(p, lg->cols, false, &lg->iu, &lg->iy, &lg->ir);
    long rows;
    eilc_status st = eilc_log_read(path, lg->cols, lg->ncols, p->cfg->N, p->cfg->Ts, &lg->data,
                                   &rows, err);
    if (st != EILC_OK)
        return st;
    /* the reference: every component or none */
    int given = 0;
    for (int j = lg->ir; j < lg->ncols; j++)
        given += lg->cols[j].index >= 0;
    lg->has_r = given > 0;
    for (int j = lg->ir; given > 0 && j < lg->ncols; j++)
        if (lg->cols[j].index < 0) {
            free(lg->data);
            lg->data = NULL;
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s:1:1: the header has some components of the reference r "
                                  "but not '%s' (give all of them or none: then the config's)",
                                  path, lg->cols[j].name);
        }
    return EILC_OK;
}

/* Column group [j0, j0 + n) of the log into out (N x n). */
static void log_group(const trial_log *lg, long N, int j0, int n, double *out)
{
    for (long t = 0; t < N; t++)
        for (int i = 0; i < n; i++)
            out[(size_t)t * (size_t)n + (size_t)i] = lg->data[(size_t)t * (size_t)lg->ncols +
                                                              (size_t)(j0 + i)];
}

/* u_applied(t) = u(t - d), 0 for t < d (offline.h) */
static void delay_input(const double *u, long N, int nu, long d, double *out)
{
    for (long t = N - 1; t >= 0; t--)
        for (int i = 0; i < nu; i++)
            out[(size_t)t * (size_t)nu + (size_t)i] =
                t >= d ? u[(size_t)(t - d) * (size_t)nu + (size_t)i] : 0.0;
}

/* U_NEXT(t) = u_applied,next(t + d), held at the last sample (offline.h) */
static void advance_input(const double *u, long N, int nu, long d, double *out)
{
    for (long t = 0; t < N; t++) {
        long s = t + d < N ? t + d : N - 1;
        for (int i = 0; i < nu; i++)
            out[(size_t)t * (size_t)nu + (size_t)i] = u[(size_t)s * (size_t)nu + (size_t)i];
    }
}

/* ---- writing ---------------------------------------------------------------------------------- */

/* Refuse an output that is one of the inputs (or another output): nothing is read or written
 * then. */
static eilc_status distinct(const char *const *outs, int nout, const char *const *ins, int nin,
                            eilc_error *err)
{
    eilc_status st = EILC_OK;
    for (int o = 0; o < nout && st == EILC_OK; o++) {
        if (!outs[o])
            continue;
        eilc_file_id a = {0};
        if ((st = eilc_file_id_of(&a, outs[o])) != EILC_OK)
            return eilc_error_set(err, st, "out of memory");
        for (int i = 0; i < nin + nout && st == EILC_OK; i++) {
            const char *other = i < nin ? ins[i] : outs[i - nin];
            if (!other || (i >= nin && i - nin == o))
                continue;
            eilc_file_id b = {0};
            if ((st = eilc_file_id_of(&b, other)) != EILC_OK) {
                st = eilc_error_set(err, st, "out of memory");
            } else if (eilc_file_id_same(&a, &b)) {
                st = eilc_error_set(err, EILC_ERR_CONFIG,
                                    "%s: the output is the same file as the %s '%s': nothing "
                                    "was written",
                                    outs[o], i < nin ? "input" : "other output", other);
            }
            eilc_file_id_free(&b);
        }
        eilc_file_id_free(&a);
    }
    return st;
}

/* The rows of a file: column groups of N rows each. */
typedef struct {
    const double *v; /* N x n */
    int n;
} group;

static eilc_status write_table(const char *path, const eilc_log_column *cols, int ncols,
                               const double *t, long N, const group *groups, int ngroups,
                               eilc_error *err)
{
    eilc_atomic_file af = {0};
    eilc_status st = eilc_atomic_open(&af, path, err);
    if (st != EILC_OK)
        return st;
    eilc_log_write_header(af.f, cols, ncols);
    for (long i = 0; i < N; i++) {
        fprintf(af.f, "%.17g", t[i]);
        for (int g = 0; g < ngroups; g++)
            for (int j = 0; j < groups[g].n; j++)
                fprintf(af.f, ",%.17g", groups[g].v[(size_t)i * (size_t)groups[g].n + (size_t)j]);
        fputc('\n', af.f);
    }
    st = eilc_atomic_commit(&af, err);
    eilc_atomic_abort(&af);
    return st;
}

/* ---- step ------------------------------------------------------------------------------------- */

/* NIS statistics of the samples (offline.h, eilc_step_result): the 95 % bounds of chi^2(ny) per
 * sample; the 99 % interval of the mean of N independent chi^2(ny); the fraction outside. */
static void nis_stats(const double *nis, long N, int ny, eilc_step_result *res)
{
    long n = 0, out = 0;
    double s = 0.0;
    res->nis_dof = ny;
    res->nis_lo = eilc_chi2_quantile(ny, 0.025);
    res->nis_hi = eilc_chi2_quantile(ny, 0.975);
    for (long t = 0; t < N; t++)
        if (isfinite(nis[t])) {
            n++;
            s += nis[t];
            out += nis[t] < res->nis_lo || nis[t] > res->nis_hi;
        }
    res->has_nis = n > 0;
    if (!res->has_nis)
        return;
    const double dn = (double)n;
    res->nis_mean = s / dn;
    res->nis_outside = (double)out / dn;
    res->mean_lo = eilc_chi2_quantile(dn * ny, 0.005) / dn;
    res->mean_hi = eilc_chi2_quantile(dn * ny, 0.995) / dn;
    /* binomial(n, 0.05): its 99.5 % point by the normal approximation */
    res->outside_max = 0.05 + 2.5758293035489 * sqrt(0.05 * 0.95 / dn);
    res->nis_consistent = res->nis_mean >= res->mean_lo && res->nis_mean <= res->mean_hi &&
                          res->nis_outside <= res->outside_max;
}

/* The replay of a log into w->rec and e_est: the estimated error's sum. */
static eilc_status replay_log(worker *w, int c, const trial_log *lg, const char *path, long delay,
                              eilc_rng *ge, double *y, double *r_log, double *nis,
                              double *sum_est, eilc_error *err)
{
    const eilc_prepared *p = w->p;
    const long N = w->N;
    const eilc_plant *plant = worker_case_plant(p, c);
    const eilc_plant_dims *d = &plant->dims;
    log_group(lg, N, lg->iu, d->nu, w->u_next); /* scratch: the commanded u */
    delay_input(w->u_next, N, d->nu, delay, w->u);
    log_group(lg, N, lg->iy, d->nmeas, y);
    const double *r = p->r;
    if (lg->has_r) {
        log_group(lg, N, lg->ir, d->nz, r_log);
        r = r_log;
    }
    eilc_status st = plant->ops->replay(w->plant, r, w->u, y, ge, &w->rec, nis, err);
    if (st != EILC_OK)
        return eilc_error_prefix(err, "%s: the %s on the log (sample t is row t + 2): ", path,
                                 eilc_estimator_name(worker_case_estimator(p->cfg, c)));
    double s_true;
    st = worker_errors(w, r, false, &s_true, sum_est, err);
    return st != EILC_OK ? eilc_error_prefix(err, "%s: ", path) : st;
}

static eilc_status write_report(const eilc_prepared *p, const eilc_step_settings *s,
                                const eilc_step_result *res, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    eilc_atomic_file af = {0};
    eilc_status st = eilc_atomic_open(&af, s->report, err);
    if (st != EILC_OK)
        return st;
    FILE *f = af.f;
    fprintf(f, "# eilc step: the report of one ILC update from a logged trial (README: Using "
               "eilc on a real system)\n");
    fprintf(f, "case: ");
    eilc_csv_write_field(f, cfg->cases[s->c].name);
    fprintf(f, "\nsolver: %s\nN: %ld\ndelay: %ld\n", eilc_solver_name(cfg->cases[s->c].solver),
            res->N, s->delay);
    fprintf(f, "estimator: %s\n", eilc_estimator_name(worker_case_estimator(cfg, s->c)));
    fprintf(f, "rmse_est: %.17g   # sqrt(mean over t = 1..N-1 of |r - z_hat|^2)\n",
            res->rmse_est);
    if (res->has_baseline)
        fprintf(f,
                "rmse_est_baseline: %.17g\nrho_est: %.17g   # 100 |r - z_hat|_k / |r - "
                "z_hat|_baseline [%%]\n",
                res->rmse_est_baseline, res->rho_est);
    else
        fprintf(f, "rho_est: null   # no --baseline\n");
    if (res->has_bound)
        fprintf(f,
                "sigma_max: %.17g   # lambda / lambda_min(T'WT + Wu + lambda I) of this step "
                "(Theorem 4: < 1)\n",
                res->sigma_max);
    fprintf(f, "u_norm: %.17g\ndu_norm: %.17g   # |u_{k+1} - u_k|_2\n", res->u_norm,
            res->du_norm);
    if (!res->has_nis) {
        fprintf(f, "nis: null   # the estimator gives no innovation\n");
    } else {
        fprintf(f, "nis:\n  dof: %d\n  mean: %.17g\n  mean_interval_99: [%.17g, %.17g]\n",
                res->nis_dof, res->nis_mean, res->mean_lo, res->mean_hi);
        fprintf(f, "  bounds_95: [%.17g, %.17g]\n  fraction_outside: %.17g\n",
                res->nis_lo, res->nis_hi, res->nis_outside);
        fprintf(f, "  fraction_outside_max: %.17g\n  consistent: %s\n", res->outside_max,
                res->nis_consistent ? "true" : "false");
    }
    st = eilc_atomic_commit(&af, err);
    eilc_atomic_abort(&af);
    return st;
}

size_t eilc_offline_step_bytes(const eilc_config *cfg, int c, bool report)
{
    eilc_plant_dims d;
    eilc_plant_ops_of(cfg->plant_type)->dims(cfg, &d);
    const eilc_solver solver = cfg->cases[c].solver;
    const size_t N = (size_t)cfg->N, sn = N * (size_t)d.nu, sm = N * (size_t)d.nz;
    /* the worker; the two logs (N rows of at most 1 + nu + nmeas + nz columns); y, r, nis, t,
     * the command; with the report the copy of G, its eigenvalues and Mt apart */
    const size_t cols = 1 + (size_t)d.nu + (size_t)d.nmeas + (size_t)d.nz;
    size_t doubles = 2 * N * cols + N * ((size_t)d.nmeas + (size_t)d.nz + 2 + (size_t)d.nu);
    if (report)
        doubles += sn * sn + sn + sn * sm;
    return worker_bytes(cfg, solver == EILC_SOLVER_LIFTED || report,
                        solver == EILC_SOLVER_RICCATI) +
           sizeof(double) * doubles;
}

eilc_status eilc_offline_step(const eilc_prepared *p, const eilc_step_settings *s,
                              eilc_step_result *res, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const eilc_case *cs = &cfg->cases[s->c];
    const long N = cfg->N;
    const eilc_plant_dims *d = &worker_case_plant(p, s->c)->dims;
    memset(res, 0, sizeof *res);
    res->N = N;
    eilc_status st = eilc_offline_check(p, s->c, err);
    const char *outs[] = {s->out, s->report}, *ins[] = {s->trial, s->baseline};
    if (st == EILC_OK)
        st = distinct(outs, 2, ins, 2, err);
    if (st == EILC_OK && s->delay >= N)
        st = eilc_error_set(err, EILC_ERR_CONFIG, "--delay %ld: at least sampling.N = %ld",
                            s->delay, N);
    if (st != EILC_OK)
        return st;

    trial_log lg = {0}, lb = {0};
    worker w = {0};
    double *block = NULL, *y = NULL, *rl = NULL, *nis = NULL, *tcol = NULL, *cmd = NULL;
    double *Gc = NULL, *ev = NULL;
    st = read_trial(p, s->trial, &lg, err);
    if (st == EILC_OK && s->baseline)
        st = read_trial(p, s->baseline, &lb, err);
    if (st != EILC_OK)
        goto done;
    const bool lifted = cs->solver == EILC_SOLVER_LIFTED || s->report;
    st = worker_init(&w, p, lifted, cs->solver == EILC_SOLVER_RICCATI);
    if (st == EILC_OK)
        worker_select(&w, s->c); /* the case's own estimator's plant, if it has one */
    const size_t sizes[] = {(size_t)N * (size_t)d->nmeas, (size_t)N * (size_t)d->nz, (size_t)N,
                            (size_t)N, (size_t)N * (size_t)d->nu};
    double **const parts[] = {&y, &rl, &nis, &tcol, &cmd};
    if (st == EILC_OK && !(block = eilc_alloc_parts(5, sizes, parts)))
        st = EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        st = eilc_error_set(err, st, "out of memory for the workspace of N = %ld", N);
        goto done;
    }
    eilc_rng g, ge;
    worker_streams(cfg, s->run, s->iteration, &g, &ge);

    /* the baseline's estimated error, then the trial's */
    double se0 = 0.0, se = 0.0;
    if (s->baseline) {
        st = replay_log(&w, s->c, &lb, s->baseline, s->delay, &ge, y, rl, nis, &se0, err);
        if (st != EILC_OK)
            goto done;
        worker_streams(cfg, s->run, s->iteration, &g, &ge);
    }
    st = replay_log(&w, s->c, &lg, s->trial, s->delay, &ge, y, rl, nis, &se, err);
    if (st != EILC_OK)
        goto done;
    res->rmse_est = sqrt(se / (double)(N - 1));
    if (s->baseline) {
        res->has_baseline = true;
        res->rmse_est_baseline = sqrt(se0 / (double)(N - 1));
        res->rho_est = 100.0 * sqrt(se) / sqrt(se0);
    }
    nis_stats(nis, N, d->nmeas, res);

    /* the update of eilc run */
    st = worker_learn(&w, s->c, err);
    if (st != EILC_OK) {
        eilc_error_prefix(err, "case '%s', the update from %s: ", cs->name, s->trial);
        goto done;
    }
    double du = 0.0, un = 0.0;
    for (size_t i = 0; i < (size_t)N * (size_t)d->nu; i++) {
        du += (w.u_next[i] - w.u[i]) * (w.u_next[i] - w.u[i]);
        un += w.u[i] * w.u[i];
    }
    res->du_norm = sqrt(du);
    res->u_norm = sqrt(un);

    /* the convergence bound of this step (Theorem 4), from the eigenvalues of T'WT + Wu */
    if (s->report) {
        eilc_ltv sys;
        worker_case_plant(p, s->c)->ops->lifted(w.plant, &w.rec, &sys);
        const size_t sn = (size_t)N * (size_t)d->nu;
        Gc = eilc_alloc(sn * sn);
        ev = eilc_alloc(sn);
        double wmin, lmin;
        if (!Gc || !ev)
            st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the bound (N = %ld)", N);
        if (st == EILC_OK)
            st = worker_gram(&w, s->c, &sys, NULL, err);
        if (st == EILC_OK && (st = worker_lambda_min(&w, s->c, Gc, ev, &wmin, &lmin)) != EILC_OK)
            eilc_error_set(err, st, "case '%s': dsyev did not converge on H", cs->name);
        if (st != EILC_OK)
            goto done;
        res->has_bound = true;
        res->sigma_max = cs->lambda > 0.0 ? cs->lambda / (lmin + cs->lambda) : 0.0;
    }

    /* U_NEXT with the trial's times; then the report */
    for (long t = 0; t < N; t++)
        tcol[t] = lg.data[(size_t)t * (size_t)lg.ncols];
    advance_input(w.u_next, N, d->nu, s->delay, cmd);
    {
        const group gu[] = {{cmd, d->nu}};
        st = write_table(s->out, lg.cols, 1 + d->nu, tcol, N, gu, 1, err);
    }
    if (st == EILC_OK && s->report)
        st = write_report(p, s, res, err);
done:
    worker_free(&w);
    eilc_free(block);
    eilc_free(Gc);
    eilc_free(ev);
    free(lg.data);
    free(lb.data);
    return st;
}

/* ---- simulate --------------------------------------------------------------------------------- */

eilc_status eilc_offline_simulate(const eilc_prepared *p, const eilc_simulate_settings *s,
                                  eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const long N = cfg->N;
    const eilc_plant_dims *d = &p->plant.dims;
    if (!p->plant.ops->measurement_names || d->nmeas <= 0)
        return eilc_error_set(err, EILC_ERR_CONFIG, "plant.type %s writes no log",
                              eilc_plant_type_name(cfg->plant_type));
    const char *outs[] = {s->out, s->truth}, *ins[] = {s->input};
    eilc_status st = check_log_names(p, err);
    if (st == EILC_OK)
        st = distinct(outs, 2, ins, 1, err);
    if (st == EILC_OK && s->delay >= N)
        st = eilc_error_set(err, EILC_ERR_CONFIG, "--delay %ld: at least sampling.N = %ld",
                            s->delay, N);
    if (st != EILC_OK)
        return st;
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    int iu, iy, ir;
    const int ncols = log_columns(p, cols, true, &iu, &iy, &ir);
    double *in = NULL, *block = NULL, *tcol = NULL, *cmd = NULL, *e = NULL;
    worker w = {0};
    if (s->input) {
        long rows;
        eilc_log_column ucols[EILC_LOG_COLUMNS_MAX];
        int nu = 0;
        eilc_log_columns_add(ucols, &nu, "t", 1, false, true);
        eilc_log_columns_add(ucols, &nu, "u", d->nu, false, true);
        if ((st = eilc_log_read(s->input, ucols, nu, N, cfg->Ts, &in, &rows, err)) != EILC_OK)
            return st;
    }
    st = worker_init(&w, p, false, false);
    const size_t sizes[] = {(size_t)N, (size_t)N * (size_t)d->nu, (size_t)N * (size_t)d->nz};
    double **const parts[] = {&tcol, &cmd, &e};
    if (st == EILC_OK && !(block = eilc_alloc_parts(3, sizes, parts)))
        st = EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        st = eilc_error_set(err, st, "out of memory for the workspace of N = %ld", N);
        goto done;
    }
    for (long t = 0; t < N; t++) {
        tcol[t] = (double)t * cfg->Ts;
        for (int i = 0; i < d->nu; i++)
            cmd[(size_t)t * (size_t)d->nu + (size_t)i] =
                in ? in[(size_t)t * (size_t)(1 + d->nu) + 1 + (size_t)i] : 0.0;
    }
    delay_input(cmd, N, d->nu, s->delay, w.u);
    eilc_rng g, ge;
    worker_streams(cfg, s->run, s->iteration, &g, &ge);
    double s_true, s_est;
    st = worker_trial(&w, &g, &ge, &s_true, &s_est, err);
    if (st != EILC_OK) {
        eilc_error_prefix(err, "run %ld, iteration %ld, ", s->run, s->iteration);
        goto done;
    }
    const group gl[] = {{cmd, d->nu}, {w.rec.y, d->nmeas}, {p->r, d->nz}};
    st = write_table(s->out, cols, ncols, tcol, N, gl, 3, err);
    if (st == EILC_OK && s->truth) {
        /* t, z, e = r - z (15) */
        for (size_t i = 0; i < (size_t)N * (size_t)d->nz; i++)
            e[i] = p->r[i] - w.rec.z[i];
        eilc_log_column tc[EILC_LOG_COLUMNS_MAX];
        int nt = 0;
        eilc_log_columns_add(tc, &nt, "t", 1, false, true);
        eilc_log_columns_add(tc, &nt, "z", d->nz, false, true);
        eilc_log_columns_add(tc, &nt, "e", d->nz, false, true);
        const group gt[] = {{w.rec.z, d->nz}, {e, d->nz}};
        st = write_table(s->truth, tc, nt, tcol, N, gt, 2, err);
    }
done:
    worker_free(&w);
    eilc_free(block);
    free(in);
    return st;
}

/* ---- evaluate --------------------------------------------------------------------------------- */

enum { EVAL_NZ_MAX = 64 };

eilc_status eilc_offline_evaluate(const char *const *truth, int n, const char *out,
                                  eilc_error *err)
{
    eilc_status st = EILC_OK;
    if (n < 1)
        return eilc_error_set(err, EILC_ERR_USAGE, "evaluate: no truth files");
    const char *outs[] = {out};
    if (out && (st = distinct(outs, 1, truth, n, err)) != EILC_OK)
        return st;
    double *rho = calloc((size_t)n, sizeof *rho), *rmse = calloc((size_t)n, sizeof *rmse);
    if (!rho || !rmse) {
        free(rho);
        free(rmse);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    }
    double s0 = 0.0;
    long N0 = 0;
    int nz0 = 0;
    for (int k = 0; k < n && st == EILC_OK; k++) {
        /* t; e or e1..; z or z1.. (not used) */
        eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
        int nc = 0;
        eilc_log_columns_add(cols, &nc, "t", 1, false, true);
        eilc_log_columns_add(cols, &nc, "e", 1, false, false);
        eilc_log_columns_add(cols, &nc, "e", EVAL_NZ_MAX, true, false);
        eilc_log_columns_add(cols, &nc, "z", 1, false, false);
        eilc_log_columns_add(cols, &nc, "z", EVAL_NZ_MAX, true, false);
        double *data;
        long N;
        st = eilc_log_read(truth[k], cols, nc, N0 > 0 ? N0 : 0, 0.0, &data, &N, err);
        if (st != EILC_OK)
            break;
        /* e alone, or e1..e_nz without a gap */
        int j0 = cols[1].index >= 0 ? 1 : 2, nz = cols[1].index >= 0 ? 1 : 0;
        while (j0 == 2 && nz < EVAL_NZ_MAX && cols[2 + nz].index >= 0)
            nz++;
        int present = 0;
        for (int j = 1; j < 2 + EVAL_NZ_MAX; j++)
            present += cols[j].index >= 0;
        if (nz == 0 || present != nz || (k > 0 && nz != nz0)) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s:1:1: expected the true error as column 'e' or 'e1'..'e%d' "
                                "without a gap%s",
                                truth[k], EVAL_NZ_MAX,
                                k > 0 ? ", as many as in the first truth file" : "");
            free(data);
            break;
        }
        /* docs/definition.md §4: s_k = sum over t = 1..N-1 of |e_k(t)|^2, in eilc run's order */
        double s = 0.0;
        for (size_t i = (size_t)nz; i < (size_t)N * (size_t)nz; i++) {
            double e = data[(i / (size_t)nz) * (size_t)nc + (size_t)(j0 + (int)(i % (size_t)nz))];
            s += e * e;
        }
        free(data);
        if (k == 0) {
            s0 = s;
            N0 = N;
            nz0 = nz;
            if (!(s0 > 0.0)) {
                st = eilc_error_set(err, EILC_ERR_CONFIG,
                                    "%s: the true error is zero at every t >= 1: rho_k = |e_k| / "
                                    "|e_0| is undefined",
                                    truth[0]);
                break;
            }
        }
        rho[k] = k == 0 ? 100.0 : 100.0 * sqrt(s) / sqrt(s0);
        rmse[k] = sqrt(s / (double)(N - 1));
    }
    if (st == EILC_OK) {
        eilc_atomic_file af = {0};
        FILE *f = stdout;
        if (out && (st = eilc_atomic_open(&af, out, err)) == EILC_OK)
            f = af.f;
        if (st == EILC_OK) {
            fprintf(f, "k,rho,rmse\n");
            for (int k = 0; k < n; k++)
                if (k == 0)
                    fprintf(f, "0,100,%.17g\n", rmse[k]);
                else
                    fprintf(f, "%d,%.17g,%.17g\n", k, rho[k], rmse[k]);
            if (out)
                st = eilc_atomic_commit(&af, err);
        }
        eilc_atomic_abort(&af);
    }
    free(rho);
    free(rmse);
    return st;
}

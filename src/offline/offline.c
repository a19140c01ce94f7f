/* ILC on a real system (offline.h): step, simulate, evaluate — the logs read by triallog.c, the
 * trial replayed through the plant interface, the update of `eilc run` (worker.h). */
#include "config/config_plant.h"
#include "offline/offline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/atomic.h"
#include "batch/batch.h"
#include "math/chi2.h"
#include "estimators/estimator.h"
#include "math/linalg.h"
#include "offline/stepreport.h"
#include "offline/triallog.h"
#include "experiment/worker.h"

/* ---- the columns ------------------------------------------------------------------------------ */

/* A log's columns: t, u (or u1..), the measurements, r (or r1..; optional when reading). Returns
 * the count; *iu, *iy, *ir the first of each group. */
static int log_columns(const eilc_prepared *p, eilc_log_column *cols, bool r_required, int *iu,
                       int *iy, int *ir)
{
    const eilc_plant_dims *d = worker_case_dims(p, -1);
    char names[EILC_LOG_COLUMNS_MAX * 8];
    p->plant.ops->measurement_names(&p->pc, p->plant.direct, names, sizeof names);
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
    p->plant.ops->measurement_names(&p->pc, p->plant.direct, names, sizeof names);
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

/* The first filter the plant type offers (ekf, kf), for messages. */
static const char *default_filter(const eilc_config *cfg)
{
    eilc_estimator_type t[EILC_ESTIMATOR_COUNT];
    const int n = eilc_plant_estimators(cfg->plant_type, t, EILC_ESTIMATOR_COUNT);
    for (int i = 0; i < n; i++)
        if (eilc_estimator_has(t[i], EILC_EST_FILTER))
            return eilc_estimator_name(t[i]);
    return "a filter";
}

eilc_status eilc_offline_check(const eilc_prepared *p, int c, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const bool own = c >= 0 && cfg->cases[c].has_estimator;
    const eilc_estimator_type e = (eilc_estimator_type)eilc_config_estimator(cfg, c)->type;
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
                                  at, default_filter(cfg));
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s: %s: an estimator that sees the simulated state, "
                              "which a log does not have, cannot run on a logged trial (use a "
                              "filter, e.g. %s)",
                              key, eilc_estimator_name(e), default_filter(cfg));
    }
    const eilc_plant_dims *d = worker_case_dims(p, -1);
    if (!p->plant.ops->measurement_names || d->nmeas <= 0)
        return eilc_error_set(err, EILC_ERR_CONFIG, "plant.type %s cannot run on a log",
                              eilc_plant_type_name(cfg->plant_type));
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

/* ---- the files ------------------------------------------------------------------------------- */

/* The checks before any work of step or simulate, reading the configuration's files and
 * args[0..nargs) (nargs <= 2) and writing outs[0..nout) (nout <= 2; NULL paths: not given):
 * those of `eilc run` (batch.h). */
static eilc_status check_files(const eilc_config *cfg, const eilc_batch_file *args, int nargs,
                               const eilc_batch_file *outs, int nout, eilc_error *err)
{
    eilc_batch_file in[EILC_BATCH_CONFIG_INPUTS + 2] = {{0}}, out[2] = {{0}};
    int nin = eilc_batch_config_inputs(cfg, in), no = 0;
    for (int i = 0; i < nargs; i++)
        if (args[i].path)
            in[nin++] = args[i];
    for (int i = 0; i < nout; i++)
        if (outs[i].path)
            out[no++] = outs[i];
    return eilc_batch_check_files(in, nin, out, no, false, err);
}

static eilc_status check_delay(const eilc_config *cfg, long delay, eilc_error *err)
{
    if (delay >= cfg->N)
        return eilc_error_set(err, EILC_ERR_CONFIG, "--delay %ld: at least sampling.N = %ld",
                              delay, cfg->N);
    return EILC_OK;
}

/* The step's files, each with what it is for the messages. */
static void step_files(const eilc_step_settings *s, eilc_batch_file in[2], eilc_batch_file out[2])
{
    in[0] = (eilc_batch_file){s->trial, "the trial (--trial)", false};
    in[1] = (eilc_batch_file){s->baseline, "the baseline (--baseline)", false};
    out[0] = (eilc_batch_file){s->out, "U_NEXT (-o)", true};
    out[1] = (eilc_batch_file){s->report, "the report (--report)", true};
}

static void simulate_files(const eilc_simulate_settings *s, eilc_batch_file *in,
                           eilc_batch_file out[2])
{
    *in = (eilc_batch_file){s->input, "the input (--input)", false};
    out[0] = (eilc_batch_file){s->out, "the trial log (-o)", true};
    out[1] = (eilc_batch_file){s->truth, "the truth file (--truth)", true};
}

eilc_status eilc_offline_step_check(const eilc_config *cfg, const eilc_step_settings *s,
                                    eilc_error *err)
{
    eilc_batch_file in[2], out[2];
    step_files(s, in, out);
    eilc_status st = check_delay(cfg, s->delay, err);
    return st == EILC_OK ? check_files(cfg, in, 2, out, 2, err) : st;
}

eilc_status eilc_offline_simulate_check(const eilc_config *cfg, const eilc_simulate_settings *s,
                                        eilc_error *err)
{
    eilc_batch_file in, out[2];
    simulate_files(s, &in, out);
    eilc_status st = check_delay(cfg, s->delay, err);
    return st == EILC_OK ? check_files(cfg, &in, 1, out, 2, err) : st;
}

/* The outputs of one command: their locks (taken before any work, held to the end), their
 * temporary files, committed as one set. */
typedef struct {
    eilc_batch_file file[2];
    int n;
    eilc_output_lock lock[2];
    eilc_atomic_file af[2];
} output_set;

static eilc_status outputs_lock(output_set *o, const eilc_batch_file *outs, int nout,
                                eilc_offline_written *w, eilc_error *err)
{
    memset(o, 0, sizeof *o);
    for (int i = 0; i < nout; i++)
        if (outs[i].path)
            o->file[o->n++] = outs[i];
    return eilc_batch_lock_outputs(o->lock, o->file, o->n, &w->no_locks, err);
}

/* Commit the set: every file finished before any is renamed (atomic.h); w: what is in place. */
static eilc_status outputs_commit(output_set *o, eilc_offline_written *w, eilc_error *err)
{
    eilc_atomic_file *set[2] = {&o->af[0], &o->af[1]};
    int published = 0;
    eilc_status st = eilc_atomic_commit_set(set, o->n, &published, err);
    for (int i = 0; i < published; i++)
        w->path[w->n++] = o->file[i].path;
    return st;
}

/* The temporaries not committed removed, the locks released. */
static void outputs_release(output_set *o)
{
    for (int i = 0; i < 2; i++) {
        eilc_atomic_abort(&o->af[i]);
        eilc_output_lock_release(&o->lock[i]);
    }
}

/* The rows of a file: column groups of N rows each. */
typedef struct {
    const double *v; /* N x n */
    int n;
} group;

/* A table into the temporary file af of path (opened here, committed by the caller); every
 * value finite (else EILC_STATUS_NONFINITE naming the row and the column, before anything is
 * opened). */
static eilc_status write_table(eilc_atomic_file *af, const char *path,
                               const eilc_log_column *cols, int ncols, const double *t, long N,
                               const group *groups, int ngroups, eilc_error *err)
{
    for (long i = 0; i < N; i++) {
        int j0 = 1;
        for (int g = 0; g < ngroups; j0 += groups[g].n, g++)
            for (int j = 0; j < groups[g].n; j++) {
                const double v = groups[g].v[(size_t)i * (size_t)groups[g].n + (size_t)j];
                if (!isfinite(v))
                    return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                          "%s: row %ld (t = %ld), column '%s': %g is not a "
                                          "finite number",
                                          path, i + 2, i, cols[j0 + j].name, v);
            }
    }
    eilc_status st = eilc_atomic_open(af, path, err);
    if (st != EILC_OK)
        return st;
    eilc_log_write_header(af->f, cols, ncols);
    for (long i = 0; i < N; i++) {
        fprintf(af->f, "%.17g", t[i]);
        for (int g = 0; g < ngroups; g++)
            for (int j = 0; j < groups[g].n; j++)
                fprintf(af->f, ",%.17g", groups[g].v[(size_t)i * (size_t)groups[g].n + (size_t)j]);
        fputc('\n', af->f);
    }
    return EILC_OK;
}

/* ---- sums of squares --------------------------------------------------------------------------- */

/* A sum of squares kept two ways: plain, in the order `eilc run` sums (so that the figures are
 * its figures bit for bit), and scaled as LAPACK's dlassq keeps it (sum = scale^2 ssq, which
 * neither overflows nor underflows). The plain sum is used while it is finite and a normal
 * number well above underflow (the squares it lost to underflow are then below its last bit);
 * else the scaled one. */
typedef struct {
    double plain, scale, ssq;
} sumsq;

static void sumsq_add(sumsq *s, double x)
{
    s->plain += x * x;
    const double a = fabs(x);
    if (a == 0.0)
        return;
    if (s->scale < a) {
        const double q = s->scale / a;
        s->ssq = 1.0 + s->ssq * q * q;
        s->scale = a;
    } else {
        const double q = a / s->scale;
        s->ssq += q * q;
    }
}

static bool sumsq_plain(const sumsq *s)
{
    return isfinite(s->plain) && (s->scale == 0.0 || s->plain >= 0x1p-900);
}

static bool sumsq_zero(const sumsq *s)
{
    return s->scale == 0.0;
}

/* sqrt(sum / d), d > 0 */
static double sumsq_rms(const sumsq *s, double d)
{
    return sumsq_plain(s) ? sqrt(s->plain / d) : s->scale * sqrt(s->ssq / d);
}

/* sqrt(sum) */
static double sumsq_norm(const sumsq *s)
{
    return sumsq_plain(s) ? sqrt(s->plain) : s->scale * sqrt(s->ssq);
}

/* 100 sqrt(a) / sqrt(b), b not zero: rho as `eilc run` computes it (38) */
static double sumsq_rho(const sumsq *a, const sumsq *b)
{
    if (sumsq_plain(a) && sumsq_plain(b))
        return 100.0 * sqrt(a->plain) / sqrt(b->plain);
    return sumsq_zero(a) ? 0.0 : 100.0 * (a->scale / b->scale) * sqrt(a->ssq / b->ssq);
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
    if (!isfinite(s)) { /* the sum overflowed: the mean of the terms divided first */
        res->nis_mean = 0.0;
        for (long t = 0; t < N; t++)
            if (isfinite(nis[t]))
                res->nis_mean += nis[t] / dn;
    }
    res->nis_outside = (double)out / dn;
    res->mean_lo = eilc_chi2_quantile(dn * ny, 0.005) / dn;
    res->mean_hi = eilc_chi2_quantile(dn * ny, 0.995) / dn;
    /* binomial(n, 0.05): its 99.5 % point by the normal approximation */
    res->outside_max = 0.05 + 2.5758293035489 * sqrt(0.05 * 0.95 / dn);
    res->nis_consistent = res->nis_mean >= res->mean_lo && res->nis_mean <= res->mean_hi &&
                          res->nis_outside <= res->outside_max;
}

/* The replay of a log into w->rec and e_est: the estimated error's sum over t >= 1 (14). */
static eilc_status replay_log(worker *w, int c, const trial_log *lg, const char *path, long delay,
                              eilc_rng *ge, double *y, double *r_log, double *nis, sumsq *sum_est,
                              eilc_error *err)
{
    const eilc_prepared *p = w->p;
    const long N = w->N;
    const eilc_plant_dims *d = worker_case_dims(p, c);
    log_group(lg, N, lg->iu, d->nu, w->u_next); /* scratch: the commanded u */
    delay_input(w->u_next, N, d->nu, delay, w->u);
    log_group(lg, N, lg->iy, d->nmeas, y);
    const double *r = p->r;
    if (lg->has_r) {
        log_group(lg, N, lg->ir, d->nz, r_log);
        r = r_log;
    }
    eilc_status st = worker_replay(w, r, y, ge, nis, err);
    if (st != EILC_OK)
        return eilc_error_prefix(err, "%s: the %s on the log (sample t is row t + 2): ", path,
                                 eilc_estimator_name(worker_case_estimator(p->cfg, c)));
    double s_true, s_est;
    st = worker_errors(w, r, false, &s_true, &s_est, err);
    if (st != EILC_OK)
        return eilc_error_prefix(err, "%s: ", path);
    /* the sum again, kept both ways: the same plain sum, and scaled (an error underflowing in
     * the plain sum is still a non-zero error) */
    memset(sum_est, 0, sizeof *sum_est);
    for (size_t i = (size_t)d->nz; i < (size_t)N * (size_t)d->nz; i++)
        sumsq_add(sum_est, w->e_est[i]);
    return EILC_OK;
}

size_t eilc_offline_step_bytes(const eilc_config *cfg, int c, bool report)
{
    const eilc_plant_config pc = eilc_config_plant(cfg);
    eilc_plant_sizes sizes;
    eilc_plant_ops_of(cfg->plant_type)
        ->sizes(&pc, eilc_plant_direct((eilc_estimator_type)cfg->estimator.type), &sizes);
    eilc_plant_dims d;
    eilc_plant_dims_of(&sizes, eilc_config_estimator(cfg, c), &d);
    const size_t N = (size_t)cfg->N, sn = N * (size_t)d.nu, sm = N * (size_t)d.nz;
    /* the worker; the two logs (N rows of at most 1 + nu + nmeas + nz columns); y, r, nis, t,
     * the command; with the report the copy of G, its eigenvalues and Mt apart */
    const size_t cols = 1 + (size_t)d.nu + (size_t)d.nmeas + (size_t)d.nz;
    size_t doubles = 2 * N * cols + N * ((size_t)d.nmeas + (size_t)d.nz + 2 + (size_t)d.nu);
    if (report)
        doubles += sn * sn + sn + sn * sm;
    return worker_bytes(cfg, report, true) + sizeof(double) * doubles;
}

/* The report into the temporary file af of s->report. */
static eilc_status write_report(eilc_atomic_file *af, const eilc_prepared *p,
                                const eilc_step_settings *s, const eilc_step_result *res,
                                eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const eilc_step_report_info info = {
        .case_name = cfg->cases[s->c].name,
        .solver = eilc_solver_name(cfg->cases[s->c].solver),
        .estimator = eilc_estimator_name(worker_case_estimator(cfg, s->c)),
        .delay = s->delay};
    eilc_status st = eilc_step_report_check(res, err);
    if (st == EILC_OK)
        st = eilc_atomic_open(af, s->report, err);
    if (st == EILC_OK)
        st = eilc_step_report_write(af->f, &info, res, err);
    return st;
}

eilc_status eilc_offline_step(const eilc_prepared *p, const eilc_step_settings *s,
                              eilc_step_result *res, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const eilc_case *cs = &cfg->cases[s->c];
    const long N = cfg->N;
    const eilc_plant_dims *d = worker_case_dims(p, s->c);
    memset(res, 0, sizeof *res);
    res->N = N;
    eilc_status st = eilc_offline_check(p, s->c, err);
    if (st == EILC_OK)
        st = eilc_offline_step_check(cfg, s, err);
    if (st != EILC_OK)
        return st;
    eilc_batch_file in[2], outs[2];
    step_files(s, in, outs);
    output_set o;
    if ((st = outputs_lock(&o, outs, 2, &res->written, err)) != EILC_OK)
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
    st = worker_init(&w, p, s->report != NULL, true);
    if (st == EILC_OK)
        worker_select(&w, s->c); /* the case's own estimator, if it has one */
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
    sumsq se0 = {0}, se = {0};
    if (s->baseline) {
        st = replay_log(&w, s->c, &lb, s->baseline, s->delay, &ge, y, rl, nis, &se0, err);
        if (st != EILC_OK)
            goto done;
        worker_streams(cfg, s->run, s->iteration, &g, &ge);
        if (sumsq_zero(&se0)) {
            st = eilc_error_set(err, EILC_STATUS_RANGE,
                                "%s: the estimated error r - z_hat of the baseline is zero at "
                                "every t >= 1: rho_est = |r - z_hat|_k / |r - z_hat|_baseline "
                                "is undefined (is the baseline a log of this plant?)",
                                s->baseline);
            goto done;
        }
    }
    st = replay_log(&w, s->c, &lg, s->trial, s->delay, &ge, y, rl, nis, &se, err);
    if (st != EILC_OK)
        goto done;
    res->rmse_est = sumsq_rms(&se, (double)(N - 1));
    if (s->baseline) {
        res->has_baseline = true;
        res->rmse_est_baseline = sumsq_rms(&se0, (double)(N - 1));
        res->rho_est = sumsq_rho(&se, &se0);
    }
    nis_stats(nis, N, d->nmeas, res);

    /* the update of eilc run */
    st = worker_learn(&w, s->c, err);
    if (st != EILC_OK) {
        eilc_error_prefix(err, "case '%s', the update from %s: ", cs->name, s->trial);
        goto done;
    }
    sumsq du = {0}, un = {0};
    for (size_t i = 0; i < (size_t)N * (size_t)d->nu; i++) {
        sumsq_add(&du, w.u_next[i] - w.u[i]);
        sumsq_add(&un, w.u[i]);
    }
    res->du_norm = sumsq_norm(&du);
    res->u_norm = sumsq_norm(&un);

    /* the convergence bound of this step (Theorem 4), from the eigenvalues of T'WT + Wu */
    if (s->report) {
        eilc_ltv sys;
        worker_lifted(&w, &sys);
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

    /* U_NEXT with the trial's times and the report, committed as a set */
    for (long t = 0; t < N; t++)
        tcol[t] = lg.data[(size_t)t * (size_t)lg.ncols];
    advance_input(w.u_next, N, d->nu, s->delay, cmd);
    {
        const group gu[] = {{cmd, d->nu}};
        st = write_table(&o.af[0], s->out, lg.cols, 1 + d->nu, tcol, N, gu, 1, err);
    }
    if (st == EILC_OK && s->report)
        st = write_report(&o.af[1], p, s, res, err);
    if (st == EILC_OK)
        st = outputs_commit(&o, &res->written, err);
done:
    outputs_release(&o);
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
                                  eilc_offline_written *written, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const long N = cfg->N;
    const eilc_plant_dims *d = worker_case_dims(p, -1);
    memset(written, 0, sizeof *written);
    if (!p->plant.ops->measurement_names || d->nmeas <= 0)
        return eilc_error_set(err, EILC_ERR_CONFIG, "plant.type %s writes no log",
                              eilc_plant_type_name(cfg->plant_type));
    eilc_status st = check_log_names(p, err);
    if (st == EILC_OK)
        st = eilc_offline_simulate_check(cfg, s, err);
    if (st != EILC_OK)
        return st;
    eilc_batch_file in, outs[2];
    simulate_files(s, &in, outs);
    output_set o;
    if ((st = outputs_lock(&o, outs, 2, written, err)) != EILC_OK)
        return st;
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    int iu, iy, ir;
    const int ncols = log_columns(p, cols, true, &iu, &iy, &ir);
    double *inp = NULL, *block = NULL, *tcol = NULL, *cmd = NULL, *e = NULL;
    worker w = {0};
    if (s->input) {
        long rows;
        eilc_log_column ucols[EILC_LOG_COLUMNS_MAX];
        int nu = 0;
        eilc_log_columns_add(ucols, &nu, "t", 1, false, true);
        eilc_log_columns_add(ucols, &nu, "u", d->nu, false, true);
        if ((st = eilc_log_read(s->input, ucols, nu, N, cfg->Ts, &inp, &rows, err)) != EILC_OK)
            goto done;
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
                inp ? inp[(size_t)t * (size_t)(1 + d->nu) + 1 + (size_t)i] : 0.0;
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
    /* the log and the truth file, committed as a set */
    const group gl[] = {{cmd, d->nu}, {w.rec.y, d->nmeas}, {p->r, d->nz}};
    st = write_table(&o.af[0], s->out, cols, ncols, tcol, N, gl, 3, err);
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
        st = write_table(&o.af[1], s->truth, tc, nt, tcol, N, gt, 2, err);
    }
    if (st == EILC_OK)
        st = outputs_commit(&o, written, err);
done:
    outputs_release(&o);
    worker_free(&w);
    eilc_free(block);
    free(inp);
    return st;
}

/* ---- evaluate --------------------------------------------------------------------------------- */

enum { EVAL_NZ_MAX = 64 };

/* One truth file read row by row: where e is, its sum of squares over t >= 1. */
typedef struct {
    const char *path;
    int k, nz0; /* the file's place; the first file's nz (k > 0) */
    int j0, nz; /* e's first column among the columns asked for, its components */
    sumsq s;
} truth_scan;

/* After the header: e alone, or e1..e_nz without a gap (as many as in the first file). */
static eilc_status truth_header(void *ctx, const eilc_log_column *cols, int ncols,
                                eilc_error *err)
{
    (void)ncols;
    truth_scan *ts = ctx;
    ts->j0 = cols[1].index >= 0 ? 1 : 2;
    ts->nz = cols[1].index >= 0 ? 1 : 0;
    while (ts->j0 == 2 && ts->nz < EVAL_NZ_MAX && cols[2 + ts->nz].index >= 0)
        ts->nz++;
    int present = 0;
    for (int j = 1; j < 2 + EVAL_NZ_MAX; j++)
        present += cols[j].index >= 0;
    if (ts->nz == 0 || present != ts->nz || (ts->k > 0 && ts->nz != ts->nz0))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s:1:1: expected the true error as column 'e' or 'e1'..'e%d' "
                              "without a gap%s",
                              ts->path, EVAL_NZ_MAX,
                              ts->k > 0 ? ", as many as in the first truth file" : "");
    return EILC_OK;
}

/* docs/definition.md §4: s_k = sum over t = 1..N-1 of |e_k(t)|^2, in the order of eilc run */
static eilc_status truth_row(void *ctx, long t, const double *v, eilc_error *err)
{
    (void)err;
    truth_scan *ts = ctx;
    for (int i = 0; t >= 1 && i < ts->nz; i++)
        sumsq_add(&ts->s, v[ts->j0 + i]);
    return EILC_OK;
}

eilc_status eilc_offline_evaluate(const char *const *truth, int n, const char *out,
                                  eilc_offline_written *written, eilc_error *err)
{
    memset(written, 0, sizeof *written);
    if (n < 1)
        return eilc_error_set(err, EILC_ERR_USAGE, "evaluate: no truth files");
    eilc_batch_file *in = calloc((size_t)n, sizeof *in);
    double *rho = calloc((size_t)n, sizeof *rho), *rmse = calloc((size_t)n, sizeof *rmse);
    const eilc_batch_file outs[] = {{out, "the output (-o)", true}};
    output_set o = {0};
    eilc_status st = EILC_OK;
    char first[4200];
    if (!in || !rho || !rmse) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
        goto done;
    }
    for (int k = 0; k < n; k++)
        in[k] = (eilc_batch_file){truth[k], "truth file", false};
    if ((st = eilc_batch_check_files(in, n, outs, out ? 1 : 0, false, err)) != EILC_OK ||
        (st = outputs_lock(&o, outs, 1, written, err)) != EILC_OK)
        goto done;
    snprintf(first, sizeof first, "the first truth file '%s'", truth[0]);
    sumsq s0 = {0};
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
        truth_scan ts = {.path = truth[k], .k = k, .nz0 = nz0};
        const eilc_log_reader r = {.N = N0,
                                   .N_from = k > 0 ? first : NULL,
                                   .Ts = 0.0,
                                   .header = truth_header,
                                   .row = truth_row,
                                   .ctx = &ts};
        long N;
        if ((st = eilc_log_scan(truth[k], cols, nc, &r, &N, err)) != EILC_OK)
            break;
        if (k == 0) {
            s0 = ts.s;
            N0 = N;
            nz0 = ts.nz;
            if (sumsq_zero(&s0)) {
                st = eilc_error_set(err, EILC_ERR_CONFIG,
                                    "%s: the true error is zero at every t >= 1: rho_k = |e_k| / "
                                    "|e_0| is undefined",
                                    truth[0]);
                break;
            }
        }
        rho[k] = k == 0 ? 100.0 : sumsq_rho(&ts.s, &s0);
        rmse[k] = sumsq_rms(&ts.s, (double)(N - 1));
        if (!isfinite(rho[k]))
            st = eilc_error_set(err, EILC_STATUS_RANGE,
                                "%s: row k = %d: rho_%d = 100 |e_%d| / |e_0| = %g is beyond the "
                                "range of a double (|e_0| of %s is %g, |e_%d| is %g)",
                                truth[k], k, k, k, rho[k], truth[0], sumsq_norm(&s0), k,
                                sumsq_norm(&ts.s));
    }
    if (st != EILC_OK)
        goto done;
    FILE *f = stdout;
    if (out) {
        if ((st = eilc_atomic_open(&o.af[0], out, err)) != EILC_OK)
            goto done;
        f = o.af[0].f;
    }
    fprintf(f, "k,rho,rmse\n");
    for (int k = 0; k < n; k++)
        if (k == 0)
            fprintf(f, "0,100,%.17g\n", rmse[k]);
        else
            fprintf(f, "%d,%.17g,%.17g\n", k, rho[k], rmse[k]);
    if (out)
        st = outputs_commit(&o, written, err);
done:
    outputs_release(&o);
    free(in);
    free(rho);
    free(rmse);
    return st;
}

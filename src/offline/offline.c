/* ILC on a real system (offline.h): step, simulate, evaluate — the logs read by triallog.c, the
 * trial replayed through the plant interface, the update of `eilc run` (worker.h). */
#include "config/config_plant.h"
#include "offline/offline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "base/atomic.h"
#include "batch/batch.h"
#include "math/chi2.h"
#include "estimators/estimator.h"
#include "math/linalg.h"
#include "offline/stepreport.h"
#include "offline/triallog.h"
#include "experiment/worker.h"

/* ---- the columns ------------------------------------------------------------------------------ */

/* The plant input a log may hold (tau, or tau1 ..): that of a plant with a feedback controller,
 * whose known input is the controller's output (the joint, a plugin); 0 for a system that
 * contains its controller (an LTI plant, the integrator: their known input is u and r). */
static int tau_columns(const eilc_prepared *p)
{
    const int t = p->cfg->plant_type;
    return t == EILC_PLANT_FLEXIBLE_JOINT || t == EILC_PLANT_PLUGIN ? p->plant.sizes.nin : 0;
}

/* Give each column the file's name of it (log.columns). */
static void rename_columns(const eilc_config *cfg, eilc_log_column *cols, int n)
{
    for (int j = 0; j < n; j++)
        cols[j].header = eilc_log_column_of(&cfg->log, cols[j].name);
}

/* How a log is read: the time unit, the columns eilc does not use ignored (their names into
 * ignored). */
static eilc_log_options log_options(const eilc_config *cfg, char *ignored, size_t cap)
{
    return (eilc_log_options){.t_scale = eilc_log_time_scale(cfg->log.time_unit),
                              .extra_ok = true,
                              .ignored = ignored,
                              .ignored_cap = cap};
}

/* A log's columns: t, u (or u1..), the measurements, r (or r1..; optional when reading), and
 * with_tau the plant input tau (or tau1..; optional), each under the file's name of it. Returns
 * the count; *iu, *iy, *ir, *it the first of each group (*it = the count without tau). */
static int log_columns(const eilc_prepared *p, eilc_log_column *cols, bool r_required,
                       bool with_tau, int *iu, int *iy, int *ir, int *it)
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
    *it = n;
    if (with_tau)
        eilc_log_columns_add(cols, &n, "tau", tau_columns(p), false, false);
    rename_columns(p->cfg, cols, n);
    return n;
}

/* An input file's columns (simulate --input, what step writes): t and u (or u1..). */
static int input_columns(const eilc_prepared *p, eilc_log_column *cols)
{
    int n = 0;
    eilc_log_columns_add(cols, &n, "t", 1, false, true);
    eilc_log_columns_add(cols, &n, "u", worker_case_dims(p, -1)->nu, false, true);
    rename_columns(p->cfg, cols, n);
    return n;
}

/* Every log.columns key names a column of this log, and no two columns have one name in the
 * file: a configuration error at log.columns.NAME. */
static eilc_status check_renames(const eilc_prepared *p, const eilc_log_column *cols, int n,
                                 eilc_error *err)
{
    const eilc_log_format *f = &p->cfg->log;
    for (int i = 0; i < f->ncolumns; i++) {
        int j = 0;
        while (j < n && strcmp(cols[j].name, f->columns[i].name) != 0)
            j++;
        char key[64];
        snprintf(key, sizeof key, "log.columns.%.*s", EILC_LOG_NAME_MAX, f->columns[i].name);
        const char *at = eilc_config_origin(p->cfg, key);
        if (j == n) {
            char list[EILC_LOG_COLUMNS_MAX * 8];
            eilc_log_columns_list(list, sizeof list, cols, n, false);
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s: '%s' is not a column of this configuration's log (its "
                                  "columns: %s)",
                                  at ? at : key, f->columns[i].name, list);
        }
    }
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (!strcmp(eilc_log_header_name(&cols[i]), eilc_log_header_name(&cols[j]))) {
                const eilc_log_column *c = cols[i].header ? &cols[i] : &cols[j];
                const eilc_log_column *o = c == &cols[i] ? &cols[j] : &cols[i];
                char key[64];
                snprintf(key, sizeof key, "log.columns.%.*s", EILC_LOG_NAME_MAX, c->name);
                const char *at = eilc_config_origin(p->cfg, key);
                return eilc_error_set(err, EILC_ERR_CONFIG,
                                      "%s: the file's column '%s' is also the column of %s: a "
                                      "column of the file holds one of eilc's (rename %s too)",
                                      at ? at : key, c->header, o->name, o->name);
            }
    return EILC_OK;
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
    int iu, iy, ir, it;
    const int n = log_columns(p, cols, true, true, &iu, &iy, &ir, &it);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (strcmp(cols[i].name, cols[j].name) == 0) {
                const char *at = eilc_config_origin(p->cfg, "plant.library");
                return eilc_error_set(err, EILC_ERR_CONFIG,
                                      "%s: the measurement '%s' has the name of another column "
                                      "of the log (t, u, the measurements, r, tau): a log cannot "
                                      "tell them apart; rename it in the plugin",
                                      at ? at : "plant.library", cols[j].name);
            }
    return check_renames(p, cols, n, err);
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
    if (1 + d->nu + d->nmeas + d->nz + tau_columns(p) > EILC_LOG_COLUMNS_MAX)
        return eilc_error_set(err, EILC_ERR_CONFIG, "a log of more than %d columns",
                              EILC_LOG_COLUMNS_MAX);
    return check_log_names(p, err);
}

/* ---- reading ---------------------------------------------------------------------------------- */

/* A log read: its columns and rows. */
typedef struct {
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    int ncols, iu, iy, ir, it;
    double *data; /* N x ncols */
    bool has_r, has_tau;
} trial_log;

/* A group of optional columns [j0, j1): all of them or none; *given: all. */
static eilc_status all_or_none(const char *path, const trial_log *lg, int j0, int j1,
                               const char *what, const char *instead, bool *given,
                               eilc_error *err)
{
    int n = 0;
    for (int j = j0; j < j1; j++)
        n += lg->cols[j].index >= 0;
    *given = n > 0;
    for (int j = j0; n > 0 && j < j1; j++)
        if (lg->cols[j].index < 0)
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "%s:1:1: the header has some components of %s but not '%s' "
                                  "(give all of them or none: then %s)",
                                  path, what, eilc_log_header_name(&lg->cols[j]), instead);
    return EILC_OK;
}

/* The columns eilc does not use, told to s's note callback. */
static void note_ignored(const eilc_note_fn note, void *ctx, const char *path,
                         const char *ignored)
{
    if (!note || !ignored[0])
        return;
    const size_t cap = strlen(path) + strlen(ignored) + 64;
    char *text = malloc(cap);
    if (!text)
        return;
    snprintf(text, cap, "note: %s: ignored the columns eilc does not use: %s", path, ignored);
    note(ctx, text);
    free(text);
}

static eilc_status read_trial(const eilc_prepared *p, const char *path, eilc_note_fn note,
                              void *note_ctx, trial_log *lg, eilc_error *err)
{
    memset(lg, 0, sizeof *lg);
    lg->ncols = log_columns(p, lg->cols, false, true, &lg->iu, &lg->iy, &lg->ir, &lg->it);
    long rows;
    char ignored[4096];
    const eilc_log_options opt = log_options(p->cfg, ignored, sizeof ignored);
    eilc_status st = eilc_log_read(path, lg->cols, lg->ncols, p->cfg->N, p->cfg->Ts, &opt,
                                   &lg->data, &rows, err);
    if (st != EILC_OK)
        return st;
    /* the reference, the plant input: every component or none (then the configuration's, the
     * controller's) */
    st = all_or_none(path, lg, lg->ir, lg->it, "the reference r", "the config's", &lg->has_r,
                     err);
    if (st == EILC_OK)
        st = all_or_none(path, lg, lg->it, lg->ncols, "the plant input tau",
                         "the controller's", &lg->has_tau, err);
    if (st != EILC_OK) {
        free(lg->data);
        lg->data = NULL;
        return st;
    }
    note_ignored(note, note_ctx, path, ignored);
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

/* The most outputs a command writes (step: U_NEXT, the report, the trace). */
enum { OUTPUTS_MAX = 3 };

/* The checks before any work of step or simulate, reading the configuration's files and
 * args[0..nargs) (nargs <= 2) and writing outs[0..nout) (nout <= OUTPUTS_MAX; NULL paths: not
 * given): those of `eilc run` (batch.h). */
static eilc_status check_files(const eilc_config *cfg, const eilc_batch_file *args, int nargs,
                               const eilc_batch_file *outs, int nout, eilc_error *err)
{
    eilc_batch_file in[EILC_BATCH_CONFIG_INPUTS + 2] = {{0}}, out[OUTPUTS_MAX] = {{0}};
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
static void step_files(const eilc_step_settings *s, eilc_batch_file in[2],
                       eilc_batch_file out[OUTPUTS_MAX])
{
    in[0] = (eilc_batch_file){s->trial, "the trial (--trial)", false};
    in[1] = (eilc_batch_file){s->baseline, "the baseline (--baseline)", false};
    out[0] = (eilc_batch_file){s->out, "U_NEXT (-o)", true};
    out[1] = (eilc_batch_file){s->report, "the report (--report)", true};
    out[2] = (eilc_batch_file){s->trace, "the trace (--trace)", true};
}

static void simulate_files(const eilc_simulate_settings *s, eilc_batch_file *in,
                           eilc_batch_file out[OUTPUTS_MAX])
{
    *in = (eilc_batch_file){s->input, "the input (--input)", false};
    out[0] = (eilc_batch_file){s->out, "the trial log (-o)", true};
    out[1] = (eilc_batch_file){s->truth, "the truth file (--truth)", true};
    out[2] = (eilc_batch_file){NULL, NULL, false};
}

eilc_status eilc_offline_step_check(const eilc_config *cfg, const eilc_step_settings *s,
                                    eilc_error *err)
{
    eilc_batch_file in[2], out[OUTPUTS_MAX];
    step_files(s, in, out);
    eilc_status st = check_delay(cfg, s->delay, err);
    return st == EILC_OK ? check_files(cfg, in, 2, out, OUTPUTS_MAX, err) : st;
}

eilc_status eilc_offline_simulate_check(const eilc_config *cfg, const eilc_simulate_settings *s,
                                        eilc_error *err)
{
    eilc_batch_file in, out[OUTPUTS_MAX];
    simulate_files(s, &in, out);
    eilc_status st = check_delay(cfg, s->delay, err);
    return st == EILC_OK ? check_files(cfg, &in, 1, out, 2, err) : st;
}

/* The outputs of one command: their locks (taken before any work, held to the end), their
 * temporary files, committed as one set. */
typedef struct {
    eilc_batch_file file[OUTPUTS_MAX];
    int n;
    eilc_output_lock lock[OUTPUTS_MAX];
    eilc_atomic_file af[OUTPUTS_MAX]; /* af[i] is file[i]'s */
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
    eilc_atomic_file *set[OUTPUTS_MAX] = {&o->af[0], &o->af[1], &o->af[2]};
    int published = 0;
    eilc_status st = eilc_atomic_commit_set(set, o->n, &published, err);
    for (int i = 0; i < published; i++)
        w->path[w->n++] = o->file[i].path;
    return st;
}

/* The temporaries not committed removed, the locks released. */
static void outputs_release(output_set *o)
{
    for (int i = 0; i < OUTPUTS_MAX; i++) {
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

/* The NIS's direction (docs/definition.md §11.5): too high when the mean is above its
 * interval, too low below it; with the mean inside but too many samples outside the bounds, the
 * side that has more of them (high on a tie). */
static eilc_nis_direction nis_direction(double mean, double lo, double hi, double outside,
                                        double outside_max, double above, double below)
{
    if (mean > hi)
        return EILC_NIS_HIGH;
    if (mean < lo)
        return EILC_NIS_LOW;
    if (outside > outside_max)
        return above >= below ? EILC_NIS_HIGH : EILC_NIS_LOW;
    return EILC_NIS_CONSISTENT;
}

/* The mean of the finite values v[t * stride] (t < N), their count, and the fractions of them
 * below lo and above hi. The sum is taken in order; when it overflows, the terms are divided
 * first. */
typedef struct {
    long n;
    double mean, below, above, outside; /* outside: (below + above) / n, as counted */
} sample_stats;

static sample_stats stats_of(const double *v, size_t stride, long N, double lo, double hi)
{
    sample_stats st = {0};
    long below = 0, above = 0;
    double s = 0.0;
    for (long t = 0; t < N; t++) {
        const double x = v[(size_t)t * stride];
        if (!isfinite(x))
            continue;
        st.n++;
        s += x;
        below += x < lo;
        above += x > hi;
    }
    if (st.n == 0)
        return st;
    const double dn = (double)st.n;
    st.mean = s / dn;
    if (!isfinite(s)) {
        st.mean = 0.0;
        for (long t = 0; t < N; t++)
            if (isfinite(v[(size_t)t * stride]))
                st.mean += v[(size_t)t * stride] / dn;
    }
    st.below = (double)below / dn;
    st.above = (double)above / dn;
    st.outside = (double)(below + above) / dn;
    return st;
}

/* NIS statistics of the samples (offline.h, eilc_step_result; docs/definition.md §11.5): the
 * 95 % bounds of chi^2(ny) per sample; the 99 % interval of the mean of n independent
 * chi^2(ny); the fraction outside; the direction; then per channel i the same of
 * NIS_i(t) = nu_i(t)^2 / S_ii(t) against chi^2(1) (into nis_i, N x ny: scratch). */
static void nis_stats(const double *nis, const double *nu, const double *S_diag, long N, int ny,
                      const char *names, double *nis_i, eilc_step_result *res)
{
    res->nis_dof = ny;
    res->nis_lo = eilc_chi2_quantile(ny, 0.025);
    res->nis_hi = eilc_chi2_quantile(ny, 0.975);
    const sample_stats all = stats_of(nis, 1, N, res->nis_lo, res->nis_hi);
    res->has_nis = all.n > 0;
    if (!res->has_nis)
        return;
    const double dn = (double)all.n;
    res->nis_mean = all.mean;
    res->nis_below = all.below;
    res->nis_above = all.above;
    res->nis_outside = all.outside;
    res->mean_lo = eilc_chi2_quantile(dn * ny, 0.005) / dn;
    res->mean_hi = eilc_chi2_quantile(dn * ny, 0.995) / dn;
    /* binomial(n, 0.05): its 99.5 % point by the normal approximation */
    res->outside_max = 0.05 + 2.5758293035489 * sqrt(0.05 * 0.95 / dn);
    res->nis_consistent = res->nis_mean >= res->mean_lo && res->nis_mean <= res->mean_hi &&
                          res->nis_outside <= res->outside_max;
    res->nis_direction = nis_direction(res->nis_mean, res->mean_lo, res->mean_hi,
                                       res->nis_outside, res->outside_max, res->nis_above,
                                       res->nis_below);
    /* per channel: NIS_i(t) = nu_i(t)^2 / S_ii(t), chi^2(1) when the filter is consistent */
    if (ny > EILC_STEP_CHANNELS_MAX)
        return;
    res->ch_lo = eilc_chi2_quantile(1.0, 0.025);
    res->ch_hi = eilc_chi2_quantile(1.0, 0.975);
    res->ch_mean_lo = eilc_chi2_quantile(dn, 0.005) / dn;
    res->ch_mean_hi = eilc_chi2_quantile(dn, 0.995) / dn;
    res->nchannels = ny;
    for (size_t i = 0; i < (size_t)N * (size_t)ny; i++)
        nis_i[i] = nu[i] * nu[i] / S_diag[i];
    for (int i = 0; i < ny; i++) {
        eilc_step_channel *ch = &res->channels[i];
        const size_t len = strcspn(names, ",");
        snprintf(ch->name, sizeof ch->name, "%.*s", (int)len, names);
        names += len + (names[len] == ',');
        /* the samples the total NIS has (the others have no innovation) */
        for (long t = 0; t < N; t++)
            if (!isfinite(nis[t]))
                nis_i[(size_t)t * (size_t)ny + (size_t)i] = NAN;
        const sample_stats c = stats_of(nis_i + i, (size_t)ny, N, res->ch_lo, res->ch_hi);
        ch->mean = c.mean;
        ch->below = c.below;
        ch->above = c.above;
        ch->outside = c.outside;
        ch->consistent = ch->mean >= res->ch_mean_lo && ch->mean <= res->ch_mean_hi &&
                         ch->outside <= res->outside_max;
        ch->direction = nis_direction(ch->mean, res->ch_mean_lo, res->ch_mean_hi, ch->outside,
                                      res->outside_max, ch->above, ch->below);
    }
}

/* What a replay fills besides the worker's record (N samples; the sizes of the case's plant
 * with its estimator): the measurements, the log's reference, each sample's NIS, and with the
 * log's tau the controller's own tau; the innovations and their covariances. */
typedef struct {
    double *y, *r_log, *nis;
    double *tau, *tau_model; /* N x ntau */
    double *nu, *S_diag;     /* N x ny */
    double *S;               /* N x ny (ny + 1) / 2, or NULL */
} replay_bufs;

/* The replay of a log into w->rec and e_est: the estimated error's sum over t >= 1 (14). */
static eilc_status replay_log(worker *w, int c, const trial_log *lg, const char *path, long delay,
                              eilc_rng *ge, const replay_bufs *b, sumsq *sum_est, eilc_error *err)
{
    const eilc_prepared *p = w->p;
    const long N = w->N;
    const eilc_plant_dims *d = worker_case_dims(p, c);
    log_group(lg, N, lg->iu, d->nu, w->u_next); /* scratch: the commanded u */
    delay_input(w->u_next, N, d->nu, delay, w->u);
    log_group(lg, N, lg->iy, d->nmeas, b->y);
    const double *r = p->r;
    if (lg->has_r) {
        log_group(lg, N, lg->ir, d->nz, b->r_log);
        r = b->r_log;
    }
    /* the plant input the machine applied, when logged: the time update's (the trial's
     * in_log for this replay) */
    const int ntau = lg->ncols - lg->it;
    if (lg->has_tau) {
        log_group(lg, N, lg->it, ntau, b->tau);
        w->trial.in_log = b->tau;
    }
    w->trial.in_model = ntau > 0 ? b->tau_model : NULL; /* the controller's, for the trace */
    w->trial.nu_log = b->nu;
    w->trial.S_diag_log = b->S_diag;
    w->trial.S_log = b->S;
    for (size_t i = 0; i < (size_t)N * (size_t)d->ny; i++)
        b->nu[i] = b->S_diag[i] = NAN;
    eilc_status st = worker_replay(w, r, b->y, ge, b->nis, err);
    w->trial.in_log = w->trial.in_model = NULL;
    w->trial.nu_log = w->trial.S_diag_log = w->trial.S_log = NULL;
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

/* The logged tau against the controller's (docs/definition.md §11.5): over every sample and
 * component, the RMS of the difference, its largest magnitude, the RMS of the logged tau. */
static void tau_stats(const double *tau, const double *model, long N, int ntau,
                      eilc_step_result *res)
{
    sumsq d = {0}, l = {0};
    double most = 0.0;
    const size_t n = (size_t)N * (size_t)ntau;
    for (size_t i = 0; i < n; i++) {
        const double e = tau[i] - model[i];
        sumsq_add(&d, e);
        sumsq_add(&l, tau[i]);
        if (fabs(e) > most)
            most = fabs(e);
    }
    res->has_tau = true;
    res->ntau = ntau;
    res->tau_rms_difference = sumsq_rms(&d, (double)n);
    res->tau_max_difference = most;
    res->tau_rms_logged = sumsq_rms(&l, (double)n);
}

/* The plant input a configuration's log may hold (tau_columns, from the configuration alone). */
static int tau_columns_of(const eilc_config *cfg, const eilc_plant_sizes *s)
{
    const int t = cfg->plant_type;
    return t == EILC_PLANT_FLEXIBLE_JOINT || t == EILC_PLANT_PLUGIN ? s->nin : 0;
}

size_t eilc_offline_step_bytes(const eilc_config *cfg, int c, bool report, bool trace)
{
    const eilc_plant_config pc = eilc_config_plant(cfg);
    eilc_plant_sizes sizes;
    eilc_plant_ops_of(cfg->plant_type)
        ->sizes(&pc, eilc_plant_direct((eilc_estimator_type)cfg->estimator.type), &sizes);
    eilc_plant_dims d;
    eilc_plant_dims_of(&sizes, eilc_config_estimator(cfg, c), &d);
    const size_t N = (size_t)cfg->N, sn = N * (size_t)d.nu, sm = N * (size_t)d.nz;
    const size_t ntau = (size_t)tau_columns_of(cfg, &sizes), ny = (size_t)d.ny;
    /* the worker; the two logs (N rows of at most 1 + nu + nmeas + nz + ntau columns); y, r,
     * nis, t, the command, tau and the controller's, the innovations, their variances and the
     * channels' NIS; with the trace the innovation covariances; with the report the copy of G,
     * its eigenvalues and Mt apart */
    const size_t cols = 1 + (size_t)d.nu + (size_t)d.nmeas + (size_t)d.nz + ntau;
    size_t doubles = 2 * N * cols +
                     N * ((size_t)d.nmeas + (size_t)d.nz + 2 + (size_t)d.nu + 2 * ntau + 3 * ny);
    if (trace)
        doubles += N * ny * (ny + 1) / 2;
    if (report)
        doubles += sn * sn + sn + sn * sm;
    return worker_bytes(cfg, report, true) + sizeof(double) * doubles;
}

/* Is path's extension .json (any case)? The report is then JSON. */
static bool is_json(const char *path)
{
    const size_t n = strlen(path);
    return n >= 5 && !strcasecmp(path + n - 5, ".json");
}

/* The report into the temporary file af of s->report: JSON by its extension, else YAML. */
static eilc_status write_report(eilc_atomic_file *af, const eilc_prepared *p,
                                const eilc_step_settings *s, const eilc_step_result *res,
                                eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const eilc_step_report_info info = {
        .case_name = cfg->cases[s->c].name,
        .solver = eilc_solver_name(cfg->cases[s->c].solver),
        .estimator = eilc_estimator_name(worker_case_estimator(cfg, s->c)),
        .delay = s->delay,
        .json = is_json(s->report)};
    eilc_status st = eilc_step_report_check(res, err);
    if (st == EILC_OK)
        st = eilc_atomic_open(af, s->report, err);
    if (st == EILC_OK)
        st = eilc_step_report_write(af->f, &info, res, err);
    return st;
}

/* The trace's columns (docs/definition.md §11.7), written as its header: sample, t, z_hat (or
 * z_hat1 ..), Sigma_e (or Sigma_e_i_j, i <= j), tau_model (or tau_model1 ..) for a plant with a
 * controller, and with an innovation nu_NAME per measurement, S_NAME_NAME (upper triangle) and
 * nis. Returns the count. */
static int trace_header(FILE *f, int nz, int ntau, int ny, const char *meas, bool innovation)
{
    int n = 2;
    fputs("sample,t", f);
    for (int i = 0; i < nz; i++, n++)
        nz == 1 ? fputs(",z_hat", f) : fprintf(f, ",z_hat%d", i + 1);
    for (int i = 0; i < nz; i++)
        for (int j = i; j < nz; j++, n++)
            nz == 1 ? fputs(",Sigma_e", f) : fprintf(f, ",Sigma_e_%d_%d", i + 1, j + 1);
    for (int i = 0; i < ntau; i++, n++)
        ntau == 1 ? fputs(",tau_model", f) : fprintf(f, ",tau_model%d", i + 1);
    if (innovation) {
        const char *m = meas;
        for (int i = 0; i < ny; i++, n++) {
            const size_t len = strcspn(m, ",");
            fprintf(f, ",nu_%.*s", (int)len, m);
            m += len + (m[len] == ',');
        }
        const char *a = meas;
        for (int i = 0; i < ny; i++) {
            const size_t la = strcspn(a, ",");
            const char *bn = a;
            for (int j = i; j < ny; j++, n++) {
                const size_t lb = strcspn(bn, ",");
                fprintf(f, ",S_%.*s_%.*s", (int)la, a, (int)lb, bn);
                bn += lb + (bn[lb] == ',');
            }
            a += la + (a[la] == ',');
        }
        fputs(",nis", f);
        n++;
    }
    fputc('\n', f);
    return n;
}

/* Row t of the trace into v (the columns of trace_header). */
static void trace_row(const worker *w, int nz, int ntau, int ny, bool innovation,
                      const double *tcol, const replay_bufs *b, long t, double *v)
{
    const size_t ts = (size_t)t, snz = (size_t)nz, sny = (size_t)ny;
    int n = 0;
    v[n++] = (double)t;
    v[n++] = tcol[ts];
    for (size_t i = 0; i < snz; i++)
        v[n++] = w->rec.zhat[ts * snz + i];
    for (size_t i = 0; i < snz; i++) /* Sigma_e(t)'s upper triangle, row by row; 0 without */
        for (size_t j = i; j < snz; j++)
            v[n++] = w->rec.Sigma ? w->rec.Sigma[ts * snz * snz + j * snz + i] : 0.0;
    for (size_t i = 0; i < (size_t)ntau; i++) /* the controller's plant input */
        v[n++] = b->tau_model[ts * (size_t)ntau + i];
    if (!innovation)
        return;
    for (size_t i = 0; i < sny; i++)
        v[n++] = b->nu[ts * sny + i];
    const size_t ns = sny * (sny + 1) / 2;
    for (size_t q = 0; q < ns; q++)
        v[n++] = b->S[ts * ns + q];
    v[n++] = b->nis[ts];
}

/* The trace (docs/definition.md §11.7) into the temporary file af of path, per sample t = 0 ..
 * N-1: the log's time, what the ILC sees z_hat and its covariance Sigma_e, the controller's
 * plant input (a plant with a controller), and with an innovation nu = y - y_hat(t|t-1), its
 * covariance S and the NIS. Every value finite, else
 * EILC_STATUS_NONFINITE naming its row and column number, before the file is opened. */
static eilc_status write_trace(eilc_atomic_file *af, const char *path, const worker *w, int c,
                               const double *tcol, const replay_bufs *b, eilc_error *err)
{
    const eilc_prepared *p = w->p;
    const eilc_plant_dims *d = worker_case_dims(p, c);
    const long N = w->N;
    const int nz = d->nz, ny = d->ny, ntau = tau_columns(p);
    const bool innovation = ny > 0 && isfinite(b->nu[0]);
    char meas[EILC_LOG_COLUMNS_MAX * 8];
    p->plant.ops->measurement_names(&p->pc, p->plant.direct, meas, sizeof meas);
    const int ncols = 2 + nz + nz * (nz + 1) / 2 + ntau +
                      (innovation ? ny + ny * (ny + 1) / 2 + 1 : 0);
    double *v = malloc(sizeof(double) * (size_t)ncols);
    if (!v)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the trace");
    eilc_status st = EILC_OK;
    for (long t = 0; t < N && st == EILC_OK; t++) {
        trace_row(w, nz, ntau, ny, innovation, tcol, b, t, v);
        for (int j = 0; j < ncols && st == EILC_OK; j++)
            if (!isfinite(v[j]))
                st = eilc_error_set(err, EILC_STATUS_NONFINITE,
                                    "%s: row %ld (t = %ld), column %d: %g is not a finite number",
                                    path, t + 2, t, j + 1, v[j]);
    }
    if (st == EILC_OK)
        st = eilc_atomic_open(af, path, err);
    if (st == EILC_OK) {
        trace_header(af->f, nz, ntau, ny, meas, innovation);
        for (long t = 0; t < N; t++) {
            trace_row(w, nz, ntau, ny, innovation, tcol, b, t, v);
            fprintf(af->f, "%ld", t);
            for (int j = 1; j < ncols; j++)
                fprintf(af->f, ",%.17g", v[j]);
            fputc('\n', af->f);
        }
    }
    free(v);
    return st;
}

/* The temporary file of the output whose path is path (one of the settings' strings). */
static eilc_atomic_file *slot_of(output_set *o, const char *path)
{
    for (int i = 0; i < o->n; i++)
        if (o->file[i].path == path)
            return &o->af[i];
    return NULL;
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
    eilc_batch_file in[2], outs[OUTPUTS_MAX];
    step_files(s, in, outs);
    output_set o;
    if ((st = outputs_lock(&o, outs, OUTPUTS_MAX, &res->written, err)) != EILC_OK)
        return st;

    trial_log lg = {0}, lb = {0};
    worker w = {0};
    double *block = NULL, *tcol = NULL, *cmd = NULL, *nis_i = NULL, *S = NULL;
    double *Gc = NULL, *ev = NULL;
    replay_bufs b = {0};
    st = read_trial(p, s->trial, s->note, s->note_ctx, &lg, err);
    if (st == EILC_OK && s->baseline)
        st = read_trial(p, s->baseline, s->note, s->note_ctx, &lb, err);
    if (st != EILC_OK)
        goto done;
    st = worker_init(&w, p, (s->report ? WORKER_GRAM : 0u) | WORKER_LEARN);
    if (st == EILC_OK)
        worker_select(&w, s->c); /* the case's own estimator, if it has one */
    const size_t ntau = (size_t)tau_columns(p), ny = (size_t)d->ny, sN = (size_t)N;
    const size_t sizes[] = {sN * (size_t)d->nmeas, sN * (size_t)d->nz, sN,
                            sN,                    sN * (size_t)d->nu, sN * ntau,
                            sN * ntau,             sN * ny,            sN * ny,
                            sN * ny,               s->trace ? sN * ny * (ny + 1) / 2 : 0};
    double **const parts[] = {&b.y,   &b.r_log,  &b.nis,  &tcol,  &cmd, &b.tau,
                              &b.tau_model, &b.nu, &b.S_diag, &nis_i, &S};
    if (st == EILC_OK && !(block = eilc_alloc_parts(11, sizes, parts)))
        st = EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        st = eilc_error_set(err, st, "out of memory for the workspace of N = %ld", N);
        goto done;
    }
    b.S = s->trace ? S : NULL;
    eilc_rng g, ge;
    worker_streams(cfg, s->run, s->iteration, &g, &ge);

    /* the baseline's estimated error, then the trial's */
    sumsq se0 = {0}, se = {0};
    if (s->baseline) {
        st = replay_log(&w, s->c, &lb, s->baseline, s->delay, &ge, &b, &se0, err);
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
    st = replay_log(&w, s->c, &lg, s->trial, s->delay, &ge, &b, &se, err);
    if (st != EILC_OK)
        goto done;
    res->rmse_est = sumsq_rms(&se, (double)(N - 1));
    if (s->baseline) {
        res->has_baseline = true;
        res->rmse_est_baseline = sumsq_rms(&se0, (double)(N - 1));
        res->rho_est = sumsq_rho(&se, &se0);
    }
    char names[EILC_LOG_COLUMNS_MAX * 8];
    p->plant.ops->measurement_names(&p->pc, p->plant.direct, names, sizeof names);
    nis_stats(b.nis, b.nu, b.S_diag, N, d->ny, names, nis_i, res);
    if (lg.has_tau)
        tau_stats(b.tau, b.tau_model, N, (int)ntau, res);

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

    /* the trace, before the update's workspace is reused for the bound */
    for (long t = 0; t < N; t++)
        tcol[t] = lg.data[(size_t)t * (size_t)lg.ncols];
    if (s->trace && (st = write_trace(slot_of(&o, s->trace), s->trace, &w, s->c, tcol, &b,
                                      err)) != EILC_OK)
        goto done;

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

    /* U_NEXT with the trial's times, the report and the trace, committed as a set */
    advance_input(w.u_next, N, d->nu, s->delay, cmd);
    {
        const group gu[] = {{cmd, d->nu}};
        st = write_table(slot_of(&o, s->out), s->out, lg.cols, 1 + d->nu, tcol, N, gu, 1, err);
    }
    if (st == EILC_OK && s->report)
        st = write_report(slot_of(&o, s->report), p, s, res, err);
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
    eilc_batch_file in, outs[OUTPUTS_MAX];
    simulate_files(s, &in, outs);
    output_set o;
    if ((st = outputs_lock(&o, outs, 2, written, err)) != EILC_OK)
        return st;
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    int iu, iy, ir, it;
    const int ncols = log_columns(p, cols, true, false, &iu, &iy, &ir, &it);
    double *inp = NULL, *block = NULL, *tcol = NULL, *tlog = NULL, *cmd = NULL, *e = NULL;
    worker w = {0};
    if (s->input) {
        long rows;
        eilc_log_column ucols[EILC_LOG_COLUMNS_MAX];
        const int nu = input_columns(p, ucols);
        char ignored[4096];
        const eilc_log_options opt = log_options(cfg, ignored, sizeof ignored);
        if ((st = eilc_log_read(s->input, ucols, nu, N, cfg->Ts, &opt, &inp, &rows, err)) !=
            EILC_OK)
            goto done;
        note_ignored(s->note, s->note_ctx, s->input, ignored);
    }
    st = worker_init(&w, p, WORKER_MEASUREMENTS);
    const size_t sizes[] = {(size_t)N, (size_t)N, (size_t)N * (size_t)d->nu,
                            (size_t)N * (size_t)d->nz};
    double **const parts[] = {&tcol, &tlog, &cmd, &e};
    if (st == EILC_OK && !(block = eilc_alloc_parts(4, sizes, parts)))
        st = EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        st = eilc_error_set(err, st, "out of memory for the workspace of N = %ld", N);
        goto done;
    }
    /* t [s] for the truth file; in the log's unit (log.time_unit) for the log */
    const double scale = eilc_log_time_scale(cfg->log.time_unit);
    for (long t = 0; t < N; t++) {
        tcol[t] = (double)t * cfg->Ts;
        tlog[t] = tcol[t] * scale;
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
    st = write_table(slot_of(&o, s->out), s->out, cols, ncols, tlog, N, gl, 3, err);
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
        st = write_table(slot_of(&o, s->truth), s->truth, tc, nt, tcol, N, gt, 2, err);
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

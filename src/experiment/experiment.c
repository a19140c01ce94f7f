/* Cases x runs x iterations: the trial / linearise / update loop over worker threads
 * (experiment.h). One worker's steps are in worker.c, one trial in trial.c. */
#include "config/config_plant.h"
#include "experiment/experiment.h"

#include <cblas.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "experiment/worker.h"

size_t eilc_experiment_worker_bytes(const eilc_config *cfg)
{
    const size_t tape = worker_tape_doubles(cfg);
    return worker_bytes(cfg, false, true) +
           (tape ? sizeof(double) * tape + (size_t)cfg->iterations + 1 : 0);
}

/* The noise of one run's trials, kept for its other cases (trial.h, eilc_trial.tape): every case
 * of run m meets the same noise in trial k (docs/definition.md §5), so the first case to run
 * trial k draws its normals into n + k per_trial and the others take them from there. Without
 * n (one case, or a tape over worker_tape_doubles' cap) every trial draws its own. */
typedef struct {
    double *n;           /* (K + 1) per_trial */
    unsigned char *have; /* K + 1: trial k's normals are on the tape */
    size_t per_trial;
    long trials; /* K + 1 */
    long m;      /* the run they are of; -1: none yet */
} noise_tape;

static void tape_init(noise_tape *tp, bool wanted, const eilc_config *cfg, const eilc_trial *tr)
{
    memset(tp, 0, sizeof *tp);
    tp->m = -1;
    const size_t doubles = wanted ? worker_tape_doubles(cfg) : 0;
    if (doubles == 0)
        return;
    tp->trials = cfg->iterations + 1;
    tp->per_trial = eilc_trial_tape_size(&tr->s, cfg->N);
    tp->n = malloc(sizeof(double) * doubles);
    tp->have = calloc((size_t)tp->trials, 1);
    if (!tp->n || !tp->have) { /* the trials draw their own: the same numbers, only slower */
        free(tp->n);
        free(tp->have);
        tp->n = NULL;
        tp->have = NULL;
    }
}

static void tape_free(noise_tape *tp)
{
    free(tp->n);
    free(tp->have);
}

/* Trial k of run m draws its normals onto the tape, or takes them from it when an earlier case
 * of the run drew them. */
static void tape_begin(noise_tape *tp, eilc_trial *tr, long m, long k)
{
    if (!tp->n)
        return;
    if (tp->m != m) {
        memset(tp->have, 0, (size_t)tp->trials);
        tp->m = m;
    }
    tr->tape = tp->n + (size_t)k * tp->per_trial;
    tr->tape_play = tp->have[k];
}

/* A trial that ran to its end has all its normals on the tape (one that stopped part way, only
 * some). */
static void tape_end(noise_tape *tp, eilc_trial *tr, long k, bool completed)
{
    if (!tp->n)
        return;
    tp->have[k] = tp->have[k] || completed;
    tr->tape = NULL;
    tr->tape_play = false;
}

void eilc_experiment_trace_columns(const eilc_config *cfg, char *buf, size_t cap)
{
    const eilc_plant_config pc = eilc_config_plant(cfg);
    eilc_plant_ops_of(cfg->plant_type)->trace_columns(&pc, buf, cap);
    if (eilc_config_has_pf(cfg)) { /* the particle filter's */
        size_t len = strlen(buf);
        snprintf(buf + len, cap > len ? cap - len : 0, ",ess_mean,resamplings");
    }
    if (eilc_config_has_constraints(cfg)) { /* the constrained update's */
        size_t len = strlen(buf);
        snprintf(buf + len, cap > len ? cap - len : 0,
                 ",qp_iterations,active_u,active_du,active_z");
    }
}

/* The traces of the trial just run (run 0): the record as the traces file shows it. */
/* What the update that made u_k did (w->qp: zero before the first update and for an
 * unconstrained case). */
static eilc_status report_trace(const worker *w, int c, long k, bool stats,
                                const eilc_experiment_opts *opts, eilc_error *err)
{
    eilc_trace tr = {.N = w->N,
                     .nu = w->nu,
                     .nz = w->nz,
                     .Ts = w->p->cfg->Ts,
                     .r = w->p->r,
                     .u = w->u,
                     .z = w->rec.z,
                     .zhat = w->rec.zhat,
                     .Sigma = w->rec.Sigma,
                     .pf = eilc_config_has_pf(w->p->cfg),
                     .has_stats = stats,
                     .ess_mean = w->rec.ess_mean,
                     .resamplings = w->rec.resamplings,
                     .qp = eilc_config_has_constraints(w->p->cfg),
                     .qp_iterations = w->qp.iterations,
                     .active_u = w->qp.active_u,
                     .active_du = w->qp.active_du,
                     .active_z = w->qp.active_z};
    return opts->on_trace(opts->ctx, c, k, &tr, err);
}

bool eilc_experiment_is_fault(eilc_status st)
{
    return st >= EILC_STATUS_NONFINITE && st != EILC_STATUS_INTERRUPTED;
}

/* One Monte Carlo run of one case: K + 1 trials and K updates. *at: the iteration it was at
 * (the trial k, or the update after it) when it returned. */
static eilc_status run_one(worker *w, noise_tape *tape, int c, long m,
                           const eilc_experiment_opts *traces, volatile sig_atomic_t *stop,
                           eilc_results *res, long *at, eilc_error *err)
{
    const eilc_config *cfg = w->p->cfg;
    const eilc_case *cs = &cfg->cases[c];
    const long N = w->N, K = cfg->iterations;
    double sum0 = 0.0;
    memset(w->u, 0, sizeof(double) * (size_t)N * (size_t)w->nu);
    memset(&w->qp, 0, sizeof w->qp); /* u_0 = 0 was made by no update */
    worker_select(w, c);
    const bool stats = eilc_estimator_get(worker_case_estimator(cfg, c))->ops->stats != NULL;

    for (long k = 0; k <= K; k++) {
        *at = k;
        if (stop && *stop)
            return EILC_STATUS_INTERRUPTED;
        eilc_rng g, ge;
        worker_streams(cfg, m, k, &g, &ge);
        double sum_true, sum_est;
        tape_begin(tape, &w->trial, m, k);
        eilc_status st = worker_trial(w, &g, &ge, &sum_true, &sum_est, err);
        tape_end(tape, &w->trial, k, st == EILC_OK);
        if (st != EILC_OK)
            return eilc_error_prefix(err, "case '%s', run %ld, iteration %ld, ", cs->name, m, k);

        /* rho (38), rmse = sqrt(mean over t = 1..N-1 of |e(t)|^2) */
        if (k == 0)
            sum0 = sum_true;
        if (!(sum0 > 0.0))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "case '%s', run %ld: the true error at k = 0 is zero at every "
                                  "t >= 1, so rho_k = |e_k| / |e_0| is undefined",
                                  cs->name, m);
        size_t idx = eilc_results_index(res, c, m, k);
        res->rho[idx] = k == 0 ? 100.0 : 100.0 * sqrt(sum_true) / sqrt(sum0);
        res->rmse[idx] = sqrt(sum_true / (double)(N - 1));
        res->rmse_est[idx] = sqrt(sum_est / (double)(N - 1));
        if (res->ess && stats) {
            res->ess[idx] = w->rec.ess_mean;
            res->resamplings[idx] = (double)w->rec.resamplings;
        }
        if (res->qp_iterations) { /* of the update that made u_k */
            res->qp_iterations[idx] = (double)w->qp.iterations;
            res->active_u[idx] = (double)w->qp.active_u;
            res->active_du[idx] = (double)w->qp.active_du;
            res->active_z[idx] = (double)w->qp.active_z;
        }
        if (traces && (st = report_trace(w, c, k, stats, traces, err)) != EILC_OK)
            return st;
        if (k == K)
            break;

        st = worker_learn(w, c, err);
        if (st != EILC_OK)
            return eilc_error_prefix(err, "case '%s', run %ld, iteration %ld: ", cs->name, m, k);
        double *sw = w->u;
        w->u = w->u_next;
        w->u_next = sw;
    }
    return EILC_OK;
}

/* The jobs of one eilc_experiment_run and what the workers share. */
typedef struct {
    const eilc_prepared *p;
    const eilc_experiment_opts *opts;
    eilc_results *res;
    long *jobs;       /* (case, run) pairs to compute: c * res->runs + (m - run0) */
    long njobs, next; /* next job to hand out */
    bool tape;        /* the workers keep a noise tape (noise_tape) */
    bool by_run;      /* hand out all the jobs of a run at once (they share its noise tape) */
    long runs_done;
    long faults;     /* runs left out after a numerical fault (opts->on_fault) */
    eilc_status fault_status; /* the first of those */
    int want_traces; /* run 0's traces go to opts->on_trace */
    pthread_mutex_t lock;
    int failed;         /* a fault or a callback error: hand out no more jobs */
    eilc_status status; /* the first fault */
    eilc_error *err;    /* its message */
} shared_state;

typedef struct {
    shared_state *sh;
    eilc_error err;
    eilc_status status; /* of this worker's setup */
} worker_arg;

static void *worker_main(void *argp)
{
    worker_arg *arg = argp;
    shared_state *sh = arg->sh;
    const eilc_config *cfg = sh->p->cfg;
    eilc_results *res = sh->res;
    volatile sig_atomic_t *stop = sh->opts ? sh->opts->stop : NULL;
    worker w;
    eilc_error_clear(&arg->err);
    arg->status = worker_init(&w, sh->p, WORKER_LEARN);
    if (arg->status != EILC_OK) {
        pthread_mutex_lock(&sh->lock);
        if (!sh->failed) {
            sh->failed = 1;
            sh->status = arg->status;
            if (arg->status == EILC_ERR_NOMEM)
                eilc_error_set(sh->err, arg->status,
                               "out of memory for the workspace of N = %ld (%zu bytes)", cfg->N,
                               eilc_experiment_worker_bytes(cfg));
            else
                eilc_error_set(sh->err, arg->status, "%s", eilc_error_text(&arg->err));
        }
        pthread_mutex_unlock(&sh->lock);
        return NULL;
    }
    noise_tape tape;
    tape_init(&tape, sh->tape, cfg, &w.trial);
    long next = 0, end = 0; /* this worker's jobs sh->jobs[next .. end) */
    for (;;) {
        pthread_mutex_lock(&sh->lock);
        if (next == end && !sh->failed && !(stop && *stop) && sh->next < sh->njobs) {
            /* the next job, with the rest of its run's when they share a tape */
            next = sh->next;
            end = next + 1;
            while (sh->by_run && end < sh->njobs &&
                   sh->jobs[end] % res->runs == sh->jobs[next] % res->runs)
                end++;
            sh->next = end;
        }
        long j = sh->failed || (stop && *stop) || next == end ? -1 : sh->jobs[next++];
        pthread_mutex_unlock(&sh->lock);
        if (j < 0)
            break;
        int c = (int)(j / res->runs);
        long m = res->run0 + j % res->runs;
        eilc_error_clear(&arg->err);
        const eilc_experiment_opts *traces = m == 0 && sh->want_traces ? sh->opts : NULL;
        long at = 0;
        eilc_status st = run_one(&w, &tape, c, m, traces, stop, res, &at, &arg->err);

        pthread_mutex_lock(&sh->lock);
        if (eilc_experiment_is_fault(st) && sh->opts && sh->opts->on_fault) {
            /* --keep-going: the run is left out (not done), the others go on */
            const eilc_status fault = st;
            eilc_error ferr = EILC_ERROR_INIT;
            st = sh->opts->on_fault(sh->opts->ctx, c, m, at, fault, eilc_error_text(&arg->err),
                                    &ferr);
            if (st == EILC_OK && sh->faults++ == 0)
                sh->fault_status = fault;
            if (st != EILC_OK) {
                eilc_error_clear(&arg->err);
                eilc_error_set(&arg->err, st, "%s", eilc_error_text(&ferr));
            }
            eilc_error_free(&ferr);
            if (st == EILC_OK && sh->opts->progress)
                sh->opts->progress(sh->opts->ctx, sh->runs_done + sh->faults, sh->njobs,
                                   sh->runs_done * res->iterations);
        } else if (st == EILC_OK) {
            res->done[eilc_results_run(res, c, m)] = 1;
            sh->runs_done++;
            if (sh->opts && sh->opts->on_run) {
                eilc_error_clear(&arg->err);
                st = sh->opts->on_run(sh->opts->ctx, res, c, m, &arg->err);
            }
            if (st == EILC_OK && sh->opts && sh->opts->progress)
                sh->opts->progress(sh->opts->ctx, sh->runs_done + sh->faults, sh->njobs,
                                   sh->runs_done * res->iterations);
        }
        if (st != EILC_OK && st != EILC_STATUS_INTERRUPTED && !sh->failed) {
            sh->failed = 1;
            sh->status = st;
            eilc_error_set(sh->err, st, "%s", eilc_error_text(&arg->err));
        }
        pthread_mutex_unlock(&sh->lock);
    }
    tape_free(&tape);
    worker_free(&w);
    return NULL;
}

eilc_status eilc_experiment_run(const eilc_prepared *p, const eilc_experiment_opts *opts,
                                eilc_results *res, eilc_error *err)
{
    shared_state sh = {.p = p, .opts = opts, .res = res, .status = EILC_OK, .err = err};
    int want_traj = opts && opts->on_trace && res->run0 == 0 && res->runs > 0;
    sh.want_traces = want_traj;
    long nruns = (long)res->ncases * res->runs;
    sh.jobs = malloc(sizeof(long) * (size_t)(nruns > 0 ? nruns : 1));
    if (!sh.jobs)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (%ld runs)", nruns);
    eilc_status st = EILC_OK;

    /* jobs run by run, all cases of a run together: an interrupted batch holds the first runs
     * of every case. A constant plant's lifted cases (T and W the same in every trial: an LTI
     * plant) keep the factor of H from run to run of the same case, so there the jobs go case
     * by case: each worker factors once per case. Run 0 is recomputed when its traces are
     * wanted. */
    bool case_major = p->est_dims[0].constant && (p->law_dims[EILC_LAW_NORM_OPTIMAL].lifted ||
                                                  p->law_dims[EILC_LAW_GRADIENT].lifted);
    for (long i = 0; i < (long)res->ncases * res->runs; i++) {
        int c = case_major ? (int)(i / res->runs) : (int)(i % res->ncases);
        long m = res->run0 + (case_major ? i % res->runs : i / res->ncases);
        size_t d = eilc_results_run(res, c, m);
        if (!res->done[d] || (want_traj && m == 0))
            sh.jobs[sh.njobs++] = (long)d; /* a done run 0 is recomputed to identical values */
    }

    int jobs = opts && opts->jobs > 1 ? opts->jobs : 1;
    if (jobs > sh.njobs)
        jobs = sh.njobs > 0 ? (int)sh.njobs : 1;
    /* a worker takes a run's cases together (one tape for them) when there are runs enough to
     * keep every worker busy: at least two per worker */
    long run_groups = 0;
    for (long i = 0; i < sh.njobs; i++)
        run_groups += i == 0 || sh.jobs[i] % res->runs != sh.jobs[i - 1] % res->runs;
    sh.tape = !case_major && worker_tape_doubles(p->cfg) > 0;
    sh.by_run = sh.tape && run_groups >= 2L * jobs;
    /* the BLAS thread count is the caller's choice, never derived from jobs: multi-threaded
     * OpenBLAS rounds differently, and the numbers must not depend on how runs are split */
    int blas_threads = openblas_get_num_threads();
    openblas_set_num_threads(opts && opts->blas_threads > 0 ? opts->blas_threads : 1);
    pthread_mutex_init(&sh.lock, NULL);
    worker_arg *args = calloc((size_t)jobs, sizeof *args);
    pthread_t *threads = calloc((size_t)jobs, sizeof *threads);
    if (st == EILC_OK && (!args || !threads))
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for %d workers", jobs);
    if (st == EILC_OK) {
        int started = 0;
        for (int i = 0; i < jobs; i++)
            args[i].sh = &sh;
        for (int i = 0; jobs > 1 && i < jobs; i++) {
            if (pthread_create(&threads[i], NULL, worker_main, &args[i]) != 0)
                break;
            started++;
        }
        if (started == 0)
            worker_main(&args[0]); /* one job (or no thread could start): run here */
        for (int i = 0; i < started; i++)
            pthread_join(threads[i], NULL);
        st = sh.status;
        if (st == EILC_OK && opts && opts->stop && *opts->stop &&
            sh.runs_done + sh.faults < sh.njobs)
            st = EILC_STATUS_INTERRUPTED;
        if (st == EILC_OK && sh.faults > 0)
            st = eilc_error_set(err, sh.fault_status,
                                "%ld of %ld runs met a numerical fault and were left out "
                                "(--keep-going; each is named above)",
                                sh.faults, sh.njobs);
    }
    openblas_set_num_threads(blas_threads);
    pthread_mutex_destroy(&sh.lock);

    for (int i = 0; args && i < jobs; i++)
        eilc_error_free(&args[i].err);
    free(args);
    free(threads);
    free(sh.jobs);
    return st;
}


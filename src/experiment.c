/* Cases x runs x iterations: the trial / linearise / update loop (experiment.h). */
#include "eilc/experiment.h"

#include <cblas.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "eilc/closedloop.h"
#include "eilc/csv.h"
#include "eilc/ekf.h"
#include "eilc/ilc.h"
#include "eilc/lifted.h"
#include "eilc/linalg.h"
#include "eilc/model.h"
#include "eilc/reference.h"
#include "eilc/riccati.h"
#include "eilc/rng.h"
#include "eilc/trial.h"

eilc_status eilc_results_alloc(eilc_results *res, const eilc_config *cfg, long run0, long run_end)
{
    memset(res, 0, sizeof *res);
    res->ncases = cfg->ncases;
    res->run0 = run0;
    res->runs = run_end > run0 ? run_end - run0 : 0;
    res->iterations = cfg->iterations + 1;
    size_t runs = (size_t)res->ncases * (size_t)res->runs;
    size_t n = runs * (size_t)res->iterations;
    res->rho = eilc_alloc(n);
    res->rmse = eilc_alloc(n);
    res->rmse_est = eilc_alloc(n);
    res->done = calloc(runs ? runs : 1, 1);
    if (!res->rho || !res->rmse || !res->rmse_est || !res->done) {
        eilc_results_free(res);
        return EILC_ERR_NOMEM;
    }
    return EILC_OK;
}

void eilc_results_free(eilc_results *res)
{
    eilc_free(res->rho);
    eilc_free(res->rmse);
    eilc_free(res->rmse_est);
    free(res->done);
    memset(res, 0, sizeof *res);
}

/* Everything one (case, run) needs, allocated once. */
typedef struct {
    const eilc_config *cfg;
    eilc_joint plant, model;
    eilc_trial_setup setup;
    eilc_ekf ekf;
    eilc_trial tr;
    long N;
    double *r;     /* reference (shared, read-only) */
    double *block; /* u, u_next, e_est, wsqrt, we, closed-loop store, lifted work */
    double *u, *u_next, *e_est, *wsqrt, *we, *cl_store, *work;
    eilc_ilc_ws ilc; /* lifted cases only: (W^(1/2) T)' built in place of H */
    eilc_riccati_ws ric;
} worker;

static int any_solver(const eilc_config *cfg, eilc_solver s)
{
    for (int c = 0; c < cfg->ncases; c++)
        if (cfg->cases[c].solver == s)
            return 1;
    return 0;
}

size_t eilc_experiment_worker_bytes(const eilc_config *cfg)
{
    size_t N = (size_t)cfg->N;
    size_t bytes = sizeof(double) * (N * 18 + 5 * N + eilc_closedloop4_size(cfg->N) + 8 * N + 8);
    if (any_solver(cfg, EILC_SOLVER_LIFTED))
        bytes += eilc_ilc_ws_bytes(cfg->N, cfg->N, true);
    if (any_solver(cfg, EILC_SOLVER_RICCATI))
        bytes += sizeof(double) * N * 6;
    return bytes;
}

static void worker_free(worker *w)
{
    eilc_ekf_free(&w->ekf);
    eilc_trial_free(&w->tr);
    eilc_free(w->block);
    eilc_ilc_ws_free(&w->ilc);
    eilc_riccati_ws_free(&w->ric);
    memset(w, 0, sizeof *w);
}

static eilc_status worker_init(worker *w, const eilc_config *cfg, double *r)
{
    memset(w, 0, sizeof *w);
    w->cfg = cfg;
    w->N = cfg->N;
    w->r = r;
    eilc_joint_init(&w->plant, &cfg->joint, cfg->Ts);
    eilc_joint_init(&w->model, &cfg->joint, cfg->Ts);

    eilc_trial_setup *s = &w->setup;
    s->plant = &w->plant;
    s->model = &w->model;
    s->kp = cfg->kp;
    memcpy(s->x0, cfg->plant_x0, sizeof s->x0);
    s->w_sd = sqrt(cfg->process_noise_var);
    s->v_sd[0] = sqrt(cfg->measurement_noise_var[0]);
    s->v_sd[1] = sqrt(cfg->measurement_noise_var[1]);
    memcpy(s->xhat0, cfg->est_x0, sizeof s->xhat0);
    memset(s->P0, 0, sizeof s->P0);
    for (int i = 0; i < 4; i++)
        EILC_AT(s->P0, 4, i, i) = cfg->est_P0[i];

    eilc_model model = eilc_joint_model(&w->model);
    if (eilc_ekf_alloc(&w->ekf, &model) != EILC_OK)
        goto nomem;
    w->ekf.Q[0] = cfg->est_Q;
    EILC_AT(w->ekf.R, 2, 0, 0) = cfg->est_R[0];
    EILC_AT(w->ekf.R, 2, 1, 1) = cfg->est_R[1];
    if (eilc_trial_alloc(&w->tr, w->N) != EILC_OK)
        goto nomem;

    /* the lifted work (impulse responses of the 4-state loop: 2 x N x 4 + 5) */
    size_t N = (size_t)w->N;
    size_t sizes[] = {N, N, N, N, N, eilc_closedloop4_size(w->N), 8 * N + 8};
    double **const parts[] = {&w->u,  &w->u_next,   &w->e_est, &w->wsqrt,
                              &w->we, &w->cl_store, &w->work};
    w->block = eilc_alloc_parts(sizeof sizes / sizeof sizes[0], sizes, parts);
    if (!w->block)
        goto nomem;
    if (any_solver(cfg, EILC_SOLVER_LIFTED) &&
        eilc_ilc_ws_alloc(&w->ilc, w->N, w->N, true) != EILC_OK)
        goto nomem;
    if (any_solver(cfg, EILC_SOLVER_RICCATI) &&
        eilc_riccati_ws_alloc(&w->ric, w->N, 4, 1, 1) != EILC_OK)
        goto nomem;
    return EILC_OK;
nomem:
    worker_free(w);
    return EILC_ERR_NOMEM;
}

/* sum_{t=1}^{N-1} e(t)^2 (SPEC §4: the sums start at t = 1) */
static double sum_sq_from_1(const double *e, long N)
{
    double s = 0.0;
    for (long t = 1; t < N; t++)
        s += e[t] * e[t];
    return s;
}

/* trajectories file: case,iteration,t,r,u,z,z_hat,var_z */
static void write_trajectory(FILE *f, const char *name, long k, const worker *w)
{
    for (long t = 0; t < w->N; t++) {
        eilc_csv_write_field(f, name);
        fprintf(f, ",%ld,%ld,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, t, w->r[t], w->u[t],
                w->tr.x[4 * t], w->tr.xhat[4 * t], w->tr.P11[t]);
    }
}

/* One Monte Carlo run of one case: K + 1 trials and K updates. */
static eilc_status run_one(worker *w, const eilc_case *cs, long m, FILE *traj,
                           volatile sig_atomic_t *stop, eilc_results *res, int c, eilc_error *err)
{
    const eilc_config *cfg = w->cfg;
    const long N = w->N, K = cfg->iterations;
    double sum0 = 0.0;
    memset(w->u, 0, sizeof(double) * (size_t)N);

    for (long k = 0; k <= K; k++) {
        if (stop && *stop)
            return EILC_STATUS_INTERRUPTED;
        eilc_rng g;
        eilc_rng_stream(&g, cfg->seed, (uint64_t)m, (uint64_t)k);
        eilc_status st = eilc_trial_run(&w->setup, &w->ekf, w->r, w->u, &g, &w->tr, err);
        if (st != EILC_OK)
            return eilc_error_prefix(err, "case '%s', run %ld, iteration %ld, ", cs->name, m, k);

        /* true error (15) and estimated error (14); rho (38), rmse over t = 1..N-1 */
        double sum_true = 0.0;
        for (long t = 1; t < N; t++) {
            double e = w->r[t] - w->tr.x[4 * t];
            sum_true += e * e;
        }
        for (long t = 0; t < N; t++)
            w->e_est[t] = w->r[t] - w->tr.xhat[4 * t];
        double sum_est = sum_sq_from_1(w->e_est, N);
        if (k == 0)
            sum0 = sum_true;
        size_t idx = eilc_results_index(res, c, m, k);
        res->rho[idx] = k == 0 ? 100.0 : 100.0 * sqrt(sum_true) / sqrt(sum0);
        res->rmse[idx] = sqrt(sum_true / (double)(N - 1));
        res->rmse_est[idx] = sqrt(sum_est / (double)(N - 1));
        if (traj)
            write_trajectory(traj, cs->name, k, w);
        if (k == K)
            break;

        /* weights (20)/(22) from P11(t|t); linearised closed loop along x_hat_k(t|t), tau_k */
        st = eilc_ilc_weights(cs->weighting, cs->scale_weights, N, w->tr.P11, w->wsqrt);
        if (st != EILC_OK)
            return eilc_error_set(err, st,
                                  "case '%s', run %ld, iteration %ld: the estimator variance "
                                  "P11(t|t) is not positive, so the weights 1/P11 are undefined",
                                  cs->name, m, k);
        eilc_ltv sys;
        eilc_closedloop4(&w->model, cfg->kp, &w->tr, w->cl_store, &sys);
        double Wu = cs->Wu;
        if (cs->solver == EILC_SOLVER_LIFTED) {
            eilc_lifted_build_transposed(&sys, w->wsqrt, w->ilc.Mt, (size_t)N, w->work);
            for (long t = 0; t < N; t++)
                w->we[t] = w->wsqrt[t] * w->e_est[t];
            st = eilc_ilc_update_lifted(&w->ilc, w->we, w->u, 1, &Wu, cs->lambda, w->u_next, err);
        } else {
            st = eilc_riccati_update(&w->ric, &sys, w->wsqrt, w->e_est, w->u, &Wu, cs->lambda,
                                     w->u_next, err);
        }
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
    const eilc_config *cfg;
    const eilc_experiment_opts *opts;
    eilc_results *res;
    double *r;
    long *jobs;       /* (case, run) pairs to compute: c * res->runs + (m - run0) */
    long njobs, next; /* next job to hand out */
    long runs_done;
    FILE **traj; /* per case: run 0's traces, concatenated in case order at the end */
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
    const eilc_config *cfg = sh->cfg;
    eilc_results *res = sh->res;
    volatile sig_atomic_t *stop = sh->opts ? sh->opts->stop : NULL;
    worker w;
    arg->status = worker_init(&w, cfg, sh->r);
    if (arg->status != EILC_OK) {
        pthread_mutex_lock(&sh->lock);
        if (!sh->failed) {
            sh->failed = 1;
            sh->status = arg->status;
            eilc_error_set(sh->err, arg->status,
                           "out of memory for the workspace of N = %ld (%zu bytes)", cfg->N,
                           eilc_experiment_worker_bytes(cfg));
        }
        pthread_mutex_unlock(&sh->lock);
        return NULL;
    }
    for (;;) {
        pthread_mutex_lock(&sh->lock);
        long j = sh->failed || (stop && *stop) || sh->next >= sh->njobs ? -1 : sh->jobs[sh->next++];
        pthread_mutex_unlock(&sh->lock);
        if (j < 0)
            break;
        int c = (int)(j / res->runs);
        long m = res->run0 + j % res->runs;
        eilc_error_clear(&arg->err);
        FILE *traj = m == 0 && sh->traj ? sh->traj[c] : NULL;
        eilc_status st = run_one(&w, &cfg->cases[c], m, traj, stop, res, c, &arg->err);

        pthread_mutex_lock(&sh->lock);
        if (st == EILC_OK) {
            res->done[eilc_results_run(res, c, m)] = 1;
            sh->runs_done++;
            if (sh->opts && sh->opts->on_run) {
                eilc_error_clear(&arg->err);
                st = sh->opts->on_run(sh->opts->ctx, res, c, m, &arg->err);
            }
            if (st == EILC_OK && sh->opts && sh->opts->progress)
                sh->opts->progress(sh->opts->ctx, sh->runs_done, sh->njobs,
                                   sh->runs_done * res->iterations);
        }
        if (st != EILC_OK && st != EILC_STATUS_INTERRUPTED && !sh->failed) {
            sh->failed = 1;
            sh->status = st;
            eilc_error_set(sh->err, st, "%s", arg->err.msg);
        }
        pthread_mutex_unlock(&sh->lock);
    }
    worker_free(&w);
    return NULL;
}

/* Append a temporary file's contents to out. */
static int append_file(FILE *out, FILE *in)
{
    char buf[65536];
    size_t n;
    rewind(in);
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, n, out) != n)
            return -1;
    return ferror(in) ? -1 : 0;
}

eilc_status eilc_experiment_run(const eilc_config *cfg, const eilc_experiment_opts *opts,
                                eilc_results *res, eilc_error *err)
{
    const long N = cfg->N;
    shared_state sh = {.cfg = cfg, .opts = opts, .res = res, .status = EILC_OK, .err = err};
    int want_traj = opts && opts->trajectories && res->run0 == 0 && res->runs > 0;
    long nruns = (long)res->ncases * res->runs;
    sh.r = eilc_alloc(2 * (size_t)N);
    sh.jobs = malloc(sizeof(long) * (size_t)(nruns > 0 ? nruns : 1));
    if (want_traj)
        sh.traj = calloc((size_t)cfg->ncases, sizeof(FILE *));
    if (!sh.r || !sh.jobs || (want_traj && !sh.traj)) {
        eilc_free(sh.r);
        free(sh.jobs);
        free(sh.traj);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld, %ld runs)", N, nruns);
    }
    eilc_reference_fir_step(cfg->amplitude, cfg->fir_length, cfg->fir_passes, N, sh.r, sh.r + N);
    eilc_status st = EILC_OK;
    for (int c = 0; want_traj && c < cfg->ncases; c++)
        if (!(sh.traj[c] = tmpfile()))
            st = eilc_error_set(err, EILC_ERR_IO,
                                "cannot create a temporary file for the "
                                "trajectories");

    /* jobs run by run, all cases of a run together: an interrupted batch holds the first runs
     * of every case; run 0 is recomputed when its trajectories are wanted */
    for (long i = 0; i < res->runs; i++)
        for (int c = 0; c < res->ncases; c++) {
            long m = res->run0 + i;
            size_t d = eilc_results_run(res, c, m);
            if (!res->done[d] || (want_traj && m == 0))
                sh.jobs[sh.njobs++] = (long)d; /* a done run 0 is recomputed to identical values */
        }

    int jobs = opts && opts->jobs > 1 ? opts->jobs : 1;
    if (jobs > sh.njobs)
        jobs = sh.njobs > 0 ? (int)sh.njobs : 1;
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
        if (st == EILC_OK && opts && opts->stop && *opts->stop && sh.runs_done < sh.njobs)
            st = EILC_STATUS_INTERRUPTED;
    }
    openblas_set_num_threads(blas_threads);
    pthread_mutex_destroy(&sh.lock);

    for (int c = 0; want_traj && c < cfg->ncases; c++) {
        if (st == EILC_OK && append_file(opts->trajectories, sh.traj[c]) != 0)
            st = eilc_error_set(err, EILC_ERR_IO, "cannot write the trajectories");
        if (sh.traj[c])
            fclose(sh.traj[c]);
    }
    free(args);
    free(threads);
    free(sh.traj);
    free(sh.jobs);
    eilc_free(sh.r);
    return st;
}

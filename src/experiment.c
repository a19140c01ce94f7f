/* Cases x runs x iterations: the trial / linearise / update loop (experiment.h). */
#include "eilc/experiment.h"

#include <math.h>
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

eilc_status eilc_results_alloc(eilc_results *res, const eilc_config *cfg)
{
    memset(res, 0, sizeof *res);
    res->ncases = cfg->ncases;
    res->runs = cfg->runs;
    res->iterations = cfg->iterations + 1;
    size_t n = (size_t)res->ncases * (size_t)res->runs * (size_t)res->iterations;
    res->rho = eilc_alloc(n);
    res->rmse = eilc_alloc(n);
    res->rmse_est = eilc_alloc(n);
    res->done = calloc((size_t)res->ncases * (size_t)res->runs, 1);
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
static eilc_status run_one(worker *w, const eilc_case *cs, const char *csv_name, long m,
                           const eilc_experiment_opts *opts, eilc_results *res, int c,
                           eilc_error *err)
{
    const eilc_config *cfg = w->cfg;
    const long N = w->N, K = cfg->iterations;
    double sum0 = 0.0;
    memset(w->u, 0, sizeof(double) * (size_t)N);

    for (long k = 0; k <= K; k++) {
        if (opts && opts->stop && *opts->stop)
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
        if (opts && opts->trajectories && m == 0)
            write_trajectory(opts->trajectories, csv_name, k, w);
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

eilc_status eilc_experiment_run(const eilc_config *cfg, const eilc_experiment_opts *opts,
                                eilc_results *res, eilc_error *err)
{
    const long N = cfg->N;
    double *r = eilc_alloc(2 * (size_t)N);
    if (!r)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the reference (N = %ld)", N);
    eilc_reference_fir_step(cfg->amplitude, cfg->fir_length, cfg->fir_passes, N, r, r + N);

    worker w;
    eilc_status st = worker_init(&w, cfg, r);
    if (st != EILC_OK) {
        eilc_free(r);
        return eilc_error_set(err, st, "out of memory for the workspace of N = %ld (%zu bytes)", N,
                              eilc_experiment_worker_bytes(cfg));
    }
    long total = (long)cfg->ncases * cfg->runs, done = 0;
    for (int c = 0; c < cfg->ncases && st == EILC_OK; c++) {
        for (long m = 0; m < cfg->runs; m++) {
            st = run_one(&w, &cfg->cases[c], cfg->cases[c].name, m, opts, res, c, err);
            if (st != EILC_OK)
                break;
            res->done[(size_t)c * (size_t)cfg->runs + (size_t)m] = 1;
            done++;
            if (opts && opts->progress)
                opts->progress(opts->progress_ctx, done, total);
        }
    }
    worker_free(&w);
    eilc_free(r);
    return st;
}

/* Cases x runs x iterations: the trial / linearise / update loop (experiment.h). */
#include "eilc/experiment.h"

#include <cblas.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "eilc/closedloop.h"
#include "eilc/ekf.h"
#include "eilc/ilc.h"
#include "eilc/lifted.h"
#include "eilc/linalg.h"
#include "eilc/lti_trial.h"
#include "eilc/joint.h"
#include "eilc/reference.h"
#include "eilc/riccati.h"
#include "eilc/rng.h"
#include "eilc/trial.h"

/* Everything one (case, run) needs, allocated once. */
typedef struct {
    const eilc_config *cfg;
    bool lti;   /* plant.type lti, else the flexible joint */
    long N;     /* samples */
    int nu, nz; /* ILC input and output dimensions */
    int nstate; /* state dimension of the lifted system */
    /* flexible joint */
    eilc_joint plant, model;
    eilc_trial_setup setup;
    eilc_ekf ekf; /* the EKF (joint) or the time-varying KF (lti, estimator kf) */
    eilc_trial tr;
    /* lti */
    eilc_lti_setup ls;
    eilc_lti_trial lt;
    eilc_ltv lsys;   /* the constant lifted system of the model */
    const double *r; /* reference, N nz (shared, read-only) */
    double *block;   /* u, u_next (N nu), e_est, we (N nz), U (N nz^2), closed-loop, work */
    double *u, *u_next, *e_est, *U, *we, *cl_store, *work;
    double *trace_z, *trace_zhat; /* the joint's z and z_hat for the traces (N each) */
    eilc_ilc_ws ilc; /* lifted cases only */
    eilc_riccati_ws ric;
    int factored_case; /* lti + lifted: the case whose H factor ilc holds, or -1 */
} worker;

static int any_solver(const eilc_config *cfg, eilc_solver s)
{
    for (int c = 0; c < cfg->ncases; c++)
        if (cfg->cases[c].solver == s)
            return 1;
    return 0;
}

/* Dimensions of the ILC problem: input nu, output nz, lifted-system states n. */
static void dimensions(const eilc_config *cfg, int *nu, int *nz, int *n)
{
    if (cfg->plant_type == EILC_PLANT_LTI) {
        *nu = cfg->lti_model.nu;
        *nz = cfg->lti_model.nz;
        *n = cfg->lti_model.nx;
    } else {
        *nu = *nz = 1;
        *n = 4;
    }
}

/* Doubles of the worker's block. */
static void block_sizes(const eilc_config *cfg, size_t sizes[9])
{
    int nu, nz, n;
    dimensions(cfg, &nu, &nz, &n);
    size_t N = (size_t)cfg->N, su = (size_t)nu, sz = (size_t)nz;
    eilc_ltv sys = {.N = cfg->N, .n = n, .nu = nu, .nz = nz};
    sizes[0] = N * su;
    sizes[1] = N * su;
    sizes[2] = N * sz;
    sizes[3] = N * sz * sz;
    sizes[4] = N * sz;
    sizes[5] = cfg->plant_type == EILC_PLANT_LTI ? 1 : eilc_closedloop4_size(cfg->N);
    sizes[6] = eilc_lifted_work_size(&sys) + 2 * (size_t)n;
    sizes[7] = sizes[8] = cfg->plant_type == EILC_PLANT_LTI ? 1 : N;
}

size_t eilc_experiment_worker_bytes(const eilc_config *cfg)
{
    int nu, nz, n;
    dimensions(cfg, &nu, &nz, &n);
    size_t N = (size_t)cfg->N, sizes[9], bytes = 0;
    block_sizes(cfg, sizes);
    for (int i = 0; i < 9; i++)
        bytes += sizeof(double) * sizes[i];
    if (cfg->plant_type == EILC_PLANT_LTI)
        bytes += sizeof(double) * N * (size_t)(cfg->lti.nx + n + 2 * nz + nz * nz);
    else
        bytes += sizeof(double) * N * 19;
    if (any_solver(cfg, EILC_SOLVER_LIFTED))
        bytes += eilc_ilc_ws_bytes(cfg->N * nu, cfg->N * nz, cfg->plant_type != EILC_PLANT_LTI);
    if (any_solver(cfg, EILC_SOLVER_RICCATI))
        bytes += sizeof(double) * N * (size_t)nu * (size_t)(n + 1);
    return bytes;
}

static void worker_free(worker *w)
{
    eilc_ekf_free(&w->ekf);
    eilc_trial_free(&w->tr);
    eilc_lti_setup_free(&w->ls);
    eilc_lti_trial_free(&w->lt);
    eilc_free(w->block);
    eilc_ilc_ws_free(&w->ilc);
    eilc_riccati_ws_free(&w->ric);
    memset(w, 0, sizeof *w);
}

/* The joint's trial setup and EKF, SPEC.md §1-§2. */
static eilc_status joint_init(worker *w, const eilc_config *cfg)
{
    eilc_joint_init(&w->plant, &cfg->joint, cfg->Ts);
    eilc_joint_init(&w->model, &cfg->model_joint, cfg->Ts);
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
        return EILC_ERR_NOMEM;
    w->ekf.Q[0] = cfg->est_Q;
    EILC_AT(w->ekf.R, 2, 0, 0) = cfg->est_R[0];
    EILC_AT(w->ekf.R, 2, 1, 1) = cfg->est_R[1];
    return eilc_trial_alloc(&w->tr, w->N);
}

/* The LTI plant's setup (noise factors, DARE), its Kalman filter and lifted system. */
static eilc_status lti_init(worker *w, const eilc_config *cfg, eilc_error *err)
{
    eilc_status st = eilc_lti_setup_init(&w->ls, cfg, err);
    if (st != EILC_OK)
        return st;
    const eilc_lti_matrices *m = &cfg->lti_model;
    if (cfg->estimator_type == EILC_ESTIMATOR_KF) {
        eilc_model model = eilc_lti_model(m);
        if (eilc_ekf_alloc(&w->ekf, &model) != EILC_OK)
            return EILC_ERR_NOMEM;
        memcpy(w->ekf.Q, cfg->lti_Q, sizeof(double) * (size_t)m->nw * (size_t)m->nw);
        memcpy(w->ekf.R, cfg->lti_R, sizeof(double) * (size_t)m->ny * (size_t)m->ny);
    }
    eilc_lti_lifted_system(m, w->N, &w->lsys);
    return eilc_lti_trial_alloc(&w->lt, w->N, &cfg->lti, m);
}

static eilc_status worker_init(worker *w, const eilc_config *cfg, const double *r, eilc_error *err)
{
    memset(w, 0, sizeof *w);
    w->cfg = cfg;
    w->N = cfg->N;
    w->r = r;
    w->lti = cfg->plant_type == EILC_PLANT_LTI;
    w->factored_case = -1;
    dimensions(cfg, &w->nu, &w->nz, &w->nstate);
    eilc_status st = w->lti ? lti_init(w, cfg, err) : joint_init(w, cfg);
    if (st != EILC_OK)
        goto fail;

    size_t sizes[9];
    block_sizes(cfg, sizes);
    double **const parts[] = {&w->u,        &w->u_next,  &w->e_est,   &w->U,         &w->we,
                              &w->cl_store, &w->work,    &w->trace_z, &w->trace_zhat};
    w->block = eilc_alloc_parts(9, sizes, parts);
    st = EILC_ERR_NOMEM;
    if (!w->block)
        goto fail;
    long n = w->N * w->nu, m = w->N * w->nz;
    /* the joint: (W^(1/2) T)' is square upper triangular, built in H's storage; an LTI plant's
     * T and W do not change between iterations (nor between runs): Mt kept, H factored once */
    if (any_solver(cfg, EILC_SOLVER_LIFTED)) {
        if (eilc_ilc_ws_alloc(&w->ilc, n, m, !w->lti) != EILC_OK)
            goto fail;
        w->ilc.reuse = w->lti;
    }
    if (any_solver(cfg, EILC_SOLVER_RICCATI) &&
        eilc_riccati_ws_alloc(&w->ric, w->N, w->nstate, w->nu, w->nz) != EILC_OK)
        goto fail;
    return EILC_OK;
fail:
    worker_free(w);
    return st;
}

/* The joint: what the ILC sees as the arm angle at t — the EKF's estimate, the true angle
 * (oracle), or the measured motor angle taken for it (motor_only). */
static double joint_seen(const worker *w, long t)
{
    switch (w->cfg->estimator_type) {
    case EILC_ESTIMATOR_ORACLE:
        return w->tr.x[4 * t];
    case EILC_ESTIMATOR_MOTOR_ONLY:
        return w->tr.y1[t];
    default:
        return w->tr.xhat[4 * t];
    }
}

/* The lifted system of the update: the joint's closed loop linearised along the trajectory the
 * ILC knows (the estimate; the true one for oracle and motor_only, with output qm for
 * motor_only), or the LTI model's constant system. */
static void lifted_system(worker *w, eilc_ltv *sys)
{
    if (w->lti) {
        *sys = w->lsys;
        return;
    }
    const eilc_estimator_type e = w->cfg->estimator_type;
    const bool truth = e == EILC_ESTIMATOR_ORACLE || e == EILC_ESTIMATOR_MOTOR_ONLY;
    eilc_closedloop4_along(&w->model, w->cfg->kp, w->N, truth ? w->tr.x : w->tr.xhat,
                           e == EILC_ESTIMATOR_MOTOR_ONLY ? 1 : 0, w->cl_store, sys);
}

/* we = U e_est: the weighted estimated error, block by block (U(t) upper triangular). */
static void weigh_error(worker *w)
{
    const int nz = w->nz;
    const size_t b = (size_t)nz * (size_t)nz;
    for (long t = 0; t < w->N; t++) {
        const double *Ut = w->U + (size_t)t * b, *et = w->e_est + (size_t)t * (size_t)nz;
        double *wt = w->we + (size_t)t * (size_t)nz;
        for (int i = 0; i < nz; i++) {
            double s = 0.0;
            for (int k = i; k < nz; k++)
                s += EILC_AT(Ut, nz, i, k) * et[k];
            wt[i] = s;
        }
    }
}

/* The case's input weight as an nu x nu matrix (Wu I for a scalar Wu). */
static void input_weight(const eilc_case *cs, int nu, double *Wu)
{
    if (cs->Wu_dim > 0) {
        memcpy(Wu, cs->Wu_mat, sizeof(double) * (size_t)nu * (size_t)nu);
        return;
    }
    memset(Wu, 0, sizeof(double) * (size_t)nu * (size_t)nu);
    for (int i = 0; i < nu; i++)
        EILC_AT(Wu, nu, i, i) = cs->Wu;
}

/* The columns of the traces file: `r,u,z,z_hat,var_z` for scalar u and z; numbered per
 * component (r1, r2, ..., var_z2) otherwise. */
void eilc_experiment_trace_columns(const eilc_config *cfg, char *buf, size_t cap)
{
    int nu, nz, n;
    dimensions(cfg, &nu, &nz, &n);
    if (nu == 1 && nz == 1) {
        snprintf(buf, cap, ",r,u,z,z_hat,var_z");
        return;
    }
    const char *names[] = {"r", "u", "z", "z_hat", "var_z"};
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < 5; k++)
        for (int i = 0; i < (k == 1 ? nu : nz) && o < cap; i++)
            o += (size_t)snprintf(buf + o, cap - o, ",%s%d", names[k], i + 1);
}

/* The traces of the trial just run (run 0): the record as the traces file shows it. */
static eilc_status report_trace(const worker *w, int c, long k, const eilc_experiment_opts *opts,
                                eilc_error *err)
{
    const long N = w->N;
    if (!w->lti) /* the joint: z = qa, what the ILC saw, P11(t|t) */
        for (long t = 0; t < N; t++) {
            w->trace_z[t] = w->tr.x[4 * t];
            w->trace_zhat[t] = joint_seen(w, t);
        }
    const bool var = !w->lti || w->cfg->estimator_type != EILC_ESTIMATOR_NONE;
    eilc_trace tr = {.N = N,
                     .nu = w->nu,
                     .nz = w->nz,
                     .r = w->r,
                     .u = w->u,
                     .z = w->lti ? w->lt.z : w->trace_z,
                     .zhat = w->lti ? w->lt.zhat : w->trace_zhat,
                     .Sigma = !var ? NULL : w->lti ? w->lt.Sigma : w->tr.P11};
    return opts->on_trace(opts->ctx, c, k, &tr, err);
}

/* One trial (on the noise stream g): the true error sum (t >= 1) and the estimated error e_est
 * (N nz) that the ILC sees. */
static eilc_status trial(worker *w, eilc_rng *g, double *sum_true, eilc_error *err)
{
    const long N = w->N;
    const int nz = w->nz;
    double s = 0.0;
    if (w->lti) {
        eilc_status st = eilc_lti_trial_run(&w->ls, &w->ekf, w->r, w->u, g, &w->lt, err);
        if (st != EILC_OK)
            return st;
        /* true error r - z (15), estimated r - z_hat (14); sums over t = 1..N-1 */
        for (size_t i = 0; i < (size_t)N * (size_t)nz; i++) {
            w->e_est[i] = w->r[i] - w->lt.zhat[i];
            if (i >= (size_t)nz) {
                double e = w->r[i] - w->lt.z[i];
                s += e * e;
            }
        }
    } else {
        eilc_status st = eilc_trial_run(&w->setup, &w->ekf, w->r, w->u, g, &w->tr, err);
        if (st != EILC_OK)
            return st;
        for (long t = 1; t < N; t++) {
            double e = w->r[t] - w->tr.x[4 * t];
            s += e * e;
        }
        for (long t = 0; t < N; t++)
            w->e_est[t] = w->r[t] - joint_seen(w, t);
    }
    *sum_true = s;
    return EILC_OK;
}

/* The weight factors U(t) of (20)/(22) for case cs after the trial just run. */
static eilc_status weights(worker *w, const eilc_case *cs, eilc_error *err)
{
    const int nz = w->nz;
    double We[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX];
    const double *Wep = NULL;
    if (cs->We_dim > 0) {
        Wep = cs->We_mat;
    } else if (cs->We != 1.0) {
        memset(We, 0, sizeof We);
        for (int i = 0; i < nz; i++)
            EILC_AT(We, nz, i, i) = cs->We;
        Wep = We;
    }
    const double *Sigma = w->lti ? w->lt.Sigma : w->tr.P11;
    long bad = 0;
    eilc_status st =
        eilc_ilc_weight_factors(cs->weighting, cs->scale_weights, w->N, nz, Sigma, Wep, w->U, &bad);
    if (st == EILC_STATUS_NOT_PD && cs->weighting == EILC_WEIGHTING_IDENTITY)
        return eilc_error_set(err, st, "the error weight We is not positive definite");
    if (st != EILC_OK)
        return eilc_error_set(err, st,
                              "t = %ld: the estimator's covariance of z, %s, is not positive "
                              "definite, so the weights Sigma_e^-1 are undefined",
                              bad, w->lti ? "Sigma_e = Cz P(t|t) Cz'" : "P11(t|t)");
    return EILC_OK;
}

/* u_{k+1} from u_k, e_est and the weights, with the case's solver (SPEC.md §3). */
static eilc_status update(worker *w, const eilc_case *cs, int c, eilc_error *err)
{
    const long N = w->N;
    const int nu = w->nu;
    double Wu[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX];
    input_weight(cs, nu, Wu);
    eilc_ltv sys;
    lifted_system(w, &sys);
    if (cs->solver == EILC_SOLVER_RICCATI)
        return eilc_riccati_update(&w->ric, &sys, w->U, w->e_est, w->u, Wu, cs->lambda, w->u_next,
                                   err);

    /* lifted: Mt = (U T)', we = U e */
    weigh_error(w);
    if (!w->ilc.reuse || w->factored_case != c) {
        w->ilc.factored = false;
        eilc_lifted_build_transposed(&sys, w->U, w->ilc.Mt, (size_t)(N * nu), w->work);
        w->factored_case = w->ilc.reuse ? c : -1;
    }
    return eilc_ilc_update_lifted(&w->ilc, w->we, w->u, nu, Wu, cs->lambda, w->u_next, err);
}

/* One Monte Carlo run of one case: K + 1 trials and K updates. */
static eilc_status run_one(worker *w, int c, long m, const eilc_experiment_opts *traces,
                           volatile sig_atomic_t *stop, eilc_results *res, eilc_error *err)
{
    const eilc_config *cfg = w->cfg;
    const eilc_case *cs = &cfg->cases[c];
    const long N = w->N, K = cfg->iterations;
    double sum0 = 0.0;
    memset(w->u, 0, sizeof(double) * (size_t)N * (size_t)w->nu);

    for (long k = 0; k <= K; k++) {
        if (stop && *stop)
            return EILC_STATUS_INTERRUPTED;
        eilc_rng g;
        eilc_rng_stream(&g, cfg->seed, (uint64_t)m, (uint64_t)k);
        double sum_true;
        eilc_status st = trial(w, &g, &sum_true, err);
        if (st != EILC_OK)
            return eilc_error_prefix(err, "case '%s', run %ld, iteration %ld, ", cs->name, m, k);

        /* rho (38), rmse = sqrt(mean over t = 1..N-1 of |e(t)|^2) */
        double sum_est = 0.0;
        for (size_t i = (size_t)w->nz; i < (size_t)N * (size_t)w->nz; i++)
            sum_est += w->e_est[i] * w->e_est[i];
        if (k == 0)
            sum0 = sum_true;
        size_t idx = eilc_results_index(res, c, m, k);
        res->rho[idx] = k == 0 ? 100.0 : 100.0 * sqrt(sum_true) / sqrt(sum0);
        res->rmse[idx] = sqrt(sum_true / (double)(N - 1));
        res->rmse_est[idx] = sqrt(sum_est / (double)(N - 1));
        if (traces && (st = report_trace(w, c, k, traces, err)) != EILC_OK)
            return st;
        if (k == K)
            break;

        st = weights(w, cs, err);
        if (st == EILC_OK)
            st = update(w, cs, c, err);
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
    const eilc_config *cfg = sh->cfg;
    eilc_results *res = sh->res;
    volatile sig_atomic_t *stop = sh->opts ? sh->opts->stop : NULL;
    worker w;
    eilc_error_clear(&arg->err);
    arg->status = worker_init(&w, cfg, sh->r, &arg->err);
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
    for (;;) {
        pthread_mutex_lock(&sh->lock);
        long j = sh->failed || (stop && *stop) || sh->next >= sh->njobs ? -1 : sh->jobs[sh->next++];
        pthread_mutex_unlock(&sh->lock);
        if (j < 0)
            break;
        int c = (int)(j / res->runs);
        long m = res->run0 + j % res->runs;
        eilc_error_clear(&arg->err);
        const eilc_experiment_opts *traces = m == 0 && sh->want_traces ? sh->opts : NULL;
        eilc_status st = run_one(&w, c, m, traces, stop, res, &arg->err);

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
            eilc_error_set(sh->err, st, "%s", eilc_error_text(&arg->err));
        }
        pthread_mutex_unlock(&sh->lock);
    }
    worker_free(&w);
    return NULL;
}

/* The reference, N x nz (r(t)_i at t nz + i): from the file, or the FIR-filtered step of SPEC.md
 * §1 per component (amplitude per component when a list is given). r holds (nz + 2) N doubles:
 * the tail is work. */
static void build_reference(const eilc_config *cfg, int nz, double *r)
{
    const long N = cfg->N;
    const size_t sN = (size_t)N, snz = (size_t)nz;
    if (cfg->reference_data) {
        memcpy(r, cfg->reference_data, sizeof(double) * sN * snz);
        return;
    }
    double *one = r + sN * snz, *work = one + sN;
    if (nz == 1) {
        eilc_reference_fir_step(cfg->namplitudes > 0 ? cfg->amplitudes[0] : cfg->amplitude,
                                cfg->fir_length, cfg->fir_passes, N, r, one);
        return;
    }
    for (int i = 0; i < nz; i++) {
        double a = cfg->namplitudes > i ? cfg->amplitudes[i] : cfg->amplitude;
        eilc_reference_fir_step(a, cfg->fir_length, cfg->fir_passes, N, one, work);
        for (long t = 0; t < N; t++)
            r[(size_t)t * snz + (size_t)i] = one[t];
    }
}

struct eilc_prepared {
    const eilc_config *cfg;
};

eilc_status eilc_experiment_prepare(const eilc_config *cfg, eilc_prepared **out, eilc_error *err)
{
    *out = calloc(1, sizeof **out);
    if (!*out)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    (*out)->cfg = cfg;
    return EILC_OK;
}

void eilc_experiment_prepared_free(eilc_prepared *p)
{
    free(p);
}

const eilc_config *eilc_prepared_config(const eilc_prepared *p)
{
    return p->cfg;
}

eilc_status eilc_experiment_run(const eilc_prepared *p, const eilc_experiment_opts *opts,
                                eilc_results *res, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    const long N = cfg->N;
    shared_state sh = {.cfg = cfg, .opts = opts, .res = res, .status = EILC_OK, .err = err};
    int want_traj = opts && opts->on_trace && res->run0 == 0 && res->runs > 0;
    sh.want_traces = want_traj;
    long nruns = (long)res->ncases * res->runs;
    int nu_, nz, n_;
    dimensions(cfg, &nu_, &nz, &n_);
    sh.r = eilc_alloc((size_t)(nz + 2) * (size_t)N);
    sh.jobs = malloc(sizeof(long) * (size_t)(nruns > 0 ? nruns : 1));
    if (!sh.r || !sh.jobs) {
        eilc_free(sh.r);
        free(sh.jobs);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld, %ld runs)", N, nruns);
    }
    build_reference(cfg, nz, sh.r);
    eilc_status st = EILC_OK;

    /* jobs run by run, all cases of a run together: an interrupted batch holds the first runs
     * of every case. An LTI plant's lifted cases keep the factor of H from run to run of the
     * same case (T and W are constant), so there the jobs go case by case: each worker factors
     * once per case. Run 0 is recomputed when its trajectories are wanted. */
    bool case_major = cfg->plant_type == EILC_PLANT_LTI && any_solver(cfg, EILC_SOLVER_LIFTED);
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

    for (int i = 0; args && i < jobs; i++)
        eilc_error_free(&args[i].err);
    free(args);
    free(threads);
    free(sh.jobs);
    eilc_free(sh.r);
    return st;
}

/* ------------------------------------------------------------------------------------------ */
/* eilc analyze                                                                                */

/* Silence the plant's noise (the filter keeps its Q and R): a noise-free prediction. */
static void worker_silence(worker *w)
{
    if (w->lti) {
        memset(w->ls.Lw, 0, sizeof(double) * (size_t)w->cfg->lti.nw * (size_t)w->cfg->lti.nw);
        memset(w->ls.Lv, 0, sizeof(double) * (size_t)w->ls.nv * (size_t)w->ls.nv);
    } else {
        w->setup.w_sd = 0.0;
        w->setup.v_sd[0] = w->setup.v_sd[1] = 0.0;
    }
}

eilc_status eilc_experiment_analyze(const eilc_prepared *p, int c, eilc_analysis *out,
                                    eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    memset(out, 0, sizeof *out);
    const eilc_case *cs = &cfg->cases[c];
    const long N = cfg->N;
    int nu, nz, n;
    dimensions(cfg, &nu, &nz, &n);
    double *r = eilc_alloc((size_t)(nz + 2) * (size_t)N);
    if (!r)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
    build_reference(cfg, nz, r);
    eilc_config one = *cfg; /* this case with the lifted solver: the worker allocates H */
    eilc_case k = *cs;
    k.solver = EILC_SOLVER_LIFTED;
    one.cases = &k;
    one.ncases = 1;
    worker w;
    eilc_status st = worker_init(&w, &one, r, err);
    if (st != EILC_OK) {
        eilc_free(r);
        return st == EILC_ERR_NOMEM
                   ? eilc_error_set(err, st, "out of memory for the lifted matrices of N = %ld", N)
                   : st;
    }
    worker_silence(&w);
    const size_t sn = (size_t)N * (size_t)nu, sm = (size_t)N * (size_t)nz;
    double *e0 = eilc_alloc(sm), *ev = eilc_alloc(sn), *uinf = eilc_alloc(sn), *Tu = eilc_alloc(sm);
    if (!e0 || !ev || !uinf || !Tu) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
        goto done;
    }

    /* trial 0 (u = 0) without noise: the true error e_0 = r - z, and what the ILC sees */
    eilc_rng g;
    eilc_rng_stream(&g, cfg->seed, 0, 0);
    double sum0;
    st = trial(&w, &g, &sum0, err);
    if (st == EILC_OK)
        st = weights(&w, &k, err);
    if (st != EILC_OK) {
        eilc_error_prefix(err, "case '%s', noise-free trial 0: ", cs->name);
        goto done;
    }
    for (long t = 0; t < N; t++)
        for (int i = 0; i < nz; i++) {
            size_t j = (size_t)t * (size_t)nz + (size_t)i;
            e0[j] = r[j] - (w.lti ? w.lt.z[j] : w.tr.x[4 * t]);
        }
    out->rms_e0 = sqrt(sum0 / (double)(N - 1));

    /* the lifted system along the trial, Mt = (U T)', G = T'WT + Wu (upper triangle) */
    eilc_ltv sys;
    lifted_system(&w, &sys);
    double *Mt = w.ilc.triangular ? eilc_alloc(sn * sm) : w.ilc.Mt, *G = w.ilc.H;
    if (!Mt) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
        goto done;
    }
    eilc_lifted_build_transposed(&sys, w.U, Mt, sn, w.work);
    cblas_dsyrk(CblasColMajor, CblasUpper, CblasNoTrans, (int)sn, (int)sm, 1.0, Mt, (int)sn, 0.0, G,
                (int)sn);
    weigh_error(&w); /* U e_est: T'W e from what the ILC sees */
    cblas_dgemv(CblasColMajor, CblasNoTrans, (int)sn, (int)sm, 1.0, Mt, (int)sn, w.we, 1, 0.0, uinf,
                1);
    if (Mt != w.ilc.Mt)
        eilc_free(Mt);
    for (size_t j = 0; j < sn; j++) /* lower triangle, for dsyev */
        for (size_t i = j + 1; i < sn; i++)
            G[j * sn + i] = G[i * sn + j];

    /* sigma_max(lambda H^-1) = lambda / lambda_min(H), lambda_min(H) = lambda_min(T'WT + Wu) +
     * lambda (eq. (10), Theorem 4) */
    double Wu[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX];
    input_weight(&k, nu, Wu);
    for (size_t b = 0; b < sn; b += (size_t)nu)
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++)
                G[(b + (size_t)j) * sn + b + (size_t)i] += EILC_AT(Wu, nu, i, j);
    double *Gc = eilc_alloc(sn * sn);
    if (!Gc) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
        goto done;
    }
    memcpy(Gc, G, sizeof(double) * sn * sn);
    st = eilc_sym_eigenvalues((int)sn, Gc, ev); /* of T'WT + Wu */
    if (st != EILC_OK) {
        eilc_free(Gc);
        eilc_error_set(err, st, "case '%s': dsyev did not converge on H", cs->name);
        goto done;
    }
    double lmin = ev[0] > 0.0 ? ev[0] : 0.0;
    out->lambda_min = lmin;
    out->sigma_max = k.lambda > 0.0 ? k.lambda / (lmin + k.lambda) : 0.0;

    /* the fixed point of (9)/(27): (T'WT + Wu) u_inf = T'W e_0, e_inf = e_0 - T u_inf */
    int pivot;
    out->has_fixed_point = lmin > 1e-12 * (ev[sn - 1] > 0.0 ? ev[sn - 1] : 1.0);
    if (out->has_fixed_point) {
        memcpy(Gc, G, sizeof(double) * sn * sn);
        if (eilc_dpotrf('U', (int)sn, Gc, (int)sn, &pivot) == EILC_OK &&
            eilc_dpotrs('U', (int)sn, 1, Gc, (int)sn, uinf, (int)sn) == EILC_OK) {
            eilc_ltv_simulate(&sys, uinf, Tu, w.work);
            double s = 0.0;
            for (size_t i = (size_t)nz; i < sm; i++) {
                double e = e0[i] - Tu[i];
                s += e * e;
            }
            out->rms_einf = sqrt(s / (double)(N - 1));
            out->rho_inf = sum0 > 0.0 ? 100.0 * sqrt(s) / sqrt(sum0) : 0.0;
        } else {
            out->has_fixed_point = 0;
        }
    }
    eilc_free(Gc);
done:
    eilc_free(e0);
    eilc_free(ev);
    eilc_free(uinf);
    eilc_free(Tu);
    worker_free(&w);
    eilc_free(r);
    return st;
}

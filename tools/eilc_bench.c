/* eilc_bench: time the pieces of one ILC iteration on the flexible joint, per trial length N.
 *
 *   eilc_bench [N ...]            default N = 250 500 1000 2000 4000
 *
 * For each N, on a trial of the default experiment (docs/definition.md §1, with noise):
 *   trial      one trial: plant + P controller + EKF (§2), through the plant interface
 *   linearise  the 4-state closed loop along the trial and the weights (§3)
 *   T          (W^(1/2) T)' by impulse propagation
 *   H          T'WT in place (dlauum) + Wu + lambda I
 *   solve      right-hand side (two dtrmv), dpotrf, dpotrs
 *   lifted     linearise + T + H + solve: one lifted update
 *   riccati    linearise + the Riccati recursion and forward pass: one Riccati update
 *   check      the optimality check every update passes (4 sampled components, simulated)
 *   syrk, potrf, gemm   plain N x N dsyrk, dpotrf and dgemm on random data, for comparison
 * Prints one CSV row per N (seconds; GFlop/s of the lifted path and of dgemm) to stdout.
 *
 *   eilc_bench --reference N L   the reference of docs/definition.md §1 (4 moving averages of
 *                                length L over N samples): seconds, one line
 *
 *   eilc_bench --laws [N ...]    one update of each learning law (ilc/law.h) on the joint's
 *                                linearised trial, default N = 250 500 1000 2000: norm_optimal
 *                                (lifted, riccati), gradient (T'W e by the dense (U T)' and by the
 *                                adjoint recursion), pd, the Q filter; seconds, one CSV row per N
 *
 * OPENBLAS_NUM_THREADS decides the BLAS threads. A benchmark, not a test. */

#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "plants/joint/closedloop.h"
#include "config/config.h"
#include "ilc/ilc.h"
#include "ilc/law.h"
#include "ilc/qfilter.h"
#include "plants/joint/joint.h"
#include "plants/joint/joint_settings.h"
#include "ilc/lifted.h"
#include "math/linalg.h"
#include "plants/plant.h"
#include "experiment/experiment.h"
#include "experiment/reference.h"
#include "experiment/worker.h"
#include "ilc/riccati.h"
#include "base/rng.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Everything one N needs. */
typedef struct {
    long N;
    eilc_config cfg;
    eilc_prepared *prep; /* the experiment prepared: its plant and estimator */
    worker w;            /* one worker: its trial and record */
    eilc_joint joint;
    eilc_trial_record tr;
    double *r, *u, *un, *wsqrt, *e, *we, *cl, *work;
    eilc_ltv sys;
    eilc_ilc_ws ilc;
    eilc_riccati_ws ric;
} bench;

/* The default experiment (docs/definition.md §1: the configuration's defaults) at length N. */
static int bench_init(bench *b, long N)
{
    memset(b, 0, sizeof *b);
    b->N = N;
    if (eilc_config_defaults(&b->cfg) != EILC_OK)
        return 0;
    b->cfg.N = N;
    eilc_joint_init(&b->joint, &((const eilc_joint_settings *)b->cfg.plant)->model, b->cfg.Ts);
    if (eilc_experiment_prepare(&b->cfg, &b->prep, NULL) != EILC_OK ||
        worker_init(&b->w, b->prep, 0u) != EILC_OK)
        return 0;
    size_t n = (size_t)N;
    b->r = eilc_alloc(n);
    b->u = eilc_alloc(n);
    b->un = eilc_alloc(n);
    b->wsqrt = eilc_alloc(n);
    b->e = eilc_alloc(n);
    b->we = eilc_alloc(n);
    b->cl = eilc_alloc(eilc_closedloop4_size(N));
    b->work = eilc_alloc(8 * n + 8);
    if (!b->r || !b->u || !b->un || !b->wsqrt || !b->e || !b->we || !b->cl || !b->work)
        return 0;
    eilc_reference_fir_step(0.25, 100, 4, N, b->r, b->un);
    if (eilc_ilc_ws_alloc(&b->ilc, N, N, true) != EILC_OK ||
        eilc_riccati_ws_alloc(&b->ric, N, 4, 1, 1) != EILC_OK)
        return 0;
    return 1;
}

static void bench_free(bench *b)
{
    if (b->w.p)
        worker_free(&b->w);
    eilc_experiment_prepared_free(b->prep);
    eilc_config_free(&b->cfg);
    double *p[] = {b->r, b->u, b->un, b->wsqrt, b->e, b->we, b->cl, b->work};
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        eilc_free(p[i]);
    eilc_ilc_ws_free(&b->ilc);
    eilc_riccati_ws_free(&b->ric);
}

static void run_trial(bench *b)
{
    eilc_rng g, ge;
    eilc_rng_stream(&g, 1, 0, 0);
    eilc_rng_stream_tagged(&ge, 1, 0, 0, EILC_STREAM_ESTIMATOR);
    double sum_true, sum_est;
    memcpy(b->w.u, b->u, sizeof(double) * (size_t)b->N);
    if (worker_trial(&b->w, &g, &ge, &sum_true, &sum_est, NULL) != EILC_OK) {
        fprintf(stderr, "eilc_bench: the trial failed\n");
        exit(1);
    }
    b->tr = b->w.rec;
}

static void linearise(bench *b)
{
    eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, b->N, b->tr.Sigma, b->wsqrt);
    for (long t = 0; t < b->N; t++) {
        b->e[t] = b->r[t] - b->tr.xhat[4 * t];
        b->we[t] = b->wsqrt[t] * b->e[t];
    }
    eilc_closedloop4(&b->joint, 1.0, b->N, b->tr.xhat, 0, b->cl, &b->sys);
}

static void build_T(bench *b)
{
    eilc_lifted_build_transposed(&b->sys, b->wsqrt, b->ilc.Mt, (size_t)b->N, b->work);
}

static void lifted_update(bench *b)
{
    const double Wu = 0.1;
    if (eilc_ilc_update_lifted(&b->ilc, b->we, b->u, 1, &Wu, 1.0, b->un, NULL) != EILC_OK) {
        fprintf(stderr, "eilc_bench: the lifted update failed\n");
        exit(1);
    }
}

static void riccati_update(bench *b)
{
    const double Wu = 0.1;
    if (eilc_riccati_update(&b->ric, &b->sys, b->wsqrt, b->e, b->u, &Wu, 1.0, b->un, NULL) !=
        EILC_OK) {
        fprintf(stderr, "eilc_bench: the Riccati update failed\n");
        exit(1);
    }
}

/* Repeat f until at least min_s seconds and 3 repetitions; return the best time of one call.
 * prep (may be NULL) runs before each call, untimed. */
static double best_time(void (*f)(bench *), void (*prep)(bench *), bench *b, double min_s)
{
    double best = INFINITY, total = 0;
    int reps = 0;
    while (reps < 3 || total < min_s) {
        if (prep)
            prep(b);
        double t0 = now();
        f(b);
        double dt = now() - t0;
        total += dt;
        best = fmin(best, dt);
        if (++reps >= 1000)
            break;
    }
    return best;
}

/* The lifted update split: H formation (dlauum + diagonal) and solve (rhs, dpotrf, dpotrs) are
 * timed on fresh copies of Mt. */
static double *mt_copy;
static void save_mt(bench *b)
{
    memcpy(mt_copy, b->ilc.Mt, sizeof(double) * (size_t)b->N * (size_t)b->N);
}
static void restore_mt(bench *b)
{
    memcpy(b->ilc.Mt, mt_copy, sizeof(double) * (size_t)b->N * (size_t)b->N);
}
static void form_H(bench *b)
{
    int n = (int)b->N;
    eilc_dlauum('U', n, b->ilc.H, n);
    for (int i = 0; i < n; i++)
        EILC_AT(b->ilc.H, n, i, i) += 1.1;
}
static void restore_H(bench *b)
{
    restore_mt(b);
    form_H(b);
}
static void solve_H(bench *b)
{
    int n = (int)b->N;
    double *v = b->ilc.v, *w = b->ilc.w;
    memcpy(v, b->u, sizeof(double) * (size_t)n);
    cblas_dtrmv(CblasColMajor, CblasUpper, CblasTrans, CblasNonUnit, n, mt_copy, n, v, 1);
    memcpy(w, v, sizeof(double) * (size_t)n);
    cblas_dtrmv(CblasColMajor, CblasUpper, CblasNoTrans, CblasNonUnit, n, mt_copy, n, w, 1);
    eilc_dpotrf('U', n, b->ilc.H, n, NULL);
    memcpy(b->un, w, sizeof(double) * (size_t)n);
    eilc_dpotrs('U', n, 1, b->ilc.H, n, b->un, n);
}
static void full_lifted(bench *b)
{
    linearise(b);
    build_T(b);
    lifted_update(b);
}
static void full_riccati(bench *b)
{
    linearise(b);
    riccati_update(b);
}
static double *check_work;
static void check_solution(bench *b)
{
    const double Wu = 0.1;
    long at;
    if (!(eilc_ilc_check_optimality(&b->sys, b->wsqrt, b->e, b->u, b->un, &Wu, 1.0, 4, &at,
                                    check_work) <= EILC_OPTIMALITY_RATIO_MAX)) {
        fprintf(stderr, "eilc_bench: the Riccati update failed its check\n");
        exit(1);
    }
}

/* --reference N L: the time of the reference filter, once warmed up. */
static int bench_reference(long N, long L)
{
    double *r = eilc_alloc((size_t)N), *w = eilc_alloc((size_t)N);
    if (!r || !w)
        return 1;
    eilc_reference_fir_step(0.25, L, 4, N, r, w);
    double t0 = now();
    eilc_reference_fir_step(0.25, L, 4, N, r, w);
    printf("reference N = %ld, L = %ld, 4 passes: %.6g s\n", N, L, now() - t0);
    eilc_free(r);
    eilc_free(w);
    return 0;
}

/* Plain BLAS/LAPACK on random data of the same size. */
static double *ra, *rb, *rc;
static long rn;
static void do_gemm(bench *b)
{
    (void)b;
    int n = (int)rn;
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, n, n, 1.0, ra, n, rb, n, 0.0, rc, n);
}
static void do_syrk(bench *b)
{
    (void)b;
    int n = (int)rn;
    cblas_dsyrk(CblasColMajor, CblasUpper, CblasTrans, n, n, 1.0, ra, n, 0.0, rc, n);
}
static void prep_spd(bench *b)
{
    (void)b;
    memcpy(rc, rb, sizeof(double) * (size_t)rn * (size_t)rn);
}
static void do_potrf(bench *b)
{
    (void)b;
    eilc_dpotrf('U', (int)rn, rc, (int)rn, NULL);
}

/* The learning laws (--laws): one update of each, through eilc_law_update, on the trial's
 * linearisation; T and W change every trial (the joint), so nothing is kept between updates. */
static eilc_law_settings law_s;
static double law_wu[1];
static void *law_ws[EILC_LAW_COUNT];
static void law_update(bench *b)
{
    eilc_law_problem p = {.sys = &b->sys, .U = b->wsqrt, .e = b->e, .u = b->u,
                          .Ts = b->cfg.Ts, .tag = 0, .constant = false};
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_law_update(law_ws[law_s.type], &law_s, &p, b->un, &err) != EILC_OK) {
        fprintf(stderr, "eilc_bench: the %s update failed: %s\n", eilc_law_name(law_s.type),
                eilc_error_text(&err));
        exit(1);
    }
    eilc_error_free(&err);
}
static void law_qfilter(bench *b)
{
    eilc_qfilter_apply(eilc_qfilter_pole(5.0, b->cfg.Ts), b->N, 1, b->un);
}

static int bench_laws(const long *sizes, int nsizes)
{
    printf("N,norm_optimal_lifted_s,norm_optimal_riccati_s,gradient_lifted_s,gradient_adjoint_s,"
           "pd_s,qfilter_s\n");
    for (int k = 0; k < nsizes; k++) {
        const long N = sizes[k];
        bench b;
        if (!bench_init(&b, N)) {
            fprintf(stderr, "eilc_bench: out of memory at N = %ld\n", N);
            return 1;
        }
        run_trial(&b);
        linearise(&b);
        const eilc_law_dims d = {.N = N, .n = 4, .nu = 1, .nz = 1, .lifted = true, .riccati = true};
        for (int t = 0; t < EILC_LAW_COUNT; t++)
            if (eilc_law_ops_of((eilc_law_type)t)->create(&d, &law_ws[t]) != EILC_OK) {
                fprintf(stderr, "eilc_bench: out of memory at N = %ld\n", N);
                return 1;
            }
        const double min_s = N >= 2000 ? 1.0 : 0.3;
        double t[6];
        eilc_law_defaults(&law_s, 1, law_wu);
        t[0] = best_time(law_update, NULL, &b, min_s);
        law_s.solver = EILC_SOLVER_RICCATI;
        t[1] = best_time(law_update, NULL, &b, min_s);
        law_s.type = EILC_LAW_GRADIENT;
        law_s.gradient.beta = eilc_law_gain_scalar(0.1);
        law_s.solver = EILC_SOLVER_LIFTED;
        t[2] = best_time(law_update, NULL, &b, min_s);
        law_s.solver = EILC_SOLVER_RICCATI;
        t[3] = best_time(law_update, NULL, &b, min_s);
        law_s.type = EILC_LAW_PD;
        law_s.pd.kp = eilc_law_gain_scalar(0.5);
        t[4] = best_time(law_update, NULL, &b, min_s);
        t[5] = best_time(law_qfilter, NULL, &b, min_s);
        printf("%ld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", N, t[0], t[1], t[2], t[3], t[4], t[5]);
        fflush(stdout);
        for (int i = 0; i < EILC_LAW_COUNT; i++)
            eilc_law_ops_of((eilc_law_type)i)->destroy(law_ws[i]);
        bench_free(&b);
    }
    return 0;
}

int main(int argc, char **argv)
{
    long sizes[16] = {250, 500, 1000, 2000, 4000};
    int nsizes = 5;
    if (argc == 4 && !strcmp(argv[1], "--reference"))
        return bench_reference(strtol(argv[2], NULL, 10), strtol(argv[3], NULL, 10));
    if (argc >= 2 && !strcmp(argv[1], "--laws")) {
        long lsizes[16] = {250, 500, 1000, 2000};
        int nl = 4;
        if (argc > 2) {
            nl = 0;
            for (int i = 2; i < argc && nl < 16; i++)
                lsizes[nl++] = strtol(argv[i], NULL, 10);
        }
        return bench_laws(lsizes, nl);
    }
    if (argc > 1) {
        nsizes = 0;
        for (int i = 1; i < argc && nsizes < 16; i++)
            sizes[nsizes++] = strtol(argv[i], NULL, 10);
    }
    printf("N,trial_s,linearise_s,T_s,H_s,solve_s,lifted_s,riccati_s,check_s,syrk_s,potrf_s,"
           "gemm_s,lifted_gflops,gemm_gflops\n");
    for (int k = 0; k < nsizes; k++) {
        long N = sizes[k];
        bench b;
        if (!bench_init(&b, N)) {
            fprintf(stderr, "eilc_bench: out of memory at N = %ld\n", N);
            return 1;
        }
        size_t nn = (size_t)N * (size_t)N;
        mt_copy = eilc_alloc(nn);
        ra = eilc_alloc(nn);
        rb = eilc_alloc(nn);
        rc = eilc_alloc(nn);
        rn = N;
        uint64_t s = 1;
        for (size_t i = 0; i < nn; i++) {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            ra[i] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
        }
        cblas_dsyrk(CblasColMajor, CblasUpper, CblasTrans, (int)N, (int)N, 1.0, ra, (int)N, 0.0, rb,
                    (int)N);
        for (long i = 0; i < N; i++)
            rb[(size_t)i * (size_t)N + (size_t)i] += (double)N;

        double min_s = N >= 2000 ? 1.0 : 0.3;
        run_trial(&b);
        double t_trial = best_time(run_trial, NULL, &b, min_s);
        double t_lin = best_time(linearise, NULL, &b, min_s);
        double t_T = best_time(build_T, NULL, &b, min_s);
        save_mt(&b);
        double t_H = best_time(form_H, restore_mt, &b, min_s);
        double t_solve = best_time(solve_H, restore_H, &b, min_s);
        double t_lifted = best_time(full_lifted, NULL, &b, min_s);
        double t_ric = best_time(full_riccati, NULL, &b, min_s);
        check_work = eilc_alloc(eilc_ilc_check_work_size(&b.sys));
        double t_check = best_time(check_solution, NULL, &b, min_s);
        eilc_free(check_work);
        double t_syrk = best_time(do_syrk, NULL, &b, min_s);
        double t_potrf = best_time(do_potrf, prep_spd, &b, min_s);
        double t_gemm = best_time(do_gemm, NULL, &b, min_s);
        /* flops of the lifted update: dlauum N^3/3 + dpotrf N^3/3 + 2 trmv + potrs (2 N^2 each) */
        double n3 = (double)N * (double)N * (double)N;
        double lifted_flops = 2.0 * n3 / 3.0 + 6.0 * (double)N * (double)N;
        printf("%ld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g\n", N,
               t_trial, t_lin, t_T, t_H, t_solve, t_lifted, t_ric, t_check, t_syrk, t_potrf, t_gemm,
               lifted_flops / t_lifted * 1e-9, 2.0 * n3 / t_gemm * 1e-9);
        fflush(stdout);
        eilc_free(mt_copy);
        eilc_free(ra);
        eilc_free(rb);
        eilc_free(rc);
        bench_free(&b);
    }
    return 0;
}

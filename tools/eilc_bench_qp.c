/* eilc_bench_qp: the constrained ILC update (issue 20; src/ilc/qp_riccati.c) against the
 * unconstrained Riccati update, per trial length N, on the flexible joint.
 *
 *   eilc_bench_qp [N ...]              default N = 250 1000 4000 10000 100000
 *   eilc_bench_qp --dump FILE N        write the problem with all bounds at N (and the Riccati
 *                                      answer) for tools/bench_qp.py (OSQP on the same QP)
 *
 * For each N, the default experiment (docs/definition.md §1, with noise) after one update: trial 0 with
 * u = 0, u_1 the unconstrained update, trial 1 with u_1, the 4-state loop linearised along it;
 * the bounds are taken from the unconstrained update u_2 so that it breaks each of them: u in
 * its range pulled in by 20 % from either end, du_max at 60 % of its largest rate, z_max 2 % of
 * the output's range below its peak. Times are the best of repeated calls (at least 0.3 s and 3
 * calls): the unconstrained update (riccati.h), the constrained one with each bound alone and
 * all together (qp_riccati.h), and the dense solver (qp_lifted.h) at N <= 1000 for scale.
 * Prints one CSV row per N to stdout. OPENBLAS_NUM_THREADS decides the BLAS threads. A
 * benchmark, not a test. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "config/config.h"
#include "experiment/reference.h"
#include "fixture_trial.h"
#include "ilc/ilc.h"
#include "ilc/qp.h"
#include "ilc/qp_lifted.h"
#include "ilc/qp_riccati.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "plants/joint/closedloop.h"
#include "plants/joint/joint.h"
#include "plants/joint/joint_settings.h"
#include "plants/plant.h"
#include "base/rng.h"
#include "qp_problem_io.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what, const eilc_error *err)
{
    fprintf(stderr, "eilc_bench_qp: %s%s%s\n", what, err ? ": " : "", err ? eilc_error_text(err) : "");
    exit(1);
}

typedef struct {
    long N;
    eilc_config cfg;
    trial_fixture ft; /* the joint and its EKF as the experiment prepares them */
    eilc_joint joint;
    double *r, *u, *u2, *un, *U, *e, *zhat, *cl;
    eilc_ltv sys;
    eilc_riccati_ws ric;
    eilc_qp_riccati_ws qp;
    eilc_qp_problem prob;
    eilc_qp_settings set;
    double Wu, u_min, u_max, du_max, z_max;
} bench;

static void trial(bench *b, uint64_t k)
{
    eilc_error err = EILC_ERROR_INIT;
    if (ft_run(&b->ft, b->r, b->u, 0, k, &err) != EILC_OK)
        die("the trial failed", &err);
    const eilc_trial_record *tr = &b->ft.rec;
    eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, b->N, tr->Sigma, b->U);
    for (long t = 0; t < b->N; t++) {
        b->zhat[t] = tr->xhat[4 * t];
        b->e[t] = b->r[t] - b->zhat[t];
    }
    eilc_closedloop4(&b->joint, 1.0, b->N, tr->xhat, 0, b->cl, &b->sys);
}

static void unconstrained(bench *b)
{
    if (eilc_riccati_update(&b->ric, &b->sys, b->U, b->e, b->u, &b->Wu, 1.0, b->un, NULL) !=
        EILC_OK)
        die("the Riccati update failed", NULL);
}

static void bench_init(bench *b, long N)
{
    memset(b, 0, sizeof *b);
    b->N = N;
    b->Wu = 0.1;
    if (eilc_config_defaults(&b->cfg) != EILC_OK)
        die("defaults", NULL);
    b->cfg.N = N;
    eilc_joint_init(&b->joint, &((const eilc_joint_settings *)b->cfg.plant)->model, b->cfg.Ts);
    eilc_error err = EILC_ERROR_INIT;
    if (ft_init(&b->ft, &b->cfg, false, &err) != EILC_OK)
        die("the plant", &err);
    const size_t n = (size_t)N;
    double **p[] = {&b->r, &b->u, &b->u2, &b->un, &b->U, &b->e, &b->zhat};
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        if (!(*p[i] = eilc_alloc(n)))
            die("out of memory", NULL);
    if (!(b->cl = eilc_alloc(eilc_closedloop4_size(N))))
        die("out of memory", NULL);
    eilc_reference_fir_step(0.25, 100, 4, N, b->r, b->un);
    if (eilc_riccati_ws_alloc(&b->ric, N, 4, 1, 1) != EILC_OK ||
        eilc_qp_riccati_ws_alloc(&b->qp, N, 4, 1, 1) != EILC_OK)
        die("out of memory", NULL);
    /* trial 0 (u = 0), the unconstrained u_1, trial 1 with it: the problem of the update k = 1 */
    trial(b, 0);
    unconstrained(b);
    memcpy(b->u, b->un, sizeof(double) * n);
    trial(b, 1);
    unconstrained(b);
    memcpy(b->u2, b->un, sizeof(double) * n);
    /* bounds the unconstrained u_2 breaks */
    double lo = INFINITY, hi = -INFINITY, rate = 0.0, zlo = INFINITY, zhi = -INFINITY;
    double *du = eilc_alloc(n), *dz = eilc_alloc(n), work[8];
    for (long t = 0; t < N; t++) {
        lo = fmin(lo, b->u2[t]);
        hi = fmax(hi, b->u2[t]);
        if (t)
            rate = fmax(rate, fabs(b->u2[t] - b->u2[t - 1]));
        du[t] = b->u2[t] - b->u[t];
    }
    eilc_ltv_simulate(&b->sys, du, dz, work);
    for (long t = 1; t < N; t++) {
        zlo = fmin(zlo, b->zhat[t] + dz[t]);
        zhi = fmax(zhi, b->zhat[t] + dz[t]);
    }
    eilc_free(du);
    eilc_free(dz);
    b->u_min = lo + 0.2 * (hi - lo);
    b->u_max = hi - 0.2 * (hi - lo);
    b->du_max = 0.6 * rate / b->cfg.Ts;
    b->z_max = zhi - 0.02 * (zhi - zlo);
    b->prob = (eilc_qp_problem){.sys = &b->sys, .U = b->U, .e = b->e, .zhat = b->zhat,
                                .u = b->u, .Wu = &b->Wu, .lambda = 1.0};
    eilc_qp_settings_default(&b->set);
}

static void bench_free(bench *b)
{
    ft_free(&b->ft);
    eilc_config_free(&b->cfg);
    double *p[] = {b->r, b->u, b->u2, b->un, b->U, b->e, b->zhat, b->cl};
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        eilc_free(p[i]);
    eilc_riccati_ws_free(&b->ric);
    eilc_qp_riccati_ws_free(&b->qp);
}

enum { B_U = 1, B_DU = 2, B_Z = 4 };

static void set_bounds(bench *b, int which)
{
    eilc_qp_bounds *q = &b->prob.bounds;
    *q = (eilc_qp_bounds){0};
    if (which & B_U) {
        q->u_min = &b->u_min;
        q->u_max = &b->u_max;
    }
    if (which & B_DU) {
        q->du_max = &b->du_max;
        q->Ts = b->cfg.Ts;
    }
    if (which & B_Z)
        q->z_max = &b->z_max;
}

static eilc_qp_info last;

static void constrained(bench *b)
{
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_qp_riccati_solve(&b->qp, &b->prob, &b->set, b->un, &last, &err) != EILC_OK)
        die("the constrained update failed", &err);
    eilc_error_free(&err);
}

static eilc_qp_lifted_ws lifted_ws;
static void constrained_lifted(bench *b)
{
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_qp_lifted_solve(&lifted_ws, &b->prob, &b->set, b->un, &last, &err) != EILC_OK)
        die("the lifted constrained update failed", &err);
    eilc_error_free(&err);
}

/* The best time of one call of f, repeated for at least min_s seconds and 3 calls. */
static double best_time(void (*f)(bench *), bench *b, double min_s)
{
    double best = INFINITY, total = 0.0;
    for (int reps = 0; reps < 3 || total < min_s; reps++) {
        double t0 = now();
        f(b);
        double dt = now() - t0;
        total += dt;
        best = fmin(best, dt);
        if (reps >= 2000)
            break;
    }
    return best;
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "--dump") == 0) {
        bench b;
        bench_init(&b, atol(argv[3]));
        set_bounds(&b, B_U | B_DU | B_Z);
        double t = best_time(constrained, &b, 0.3);
        const char *names[] = {"riccati"};
        const double *ans[] = {b.un};
        if (qpio_write(argv[2], &b.prob, 1, names, ans) != 0)
            die("cannot write the problem", NULL);
        printf("N,riccati_s,iterations,active\n%ld,%.6e,%d,%ld\n", b.N, t, last.iterations,
               last.active);
        bench_free(&b);
        return 0;
    }
    long Ns[16] = {250, 1000, 4000, 10000, 100000};
    int count = 5;
    if (argc > 1) {
        count = 0;
        for (int i = 1; i < argc && count < 16; i++)
            Ns[count++] = atol(argv[i]);
    }
    printf("N,unconstrained_s,u_s,u_it,u_active,du_s,du_it,du_active,z_s,z_it,z_active,all_s,"
           "all_it,all_active,lifted_all_s\n");
    for (int i = 0; i < count; i++) {
        bench b;
        bench_init(&b, Ns[i]);
        const double tu = best_time(unconstrained, &b, 0.3);
        printf("%ld,%.6e", b.N, tu);
        const int cases[] = {B_U, B_DU, B_Z, B_U | B_DU | B_Z};
        for (int c = 0; c < 4; c++) {
            set_bounds(&b, cases[c]);
            double t = best_time(constrained, &b, 0.3);
            printf(",%.6e,%d,%ld", t, last.iterations, last.active);
        }
        double tl = NAN;
        if (b.N <= 1000) {
            if (eilc_qp_lifted_ws_alloc(&lifted_ws, b.N, 4, 1, 1) != EILC_OK)
                die("out of memory", NULL);
            tl = best_time(constrained_lifted, &b, 0.3);
            eilc_qp_lifted_ws_free(&lifted_ws);
        }
        printf(",%.6e\n", tl);
        fflush(stdout);
        bench_free(&b);
    }
    return 0;
}

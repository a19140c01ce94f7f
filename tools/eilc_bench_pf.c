/* The particle filter's speed (tools/bench.sh section 6; a benchmark, not a test): particle-steps
 * per second on one core, update + predict (+ resampling when the ESS falls below half), for
 *   lgss   the 2-state, 2-input, 2-output linear-Gaussian model of LowLevelParticleFilters.jl's
 *          benchmark (docs/src/benchmark.md, src/example_lineargaussian.jl there): A = Tr
 *          diag(0.5, 0.95) Tr^-1, B and C 2 x 2 (random there; fixed numbers here), unit process
 *          and measurement noise, u ~ N(0, I), x0 ~ N(0, 2 I)
 *   joint  the flexible joint's 4-state model (docs/definition.md §1 defaults, Q = 1e-6, R =
 *          diag(1e-4)) on a simulated trajectory
 * for particle counts 10 ... 1000 and horizons 20 ... 200 (CSV: model,particles,T,
 * particle_steps_per_s, best of repeats of at least ~0.05 s each), then that benchmark's own
 * protocol: N in {10, 20, 50, 100, 200, 500, 1000}, T in {20, 100, 200}, 2 * 1000 * 200 / T / N
 * filter runs each, N T particles counted per run, the total over the total time (the figure it
 * publishes: 7365 particles per millisecond). */
#include "estimators/est_pf.h"
#include "estimators/estimator.h"
#include "plants/joint/joint.h"
#include "math/linalg.h"
#include "plants/lti/lti.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* best particle-steps/s of filtering the T samples of y (ny per sample) with inputs in (nin) */
static double run(const eilc_est_settings *s, long T, const double *y, const double *in, int nin)
{
    const eilc_estimator_ops *pf = eilc_estimator_get(EILC_ESTIMATOR_PF)->ops;
    void *st = NULL;
    if (pf->create(s, NULL, &st) != EILC_OK) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    eilc_error err = EILC_ERROR_INIT;
    double best = 0.0;
    const int ny = s->model.ny;
    for (int rep = 0; rep < 5; rep++) {
        long trials = 0;
        double t0 = now(), t1;
        do {
            eilc_rng g;
            eilc_rng_stream_tagged(&g, 1, (uint64_t)rep, (uint64_t)trials, 1);
            pf->reset(st, &g);
            for (long t = 0; t < T; t++) {
                eilc_est_sample smp = {.y = y + t * ny, .in = in ? in + t * nin : NULL};
                if (pf->update(st, &smp, t, &err) != EILC_OK) {
                    fprintf(stderr, "%s\n", eilc_error_text(&err));
                    exit(1);
                }
                pf->predict(st, in ? in + t * nin : NULL);
            }
            trials++;
            t1 = now();
        } while (t1 - t0 < 0.05);
        double rate = (double)trials * (double)T * (double)((const eilc_pf_settings *)s->own)->particles / (t1 - t0);
        if (rate > best)
            best = rate;
    }
    pf->destroy(st);
    eilc_error_free(&err);
    return best;
}

/* runs filter runs of T samples (T - 1 update + predict steps, as that benchmark's loop) */
static void filter_runs(const eilc_est_settings *s, long T, long runs, const double *y,
                        const double *in, int nin)
{
    const eilc_estimator_ops *pf = eilc_estimator_get(EILC_ESTIMATOR_PF)->ops;
    void *st = NULL;
    if (pf->create(s, NULL, &st) != EILC_OK) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    eilc_error err = EILC_ERROR_INIT;
    const int ny = s->model.ny;
    for (long r = 0; r < runs; r++) {
        eilc_rng g;
        eilc_rng_stream_tagged(&g, 2, (uint64_t)r, (uint64_t)T, 1);
        pf->reset(st, &g);
        for (long t = 0; t + 1 < T; t++) {
            eilc_est_sample smp = {.y = y + t * ny, .in = in + t * nin};
            if (pf->update(st, &smp, t, &err) != EILC_OK) {
                fprintf(stderr, "%s\n", eilc_error_text(&err));
                exit(1);
            }
            pf->predict(st, in + t * nin);
        }
    }
    pf->destroy(st);
    eilc_error_free(&err);
}

int main(void)
{
    /* A = Tr diag(0.5, 0.95) Tr^-1 with Tr = [1 0.3; -0.4 0.8] (column-major) */
    static double A[4] = {0.55869565217391, 0.15652173913043, 0.14673913043478, 0.89130434782609};
    static double B[4] = {0.3, 0.8, -1.2, 0.5}, C[4] = {1.1, 0.2, -0.4, 0.9};
    static double Z2[4] = {0}, I2[4] = {1, 0, 0, 1}, Cz[2] = {1, 0};
    static double Zc[2] = {0}, Zzr[1] = {0}, Zbr[2] = {0};
    const eilc_lti_matrices m = {.nx = 2, .nu = 2, .ny = 2, .nz = 1, .nw = 2, .A = A, .Bu = B,
                                 .Br = Zbr, .G = I2, .Cy = C, .Dyu = Z2, .Dyr = Zc, .Cz = Cz,
                                 .Dzu = Zc, .Dzr = Zzr};
    static double P0[4] = {2, 0, 0, 2}, x0[2] = {0, 0};
    enum { TMAX = 200 };
    static double y[2 * TMAX], in[3 * TMAX], yj[2 * TMAX], tau[TMAX];
    eilc_rng g;
    eilc_rng_stream(&g, 7, 0, 0);
    double x[4] = {eilc_rng_normal(&g), eilc_rng_normal(&g), 0, 0};
    for (int t = 0; t < TMAX; t++) {
        in[3 * t] = eilc_rng_normal(&g); /* u (2), r (nz = 1: zero) */
        in[3 * t + 1] = eilc_rng_normal(&g);
        in[3 * t + 2] = 0.0;
        y[2 * t] = C[0] * x[0] + C[2] * x[1] + eilc_rng_normal(&g);
        y[2 * t + 1] = C[1] * x[0] + C[3] * x[1] + eilc_rng_normal(&g);
        double xn[2];
        eilc_lti_next(&m, x, in + 3 * t, xn);
        x[0] = xn[0] + eilc_rng_normal(&g);
        x[1] = xn[1] + eilc_rng_normal(&g);
    }
    eilc_joint_params jp = {.Jm = 5.0e-3, .Ja = 0.042, .k1 = 16.7, .k3 = 1.5e4, .d = 0.1,
                            .fv = 6.0e-3, .fc = 0.01, .mu_k = 0.5, .alpha = 100, .beta = 10,
                            .arm_length = 1.53, .gear_ratio = 220};
    eilc_joint joint;
    eilc_joint_init(&joint, &jp, 1e-3);
    double s[4] = {0, 0, 0, 0};
    for (int t = 0; t < TMAX; t++) {
        tau[t] = 0.05 * sin(0.02 * t);
        eilc_joint_meas(&joint, s, yj + 2 * t);
        yj[2 * t] += 1e-2 * eilc_rng_normal(&g);
        yj[2 * t + 1] += 1e-2 * eilc_rng_normal(&g);
        eilc_joint_step(&joint, s, tau[t], s);
    }
    static double Qj[1] = {1e-6}, Rj[4] = {1e-4, 0, 0, 1e-4};
    static double P0j[16] = {1e-4, 0, 0, 0, 0, 1e-4, 0, 0, 0, 0, 1e-4, 0, 0, 0, 0, 1e-4};
    static double x0j[4] = {0};
    printf("model,particles,T,particle_steps_per_s\n");
    const long nps[] = {10, 100, 1000}, Ts[] = {20, 200};
    for (size_t a = 0; a < 3; a++)
        for (size_t b = 0; b < 2; b++) {
            eilc_pf_settings par = {.particles = nps[a], .resampling = EILC_RESAMPLING_SYSTEMATIC,
                                    .ess_threshold = 0.5};
            eilc_est_settings es = {.model = eilc_lti_model(&m), .Q = I2, .R = I2, .P0 = P0,
                                    .x0 = x0, .nx_true = 2, .own = &par};
            printf("lgss,%ld,%ld,%.4g\n", nps[a], Ts[b], run(&es, Ts[b], y, in, 3));
            eilc_est_settings js = {.model = eilc_joint_model(&joint), .Q = Qj, .R = Rj,
                                    .P0 = P0j, .x0 = x0j, .nx_true = 4, .own = &par};
            printf("joint,%ld,%ld,%.4g\n", nps[a], Ts[b], run(&js, Ts[b], yj, tau, 1));
            fflush(stdout);
        }
    /* LowLevelParticleFilters.jl's protocol, on the lgss model */
    const long counts[] = {10, 20, 50, 100, 200, 500, 1000}, horizons[] = {20, 100, 200};
    double particles = 0.0, seconds = 0.0;
    for (size_t b = 0; b < 3; b++)
        for (size_t a = 0; a < 7; a++) {
            eilc_pf_settings par = {.particles = counts[a],
                                    .resampling = EILC_RESAMPLING_SYSTEMATIC,
                                    .ess_threshold = 0.5};
            eilc_est_settings es = {.model = eilc_lti_model(&m), .Q = I2, .R = I2, .P0 = P0,
                                    .x0 = x0, .nx_true = 2, .own = &par};
            const long runs = 2 * 1000 * 200 / horizons[b] / counts[a];
            const double t0 = now();
            filter_runs(&es, horizons[b], runs, y, in, 3);
            seconds += now() - t0;
            particles += (double)runs * (double)counts[a] * (double)horizons[b];
        }
    fprintf(stderr,
            "LowLevelParticleFilters.jl's protocol (lgss): %.0f particles in %.3f s, %.0f particles "
            "per millisecond (%.3g particle-steps/s)\n",
            particles, seconds, particles / seconds / 1000.0, particles / seconds);
    return 0;
}

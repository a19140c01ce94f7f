/* The particle filter (est_pf.c) and its resampling (resample.c), against theory and an
 * independent computation:
 *   - each scheme is unbiased: over M = 20000 draws on a fixed weight vector (zeros included)
 *     the mean count of particle i is Np w_i within 5 Monte Carlo standard errors (the
 *     multinomial's sqrt(Np w (1 - w) / M), an upper bound for the other schemes); every draw
 *     gives Np ascending indices of particles with a positive weight;
 *   - systematic keeps every count in floor(Np w_i) .. ceil(Np w_i); stratified in
 *     floor(Np w_i) - 1 .. ceil(Np w_i) + 1 (particle i's interval of length Np w_i meets at most
 *     ceil + 1 strata and holds at least floor - 1 whole ones); residual at least floor(Np w_i);
 *   - on an LTI model the PF's mean and covariance approach the Kalman filter's (the `kf`
 *     estimator): the RMS difference over 40 samples and 4 seeds, fitted against 100 .. 10^4
 *     particles on log-log axes, falls with slope -0.5 +- 0.15;
 *   - every weight zero or not finite is a runtime error naming t;
 *   - the keys: each loads with its estimator type and changes the hash, is refused with another
 *     type, particles >= 1, ess_threshold in [0, 1], n + kappa > 0 (file:line, allowed values);
 *   - the joint: ukf and pf run Tests 1 and 2 end to end (rho falls, finite), and --jobs 1 and
 *     --jobs 2 write identical CSVs. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "batch/batch.h"
#include "config/config.h"
#include "estimators/estimator.h"
#include "math/linalg.h"
#include "plants/lti/lti.h"
#include "estimators/resample.h"
#include "testutil.h"
#include "testcfg.h"

#ifndef EILC_BINARY
#error "EILC_BINARY must be defined"
#endif

enum { NP = 50, DRAWS = 20000 };

static void weights(double *w)
{
    uint64_t s = 3;
    double sum = 0.0;
    for (int i = 0; i < NP; i++) {
        w[i] = i % 7 == 3 ? 0.0 : 1.0 + tu_uniform(&s); /* some zeros */
        if (i == 10)
            w[i] = 12.0; /* one heavy particle: count well above 1 */
        sum += w[i];
    }
    for (int i = 0; i < NP; i++)
        w[i] /= sum;
}

static void test_resampling(void **state)
{
    (void)state;
    double w[NP], work[NP], mean[NP];
    long idx[NP], counts[NP], c[NP];
    weights(w);
    for (int sch = 0; sch < EILC_RESAMPLING_COUNT; sch++) {
        eilc_rng g;
        eilc_rng_stream(&g, 99, (uint64_t)sch, 0);
        memset(mean, 0, sizeof mean);
        for (int d = 0; d < DRAWS; d++) {
            eilc_resample((eilc_resampling)sch, NP, w, &g, idx, work, counts);
            memset(c, 0, sizeof c);
            for (int k = 0; k < NP; k++) {
                assert_true(idx[k] >= 0 && idx[k] < NP);
                assert_true(w[idx[k]] > 0.0);
                if (k > 0)
                    assert_true(idx[k] >= idx[k - 1]);
                c[idx[k]]++;
            }
            for (int i = 0; i < NP; i++) {
                const double nw = NP * w[i];
                const long lo = (long)floor(nw), hi = (long)ceil(nw);
                if (sch == EILC_RESAMPLING_SYSTEMATIC && (c[i] < lo || c[i] > hi))
                    fail_msg("systematic: count %ld of particle %d outside %ld..%ld", c[i], i, lo,
                             hi);
                if (sch == EILC_RESAMPLING_STRATIFIED && (c[i] < lo - 1 || c[i] > hi + 1))
                    fail_msg("stratified: count %ld of particle %d outside %ld..%ld", c[i], i,
                             lo - 1, hi + 1);
                if (sch == EILC_RESAMPLING_RESIDUAL && c[i] < lo)
                    fail_msg("residual: count %ld of particle %d below %ld", c[i], i, lo);
                mean[i] += (double)c[i] / DRAWS;
            }
        }
        double worst = 0.0;
        for (int i = 0; i < NP; i++) {
            const double nw = NP * w[i], se = sqrt(nw * (1.0 - w[i]) / DRAWS);
            if (w[i] == 0.0) {
                assert_true(mean[i] == 0.0);
                continue;
            }
            const double z = fabs(mean[i] - nw) / se;
            worst = fmax(worst, z);
            if (z > 5.0)
                fail_msg("%s: mean count %.5f of particle %d, Np w = %.5f, %.1f standard errors",
                         eilc_resampling_name((eilc_resampling)sch), mean[i], i, nw, z);
        }
        print_message("%-11s worst |mean count - Np w| = %.2f standard errors\n",
                      eilc_resampling_name((eilc_resampling)sch), worst);
    }
}

/* Systematic resampling as docs/definition.md §8 defines it, written out: l the last index with
 * a positive weight (0 if none); i = 0, c = w_0; for k = 0 .. np-1 the position
 * p = (k + u) (1/np), then while p >= c and i < l: i = i + 1, c = c + w_i; ancestor k is i. */
static void textbook_systematic(long np, const double *w, double u, long *idx)
{
    long l = 0;
    for (long i = 0; i < np; i++)
        if (w[i] > 0.0)
            l = i;
    const double inv_np = 1.0 / (double)np;
    long i = 0;
    double c = w[0];
    for (long k = 0; k < np; k++) {
        const double p = ((double)k + u) * inv_np;
        while (p >= c && i < l) {
            i++;
            c += w[i];
        }
        idx[k] = i;
    }
}

/* Weights of kind 0 .. 6 (test_systematic_textbook), normalised as the particle filter does
 * (s the sum in ascending order, w_i (1/s)). */
static void drawn_weights(int kind, long np, eilc_rng *gw, double *w)
{
    const long hot = (long)(eilc_rng_uniform(gw) * (double)np) % np;
    const long tail = (long)(eilc_rng_uniform(gw) * (double)np) % np; /* zeros at the end */
    const double pzero = eilc_rng_uniform(gw);
    for (long i = 0; i < np; i++) {
        const double v = 1.0 - eilc_rng_uniform(gw); /* (0, 1] */
        const bool zero = eilc_rng_uniform(gw) < pzero;
        switch (kind) {
        case 0: w[i] = v; break;
        case 1: w[i] = zero || (hot < np / 4 && i <= hot) ? 0.0 : v; break; /* leading zeros */
        case 2: w[i] = i >= np - tail ? 0.0 : v; break;
        case 3: w[i] = i == hot ? 1.0 : 0.0; break;
        case 4: w[i] = 1.0; break;
        case 5: w[i] = pow(10.0, -300.0 * eilc_rng_uniform(gw)); break;
        default: w[i] = zero || i >= np - tail ? 0.0 : pow(10.0, -300.0 * eilc_rng_uniform(gw));
        }
    }
    double s = 0.0;
    for (long i = 0; i < np; i++)
        s += w[i];
    if (!(s > 0.0)) { /* every weight drawn zero: the filter stops before resampling */
        w[hot] = 1.0;
        s = 1.0;
    }
    const double inv_s = 1.0 / s;
    for (long i = 0; i < np; i++)
        w[i] *= inv_s;
}

/* Weights whose running sums (formed as the resampling forms them) fall on the systematic
 * positions of the next draw of g or within 2 ulps of them, at random positions, with zeros
 * between; then either a last weight that brings the sum to 1, or only zeros (the sum ends just
 * at or below a position: past the running sum, the definition's last positive particle). */
static void adversarial_weights(long np, eilc_rng g, eilc_rng *gw, double *w)
{
    const double u = eilc_rng_uniform(&g), inv_np = 1.0 / (double)np;
    long n = 0;
    double c = 0.0;
    for (long k = 0; k < np && n < np; k++) {
        const double r = eilc_rng_uniform(gw);
        if (r < 0.1) {
            w[n++] = 0.0;
            continue;
        }
        if (r < 0.5)
            continue;
        double t = ((double)k + u) * inv_np;
        const long ulps = (long)(eilc_rng_uniform(gw) * 5.0) - 2;
        for (long j = 0; j < labs(ulps); j++)
            t = nextafter(t, ulps < 0 ? 0.0 : 2.0);
        if (!(t > c))
            continue;
        w[n] = n == 0 ? t : t - c;
        c = n == 0 ? w[0] : c + w[n];
        n++;
    }
    if (n < np && (c == 0.0 || (eilc_rng_uniform(gw) < 0.5 && c < 1.0)))
        w[n++] = 1.0 - c;
    while (n < np)
        w[n++] = 0.0;
}

/* eilc_resample's systematic scheme against textbook_systematic on 20000 weight vectors of 1 ..
 * 3000 particles, one in five of 1 .. 8: random, with exact zeros (leading ones too), with
 * trailing zeros, one-hot, equal, spanning 1e-300 .. 1, the last two mixed (drawn_weights),
 * and running sums on the positions or within 2 ulps of them (adversarial_weights). Every index
 * the same, and the stream moved on by exactly the one uniform u (the next two draws agree with
 * a copy that drew u alone). */
static void test_systematic_textbook(void **state)
{
    (void)state;
    enum { VECTORS = 20000, MAXNP = 3000, KINDS = 8 };
    double *w = malloc(MAXNP * sizeof(double)), *work = malloc(MAXNP * sizeof(double));
    long *idx = malloc(MAXNP * sizeof(long)), *ref = malloc(MAXNP * sizeof(long));
    long *counts = malloc(MAXNP * sizeof(long));
    assert_true(w && work && idx && ref && counts);
    eilc_rng gw, g;
    eilc_rng_stream(&gw, 17, 0, 0);
    eilc_rng_stream(&g, 17, 1, 0);
    for (long d = 0; d < VECTORS; d++) {
        const int kind = (int)(d % KINDS);
        const long np = d % 5 == 0 ? 1 + (long)(eilc_rng_uniform(&gw) * 8.0)
                                   : 1 + (long)(eilc_rng_uniform(&gw) * MAXNP) % MAXNP;
        if (kind == KINDS - 1)
            adversarial_weights(np, g, &gw, w);
        else
            drawn_weights(kind, np, &gw, w);
        eilc_rng g_ref = g;
        eilc_resample(EILC_RESAMPLING_SYSTEMATIC, np, w, &g, idx, work, counts);
        textbook_systematic(np, w, eilc_rng_uniform(&g_ref), ref);
        for (long k = 0; k < np; k++)
            if (idx[k] != ref[k])
                fail_msg("vector %ld (kind %d, np %ld): index %ld is %ld, the textbook's %ld", d,
                         kind, np, k, idx[k], ref[k]);
        for (int r = 0; r < 2; r++)
            assert_true(eilc_rng_next(&g) == eilc_rng_next(&g_ref));
    }
    free(w);
    free(work);
    free(idx);
    free(ref);
    free(counts);
}

/* A 2-state LTI model: x+ = A x + Bu u + G w, y = Cy x + v. */
static double A[4] = {0.9, -0.2, 0.3, 0.8}, Bu[2] = {0.0, 1.0}, Br[2] = {0}, G[4] = {1, 0, 0, 1};
static double Cy[4] = {1.0, 0.2, 0.0, 1.0}, Dyu[2] = {0}, Dyr[2] = {0}, Cz[2] = {1, 0};
static double Dzu[1] = {0}, Dzr[1] = {0};
static double Q[4] = {0.1, 0.02, 0.02, 0.05}, R[4] = {0.2, 0, 0, 0.1}, P0[4] = {1, 0, 0, 1};
static double X0[2] = {0.5, -0.5};

static const eilc_lti_matrices lti2 = {.nx = 2, .nu = 1, .ny = 2, .nz = 1, .nw = 2, .A = A,
                                       .Bu = Bu, .Br = Br, .G = G, .Cy = Cy, .Dyu = Dyu,
                                       .Dyr = Dyr, .Cz = Cz, .Dzu = Dzu, .Dzr = Dzr};

enum { T_STEPS = 40, SEEDS = 4 };

/* RMS over t and seeds of |x_pf - x_kf| and of |P_pf - P_kf| (Frobenius) */
static void pf_vs_kf(long np, double *ex, double *eP)
{
    eilc_pf_settings par = {.particles = np, .resampling = EILC_RESAMPLING_SYSTEMATIC,
                            .ess_threshold = 0.5};
    eilc_est_settings s = {.model = eilc_lti_model(&lti2), .Q = Q, .R = R, .P0 = P0, .x0 = X0,
                           .nx_true = 2, .own = &par};
    const eilc_estimator_ops *kf = eilc_estimator_get(EILC_ESTIMATOR_KF)->ops;
    const eilc_estimator_ops *pf = eilc_estimator_get(EILC_ESTIMATOR_PF)->ops;
    void *a = NULL, *b = NULL;
    assert_int_equal(kf->create(&s, NULL, &a), EILC_OK);
    assert_int_equal(pf->create(&s, NULL, &b), EILC_OK);
    eilc_error err = EILC_ERROR_INIT;
    double sx = 0, sP = 0;
    for (int seed = 0; seed < SEEDS; seed++) {
        eilc_rng ge, data;
        eilc_rng_stream_tagged(&ge, 5, (uint64_t)seed, (uint64_t)np, 1);
        eilc_rng_stream(&data, 77, (uint64_t)seed, 0); /* the same data for every np */
        kf->reset(a, NULL);
        pf->reset(b, &ge);
        double x[2] = {0.3, 0.1};
        for (long t = 0; t < T_STEPS; t++) {
            double y[2], in[2] = {sin(0.3 * (double)t), 0.0};
            for (int i = 0; i < 2; i++)
                y[i] = EILC_AT(Cy, 2, i, 0) * x[0] + EILC_AT(Cy, 2, i, 1) * x[1] +
                       sqrt(R[i * 3]) * eilc_rng_normal(&data);
            eilc_est_sample smp = {.y = y, .in = in};
            assert_int_equal(kf->update(a, &smp, t, &err), EILC_OK);
            assert_int_equal(pf->update(b, &smp, t, &err), EILC_OK);
            const double *xa = kf->mean(a), *xb = pf->mean(b);
            const double *Pa = kf->covariance(a), *Pb = pf->covariance(b);
            for (int i = 0; i < 2; i++)
                sx += (xa[i] - xb[i]) * (xa[i] - xb[i]);
            for (int i = 0; i < 4; i++)
                sP += (Pa[i] - Pb[i]) * (Pa[i] - Pb[i]);
            kf->predict(a, in);
            pf->predict(b, in);
            double xn[2];
            eilc_lti_next(&lti2, x, in, xn);
            x[0] = xn[0] + 0.3 * eilc_rng_normal(&data);
            x[1] = xn[1] + 0.2 * eilc_rng_normal(&data);
        }
    }
    *ex = sqrt(sx / (SEEDS * T_STEPS));
    *eP = sqrt(sP / (SEEDS * T_STEPS));
    double mess;
    long nres;
    pf->stats(b, &mess, &nres);
    assert_true(mess >= 1.0 && mess <= (double)np);
    assert_true(nres >= 0 && nres <= T_STEPS);
    kf->destroy(a);
    pf->destroy(b);
    eilc_error_free(&err);
}

static double slope(const double *x, const double *y, int n)
{
    double mx = 0, my = 0, sxy = 0, sxx = 0;
    for (int i = 0; i < n; i++) {
        mx += x[i] / n;
        my += y[i] / n;
    }
    for (int i = 0; i < n; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxy / sxx;
}

static void test_pf_approaches_kf(void **state)
{
    (void)state;
    const long nps[] = {100, 316, 1000, 3162, 10000};
    enum { K = sizeof nps / sizeof nps[0] };
    double lx[K], lex[K], leP[K];
    for (int k = 0; k < K; k++) {
        double ex, eP;
        pf_vs_kf(nps[k], &ex, &eP);
        lx[k] = log((double)nps[k]);
        lex[k] = log(ex);
        leP[k] = log(eP);
        print_message("Np %5ld: RMS |x_pf - x_kf| %.3e, |P_pf - P_kf| %.3e\n", nps[k], ex, eP);
    }
    const double sx = slope(lx, lex, K), sP = slope(lx, leP, K);
    print_message("fitted slopes: mean %.3f, covariance %.3f (want -0.5 +- 0.15)\n", sx, sP);
    assert_true(sx > -0.65 && sx < -0.35);
    assert_true(sP > -0.65 && sP < -0.35);
}

static void test_all_weights_zero(void **state)
{
    (void)state;
    eilc_pf_settings par = {.particles = 20, .resampling = EILC_RESAMPLING_SYSTEMATIC,
                            .ess_threshold = 0.5};
    eilc_est_settings s = {.model = eilc_lti_model(&lti2), .Q = Q, .R = R, .P0 = P0, .x0 = X0,
                           .nx_true = 2, .own = &par};
    const eilc_estimator_ops *pf = eilc_estimator_get(EILC_ESTIMATOR_PF)->ops;
    void *b = NULL;
    assert_int_equal(pf->create(&s, NULL, &b), EILC_OK);
    eilc_rng ge;
    eilc_rng_stream(&ge, 1, 2, 3);
    const double ys[][2] = {{1e200, 0.0}, {NAN, 0.0}};
    for (int c = 0; c < 2; c++) {
        pf->reset(b, &ge);
        eilc_error err = EILC_ERROR_INIT;
        double in[2] = {0, 0};
        double y[2] = {0.1, 0.1};
        eilc_est_sample smp = {.y = y, .in = in};
        for (long t = 0; t < 3; t++) {
            assert_int_equal(pf->update(b, &smp, t, &err), EILC_OK);
            pf->predict(b, in);
        }
        memcpy(y, ys[c], sizeof y);
        assert_int_equal(pf->update(b, &smp, 3, &err), EILC_STATUS_NONFINITE);
        assert_non_null(strstr(eilc_error_text(&err), "t = 3: every particle's weight"));
        eilc_error_free(&err);
    }
    pf->destroy(b);
}

/* the loader on a joint configuration with overrides: its status and message */
static eilc_status load(const char *const *ov, int n, eilc_config *c, char *msg, size_t cap)
{
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_config_load(c, EILC_SOURCE_DIR "/configs/paper.yaml", ov, n, &err);
    snprintf(msg, cap, "%s", eilc_error_text(&err));
    eilc_error_free(&err);
    return st;
}

static void test_est_keys(void **state)
{
    (void)state;
    char msg[2048];
    eilc_config c;
    /* each key loads with its type and changes the hash */
    const char *keys[][3] = {{"ukf", "estimator.alpha", "0.5"},   {"ukf", "estimator.beta", "0"},
                             {"ukf", "estimator.kappa", "-1"},    {"pf", "estimator.particles", "7"},
                             {"pf", "estimator.resampling", "residual"},
                             {"pf", "estimator.ess_threshold", "1"}};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        char type[64], kv[128];
        snprintf(type, sizeof type, "estimator.type=%s", keys[i][0]);
        snprintf(kv, sizeof kv, "%s=%s", keys[i][1], keys[i][2]);
        const char *base[] = {type}, *ov[] = {type, kv};
        assert_int_equal(load(base, 1, &c, msg, sizeof msg), EILC_OK);
        const uint64_t h = eilc_config_hash(&c);
        eilc_config_free(&c);
        if (load(ov, 2, &c, msg, sizeof msg) != EILC_OK)
            fail_msg("--set %s: %s", kv, msg);
        assert_true(eilc_config_hash(&c) != h);
        char want[256];
        snprintf(want, sizeof want, "--set %s: %s: %s", kv, keys[i][1], keys[i][2]);
        assert_string_equal(eilc_config_origin(&c, keys[i][1]), want);
        eilc_config_free(&c);
        /* with another estimator type: refused, naming both */
        const char *other[] = {kv};
        assert_int_equal(load(other, 1, &c, msg, sizeof msg), EILC_ERR_CONFIG);
        snprintf(want, sizeof want, "a key of estimator.type %s, not used with estimator.type ekf",
                 keys[i][0]);
        if (!strstr(msg, want))
            fail_msg("--set %s with ekf: %s", kv, msg);
    }
    /* ranges */
    const char *bad[][3] = {{"pf", "estimator.particles=0", "must be >= 1"},
                            {"pf", "estimator.ess_threshold=1.5", "[0, 1]"},
                            {"pf", "estimator.ess_threshold=-0.1", "[0, 1]"},
                            {"pf", "estimator.resampling=sorted", "systematic, stratified"},
                            {"ukf", "estimator.alpha=0", "> 0"},
                            {"ukf", "estimator.kappa=-4", "n + kappa > 0"}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char type[64];
        snprintf(type, sizeof type, "estimator.type=%s", bad[i][0]);
        const char *ov[] = {type, bad[i][1]};
        eilc_status st = load(ov, 2, &c, msg, sizeof msg);
        if (st != EILC_ERR_CONFIG || !strstr(msg, bad[i][2]))
            fail_msg("--set %s: status %d, message %s", bad[i][1], (int)st, msg);
    }
}

/* The joint, Tests 1 and 2 (Table 1), short: rho falls and is finite; --jobs 2 = --jobs 1. */
static void test_joint_end_to_end(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    const char *est[] = {"ukf", "pf"};
    for (int e = 0; e < 2; e++) {
        char out[4096];
        for (int jobs = 1; jobs <= 2; jobs++) {
            int rc = tu_run(out, sizeof out,
                            "%s run %s/configs/paper.yaml --runs 2 --jobs %d -q --set "
                            "estimator.type=%s --set ilc.iterations=4 --set sampling.N=400 --set "
                            "'cases=[{name: Test 1, Wu: 0.1, lambda: 1}, {name: Test 2, Wu: 0.01, "
                            "lambda: 1}]' %s -o %s/%s_%d.csv",
                            EILC_BINARY, EILC_SOURCE_DIR, jobs, est[e],
                            e == 1 ? "--set estimator.particles=300" : "", dir, est[e], jobs);
            if (rc != 0)
                fail_msg("%s --jobs %d: exit %d: %s", est[e], jobs, rc, out);
        }
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/%s_1.csv", dir, est[e]);
        snprintf(b, sizeof b, "%s/%s_2.csv", dir, est[e]);
        char *ta = tu_read_file(a), *tb = tu_read_file(b);
        assert_non_null(ta);
        assert_non_null(tb);
        assert_string_equal(ta, tb);
        /* case,run,iteration,rho,...: rho at k = 4 below 60 for every case and run */
        int last = 0;
        for (char *line = strtok(ta, "\n"); line; line = strtok(NULL, "\n")) {
            char *f[8];
            if (line[0] == '#' || tu_split_csv(line, f, 8) < 4 || strcmp(f[0], "case") == 0)
                continue;
            const double rho = strtod(f[3], NULL);
            assert_true(isfinite(rho));
            if (atoi(f[2]) == 4) {
                if (!(rho < 60.0))
                    fail_msg("%s: %s run %s: rho_4 = %g", est[e], f[0], f[1], rho);
                last++;
            }
        }
        assert_int_equal(last, 4);
        free(ta);
        free(tb);
    }
}

/* The traces file of a pf run: ess_mean and resamplings per trial, in every row of the trial,
 * 1 <= ess_mean <= particles and 0 <= resamplings <= N; the summary names them. */
static void test_pf_traces(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[8192];
    int rc = tu_run(out, sizeof out,
                    "%s run %s/configs/paper.yaml --runs 1 --jobs 1 --set estimator.type=pf --set "
                    "estimator.particles=200 --set ilc.iterations=1 --set sampling.N=200 --set "
                    "output.trajectories=%s/tr.csv -o %s/pf.csv",
                    EILC_BINARY, EILC_SOURCE_DIR, dir, dir);
    if (rc != 0)
        fail_msg("exit %d: %s", rc, out);
    assert_non_null(strstr(out, "Test 1                   pf: mean ESS "));
    char path[512];
    snprintf(path, sizeof path, "%s/tr.csv", dir);
    char *text = tu_read_file(path);
    assert_non_null(text);
    const char *head = "case,iteration,t,time_s,r,u,z,z_hat,var_z,ess_mean,resamplings\n";
    assert_true(strncmp(text, head, strlen(head)) == 0);
    long rows = 0;
    for (char *line = strtok(text + strlen(head), "\n"); line; line = strtok(NULL, "\n")) {
        char *f[12];
        assert_int_equal(tu_split_csv(line, f, 12), 11);
        const double ess = strtod(f[9], NULL);
        const long nres = strtol(f[10], NULL, 10);
        assert_true(ess >= 1.0 && ess <= 200.0);
        assert_true(nres >= 0 && nres <= 200);
        rows++;
    }
    assert_int_equal(rows, 5 * 2 * 200);
    free(text);
}

/* cases[].estimator: loads with its origin, is written to the effective file and hashed (the
 * effective file reloads to the same hash), and its errors are located */
static void test_case_estimator_keys(void **state)
{
    (void)state;
    char msg[4096];
    eilc_config c;
    const char *ok[] = {"cases=[{name: a, estimator: {type: pf, particles: 50}}, {name: b}]"};
    assert_int_equal(load(ok, 1, &c, msg, sizeof msg), EILC_OK);
    assert_true(c.cases[0].has_estimator && !c.cases[1].has_estimator);
    assert_int_equal(c.cases[0].estimator.type, EILC_ESTIMATOR_PF);
    assert_int_equal(tu_pf(&c.cases[0].estimator)->particles, 50);
    assert_int_equal(tu_pf(&c.cases[0].estimator)->resampling, EILC_RESAMPLING_SYSTEMATIC);
    assert_non_null(eilc_config_origin(&c, "cases[0].estimator.particles"));
    assert_non_null(eilc_config_origin(&c, "cases[0].estimator.type"));
    const uint64_t h = eilc_config_hash(&c);
    const char *dir = tu_temp_dir();
    char path[512];
    snprintf(path, sizeof path, "%s/eff.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(eilc_config_write_effective(&c, f), EILC_OK);
    fclose(f);
    eilc_config_free(&c);
    eilc_config back;
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_config_load(&back, path, NULL, 0, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    assert_true(eilc_config_hash(&back) == h);
    assert_int_equal(tu_pf(&back.cases[0].estimator)->particles, 50);
    eilc_config_free(&back);
    eilc_error_free(&err);
    const char *other[] = {"cases=[{name: a, estimator: {type: pf, particles: 51}}, {name: b}]"};
    assert_int_equal(load(other, 1, &c, msg, sizeof msg), EILC_OK);
    assert_true(eilc_config_hash(&c) != h);
    eilc_config_free(&c);

    const char *bad[][2] = {
        {"cases=[{name: a, estimator: {type: ukff}}]",
         "cases[0].estimator.type: ukff: unknown value (did you mean 'ukf'?); allowed values: "
         "ekf, oracle, motor_only, ukf, pf"},
        {"cases=[{name: a, estimator: {particles: 5}}]", "cases[0].estimator: "},
        {"cases=[{name: a, estimator: pf}]", "expected a mapping with the case's estimator.type"},
        {"cases=[{name: a, estimator: {type: pf, Q: 1.0e-6}}]",
         "cases[0].estimator.Q: 1.0e-6: not a key of a case's estimator"},
        {"cases=[{name: a, estimator: {type: ukf, particles: 5}}]",
         "cases[0].estimator.particles: 5: a key of estimator.type pf, not used with "
         "estimator.type ukf"},
        {"cases=[{name: a, estimator: {type: pf, particles: 0}}]",
         "cases[0].estimator.particles: 0: must be >= 1"},
        {"cases=[{name: a, estimator: {type: pf, ess_threshold: 2}}]", "must be in [0, 1]"},
        {"cases=[{name: a, estimator: {type: ukf, kappa: -4}}]",
         "cases[0].estimator.kappa: -4: the unscented transform needs n + kappa > 0"},
        {"cases=[{name: a, estimator: {type: oracle}}]",
         "cases[0].estimator.type: oracle: estimator.type oracle gives no covariance"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *ov[] = {bad[i][0]};
        eilc_status st = load(ov, 1, &c, msg, sizeof msg);
        if (st != EILC_ERR_CONFIG || !strstr(msg, bad[i][1]))
            fail_msg("--set %s: status %d, message:\n%s\nwant: %s", bad[i][0], (int)st, msg,
                     bad[i][1]);
    }
    /* an LTI plant: `none` is not a case's, and a filter needs the section's to be one */
    eilc_error e2 = EILC_ERROR_INIT;
    const char *lti_none[] = {"cases=[{name: a, estimator: {type: none}, weighting: identity}]"};
    assert_int_equal(eilc_config_load(&c, EILC_SOURCE_DIR "/configs/joint_lti.yaml", lti_none, 1,
                                      &e2),
                     EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&e2), "not a case's estimator"));
    eilc_error_free(&e2);
}

/* per-case estimators: --jobs 1 and --jobs 2 write identical files (CSV and traces) */
static void test_case_estimators_jobs(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    for (int jobs = 1; jobs <= 2; jobs++) {
        char out[4096];
        int rc = tu_run(out, sizeof out,
                        "%s run %s/configs/paper.yaml --runs 3 --jobs %d -q --set "
                        "ilc.iterations=2 --set sampling.N=300 --set 'cases=[{name: e}, {name: "
                        "u, estimator: {type: ukf}}, {name: p, estimator: {type: pf, particles: "
                        "100, resampling: stratified}}]' --set output.trajectories=%s/t%d.csv -o "
                        "%s/c%d.csv",
                        EILC_BINARY, EILC_SOURCE_DIR, jobs, dir, jobs, dir, jobs);
        if (rc != 0)
            fail_msg("--jobs %d: exit %d: %s", jobs, rc, out);
    }
    const char *names[] = {"c", "t"};
    for (int i = 0; i < 2; i++) {
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/%s1.csv", dir, names[i]);
        snprintf(b, sizeof b, "%s/%s2.csv", dir, names[i]);
        char *ta = tu_read_file(a), *tb = tu_read_file(b);
        assert_non_null(ta);
        assert_non_null(tb);
        assert_string_equal(ta, tb);
        free(ta);
        free(tb);
    }
}

/* The memory check bounds the particles: the worker's bytes grow by the particles' storage, and
 * a budget below the need is refused naming estimator.particles (or the case's key). */
static void test_particles_memory_check(void **state)
{
    (void)state;
    char msg[2048];
    eilc_config a, b;
    const char *ov1[] = {"estimator.type=pf", "estimator.particles=1000"};
    const char *ov2[] = {"estimator.type=pf", "estimator.particles=2000000"};
    assert_int_equal(load(ov1, 2, &a, msg, sizeof msg), EILC_OK);
    assert_int_equal(load(ov2, 2, &b, msg, sizeof msg), EILC_OK);
    /* per particle: X and X' (2 nx doubles), log w, w, work (3 doubles), its normals
     * (max(nx, nw) = 4 doubles), h (ny = 2 doubles), two indices */
    const size_t per = 2 * 4 * sizeof(double) + 3 * sizeof(double) + 4 * sizeof(double) +
                       2 * sizeof(double) + 2 * sizeof(long);
    assert_int_equal(eilc_experiment_worker_bytes(&b) - eilc_experiment_worker_bytes(&a),
                     (2000000 - 1000) * per);
    eilc_error err = EILC_ERROR_INIT;
    eilc_batch_paths p;
    const char *dir = tu_temp_dir();
    char csv[512];
    snprintf(csv, sizeof csv, "%s/m.csv", dir);
    assert_int_equal(eilc_batch_paths_init(&p, csv, &err), EILC_OK);
    eilc_batch_settings s = {.jobs = 2};
    eilc_batch_memory m;
    eilc_batch_memory_need(&b, &s, &m);
    snprintf(s.budget.memory_from, sizeof s.budget.memory_from, "the test's figure");
    s.budget.memory = m.total - 1;
    assert_int_equal(eilc_batch_check(&b, &p, &s, &err), EILC_ERR_CONFIG);
    if (!strstr(eilc_error_text(&err), "--set estimator.particles=2000000: estimator.particles: "
                                       "2000000: the particle filter with 2 parallel runs needs"))
        fail_msg("%s", eilc_error_text(&err));
    assert_non_null(strstr(eilc_error_text(&err), "use fewer particles or fewer --jobs"));
    s.budget.memory = m.total;
    eilc_error_clear(&err);
    assert_int_equal(eilc_batch_check(&b, &p, &s, &err), EILC_OK);
    eilc_batch_paths_free(&p);
    eilc_config_free(&a);
    eilc_config_free(&b);
    eilc_error_free(&err);
}

/* Through the binary: a UKF whose weights make P indefinite stops the run with case, run,
 * iteration and t (exit 1); and a case's own estimator gives the rows of a run with that
 * estimator as the section's, bit for bit (ukf, pf: the pf's draws are its own stream's, and
 * ekf with the RTS smoother: the case's smoother is its own). */
static void test_runtime_error_and_case_equals_section(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    char out[8192];
    int rc = tu_run(out, sizeof out,
                    "%s run %s/configs/paper.yaml --runs 1 --jobs 1 --set estimator.type=ukf --set "
                    "estimator.kappa=-3.9 --set estimator.beta=0 --set ilc.iterations=1 --set "
                    "sampling.N=300 -q -o %s/npd.csv",
                    EILC_BINARY, EILC_SOURCE_DIR, dir);
    assert_int_equal(rc, 1);
    if (!strstr(out, "case 'Test 1', run 0, iteration 0, t = ") ||
        !strstr(out, "the UKF's covariance P(t|t-1) is not positive definite"))
        fail_msg("%s", out);
    const char *common = "--runs 2 --jobs 1 -q --set ilc.iterations=2 --set sampling.N=250";
    rc = tu_run(out, sizeof out,
                "%s run %s/configs/paper.yaml %s --set 'cases=[{name: u, estimator: {type: ukf, "
                "kappa: 1}}, {name: p, estimator: {type: pf, particles: 150, resampling: "
                "multinomial}}, {name: s, estimator: {type: ekf, smoother: rts}}]' -o %s/cases.csv",
                EILC_BINARY, EILC_SOURCE_DIR, common, dir);
    if (rc != 0)
        fail_msg("%s", out);
    const char *sets[] = {"--set estimator.type=ukf --set estimator.kappa=1 --set 'cases=[{name: u}]'",
                          "--set estimator.type=pf --set estimator.particles=150 --set "
                          "estimator.resampling=multinomial --set 'cases=[{name: p}]'",
                          "--set estimator.smoother=rts --set 'cases=[{name: s}]'"};
    char *all = NULL;
    {
        char path[512];
        snprintf(path, sizeof path, "%s/cases.csv", dir);
        all = tu_read_file(path);
        assert_non_null(all);
    }
    for (int i = 0; i < 3; i++) {
        rc = tu_run(out, sizeof out, "%s run %s/configs/paper.yaml %s %s -o %s/one%d.csv",
                    EILC_BINARY, EILC_SOURCE_DIR, common, sets[i], dir, i);
        if (rc != 0)
            fail_msg("%s", out);
        char path[512];
        snprintf(path, sizeof path, "%s/one%d.csv", dir, i);
        char *one = tu_read_file(path);
        assert_non_null(one);
        /* every data row of the single-estimator file is in the per-case file */
        int rows = 0;
        for (char *line = strtok(one, "\n"); line; line = strtok(NULL, "\n")) {
            if (line[0] == '#' || strncmp(line, "case,", 5) == 0)
                continue;
            char want[1024];
            snprintf(want, sizeof want, "\n%s\n", line);
            if (!strstr(all, want))
                fail_msg("row %s of the %s run is not in the per-case file:\n%s", line,
                         (const char *[]){"ukf", "pf", "ekf + rts"}[i], all);
            rows++;
        }
        assert_int_equal(rows, 2 * 3);
        free(one);
    }
    free(all);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_resampling),      cmocka_unit_test(test_systematic_textbook),
        cmocka_unit_test(test_pf_approaches_kf),
        cmocka_unit_test(test_all_weights_zero), cmocka_unit_test(test_est_keys),
        cmocka_unit_test(test_joint_end_to_end), cmocka_unit_test(test_pf_traces),
        cmocka_unit_test(test_case_estimator_keys), cmocka_unit_test(test_case_estimators_jobs),
        cmocka_unit_test(test_particles_memory_check),
        cmocka_unit_test(test_runtime_error_and_case_equals_section),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/*
 * plant.type integrator (src/plants/integrator/integrator.c), the smallest plant: eilc run's
 * rows against an independent computation written here from the definition — the moving-average
 * reference, the plant's noise from eilc's streams (v(t), then w(t)), the Kalman filter in
 * Joseph form, the covariance weights scaled by their value at t = 0, the update (33) solved
 * by a dense Cholesky factorisation of H = T'WT + (Wu + lambda) I with T(t, j) = 1 for t > j,
 * and rho, rmse, rmse_est with the sums from t = 1. Both solvers; tolerance 1e-9 relative (the
 * filter's gain is a Cholesky solve in eilc, a division here). Also: its keys load, write and
 * read back, and a key of another plant type or a controller section is refused.
 */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/rng.h"

#define BIN EILC_BINARY

enum { N = 60, K = 4, RUNS = 2 };

static const char yaml[] = "plant: {type: integrator, process_noise_var: 4.0e-4, "
                           "measurement_noise_var: 2.5e-3, x0: 0.05}\n"
                           "estimator: {Q: 1.0e-4, R: 4.0e-3, P0: 0.5, x0: -0.02}\n"
                           "sampling: {N: 60}\n"
                           "reference: {amplitude: 0.3, fir_length: 7, fir_passes: 3}\n"
                           "ilc: {iterations: 4, Wu: 0.05, lambda: 0.5}\n"
                           "montecarlo: {runs: 2, seed: 11}\n";

/* the moving average of length L, zero initial state, passes times over a step */
static void reference(double a, int L, int passes, double *r)
{
    double x[N], y[N];
    for (int t = 0; t < N; t++)
        x[t] = a;
    for (int p = 0; p < passes; p++) {
        for (int t = 0; t < N; t++) {
            double s = 0.0;
            for (int i = t - L + 1 < 0 ? 0 : t - L + 1; i <= t; i++)
                s += x[i];
            y[t] = s / L;
        }
        memcpy(x, y, sizeof x);
    }
    memcpy(r, x, sizeof x);
}

/* one trial: the true z and the filter's z_hat = x_hat(t|t) with P(t|t) */
static void trial(const double *u, long m, long k, double *z, double *zh, double *P)
{
    const double qw = 4.0e-4, rv = 2.5e-3, Q = 1.0e-4, R = 4.0e-3;
    eilc_rng g;
    eilc_rng_stream(&g, 11, (uint64_t)m, (uint64_t)k);
    double x = 0.05, xh = -0.02, p = 0.5;
    for (int t = 0; t < N; t++) {
        const double v = sqrt(rv) * eilc_rng_normal(&g);
        const double w = sqrt(qw) * eilc_rng_normal(&g);
        const double y = x + v;
        const double gain = p / (p + R); /* K = P H' (H P H' + R)^-1 */
        xh += gain * (y - xh);
        p = (1 - gain) * p * (1 - gain) + gain * R * gain; /* Joseph form */
        z[t] = x;
        zh[t] = xh;
        P[t] = p;
        x = x + u[t] + w;
        xh = xh + u[t];
        p = p + Q;
    }
}

/* Cholesky of the n x n SPD matrix A (column-major) in place, then solve A x = b in b */
static void chol_solve(int n, double *A, double *b)
{
    for (int j = 0; j < n; j++) {
        double d = A[j * n + j];
        for (int k = 0; k < j; k++)
            d -= A[k * n + j] * A[k * n + j];
        assert_true(d > 0);
        A[j * n + j] = sqrt(d);
        for (int i = j + 1; i < n; i++) {
            double s = A[j * n + i];
            for (int k = 0; k < j; k++)
                s -= A[k * n + i] * A[k * n + j];
            A[j * n + i] = s / A[j * n + j];
        }
    }
    for (int i = 0; i < n; i++) { /* L y = b */
        double s = b[i];
        for (int k = 0; k < i; k++)
            s -= A[k * n + i] * b[k];
        b[i] = s / A[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) { /* L' x = y */
        double s = b[i];
        for (int k = i + 1; k < n; k++)
            s -= A[i * n + k] * b[k];
        b[i] = s / A[i * n + i];
    }
}

/* the rows of run m: rho, rmse, rmse_est for k = 0..K */
static void run(long m, double rows[K + 1][3])
{
    const double Wu = 0.05, lambda = 0.5;
    double r[N], u[N] = {0}, z[N], zh[N], P[N], W[N], e[N];
    static double H[N * N];
    reference(0.3, 7, 3, r);
    double sum0 = 0.0;
    for (int k = 0; k <= K; k++) {
        trial(u, m, k, z, zh, P);
        double s = 0.0, se = 0.0;
        for (int t = 0; t < N; t++) {
            e[t] = r[t] - zh[t];
            if (t >= 1) {
                s += (r[t] - z[t]) * (r[t] - z[t]);
                se += e[t] * e[t];
            }
        }
        if (k == 0)
            sum0 = s;
        rows[k][0] = k == 0 ? 100.0 : 100.0 * sqrt(s) / sqrt(sum0);
        rows[k][1] = sqrt(s / (N - 1));
        rows[k][2] = sqrt(se / (N - 1));
        if (k == K)
            break;
        /* W = 1/P(t|t) scaled by its value at t = 0; T(t, j) = 1 for t > j */
        for (int t = 0; t < N; t++)
            W[t] = (1.0 / P[t]) / (1.0 / P[0]);
        /* H = T'WT + (Wu + lambda) I, rhs = (lambda I + T'WT) u + T'W e */
        double rhs[N];
        for (int i = 0; i < N; i++) {
            for (int j = 0; j < N; j++) {
                double s2 = 0.0;
                for (int t = (i > j ? i : j) + 1; t < N; t++)
                    s2 += W[t];
                H[j * N + i] = s2 + (i == j ? Wu + lambda : 0.0);
            }
            double te = 0.0;
            for (int t = i + 1; t < N; t++)
                te += W[t] * e[t];
            rhs[i] = te + lambda * u[i];
        }
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++)
                rhs[i] += (H[j * N + i] - (i == j ? Wu + lambda : 0.0)) * u[j];
        chol_solve(N, H, rhs);
        memcpy(u, rhs, sizeof u);
    }
}

static void test_rows_are_the_definition(void **state)
{
    (void)state;
    const char *cfg = tu_write_temp("integrator.yaml", yaml);
    const char *dir = tu_temp_dir();
    double want[RUNS][K + 1][3];
    for (long m = 0; m < RUNS; m++)
        run(m, want[m]);
    const char *solvers[] = {"lifted", "riccati"};
    for (int s = 0; s < 2; s++) {
        char out[4096], csv[600];
        snprintf(csv, sizeof csv, "%s/integrator_%s.csv", dir, solvers[s]);
        int rc = tu_run(out, sizeof out, "%s run %s -q -j 1 -o %s --set ilc.solver=%s", BIN, cfg,
                        csv, solvers[s]);
        if (rc != 0)
            fail_msg("eilc run (%s): %s", solvers[s], out);
        FILE *f = fopen(csv, "r");
        assert_non_null(f);
        char line[512];
        int rows = 0;
        double worst = 0.0;
        while (fgets(line, sizeof line, f)) {
            char name[32];
            long m, k;
            double v[3];
            if (sscanf(line, "%31[^,],%ld,%ld,%lf,%lf,%lf", name, &m, &k, &v[0], &v[1], &v[2]) != 6)
                continue;
            assert_true(m >= 0 && m < RUNS && k >= 0 && k <= K);
            for (int i = 0; i < 3; i++) {
                const double d = fabs(v[i] - want[m][k][i]) / fmax(fabs(want[m][k][i]), 1e-300);
                worst = fmax(worst, d);
                if (d > 1e-9)
                    fail_msg("%s: run %ld, k = %ld, column %d: eilc %.17g, definition %.17g",
                             solvers[s], m, k, i, v[i], want[m][k][i]);
            }
            rows++;
        }
        fclose(f);
        assert_int_equal(rows, RUNS * (K + 1));
        print_message("integrator, %s: %d rows, worst relative difference %.2e\n", solvers[s],
                      rows, worst);
    }
}

/* Its keys: the effective file loads back to the same hash; another plant type's key and a
 * controller section are refused, located. */
static void test_keys(void **state)
{
    (void)state;
    const char *cfg = tu_write_temp("integrator_keys.yaml", yaml);
    const char *dir = tu_temp_dir();
    char out[8192], csv[600], eff[600];
    snprintf(csv, sizeof csv, "%s/k.csv", dir);
    snprintf(eff, sizeof eff, "%s/k.effective.yaml", dir);
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q -o %s --runs 1 --set ilc.iterations=1",
                            BIN, cfg, csv),
                     0);
    char *text = tu_read_file(eff);
    assert_non_null(text);
    assert_non_null(strstr(text, "  type: integrator\n  process_noise_var: 0.0004\n"));
    assert_non_null(strstr(text, "  Q: 0.0001\n  R: 0.004\n  P0: 0.5\n  x0: -0.02\n"));
    char hash[40];
    const char *h = strstr(text, "# config-hash: ");
    assert_non_null(h);
    snprintf(hash, sizeof hash, "%.31s", h);
    free(text);
    char csv2[600];
    snprintf(csv2, sizeof csv2, "%s/k2.csv", dir);
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q -o %s --runs 1 --set ilc.iterations=1",
                            BIN, eff, csv2),
                     0);
    snprintf(eff, sizeof eff, "%s/k2.effective.yaml", dir);
    text = tu_read_file(eff);
    assert_non_null(strstr(text, hash));
    free(text);

    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q -o %s --set plant.k1=2", BIN, cfg,
                            csv),
                     2);
    assert_non_null(strstr(out, "plant.k1: unknown key"));
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q -o %s --set controller.kp=2", BIN, cfg,
                            csv),
                     2);
    assert_non_null(strstr(out, "controller: {mapping}: not used with plant.type integrator"));
    assert_int_equal(tu_run(out, sizeof out, "%s run %s -q -o %s --set estimator.type=ekf", BIN,
                            cfg, csv),
                     2);
    assert_non_null(strstr(out, "estimator.type: ekf: an estimator of plant.type flexible_joint"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rows_are_the_definition),
        cmocka_unit_test(test_keys),
    };
    return cmocka_run_group_tests_name("integrator", tests, NULL, NULL);
}

/* Stationary Kalman filter (dare.h). P is checked against the scalar closed form and against the
 * limit of the Riccati difference equation (the plain KF covariance recursion from P = I, written
 * here independently with loops and a dgesv solve); K against an independent dgesv solve; Pf
 * against the short update P - K C P; every failure mode provokes its status and message. */
#include "testutil.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "math/dare.h"
#include "math/linalg.h"

#define NMAX 6

/* --- 1. scalar closed form ------------------------------------------------------------------ */

/* P = a^2 P - a^2 c^2 P^2 / (c^2 P + r) + g^2 q  <=>  c^2 P^2 + b P - g^2 q r = 0,
 * b = r (1 - a^2) - g^2 q c^2; the positive root, without cancellation. */
static double scalar_root(double a, double c, double g, double q, double r)
{
    double b = r * (1 - a * a) - g * g * q * c * c, d = sqrt(b * b + 4 * c * c * g * g * q * r);
    return b > 0 ? 2 * g * g * q * r / (b + d) : (d - b) / (2 * c * c);
}

static void test_scalar_closed_form(void **state)
{
    (void)state;
    /* a, c, g, q, r: stable, unstable (|a| > 1), marginal (a = 1), small and large P */
    const double cases[][5] = {
        {0.9, 1, 1, 0.1, 1},       {1.5, 1, 1, 1, 0.5}, {-2, 0.5, 1, 0.01, 2}, {1, 1, 1, 1, 1},
        {0.3, 2, 0.5, 1e-3, 1e-2}, {5, 0.1, 2, 3, 0.2}, {-0.99, 3, 1, 1e-6, 1}};
    double worst = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double a = cases[i][0], c = cases[i][1], g = cases[i][2], q = cases[i][3], r = cases[i][4];
        double P, K, Pf, ref = scalar_root(a, c, g, q, r);
        eilc_dare_info info;
        eilc_error err = EILC_ERROR_INIT;
        assert_int_equal(eilc_dare_kf(1, 1, 1, &a, &c, &g, &q, &r, &P, &K, &Pf, &info, &err),
                         EILC_OK);
        /* relative 1e-12 on P, on K = P c / (c^2 P + r) and on Pf = P r / (c^2 P + r) */
        double dev = fabs(P - ref) / ref;
        dev = fmax(dev, fabs(K - ref * c / (c * c * ref + r)) / fabs(ref * c / (c * c * ref + r)));
        dev = fmax(dev, fabs(Pf - ref * r / (c * c * ref + r)) / (ref * r / (c * c * ref + r)));
        assert_true(dev <= 1e-12);
        assert_true(info.spectral_radius < 1.0);
        assert_close(info.spectral_radius, fabs(a * (1 - K * c)), 1e-12);
        worst = fmax(worst, dev);
        eilc_error_free(&err);
    }
    print_message("scalar: max relative deviation from the closed form %.3g\n", worst);
}

/* --- 2./3. random systems against the Riccati difference equation -------------------------- */

typedef struct {
    int nx, ny, nw;
    double rho; /* spectral radius A is scaled to (> 1: unstable) */
    uint64_t seed;
    double rscale; /* R multiplied by this (large: little information, slow closed loop) */
} dare_case;

typedef struct {
    double A[NMAX * NMAX], C[2 * NMAX], G[NMAX * NMAX], Q[NMAX * NMAX], R[4];
} sys_t;

static double spectral_radius(int n, const double *M)
{
    double T[NMAX * NMAX], wr[NMAX], wi[NMAX], rho = 0;
    memcpy(T, M, sizeof(double) * (size_t)(n * n));
    assert_int_equal(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', n, T, n, wr, wi, NULL, 1, NULL, 1),
                     0);
    for (int i = 0; i < n; i++)
        rho = fmax(rho, hypot(wr[i], wi[i]));
    return rho;
}

/* Q = M M' + 0.1 I (k x k) from random M */
static void random_spd(int k, uint64_t *s, double *Q)
{
    double M[NMAX * NMAX];
    for (int i = 0; i < k * k; i++)
        M[i] = tu_uniform(s);
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) {
            double v = i == j ? 0.1 : 0.0;
            for (int p = 0; p < k; p++)
                v += EILC_AT(M, k, i, p) * EILC_AT(M, k, j, p);
            EILC_AT(Q, k, i, j) = v;
        }
}

static void make_system(const dare_case *c, sys_t *sy)
{
    uint64_t s = c->seed;
    int n = c->nx;
    for (int i = 0; i < n * n; i++)
        sy->A[i] = tu_uniform(&s);
    double scale = c->rho / spectral_radius(n, sy->A);
    for (int i = 0; i < n * n; i++)
        sy->A[i] *= scale;
    for (int i = 0; i < c->ny * n; i++)
        sy->C[i] = tu_uniform(&s);
    for (int i = 0; i < n * c->nw; i++)
        sy->G[i] = tu_uniform(&s);
    random_spd(c->nw, &s, sy->Q);
    random_spd(c->ny, &s, sy->R);
    for (int i = 0; i < c->ny * c->ny; i++)
        sy->R[i] *= c->rscale;
}

/* Y = S^-1 B (S m x m, B m x n) by dgesv on copies */
static void solve(int m, int n, const double *S, const double *B, double *Y)
{
    double F[4];
    lapack_int ipiv[2];
    memcpy(F, S, sizeof(double) * (size_t)(m * m));
    memcpy(Y, B, sizeof(double) * (size_t)(m * n));
    assert_int_equal(LAPACKE_dgesv(LAPACK_COL_MAJOR, m, n, F, m, ipiv, Y, m), 0);
}

/* Kalman filter covariance recursion P <- A P A' + G Q G' - A P C' (C P C' + R)^-1 C P A' from
 * P = I until the relative change is below 1e-15 (or 200000 steps); returns the steps taken. */
static int riccati_limit(const dare_case *c, const sys_t *sy, double *P)
{
    int n = c->nx, m = c->ny, nw = c->nw;
    double AP[NMAX * NMAX], Pn[NMAX * NMAX], APC[2 * NMAX], CPA[2 * NMAX], S[4], Y[2 * NMAX];
    double GQG[NMAX * NMAX] = {0};
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int a = 0; a < nw; a++)
                for (int b = 0; b < nw; b++)
                    EILC_AT(GQG, n, i, j) += EILC_AT(sy->G, n, i, a) * EILC_AT(sy->Q, nw, a, b) *
                                             EILC_AT(sy->G, n, j, b);
    memset(P, 0, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < n; i++)
        EILC_AT(P, n, i, i) = 1.0;
    for (int step = 1; step <= 200000; step++) {
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                AP[i + n * j] = 0;
                for (int k = 0; k < n; k++)
                    AP[i + n * j] += EILC_AT(sy->A, n, i, k) * EILC_AT(P, n, k, j);
            }
        for (int i = 0; i < n; i++) /* A P C' (n x m) and its transpose C P A' */
            for (int j = 0; j < m; j++) {
                APC[i + n * j] = 0;
                for (int k = 0; k < n; k++)
                    APC[i + n * j] += AP[i + n * k] * EILC_AT(sy->C, m, j, k);
                CPA[j + m * i] = APC[i + n * j];
            }
        for (int i = 0; i < m; i++)
            for (int j = 0; j < m; j++) {
                S[i + m * j] = EILC_AT(sy->R, m, i, j);
                for (int k = 0; k < n; k++)
                    for (int l = 0; l < n; l++)
                        S[i + m * j] +=
                            EILC_AT(sy->C, m, i, k) * EILC_AT(P, n, k, l) * EILC_AT(sy->C, m, j, l);
            }
        solve(m, n, S, CPA, Y); /* Y = S^-1 C P A' */
        double dmax = 0, pmax = 0;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double v = EILC_AT(GQG, n, i, j);
                for (int k = 0; k < n; k++)
                    v += AP[i + n * k] * EILC_AT(sy->A, n, j, k);
                for (int k = 0; k < m; k++)
                    v -= APC[i + n * k] * Y[k + m * j];
                Pn[i + n * j] = v;
            }
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double v = 0.5 * (Pn[i + n * j] + Pn[j + n * i]);
                dmax = fmax(dmax, fabs(v - EILC_AT(P, n, i, j)));
                pmax = fmax(pmax, fabs(v));
                EILC_AT(P, n, i, j) = v;
            }
        if (dmax <= 1e-15 * pmax)
            return step;
    }
    return -1;
}

typedef struct {
    double P[NMAX * NMAX], K[2 * NMAX], Pf[NMAX * NMAX];
    eilc_dare_info info;
} dare_out;

static void solve_case(const dare_case *c, sys_t *sy, dare_out *o)
{
    make_system(c, sy);
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_dare_kf(c->nx, c->ny, c->nw, sy->A, sy->C, sy->G, sy->Q, sy->R, o->P,
                                  o->K, o->Pf, &o->info, &err);
    if (st != EILC_OK)
        fail_msg("eilc_dare_kf: %s: %s", eilc_strerror(st), eilc_error_text(&err));
    eilc_error_free(&err);
}

static const dare_case cases[] = {
    {2, 1, 1, 0.8, 11, 1},     {2, 2, 2, 1.3, 12, 1},    {4, 1, 4, 0.95, 13, 1},
    {4, 2, 1, 1.2, 14, 1},     {4, 1, 1, 1.4, 15, 1},    {6, 1, 6, 1.1, 16, 1},
    {6, 2, 1, 0.7, 17, 1},     {6, 2, 6, 1.5, 18, 1},    {6, 1, 1, 1.25, 19, 1},
    {4, 1, 1, 0.999, 20, 1e4}, {6, 2, 6, 1.02, 21, 1e4},
};

static void test_random_system(void **state)
{
    const dare_case *c = *state;
    int n = c->nx, m = c->ny;
    sys_t sy;
    dare_out o;
    solve_case(c, &sy, &o);

    /* P equals the limit of the Riccati difference equation, 1e-9 relative */
    double Pref[NMAX * NMAX];
    int steps = riccati_limit(c, &sy, Pref);
    assert_true(steps > 0);
    double devP = tu_rel_diff(o.P, Pref, (size_t)(n * n));
    assert_true(devP <= 1e-9);
    /* residual of the DARE 1e-12; stabilising: spectral radius < 1 */
    assert_true(o.info.residual <= 1e-12);
    assert_true(o.info.spectral_radius < 1.0);

    /* P and Pf exactly symmetric and positive definite (Cholesky succeeds) */
    double L[NMAX * NMAX];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            assert_true(EILC_AT(o.P, n, i, j) == EILC_AT(o.P, n, j, i));
            assert_true(EILC_AT(o.Pf, n, i, j) == EILC_AT(o.Pf, n, j, i));
        }
    memcpy(L, o.P, sizeof L);
    assert_int_equal(eilc_small_chol(n, L), EILC_OK);
    memcpy(L, o.Pf, sizeof L);
    assert_int_equal(eilc_small_chol(n, L), EILC_OK);

    /* K = P C' (C P C' + R)^-1: K' = S^-1 C P by dgesv, 1e-10 relative */
    double CP[2 * NMAX], S[4], Kt[2 * NMAX], Kref[2 * NMAX];
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++) {
            CP[i + m * j] = 0;
            for (int k = 0; k < n; k++)
                CP[i + m * j] += EILC_AT(sy.C, m, i, k) * EILC_AT(o.P, n, k, j);
        }
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            S[i + m * j] = EILC_AT(sy.R, m, i, j);
            for (int k = 0; k < n; k++)
                S[i + m * j] += CP[i + m * k] * EILC_AT(sy.C, m, j, k);
        }
    solve(m, n, S, CP, Kt);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < m; j++)
            Kref[i + n * j] = Kt[j + m * i];
    double devK = tu_rel_diff(o.K, Kref, (size_t)(n * m));
    assert_true(devK <= 1e-10);

    /* the reported radius is that of A (I - K C) with the test's K, 1e-10 */
    double Acl[NMAX * NMAX];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double v = EILC_AT(sy.A, n, i, j);
            for (int k = 0; k < n; k++)
                for (int l = 0; l < m; l++)
                    v -= EILC_AT(sy.A, n, i, k) * Kref[k + n * l] * EILC_AT(sy.C, m, l, j);
            Acl[i + n * j] = v;
        }
    assert_close(o.info.spectral_radius, spectral_radius(n, Acl), 1e-10);
    print_message("nx %d ny %d nw %d rho(A) %g R x%g: %d doublings, residual %.2e, radius %.4f, "
                  "|P - RDE limit (%d steps)| %.2e, |K - dgesv| %.2e\n",
                  n, m, c->nw, c->rho, c->rscale, o.info.iterations, o.info.residual,
                  o.info.spectral_radius, steps, devP, devK);
}

/* 3. Pf (Joseph form) equals the short measurement update P - K C P, 1e-10 relative */
static void test_filtered_covariance(void **state)
{
    (void)state;
    double worst = 0;
    for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ci++) {
        const dare_case *c = &cases[ci];
        int n = c->nx, m = c->ny;
        sys_t sy;
        dare_out o;
        solve_case(c, &sy, &o);
        double ref[NMAX * NMAX];
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double v = EILC_AT(o.P, n, i, j);
                for (int k = 0; k < m; k++)
                    for (int l = 0; l < n; l++)
                        v -= EILC_AT(o.K, n, i, k) * EILC_AT(sy.C, m, k, l) * EILC_AT(o.P, n, l, j);
                ref[i + n * j] = v;
            }
        double dev = tu_rel_diff(o.Pf, ref, (size_t)(n * n));
        assert_true(dev <= 1e-10);
        worst = fmax(worst, dev);
    }
    print_message("Pf vs P - K C P: max relative deviation %.3g\n", worst);
}

/* --- 4. errors ------------------------------------------------------------------------------ */

static void expect_error(int n, int m, const double *A, const double *C, const double *R, double q,
                         eilc_status want, const char *text)
{
    double G[4] = {1, 0, 0, 1}, Q[4] = {q, 0, 0, q}, P[4], K[4], Pf[4];
    eilc_error err = EILC_ERROR_INIT;
    eilc_dare_info info;
    assert_int_equal(eilc_dare_kf(n, m, n, A, C, G, Q, R, P, K, Pf, &info, &err), want);
    assert_int_equal(err.code, want);
    if (!strstr(eilc_error_text(&err), text))
        fail_msg("message '%s' does not mention '%s'", eilc_error_text(&err), text);
    print_message("%s\n", eilc_error_text(&err));
    eilc_error_free(&err);
}

/* An unstable mode the noise does not excite (q = 0, |a| > 1): the doubling, which starts at
 * P = 0, stays there (not stabilising); the fallback recursion from P = I finds the stabilising
 * P = (a^2 - 1) r / c^2 (the positive root of P = a^2 P r / (c^2 P + r)). */
static void test_unstable_mode_without_noise(void **state)
{
    (void)state;
    const double as[] = {2.0, -1.5, 1.01};
    for (int i = 0; i < 3; i++) {
        double a = as[i], c = 0.7, g = 1, q = 0, r = 0.3, P, K, Pf;
        eilc_error err = EILC_ERROR_INIT;
        eilc_dare_info info;
        assert_int_equal(eilc_dare_kf(1, 1, 1, &a, &c, &g, &q, &r, &P, &K, &Pf, &info, &err),
                         EILC_OK);
        double want = (a * a - 1.0) * r / (c * c);
        print_message("a = %g, q = 0: P = %.17g (closed form %.17g), radius %.6g\n", a, P, want,
                      info.spectral_radius);
        assert_true(fabs(P - want) <= 1e-10 * want);
        assert_true(fabs(info.spectral_radius - 1.0 / fabs(a)) <= 1e-9); /* |a| r / (c^2 P + r) */
        eilc_error_free(&err);
    }
}

static void test_errors(void **state)
{
    (void)state;
    const double A2[4] = {0.5, 0, 0, 0.3}, C2[4] = {1, 0, 0, 1};
    /* R not positive definite: indefinite 2 x 2, and zero scalar */
    const double Rbad[4] = {1, 2, 2, 1}, a = 0.5, c = 1, zero = 0;
    expect_error(2, 2, A2, C2, Rbad, 1, EILC_STATUS_NOT_PD, "R is not positive definite");
    expect_error(1, 1, &a, &c, &zero, 1, EILC_STATUS_NOT_PD, "R is not positive definite");

    /* not detectable: the unstable mode 1.5 is unobservable from C = [0 1] */
    const double Au[4] = {1.5, 0, 0, 0.5}, C01[2] = {0, 1}, r = 1;
    expect_error(2, 1, Au, C01, &r, 1, EILC_STATUS_NO_SOLUTION, "no stabilising solution");
    expect_error(2, 1, Au, C01, &r, 1, EILC_STATUS_NO_SOLUTION, "not detectable");
    /* unobservable mode on the unit circle: P grows without bound, linearly */
    const double Am[4] = {1, 0, 0, 0.5};
    expect_error(2, 1, Am, C01, &r, 1, EILC_STATUS_NO_SOLUTION, "no convergence");
    /* a marginal mode (a = 1) not excited by noise: P -> 0 like 1/t, A (I - K C) -> 1: none */
    const double a1 = 1;
    expect_error(1, 1, &a1, &c, &r, 0, EILC_STATUS_NO_SOLUTION, "spectral radius");
    expect_error(1, 1, &a1, &c, &r, 0, EILC_STATUS_NO_SOLUTION, "recursion from P = I");
    /* non-finite input, bad sizes, NULL matrices */
    const double anan = NAN;
    expect_error(1, 1, &anan, &c, &r, 1, EILC_STATUS_NONFINITE, "non-finite entry in A");
    expect_error(0, 1, &a, &c, &r, 1, EILC_ERR_BUG, "bad arguments");
    double P, K, Pf, g = 1, q = 1;
    assert_int_equal(eilc_dare_kf(1, 1, 1, &a, NULL, &g, &q, &r, &P, &K, &Pf, NULL, NULL),
                     EILC_ERR_BUG);
}

int main(void)
{
    enum { NC = sizeof cases / sizeof cases[0] };
    static char names[NC][64];
    struct CMUnitTest tests[NC + 4];
    tests[0] = (struct CMUnitTest)cmocka_unit_test(test_scalar_closed_form);
    for (int i = 0; i < NC; i++) {
        snprintf(names[i], sizeof names[i], "random_nx%d_ny%d_nw%d_rho%g_R%g", cases[i].nx,
                 cases[i].ny, cases[i].nw, cases[i].rho, cases[i].rscale);
        tests[i + 1] =
            (struct CMUnitTest){names[i], test_random_system, NULL, NULL, (void *)&cases[i]};
    }
    tests[NC + 1] = (struct CMUnitTest)cmocka_unit_test(test_filtered_covariance);
    tests[NC + 2] = (struct CMUnitTest)cmocka_unit_test(test_errors);
    tests[NC + 3] = (struct CMUnitTest)cmocka_unit_test(test_unstable_mode_without_noise);
    return cmocka_run_group_tests(tests, NULL, NULL);
}

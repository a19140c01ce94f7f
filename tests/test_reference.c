/* Reference signal of Section 6: four passes of MA100 over a step, checked by hand.
 * Closed form for t < L: r(t) = a C(t+4, 4) / L^4 (the step convolved with four boxes);
 * r is the CDF of a sum of four uniforms on {0..L-1}, so r(t) + r(4(L-1)-1-t) = a.
 * Long windows take the compensated running sum: it equals a direct sum computed here to 1e-13
 * relative to max |y|, on steps, random data and data spanning many decades, and the closed
 * form with L = 1000. */
#include "testutil.h"

#include <math.h>

#include "experiment/reference.h"

static double binom4(double n)
{
    return n * (n - 1) * (n - 2) * (n - 3) / 24.0;
}

static void test_four_passes_of_ma100(void **state)
{
    (void)state;
    enum { N = 1000 };
    static double r[N], work[N];
    const double a = 0.25;
    eilc_reference_fir_step(a, 100, 4, N, r, work);
    assert_close(r[0], a / 1e8, 1e-12);
    assert_close(r[1], a * 5 / 1e8, 1e-12);
    assert_close(r[50], a * binom4(54) / 1e8, 1e-12);
    assert_close(r[99], a * binom4(103) / 1e8, 1e-12);
    /* symmetric around the midpoint t = 198: r(197) + r(198) = a */
    assert_close(r[197] + r[198], a, 1e-13);
    assert_close(r[100] + r[295], a, 1e-13);
    /* r(395) = a (1 - 1/L^4), r(t) = a from t = 396 on */
    assert_close(r[395], a * (1 - 1e-8), 1e-13);
    assert_close(r[396], a, 1e-14);
    assert_close(r[999], a, 1e-14);
    assert_true(r[395] < a);
    /* monotone non-decreasing */
    for (int t = 1; t < N; t++)
        assert_true(r[t] >= r[t - 1] - 1e-17);
}

static void test_passes_and_length(void **state)
{
    (void)state;
    double r[8], work[8];
    eilc_reference_fir_step(2.0, 3, 0, 8, r, work); /* no filtering: the step itself */
    for (int t = 0; t < 8; t++)
        assert_close(r[t], 2.0, 1e-15);
    eilc_reference_fir_step(2.0, 3, 1, 8, r, work); /* one pass: a ramp over 3 samples */
    assert_close(r[0], 2.0 / 3, 1e-15);
    assert_close(r[1], 4.0 / 3, 1e-15);
    assert_close(r[2], 2.0, 1e-15);
    assert_close(r[7], 2.0, 1e-15);
    eilc_reference_fir_step(1.0, 1, 4, 8, r, work); /* L = 1 is the identity filter */
    assert_close(r[0], 1.0, 1e-15);
}

/* The moving average summed directly, in the test (O(N L)). */
static void direct_average(const double *x, long N, long L, double *y)
{
    for (long t = 0; t < N; t++) {
        double s = 0.0;
        for (long i = t - L + 1 < 0 ? 0 : t - L + 1; i <= t; i++)
            s += x[i];
        y[t] = s / (double)L;
    }
}

static double max_abs(const double *v, long n)
{
    double m = 0.0;
    for (long i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

static void test_running_sum_equals_direct(void **state)
{
    (void)state;
    enum { N = 20000 };
    static double x[N], y[N], yd[N];
    const long lengths[] = {EILC_MA_DIRECT_MAX + 1, 1000, 7919, N, 3 * N};
    uint64_t s = 99;
    for (int kind = 0; kind < 3; kind++) {
        for (long t = 0; t < N; t++) {
            double u = tu_uniform(&s);
            x[t] = kind == 0 ? 0.25 : kind == 1 ? u : u * pow(10.0, 8.0 * tu_uniform(&s));
        }
        for (size_t k = 0; k < sizeof lengths / sizeof lengths[0]; k++) {
            const long L = lengths[k];
            eilc_moving_average(x, N, L, y);
            direct_average(x, N, L, yd);
            double dev = 0.0;
            for (long t = 0; t < N; t++)
                dev = fmax(dev, fabs(y[t] - yd[t]));
            if (dev > 1e-13 * max_abs(yd, N))
                fail_msg("data %d, L = %ld: running sum differs from the direct sum by %.3g "
                         "(max |y| %.3g)",
                         kind, L, dev, max_abs(yd, N));
        }
    }
    /* a short window is the direct sum itself, bit for bit */
    eilc_moving_average(x, N, EILC_MA_DIRECT_MAX, y);
    direct_average(x, N, EILC_MA_DIRECT_MAX, yd);
    assert_memory_equal(y, yd, sizeof y);
}

static void test_long_window_closed_form(void **state)
{
    (void)state;
    enum { N = 5000, L = 1000 };
    static double r[N], work[N];
    const double a = 0.25, L4 = 1e12;
    eilc_reference_fir_step(a, L, 4, N, r, work);
    assert_close(r[0], a / L4, 1e-12);
    assert_close(r[500], a * binom4(504) / L4, 1e-12);
    assert_close(r[999], a * binom4(1003) / L4, 1e-12);
    assert_close(r[1997] + r[1998], a, 1e-13);
    assert_close(r[3995], a * (1 - 1.0 / L4), 1e-13);
    assert_close(r[3996], a, 1e-14);
    assert_close(r[N - 1], a, 1e-14);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_four_passes_of_ma100),
        cmocka_unit_test(test_passes_and_length),
        cmocka_unit_test(test_running_sum_equals_direct),
        cmocka_unit_test(test_long_window_closed_form),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

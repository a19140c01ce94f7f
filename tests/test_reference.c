/* Reference signal of Section 6: four passes of MA100 over a step, checked by hand.
 * Closed form for t < L: r(t) = a C(t+4, 4) / L^4 (the step convolved with four boxes);
 * r is the CDF of a sum of four uniforms on {0..L-1}, so r(t) + r(4(L-1)-1-t) = a. */
#include "testutil.h"

#include <math.h>

#include "eilc/reference.h"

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_four_passes_of_ma100),
        cmocka_unit_test(test_passes_and_length),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

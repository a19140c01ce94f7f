/* chi2.c against closed forms: chi^2(1) = N(0,1)^2, so P(x) = erf(sqrt(x/2)); chi^2(2) is the
 * exponential, x_p = -2 ln(1 - p); for even nu = 2m, P(x) = 1 - e^(-x/2) sum_{j<m} (x/2)^j / j!
 * (Abramowitz & Stegun 26.4.21); table values (A&S Table 26.8). Tolerances stated per check. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "math/chi2.h"

/* 1 - e^(-x/2) sum_{j<m} (x/2)^j / j!, summed in long double */
static double cdf_even(int m, double x)
{
    long double term = 1.0L, sum = 1.0L, h = 0.5L * x;
    for (int j = 1; j < m; j++) {
        term *= h / j;
        sum += term;
    }
    return (double)(1.0L - expl(-h) * sum);
}

static void test_nu1_closed_form(void **state)
{
    (void)state;
    const double ps[] = {0.005, 0.025, 0.5, 0.975, 0.995};
    for (int i = 0; i < 5; i++) {
        double q = eilc_chi2_quantile(1, ps[i]);
        /* the CDF at the quantile by erf: within 1e-14 of p */
        assert_true(fabs(erf(sqrt(q / 2)) - ps[i]) < 1e-14);
    }
    /* the 97.5 % point: 1.959963984540054^2 */
    double z = 1.959963984540054;
    assert_true(fabs(eilc_chi2_quantile(1, 0.95) - z * z) < 1e-12);
    /* the 2.5 % point (A&S Table 26.8: 0.000982; Wilson-Hilferty gives a negative number) */
    assert_true(fabs(eilc_chi2_quantile(1, 0.025) - 0.000982) < 5e-7);
}

static void test_nu2_closed_form(void **state)
{
    (void)state;
    const double ps[] = {0.005, 0.025, 0.5, 0.975, 0.995};
    for (int i = 0; i < 5; i++) {
        double want = -2.0 * log1p(-ps[i]);
        assert_true(fabs(eilc_chi2_quantile(2, ps[i]) - want) < 1e-14 * want + 1e-300);
    }
}

static void test_even_nu(void **state)
{
    (void)state;
    const int nus[] = {4, 10, 40, 400, 2000};
    const double ps[] = {0.005, 0.025, 0.975, 0.995};
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 4; j++) {
            double q = eilc_chi2_quantile(nus[i], ps[j]);
            /* the independent CDF at the quantile: within 1e-12 of p */
            assert_true(fabs(cdf_even(nus[i] / 2, q) - ps[j]) < 1e-12);
        }
    /* A&S Table 26.8: chi^2(10) 97.5 % = 20.4832 */
    assert_true(fabs(eilc_chi2_quantile(10, 0.975) - 20.4832) < 5e-5);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    assert_true(isnan(eilc_chi2_quantile(0, 0.5)));
    assert_true(isnan(eilc_chi2_quantile(1, 0)));
    assert_true(isnan(eilc_chi2_quantile(1, 1)));
    assert_true(isnan(eilc_gamma_p(-1, 1)));
    assert_true(eilc_gamma_p(2, 0) == 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nu1_closed_form),
        cmocka_unit_test(test_nu2_closed_form),
        cmocka_unit_test(test_even_nu),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

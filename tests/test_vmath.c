/* The particle filter's exp, cosh and tanh over arrays (math/vmath.h, docs/definition.md §8.2):
 * - their accuracy against the C library's long double functions (64-bit significands: their
 *   own error is below a thousandth of a double's unit in the last place) on 3·10⁵ arguments
 *   per function, spread over every range the definition treats apart: within 1.05, 1.5 and
 *   1.5 units in the last place (ulp) of the double nearest the true value (exp, cosh, tanh;
 *   the worst of 8·10⁷ arguments were 1.01, 1.43 and 1.48), and at most 2 ulp from the C
 *   library's double functions;
 * - the special values (±0, ±∞, NaN, the ends of the ranges, saturation, underflow);
 * - the AVX2 kernel against the portable loop, bit for bit, out of place and in place, with
 *   lengths that leave every remainder, and eilc_vmath_sum's sum against the portable values'
 *   sum in index order (skipped where the processor has no AVX2);
 * - the portable loop against tests/reference/ref_vmath.py, a Python transcription of the
 *   definition, bit for bit on 6000 arguments (both NaN or the same bits). */
#include "testutil.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/rng.h"
#include "math/linalg.h"
#include "math/vmath.h"

static const char *const NAMES[3] = {"exp", "cosh", "tanh"};

/* Both NaN (any payload), or the same bits (so +0 and -0 differ). */
static bool same_bits(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

/* |y - ref| in units of the last place of the double nearest ref (ref finite, normal range) */
static double ulps(double y, long double ref)
{
    const double r = (double)ref;
    const double ulp = nextafter(fabs(r), INFINITY) - fabs(r);
    return (double)(fabsl((long double)y - ref) / (long double)ulp);
}

static long double ref_of(eilc_vfun f, double x)
{
    switch (f) {
    case EILC_VEXP:
        return expl((long double)x);
    case EILC_VCOSH:
        return coshl((long double)x);
    case EILC_VTANH:
        return tanhl((long double)x);
    }
    return 0.0L;
}

static double libm_of(eilc_vfun f, double x)
{
    switch (f) {
    case EILC_VEXP:
        return exp(x);
    case EILC_VCOSH:
        return cosh(x);
    case EILC_VTANH:
        return tanh(x);
    }
    return 0.0;
}

/* n arguments: uniform in each of the bands [lo, hi] (both signs where the function is even or
 * odd), and log-uniform magnitudes down to 1e-300 */
static void arguments(eilc_vfun f, double *x, size_t n, uint64_t seed)
{
    static const double bands[][2] = {{-1e-3, 1e-3}, {-0.35, 0.35}, {-1.0, 1.0}, {-3.0, 3.0},
                                      {-25.0, 25.0}, {-708.0, 708.0}};
    eilc_rng g;
    eilc_rng_stream(&g, seed, (uint64_t)f, 0);
    const size_t nb = sizeof bands / sizeof bands[0];
    for (size_t i = 0; i < n; i++) {
        const double u = eilc_rng_uniform(&g);
        if (i % (nb + 1) == nb) {
            const double m = pow(10.0, -300.0 + 300.5 * u);
            x[i] = eilc_rng_uniform(&g) < 0.5 ? -m : m;
        } else {
            const double *b = bands[i % (nb + 1)];
            x[i] = b[0] + (b[1] - b[0]) * u;
        }
        if (f == EILC_VTANH && fabs(x[i]) > 25.0)
            x[i] *= 25.0 / 708.0; /* tanh is ±1 beyond 19: keep its arguments where it is not */
    }
}

static void test_accuracy(void **state)
{
    (void)state;
    enum { N = 300000 };
    double *x = eilc_alloc(N), *y = eilc_alloc(N);
    for (int f = 0; f < 3; f++) {
        arguments((eilc_vfun)f, x, N, 11);
        eilc_vmath((eilc_vfun)f, x, y, N);
        double worst = 0.0, worst_libm = 0.0, at = 0.0;
        for (size_t i = 0; i < N; i++) {
            const long double ref = ref_of((eilc_vfun)f, x[i]);
            if (fabsl(ref) < (long double)DBL_MIN)
                continue; /* tanh of a subnormal: below, with the special values */
            const double e = ulps(y[i], ref);
            if (e > worst) {
                worst = e;
                at = x[i];
            }
            const double r = libm_of((eilc_vfun)f, x[i]);
            const double el = fabs(y[i] - r) / (nextafter(fabs(r), INFINITY) - fabs(r));
            worst_libm = el > worst_libm ? el : worst_libm;
        }
        print_message("%s: at most %.3f ulp from the true value (at %a), %.0f ulp from the C "
                      "library's\n",
                      NAMES[f], worst, at, worst_libm);
        static const double bound[3] = {1.05, 1.5, 1.5};
        if (!(worst <= bound[f]))
            fail_msg("%s(%a): %.3f ulp from the true value (at most %g)", NAMES[f], at, worst,
                     bound[f]);
        assert_true(worst_libm <= 2.0);
    }
    eilc_free(x);
    eilc_free(y);
}

static double one(eilc_vfun f, double x)
{
    double y;
    eilc_vmath(f, &x, &y, 1);
    return y;
}

static void expect(eilc_vfun f, double x, double want)
{
    double got[5], in[5] = {x, x, x, x, x};
    eilc_vmath(f, in, got, 5); /* lanes of a vector and the remainder */
    for (int i = 0; i < 5; i++)
        if (!same_bits(got[i], want))
            fail_msg("%s(%a) = %a, expected %a", NAMES[f], x, got[i], want);
}

static void test_special_values(void **state)
{
    (void)state;
    expect(EILC_VEXP, 0.0, 1.0);
    expect(EILC_VEXP, -0.0, 1.0);
    expect(EILC_VEXP, -INFINITY, 0.0);
    expect(EILC_VEXP, INFINITY, INFINITY);
    expect(EILC_VEXP, -746.5, 0.0);
    expect(EILC_VEXP, -1e300, 0.0);
    expect(EILC_VEXP, 710.0, INFINITY);
    expect(EILC_VEXP, -720.0, exp(-720.0)); /* subnormal: the C library's */
    expect(EILC_VEXP, 709.5, exp(709.5));
    assert_true(isnan(one(EILC_VEXP, NAN)));
    expect(EILC_VCOSH, 0.0, 1.0);
    expect(EILC_VCOSH, -0.0, 1.0);
    expect(EILC_VCOSH, INFINITY, INFINITY);
    expect(EILC_VCOSH, -INFINITY, INFINITY);
    expect(EILC_VCOSH, -709.0, cosh(-709.0));
    expect(EILC_VCOSH, 711.0, INFINITY);
    assert_true(isnan(one(EILC_VCOSH, NAN)));
    expect(EILC_VTANH, 0.0, 0.0);
    expect(EILC_VTANH, -0.0, -0.0);
    expect(EILC_VTANH, INFINITY, 1.0);
    expect(EILC_VTANH, -INFINITY, -1.0);
    expect(EILC_VTANH, 19.5, 1.0);
    expect(EILC_VTANH, -30.0, -1.0);
    expect(EILC_VTANH, 1e300, 1.0);
    expect(EILC_VTANH, 1e-300, 1e-300);
    expect(EILC_VTANH, -0x1p-1070, -0x1p-1070); /* subnormal: tanh x = x */
    assert_true(isnan(one(EILC_VTANH, NAN)));
    /* symmetry: cosh even, tanh odd, bit for bit */
    for (double x = 1e-3; x < 40.0; x *= 1.37) {
        assert_true(same_bits(one(EILC_VCOSH, -x), one(EILC_VCOSH, x)));
        assert_true(same_bits(one(EILC_VTANH, -x), -one(EILC_VTANH, x)));
    }
    /* exp(a) exp(-a) within 4 ulp of 1; tanh and cosh on either side of the switch at |x| = 1 */
    for (double a = 0.01; a < 700.0; a *= 1.91)
        assert_true(fabs(one(EILC_VEXP, a) * one(EILC_VEXP, -a) - 1.0) <= 4 * DBL_EPSILON);
    assert_true(ulps(one(EILC_VTANH, nextafter(1.0, 0.0)), tanhl(nextafterl(1.0L, 0.0L))) <= 2);
    assert_true(ulps(one(EILC_VTANH, 1.0), tanhl(1.0L)) <= 2);
}

static void test_kernel_same_bits(void **state)
{
    (void)state;
    if (!eilc_vmath_avx2(EILC_VEXP, (const double[1]){0.0}, (double[1]){0.0}, 1)) {
        print_message("no AVX2 on this processor or in this build: the portable loop alone\n");
        skip();
    }
    enum { N = 40003 };
    double *x = eilc_alloc(N), *a = eilc_alloc(N), *p = eilc_alloc(N), *in = eilc_alloc(N);
    for (int f = 0; f < 3; f++) {
        arguments((eilc_vfun)f, x, N, 29);
        /* special values scattered over the lanes */
        const double sp[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, -800.0, 709.9, -745.5, 710.0,
                             -0x1p-1070, 1.0, nextafter(1.0, 0.0), 22.0, 44.0, -708.0, 708.0};
        for (size_t k = 0; k < sizeof sp / sizeof sp[0]; k++)
            x[37 * k + k % 4] = sp[k];
        for (size_t n = N - 3; n <= N; n++) { /* every remainder */
            assert_true(eilc_vmath_avx2((eilc_vfun)f, x, a, n));
            eilc_vmath_portable((eilc_vfun)f, x, p, n);
            memcpy(in, x, n * sizeof *x);
            assert_true(eilc_vmath_avx2((eilc_vfun)f, in, in, n));
            for (size_t i = 0; i < n; i++)
                if (!same_bits(a[i], p[i]) || !same_bits(in[i], p[i]))
                    fail_msg("%s(%a): AVX2 %a (in place %a), portable %a", NAMES[f], x[i], a[i],
                             in[i], p[i]);
            /* the sum in the same pass: the portable values' sum in index order */
            const double sa = eilc_vmath_sum((eilc_vfun)f, x, a, n);
            const double sp = eilc_vmath_sum_portable((eilc_vfun)f, x, p, n);
            double plain = 0.0;
            for (size_t i = 0; i < n; i++) {
                plain += p[i];
                if (!same_bits(a[i], p[i]))
                    fail_msg("%s(%a) summed: AVX2 %a, portable %a", NAMES[f], x[i], a[i], p[i]);
            }
            if (!same_bits(sa, sp) || !same_bits(sp, plain))
                fail_msg("%s, n = %zu: sums %a (AVX2), %a (portable), %a (plain)", NAMES[f], n, sa,
                         sp, plain);
        }
    }
    /* a finite sum, as the particle filter's: the weights exp(log w_i - max) */
    eilc_rng g;
    eilc_rng_stream(&g, 7, 7, 7);
    for (size_t i = 0; i < N; i++)
        x[i] = -40.0 * eilc_rng_uniform(&g);
    for (size_t n = N - 3; n <= N; n++) {
        const double sa = eilc_vmath_sum(EILC_VEXP, x, a, n);
        const double sp = eilc_vmath_sum_portable(EILC_VEXP, x, p, n);
        assert_true(isfinite(sa) && sa > 0.0);
        if (!same_bits(sa, sp))
            fail_msg("weights, n = %zu: sums %a (AVX2), %a (portable)", n, sa, sp);
    }
    eilc_free(x);
    eilc_free(a);
    eilc_free(p);
    eilc_free(in);
}

static void test_python_transcription(void **state)
{
    (void)state;
    enum { PER = 2000 };
    double x[3][PER], y[3][PER];
    char in[4096], out[4096], msg[4096];
    snprintf(in, sizeof in, "%s/vmath_in.txt", tu_temp_dir());
    snprintf(out, sizeof out, "%s/vmath_out.txt", tu_temp_dir());
    FILE *fi = fopen(in, "w");
    assert_non_null(fi);
    for (int f = 0; f < 3; f++) {
        arguments((eilc_vfun)f, x[f], PER, 41);
        x[f][7] = -800.0;
        x[f][8] = 709.0;
        x[f][9] = -0.0;
        eilc_vmath_portable((eilc_vfun)f, x[f], y[f], PER);
        for (int i = 0; i < PER; i++)
            fprintf(fi, "%s %a\n", NAMES[f], x[f][i]);
    }
    fclose(fi);
    const int rc = tu_run(msg, sizeof msg,
                          "py=$(%s/tools/python.sh) && \"$py\" %s/reference/ref_vmath.py %s %s",
                          EILC_SOURCE_DIR, EILC_TEST_DATA_DIR, in, out);
    if (rc != 0)
        fail_msg("ref_vmath.py: exit %d: %s", rc, msg);
    FILE *fo = fopen(out, "r");
    assert_non_null(fo);
    char line[128];
    for (int f = 0; f < 3; f++)
        for (int i = 0; i < PER; i++) {
            assert_non_null(fgets(line, sizeof line, fo));
            const double want = strtod(line, NULL);
            if (!same_bits(y[f][i], want))
                fail_msg("%s(%a): eilc %a, ref_vmath.py %a", NAMES[f], x[f][i], y[f][i], want);
        }
    fclose(fo);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accuracy),
        cmocka_unit_test(test_special_values),
        cmocka_unit_test(test_kernel_same_bits),
        cmocka_unit_test(test_python_transcription),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* The particle filter's normals, the 256-layer ziggurat (docs/definition.md §8.1): its tables
 * against their defining equations (equal areas, the closure at the top, r found again by
 * bisection), and its draws from a fixed stream against N(0, 1): moments, a Kolmogorov-Smirnov
 * and a chi-square test over 10^6 draws, the tail beyond r (its mass and its shape) over 10^7.
 * Thresholds are five standard errors of each statistic (KS: the 0.1 % critical value), so a
 * correct generator fails none of them but by a one-in-a-million chance, and the seed is fixed. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/rng.h"

static double f(double x)
{
    return exp(-0.5 * x * x);
}

/* Phi(x) = P(X <= x), X ~ N(0, 1) */
static double Phi(double x)
{
    return 0.5 * erfc(-x / sqrt(2.0));
}

static double tail_area(double r)
{
    return sqrt(acos(-1.0) / 2.0) * erfc(r / sqrt(2.0));
}

/* The closure of 256 layers of area v(r) = r f(r) + tail(r) stacked from r: the top layer's area
 * minus v (> 0: r too large), or -1 when the stack passes the top before the last layer (r too
 * small). */
static double closure(double r)
{
    const double v = r * f(r) + tail_area(r);
    double x = r;
    for (int i = 1; i < EILC_ZIGGURAT_LAYERS - 1; i++) {
        const double y = v / x + f(x);
        if (!(y < 1.0))
            return -1.0;
        x = sqrt(-2.0 * log(y));
    }
    return x * (1.0 - f(x)) - v;
}

static void test_tables(void **state)
{
    (void)state;
    eilc_ziggurat *z = malloc(sizeof *z);
    assert_non_null(z);
    eilc_ziggurat_init(z);
    const double r = z->x[1], v = r * f(r) + tail_area(r);
    /* r is the root of the closure: bisection on [3, 4] to 1e-13 */
    double lo = 3.0, hi = 4.0;
    while (hi - lo > 1e-13) {
        const double mid = 0.5 * (lo + hi);
        if (closure(mid) < 0.0)
            lo = mid;
        else
            hi = mid;
    }
    printf("r = %.17g, bisection [%.17g, %.17g]\n", r, lo, hi);
    assert_true(fabs(r - 0.5 * (lo + hi)) < 1e-12);
    /* the base: x0 f(r) = v; each layer i = 1 .. 255: x_i (f(x_{i+1}) - f(x_i)) = v */
    assert_true(fabs(z->x[0] * f(r) - v) <= 4e-16 * v);
    double worst = 0.0;
    for (int i = 1; i < EILC_ZIGGURAT_LAYERS; i++) {
        const double area = z->x[i] * (z->fx[i + 1] - z->fx[i]);
        worst = fmax(worst, fabs(area - v) / v);
        assert_true(z->x[i + 1] < z->x[i]);
        assert_true(z->fx[i] == f(z->x[i]));
        assert_true(z->xs[i] == ldexp(z->x[i], -53));
    }
    printf("layers' areas: worst relative deviation from v = %.17g: %.2e\n", v, worst);
    assert_true(worst < 1e-11);
    assert_true(z->x[EILC_ZIGGURAT_LAYERS] == 0.0 && z->fx[EILC_ZIGGURAT_LAYERS] == 1.0);
    free(z);
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_distribution(void **state)
{
    (void)state;
    enum { N = 1000000, BINS = 100 };
    eilc_ziggurat *z = malloc(sizeof *z);
    double *x = malloc(sizeof(double) * N);
    assert_non_null(z);
    assert_non_null(x);
    eilc_ziggurat_init(z);
    eilc_rng g;
    eilc_rng_stream_tagged(&g, 11, 0, 0, 1);
    eilc_rng_normals_zig(z, &g, x, N);
    /* moments: standard errors sqrt(1/n), sqrt(2/n), sqrt(6/n), sqrt(24/n) */
    double m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0;
    long neg = 0;
    for (long i = 0; i < N; i++) {
        assert_true(isfinite(x[i]));
        m1 += x[i];
        neg += signbit(x[i]) != 0;
    }
    m1 /= N;
    for (long i = 0; i < N; i++) {
        const double d = x[i] - m1, d2 = d * d;
        m2 += d2;
        m3 += d2 * d;
        m4 += d2 * d2;
    }
    m2 /= N;
    m3 /= N;
    m4 /= N;
    const double skew = m3 / pow(m2, 1.5), kurt = m4 / (m2 * m2) - 3.0;
    printf("mean %.2e, variance %.6f, skewness %.2e, excess kurtosis %.2e, negative %.6f\n", m1,
           m2, skew, kurt, (double)neg / N);
    assert_true(fabs(m1) < 5.0 * sqrt(1.0 / N));
    assert_true(fabs(m2 - 1.0) < 5.0 * sqrt(2.0 / N));
    assert_true(fabs(skew) < 5.0 * sqrt(6.0 / N));
    assert_true(fabs(kurt) < 5.0 * sqrt(24.0 / N));
    assert_true(fabs((double)neg / N - 0.5) < 5.0 * 0.5 / sqrt((double)N));
    /* chi-square over 100 bins of equal probability (99 degrees of freedom: mean 99, standard
     * deviation sqrt(198)) */
    long count[BINS] = {0};
    for (long i = 0; i < N; i++) {
        int b = (int)(Phi(x[i]) * BINS);
        count[b < BINS ? b : BINS - 1]++;
    }
    double chi2 = 0.0;
    for (int b = 0; b < BINS; b++) {
        const double e = (double)N / BINS;
        chi2 += ((double)count[b] - e) * ((double)count[b] - e) / e;
    }
    printf("chi-square over %d bins: %.1f (threshold %.1f)\n", BINS, chi2,
           99.0 + 5.0 * sqrt(198.0));
    assert_true(chi2 < 99.0 + 5.0 * sqrt(198.0));
    /* Kolmogorov-Smirnov: sqrt(n) D_n below 1.95 (its 0.1 % critical value) */
    qsort(x, N, sizeof(double), cmp_double);
    double D = 0.0;
    for (long i = 0; i < N; i++) {
        const double F = Phi(x[i]);
        D = fmax(D, fmax((double)(i + 1) / N - F, F - (double)i / N));
    }
    printf("Kolmogorov-Smirnov: sqrt(n) D = %.3f (threshold 1.95)\n", sqrt((double)N) * D);
    assert_true(sqrt((double)N) * D < 1.95);
    free(x);
    free(z);
}

/* Beyond the last layer's edge r (the tail algorithm): over 10^7 draws, the number with |x| > r
 * (expected n erfc(r / sqrt 2), Poisson) and, given |x| > r, the tail's own distribution
 * P(|X| > t | |X| > r) = erfc(t / sqrt 2) / erfc(r / sqrt 2), uniform under H0 (KS). */
static void test_tail(void **state)
{
    (void)state;
    enum { N = 10000000 };
    eilc_ziggurat *z = malloc(sizeof *z);
    double *x = malloc(sizeof(double) * N);
    assert_non_null(z);
    assert_non_null(x);
    eilc_ziggurat_init(z);
    const double r = z->x[1];
    eilc_rng g;
    eilc_rng_stream_tagged(&g, 12, 3, 4, 1);
    eilc_rng_normals_zig(z, &g, x, N);
    long nt = 0;
    for (long i = 0; i < N; i++)
        if (fabs(x[i]) > r)
            x[nt++] = erfc(fabs(x[i]) / sqrt(2.0)) / erfc(r / sqrt(2.0));
    const double expected = N * erfc(r / sqrt(2.0));
    printf("beyond r = %.4f: %ld draws (expected %.1f +- %.1f)\n", r, nt, expected,
           sqrt(expected));
    assert_true(fabs((double)nt - expected) < 5.0 * sqrt(expected));
    qsort(x, (size_t)nt, sizeof(double), cmp_double);
    double D = 0.0;
    for (long i = 0; i < nt; i++)
        D = fmax(D, fmax((double)(i + 1) / (double)nt - x[i], x[i] - (double)i / (double)nt));
    printf("the tail's Kolmogorov-Smirnov: sqrt(n) D = %.3f (threshold 1.95)\n",
           sqrt((double)nt) * D);
    assert_true(sqrt((double)nt) * D < 1.95);
    free(x);
    free(z);
}

/* The draws do not depend on how a fill is split (the stream carries no state but its four words),
 * and the first normal is the bit mapping of §8.1 applied to the stream's first 64 bits when that
 * candidate lies in its layer's core. */
static void test_stream_use(void **state)
{
    (void)state;
    eilc_ziggurat *z = malloc(sizeof *z);
    assert_non_null(z);
    eilc_ziggurat_init(z);
    double a[1000], b[1000];
    eilc_rng g1, g2;
    eilc_rng_stream_tagged(&g1, 5, 6, 7, 1);
    g2 = g1;
    eilc_rng_normals_zig(z, &g1, a, 1000);
    eilc_rng_normals_zig(z, &g2, b, 1);
    eilc_rng_normals_zig(z, &g2, b + 1, 599);
    eilc_rng_normals_zig(z, &g2, b + 600, 400);
    assert_memory_equal(a, b, sizeof a);
    assert_memory_equal(g1.s, g2.s, sizeof g1.s);
    /* the first normal by hand from the first 64 bits, when its layer's core takes it */
    eilc_rng h;
    eilc_rng_stream_tagged(&h, 5, 6, 7, 1);
    const uint64_t bits = eilc_rng_next(&h);
    const int i = (int)(bits & 0xff);
    const double c = (double)(bits >> 11) * ldexp(z->x[i], -53);
    if (c < z->x[i + 1])
        assert_true(a[0] == ((bits >> 8) & 1 ? -c : c));
    free(z);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tables),
        cmocka_unit_test(test_distribution),
        cmocka_unit_test(test_tail),
        cmocka_unit_test(test_stream_use),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

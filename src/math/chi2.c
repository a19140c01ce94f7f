/* The chi-square CDF and quantile through the regularized incomplete gamma function (chi2.h;
 * Numerical Recipes' gser/gcf, Abramowitz & Stegun 6.5.29 and 6.5.31). */
#include "math/chi2.h"

#include <float.h>
#include <math.h>

enum { GAMMA_ITER_MAX = 100000 };

/* P(a, x) by the series e^-x x^a / Gamma(a+1) sum_n x^n / ((a+1)...(a+n)), x < a + 1 */
static double gamma_p_series(double a, double x)
{
    double ap = a, del = 1.0 / a, sum = del;
    for (int n = 0; n < GAMMA_ITER_MAX; n++) {
        ap += 1.0;
        del *= x / ap;
        sum += del;
        if (fabs(del) < fabs(sum) * 1e-17)
            break;
    }
    return sum * exp(-x + a * log(x) - lgamma(a));
}

/* Q(a, x) = 1 - P(a, x) by its continued fraction (modified Lentz), x >= a + 1 */
static double gamma_q_fraction(double a, double x)
{
    const double tiny = DBL_MIN / DBL_EPSILON;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    for (int i = 1; i < GAMMA_ITER_MAX; i++) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < tiny)
            d = tiny;
        c = b + an / c;
        if (fabs(c) < tiny)
            c = tiny;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < 1e-17)
            break;
    }
    return exp(-x + a * log(x) - lgamma(a)) * h;
}

double eilc_gamma_p(double a, double x)
{
    if (!(a > 0.0) || !(x >= 0.0) || !isfinite(a))
        return NAN;
    if (x == 0.0)
        return 0.0;
    if (isinf(x))
        return 1.0;
    return x < a + 1.0 ? gamma_p_series(a, x) : 1.0 - gamma_q_fraction(a, x);
}

double eilc_chi2_cdf(double nu, double x)
{
    return eilc_gamma_p(0.5 * nu, 0.5 * x);
}

double eilc_chi2_quantile(double nu, double p)
{
    if (!(nu > 0.0) || !(p > 0.0 && p < 1.0) || !isfinite(nu))
        return NAN;
    double lo = 0.0, hi = nu + 10.0 * sqrt(2.0 * nu) + 10.0;
    while (eilc_chi2_cdf(nu, hi) < p)
        hi *= 2.0;
    /* bisection until the interval holds no double between its ends */
    for (int i = 0; i < 2000; i++) {
        double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi)
            break;
        if (eilc_chi2_cdf(nu, mid) < p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

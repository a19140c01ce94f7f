/**
 * @file chi2.h
 * @brief The chi-square distribution: its CDF (the regularized lower incomplete gamma function
 *        P(nu/2, x/2)) and its quantile, for the NIS consistency check of `eilc step`.
 */
#ifndef EILC_CHI2_H
#define EILC_CHI2_H

/** P(a, x) = gamma(a, x) / Gamma(a), a > 0, x >= 0: by its series for x < a + 1, else by the
 *  continued fraction of Q = 1 - P (modified Lentz), each to a relative 1e-16. NaN for bad
 *  arguments. */
double eilc_gamma_p(double a, double x);

/** Pr[X <= x] for X ~ chi^2 with nu > 0 degrees of freedom. */
double eilc_chi2_cdf(double nu, double x);

/** The p-quantile (0 < p < 1) of chi^2(nu): x with eilc_chi2_cdf(nu, x) = p, by bisection on the
 *  CDF to the last bit (closed forms for nu = 1 and 2 are what the tests check against). NaN for
 *  bad arguments. */
double eilc_chi2_quantile(double nu, double p);

#endif

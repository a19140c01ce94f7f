/* The zero-phase first-order Q filter (qfilter.h). */
#include "ilc/qfilter.h"

#include <math.h>
#include <stddef.h>

#define TWO_PI 6.283185307179586476925286766559

double eilc_qfilter_pole(double cutoff, double Ts)
{
    return exp(-TWO_PI * cutoff * Ts);
}

void eilc_qfilter_apply(double a, long N, int stride, double *x)
{
    const double b = 1.0 - a;
    const size_t s = (size_t)stride;
    if (N <= 0)
        return;
    for (size_t c = 0; c < s; c++) {
        /* forward: y(t) = a y(t-1) + (1 - a) x(t), y(0) = x(0) (in place: x(t) becomes y(t)) */
        for (long t = 1; t < N; t++)
            x[(size_t)t * s + c] = a * x[(size_t)(t - 1) * s + c] + b * x[(size_t)t * s + c];
        /* backward over y: q(t) = a q(t+1) + (1 - a) y(t), q(N-1) = y(N-1) */
        for (long t = N - 2; t >= 0; t--)
            x[(size_t)t * s + c] = a * x[(size_t)(t + 1) * s + c] + b * x[(size_t)t * s + c];
    }
}

double eilc_qfilter_response(double a, double omega, double Ts)
{
    /* |1 - a e^{-j w Ts}|^2 = 1 - 2 a cos(w Ts) + a^2 = (1 - a)^2 + 4 a sin^2(w Ts / 2), the
     * second form without the cancellation at low frequencies (exactly 1 at w = 0) */
    const double b = 1.0 - a, s = sin(0.5 * omega * Ts);
    return b * b / (b * b + 4.0 * a * s * s);
}

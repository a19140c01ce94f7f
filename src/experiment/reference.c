/* Reference signal, paper Section 6: step filtered `passes` times by a length-L moving average. */
#include "experiment/reference.h"

#include <math.h>
#include <string.h>

/* Neumaier's compensated sum: s + c carries the sum with a rounding error of a few ulps of the
 * result, whatever the number of terms (Higham, Accuracy and Stability, §4.3). */
typedef struct {
    double s, c;
} comp_sum;

static void comp_add(comp_sum *a, double v)
{
    double t = a->s + v;
    if (fabs(a->s) >= fabs(v))
        a->c += (a->s - t) + v;
    else
        a->c += (v - t) + a->s;
    a->s = t;
}

void eilc_moving_average(const double *x, long N, long L, double *y)
{
    /* y(t) = (1/L) sum_{i=0}^{L-1} x(t-i), x(t) = 0 for t < 0. A short window is summed
     * directly, in order (at most EILC_MA_DIRECT_MAX terms a sample: O(N), and the numbers of
     * every configuration eilc ran before this running sum existed stay the same to the bit); a
     * longer one by a running sum, x(t) in and x(t-L) out, O(N) for any L, compensated so that
     * its error stays at the rounding of the window's own sum instead of growing with t. */
    if (L <= EILC_MA_DIRECT_MAX) {
        for (long t = 0; t < N; t++) {
            double s = 0.0;
            for (long i = t - L + 1 < 0 ? 0 : t - L + 1; i <= t; i++)
                s += x[i];
            y[t] = s / (double)L;
        }
        return;
    }
    comp_sum w = {0.0, 0.0};
    for (long t = 0; t < N; t++) {
        comp_add(&w, x[t]);
        if (t >= L)
            comp_add(&w, -x[t - L]);
        y[t] = (w.s + w.c) / (double)L;
    }
}

void eilc_reference_fir_step(double amplitude, long fir_length, long passes, long N, double *r,
                             double *work)
{
    for (long t = 0; t < N; t++)
        r[t] = amplitude;
    for (long pass = 0; pass < passes; pass++) {
        memcpy(work, r, sizeof(double) * (size_t)N);
        eilc_moving_average(work, N, fir_length, r);
    }
}

/* Reference signal, paper Section 6: step filtered `passes` times by a length-L moving average. */
#include "eilc/reference.h"

#include <string.h>

void eilc_reference_fir_step(double amplitude, long fir_length, long passes, long N, double *r,
                             double *work)
{
    for (long t = 0; t < N; t++)
        r[t] = amplitude;
    for (long pass = 0; pass < passes; pass++) {
        memcpy(work, r, sizeof(double) * (size_t)N);
        /* y(t) = (1/L) sum_{i=0}^{L-1} x(t-i), x(t) = 0 for t < 0; summed directly (no running
         * sum, so no round-off drift over long trials) */
        for (long t = 0; t < N; t++) {
            double s = 0.0;
            long i0 = t - fir_length + 1 < 0 ? 0 : t - fir_length + 1;
            for (long i = i0; i <= t; i++)
                s += work[i];
            r[t] = s / (double)fir_length;
        }
    }
}

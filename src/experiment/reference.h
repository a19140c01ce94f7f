/**
 * @file reference.h
 * @brief The reference trajectory of Section 6: a step filtered by a moving average, repeatedly.
 */
#ifndef EILC_REFERENCE_H
#define EILC_REFERENCE_H

/** Windows up to this length are summed directly (exactly as before the running sum). */
#define EILC_MA_DIRECT_MAX 128

/**
 * The causal moving average y(t) = (1/L) sum_{i=0}^{L-1} x(t-i) with zero initial state, in
 * O(N) for any L: the direct sum for L <= EILC_MA_DIRECT_MAX, a compensated running sum for
 * longer windows, within a few ulps of the direct sum (1e-13 relative to max |y| is tested).
 * y (N entries) must not alias x.
 */
void eilc_moving_average(const double *x, long N, long L, double *y);

/**
 * r = MA_L^passes(step), step(t) = amplitude for t >= 0; each pass is the causal moving average
 * y(t) = (1/L) sum_{i=0}^{L-1} x(t-i) with zero initial state. With L = 100 and 4 passes
 * r(0) = amplitude/100^4 and r(t) = amplitude for t >= 396. r has N entries (caller's memory);
 * work must hold N doubles.
 */
void eilc_reference_fir_step(double amplitude, long fir_length, long passes, long N, double *r,
                             double *work);

#endif

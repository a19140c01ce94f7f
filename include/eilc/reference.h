/**
 * @file reference.h
 * @brief The reference trajectory of Section 6: a step filtered by a moving average, repeatedly.
 */
#ifndef EILC_REFERENCE_H
#define EILC_REFERENCE_H

/**
 * r = MA_L^passes(step), step(t) = amplitude for t >= 0; each pass is the causal moving average
 * y(t) = (1/L) sum_{i=0}^{L-1} x(t-i) with zero initial state. With L = 100 and 4 passes
 * r(0) = amplitude/100^4 and r(t) = amplitude for t >= 396. r has N entries (caller's memory);
 * work must hold N doubles.
 */
void eilc_reference_fir_step(double amplitude, long fir_length, long passes, long N, double *r,
                             double *work);

#endif

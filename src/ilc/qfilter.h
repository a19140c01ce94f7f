/**
 * @file qfilter.h
 * @brief The zero-phase Q filter of the learning laws (law.h): a first-order low-pass run
 *        forward over the trial and then backward over its output.
 *
 * With a = exp(-2 pi f_c Ts), for a sequence x(0..N-1):
 *   forward   y(t) = a y(t-1) + (1 - a) x(t),   y(0) = x(0),
 *   backward  q(t) = a q(t+1) + (1 - a) y(t),   q(N-1) = y(N-1).
 * Away from the ends its frequency response is that of the forward pass times its conjugate,
 *   Q(w) = |(1 - a) / (1 - a e^{-j w Ts})|^2 = (1 - a)^2 / (1 - 2 a cos(w Ts) + a^2),
 * real (zero phase), Q(0) = 1. Starting each pass at its input's end value passes a constant
 * through unchanged.
 */
#ifndef EILC_QFILTER_H
#define EILC_QFILTER_H

/** The pole a = exp(-2 pi cutoff Ts) of each pass: cutoff f_c [Hz], Ts [s]. */
double eilc_qfilter_pole(double cutoff, double Ts);

/**
 * Filter x in place, each of its `stride` components separately: component c of sample t is
 * x[t stride + c], t = 0..N-1. a is the pole (eilc_qfilter_pole). No allocation.
 */
void eilc_qfilter_apply(double a, long N, int stride, double *x);

/** The filter's frequency response at w [rad/s] (real and >= 0): |(1-a)/(1-a e^{-j w Ts})|^2. */
double eilc_qfilter_response(double a, double omega, double Ts);

#endif

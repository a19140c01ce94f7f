/**
 * @file frequency.h
 * @brief The frequency view of the learning laws (law.h) on a time-invariant plant with one input
 *        and one output: for long trials the lifted update u_{k+1} = Q(u_k + L e_k) acts on each
 *        frequency separately, and its figures at each frequency say whether and how fast the
 *        learning converges and how much model error it tolerates.
 *
 * The model's frequency response at omega [rad/s], with z = e^{j omega Ts},
 *   G = Cz (z I - A)^-1 Bu + Dzu          (the complex system (z I - A) x = Bu solved, no inverse)
 * on the grid omega_i = om0 (om1 / om0)^(i / (M-1)), om0 = 2 pi / (N Ts), om1 = pi / Ts,
 * i = 0..M-1. The laws as u_{k+1} = Q (u_k + L e_k), e_k = r - G u_k, at each omega:
 *   norm_optimal  Q = (w|G|^2 + lambda) / (w|G|^2 + Wu + lambda),
 *                 L = w conj(G) / (w|G|^2 + lambda)
 *   pd            Q = 1,  L = (kp + kd (1 - z^-1)) z^d
 *   gradient      Q = 1,  L = beta w conj(G)
 * with a Q filter (qfilter.h), Q is multiplied by its response (1-a)^2 / |1 - a z^-1|^2. Here w
 * is the error weight: We for identity weights; for covariance weights the stationary filter's
 * Sigma_e^-1, which the scaling makes 1. From them:
 *   conv      = |Q (1 - L G)|                the factor e and u contract by at omega (< 1 at
 *                                            every omega: monotone convergence, long trials)
 *   e_inf     = |(1 - Q) / (1 - Q + Q L G)|  the asymptotic error relative to the reference
 *   delta_max = (1 - conv) / |Q L G|         the multiplicative model error |Delta(omega)| that
 *                                            keeps conv < 1 when the true plant is G (1 + Delta)
 *                                            (negative where conv >= 1: none is tolerated)
 * The view describes the lifted update only as far as the plant is stable and the trial long
 * next to its impulse response; at the ends of a trial the lifted matrices differ from Toeplitz.
 */
#ifndef EILC_FREQUENCY_H
#define EILC_FREQUENCY_H

#include <stdbool.h>
#include <stdio.h>

#include "eilc/error.h"
#include "ilc/law.h"
#include "ilc/lifted.h"

/** Frequency points when none are asked for (`--points`). */
#define EILC_FREQUENCY_POINTS_DEFAULT 200

/** One case of the view: a name, its law and the error weight the law sees. */
typedef struct {
    const char *name;             ///< the case's name (the CSV's first column)
    const eilc_law_settings *law; ///< its law (nu = nz = 1: scalar or 1 x 1 gains)
    /** the error weight w, > 0: We for identity weights; for covariance weights the stationary
     *  filter's Sigma_e^-1 (1 with scale_weights) */
    double w;
} eilc_frequency_case;

/** The view of one case at one frequency (a row of the CSV). */
typedef struct {
    double omega;       ///< the frequency [rad/s]
    double G_mag;       ///< |G(omega)|
    double G_phase_deg; ///< arg G(omega) [degrees], in (-180, 180] (not unwrapped)
    double Q_mag;       ///< |Q(omega)|
    double L_mag;       ///< |L(omega)|
    double conv;        ///< |Q (1 - L G)|
    double e_inf;       ///< |(1 - Q) / (1 - Q + Q L G)|
    double delta_max;   ///< (1 - conv) / |Q L G|
} eilc_frequency_point;

/** The view of one case over the grid. */
typedef struct {
    double conv_max;       ///< the largest conv on the grid
    double conv_max_omega; ///< where [rad/s] (the lowest such frequency)
    bool monotone;         ///< conv < 1 at every grid frequency
    int band_points;       ///< grid frequencies where delta_max < 1 (0: none)
    double band_lo;        ///< the lowest of them [rad/s] (0 when band_points is 0)
    double band_hi;        ///< the highest of them [rad/s] (0 when band_points is 0)
    bool band_contiguous;  ///< they are consecutive grid points (the band is one interval)
} eilc_frequency_summary;

/** The grid omega_i = om0 (om1 / om0)^(i / (M-1)) [rad/s], om0 = 2 pi / (N Ts), om1 = pi / Ts,
 *  into omega (M entries; omega_0 = om0 and omega_{M-1} = om1 exactly). EILC_ERR_CONFIG unless
 *  N >= 3 and Ts > 0 (then om0 < om1), EILC_ERR_USAGE unless M >= 2. */
eilc_status eilc_frequency_grid(long N, double Ts, int M, double *omega, eilc_error *err);

/**
 * The frequency view of each case on the model sys (N = sys->N, Ts [s]) at M grid points: case
 * c at frequency i into points[c M + i] (ncases M entries, the caller's), its summary into
 * summary[c] (ncases entries; may be NULL). sys must be time invariant (every stride 0: the
 * lifted system of an LTI model, eilc_lti_lifted_system) with nu = nz = 1: otherwise
 * EILC_ERR_CONFIG saying so. A case's law must pass eilc_law_check (its messages,
 * EILC_ERR_CONFIG) and its w be > 0. EILC_STATUS_SINGULAR when z I - A is singular at a grid
 * frequency (an eigenvalue of A on the unit circle); EILC_STATUS_NONFINITE, naming the case and
 * frequency, when a figure is not finite (L with lambda = 0 where G = 0, delta_max where
 * Q L G = 0: a law that does not learn at that frequency). Allocates its nx x nx work.
 */
eilc_status eilc_frequency_view(const eilc_ltv *sys, double Ts, const eilc_frequency_case *cases,
                                int ncases, int M, eilc_frequency_point *points,
                                eilc_frequency_summary *summary, eilc_error *err);

/** Write the view as CSV to f: the header
 *  `case,omega,G_mag,G_phase_deg,Q_mag,L_mag,conv,e_inf,delta_max`, then one row per case and
 *  frequency (points as eilc_frequency_view filled them), numbers %.17g, the case name quoted
 *  where RFC 4180 needs it. EILC_ERR_IO when a write fails. */
eilc_status eilc_frequency_write_csv(FILE *f, const eilc_frequency_case *cases, int ncases, int M,
                                     const eilc_frequency_point *points, eilc_error *err);

#endif

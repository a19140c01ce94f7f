/**
 * @file lti_trial.h
 * @brief One trial of a linear plant with its estimator (SPEC.md §2 order, the LTI schema).
 *
 * Per sample t = 0..N-1, in this order: draw v(t) (nv normals) then w(t) (nw normals); measure
 * y(t); update x_hat(t|t) (innovation y - Cy x_hat(t|t-1) - Dyu u - Dyr r); form
 * z_hat = Cz x_hat(t|t) + Dzu u + Dzr r and Sigma_e(t) = Cz P(t|t) Cz' (18c)-(19c); step the plant;
 * predict x_hat(t+1|t) = A x_hat(t|t) + Bu u + Br r. The estimator works on the model's matrices,
 * the simulation on the plant's. Estimators:
 *   kf            the time-varying Kalman filter from P0 (the EKF of ekf.h on a linear model is
 *                 exactly the KF: same Cholesky gain, same Joseph form);
 *   stationary_kf the constant gain of the filter DARE (dare.h), P(t|t) constant;
 *   none          z is measured directly: the ILC sees z + v, v ~ N(0, measurement_noise_cov)
 *                 (nz x nz), the plain norm-optimal ILC of Section 2.1.
 */
#ifndef EILC_LTI_TRIAL_H
#define EILC_LTI_TRIAL_H

#include "eilc/config.h"
#include "eilc/ekf.h"
#include "eilc/error.h"
#include "eilc/lti.h"
#include "eilc/rng.h"

/** What an LTI trial needs besides r and u, derived once from the configuration. */
typedef struct {
    const eilc_lti_matrices *plant; ///< the simulated system
    const eilc_lti_matrices *model; ///< what the estimator and the ILC assume
    eilc_estimator_type estimator;  ///< kf, stationary_kf or none
    const double *x0;               ///< plant initial state (plant nx)
    const double *xhat0;            ///< x_hat(0|-1) (model nx)
    const double *P0;               ///< P(0|-1) (model nx x nx), kf
    int nv;                         ///< measurement-noise components: ny, or nz with none
    double *Lw;                     ///< plant nw x nw, Lw Lw' = process_noise_cov
    double *Lv;                     ///< nv x nv, Lv Lv' = measurement_noise_cov
    double *Kinf;                   ///< stationary gain, model nx x ny (stationary_kf)
    double *Pf;                     ///< stationary P(t|t), model nx x nx (stationary_kf)
    double dare_residual;           ///< relative residual of the DARE solution
    double *block;
} eilc_lti_setup;

/** Fill s from cfg (plant.type lti): noise factors, and the DARE for stationary_kf (a failure
 *  there is reported in err). Frees nothing of cfg; cfg must outlive s. */
eilc_status eilc_lti_setup_init(eilc_lti_setup *s, const eilc_config *cfg, eilc_error *err);
void eilc_lti_setup_free(eilc_lti_setup *s);

/** The record of one trial: N samples of each signal. */
typedef struct {
    long N;
    int nx, nxm, nz; ///< plant states, model states, outputs
    double *x;       ///< plant state, nx per sample
    double *xhat;    ///< x_hat(t|t), nxm per sample (kf, stationary_kf)
    double *z;       ///< true z(t), nz per sample
    double *zhat;    ///< what the ILC sees: z_hat(t|t), or z + v with estimator none
    double *Sigma;   ///< Sigma_e(t) = Cz P(t|t) Cz', nz x nz per sample (kf, stationary_kf)
    double *block;
} eilc_lti_trial;

eilc_status eilc_lti_trial_alloc(eilc_lti_trial *tr, long N, const eilc_lti_matrices *plant,
                                 const eilc_lti_matrices *model);
void eilc_lti_trial_free(eilc_lti_trial *tr);

/**
 * Run one trial with reference r (N nz) and ILC input u (N nu), noise from g. kf: a filter
 * allocated on eilc_lti_model(s->model) with Q and R filled in (unused by the other estimators).
 * Returns EILC_OK, EILC_STATUS_NONFINITE (a state or estimate not finite: an unstable plant or
 * filter) or EILC_STATUS_NOT_PD (innovation covariance), with t and the cause in err.
 */
eilc_status eilc_lti_trial_run(const eilc_lti_setup *s, eilc_ekf *kf, const double *r,
                               const double *u, eilc_rng *g, eilc_lti_trial *out, eilc_error *err);

#endif

/**
 * @file est_ukf.h
 * @brief The unscented Kalman filter's own keys (`estimator.type: ukf`): the scaled unscented
 *        transform's alpha, beta, kappa (est_ukf.c; rows of its ops' keys).
 */
#ifndef EILC_EST_UKF_H
#define EILC_EST_UKF_H

/** estimator.alpha, beta, kappa: lambda = alpha^2 (n + kappa) - n; n + kappa > 0. */
typedef struct {
    double alpha; ///< spread of the sigma points, > 0 (default 1)
    double beta;  ///< the centre point's covariance weight, >= 0 (default 2: Gaussian prior)
    double kappa; ///< any, with n + kappa > 0 (default 0)
} eilc_ukf_settings;

#endif

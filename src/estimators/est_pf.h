/**
 * @file est_pf.h
 * @brief The particle filter's own keys (`estimator.type: pf`): particles, resampling scheme and
 *        the effective-sample-size threshold (est_pf.c; rows of its ops' keys).
 */
#ifndef EILC_EST_PF_H
#define EILC_EST_PF_H

#include "estimators/resample.h"

/** estimator.particles, resampling, ess_threshold. */
typedef struct {
    long particles;             ///< number of particles, >= 1 (default 1000)
    eilc_resampling resampling; ///< the resampling scheme (default systematic)
    double ess_threshold;       ///< resample when ESS < ess_threshold * particles, in [0, 1]
} eilc_pf_settings;

#endif

/**
 * @file lti_settings.h
 * @brief A linear plant's settings (plant.type lti): the system S of the paper's eq. (23)-(24)
 *        and the model the filter and the ILC assume, the plant's noise and initial state. Its
 *        configuration keys are rows into this struct (lti_config.c), read there because the
 *        sizes come from the matrices themselves.
 */
#ifndef EILC_LTI_SETTINGS_H
#define EILC_LTI_SETTINGS_H

#include "plants/lti/lti.h"

typedef struct {
    eilc_lti_matrices plant; ///< the simulated system (plant.A ... plant.Dzr; owned)
    eilc_lti_matrices model; ///< what the filter and the ILC assume (model.*: the plant's
                             ///< matrices unless given; owned, a full copy)
    double *process_cov;     ///< nw x nw, covariance of the plant's w (zero when omitted)
    double *meas_cov;        ///< ny x ny, covariance of its v (nz x nz with estimator none: v
                             ///< is added to z)
    double *x0;              ///< nx, plant initial state (zero when omitted)
} eilc_lti_settings;

#endif

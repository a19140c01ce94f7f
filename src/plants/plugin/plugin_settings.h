/**
 * @file plugin_settings.h
 * @brief A plugin plant's settings (plant.type plugin): the loaded library, the parameters of
 *        the simulated plant and of the model, the plant's noise and initial state, and the
 *        feedback controller. Its configuration keys are rows into this struct
 *        (plugin_config.c); their sizes are the plugin's.
 */
#ifndef EILC_PLUGIN_SETTINGS_H
#define EILC_PLUGIN_SETTINGS_H

#include "plants/plugin/controller.h"
#include "plants/plugin/plugin_load.h"

typedef struct {
    eilc_plugin_lib *lib;      ///< the loaded library (owned; NULL until plant.library is read)
    char *library;             ///< plant.library as resolved (absolute; owned)
    double *params;            ///< np: plant.params over the plugin's defaults
    double *model_params;      ///< np: model.params over the plant's
    double *x0;                ///< nx: plant initial state
    double *process_cov;       ///< nw x nw: covariance of w
    double *meas_cov;          ///< ny x ny: covariance of v
    double *Cy;                ///< nz x ny: the measurements the controller compares
    double *Kp, *Ki, *Kd;      ///< ntau x nz gains
    eilc_injection injection;  ///< where the ILC signal enters the loop
} eilc_plugin_settings;

/** The descriptor of the plugin loaded for settings s. */
static inline const eilc_plugin *eilc_plugin_settings_desc(const eilc_plugin_settings *s)
{
    return s->lib->d;
}

#endif

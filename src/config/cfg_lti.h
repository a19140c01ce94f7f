/**
 * @file cfg_lti.h
 * @brief plant.type lti (private to the loader): the sections plant, model and estimator of a
 *        linear plant.
 */
#ifndef EILC_CFG_LTI_H
#define EILC_CFG_LTI_H

#include "config/cfg_schema.h"

/**
 * Read plant, model and estimator of plant.type lti (sec[s]: the value of section s, NULL if
 * absent) into c: the matrices and their sizes (every mismatch reported naming both sizes),
 * the noise covariances, initial states and the estimator's matrices sized by the model.
 * Sets x->nu, x->nz (-1 when the plant is invalid) and where they come from. etype: the
 * estimator.type node (NULL: the default), etype_ok: it was valid.
 */
void cfg_read_lti(cfg_ctx *x, const yt_node *const *sec, eilc_config *c, const yt_node *etype,
                  bool etype_ok);

/** The controller section has no keys for plant.type lti (ctl: its value, NULL if absent): the
 *  system S includes any controller. */
void cfg_check_lti_controller(cfg_ctx *x, const yt_node *ctl);

#endif

/*
 * The rules of the ukf's and the pf's keys that involve the model (private to the loader): the
 * unscented transform needs n + kappa > 0, n the model's states (4 for the joint, the model's
 * nx for an LTI plant). The keys themselves are rows of the schema (cfg_schema.c).
 */
#ifndef EILC_CFG_ESTIMATORS_H
#define EILC_CFG_ESTIMATORS_H

#include "cfg_base.h"
#include "eilc/config.h"

/** Check the estimator section est (may be NULL) of c, read already. */
void cfg_check_estimator_params(cfg_ctx *x, const yt_node *est, const eilc_config *c);

#endif

/**
 * @file cfg_types.h
 * @brief The two keys the loader reads before the rest (private to the loader): plant.type and
 *        estimator.type, which decide the keys of plant, model and estimator. Their names and
 *        the estimators of each plant type come from the registries (plant.h, estimator.h).
 */
#ifndef EILC_CFG_TYPES_H
#define EILC_CFG_TYPES_H

#include "schema/cfg_base.h"
#include "config/config.h"

/** plant.type (n: its value): one of the plant registry's names, into c->plant_type. */
bool cfg_read_plant_type(cfg_ctx *x, const yt_node *n, int *type);

/** estimator.type (n: its value): one of the estimators of c->plant_type, into
 *  c->estimator_type. */
bool cfg_read_estimator_type(cfg_ctx *x, const yt_node *n, eilc_config *c);

#endif

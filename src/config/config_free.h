/**
 * @file config_free.h
 * @brief Freeing part of a configuration (private to the loader): the plant type's settings,
 *        when the loader replaces them (plant.type read) or frees the configuration.
 */
#ifndef EILC_CONFIG_FREE_H
#define EILC_CONFIG_FREE_H

#include "config/config.h"

/** Free c's plant settings (its rows' values, then its class's free) and the filter's block;
 *  c->plant NULL after. Safe on a zeroed configuration. */
void cfg_free_plant(eilc_config *c);

#endif

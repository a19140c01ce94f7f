/**
 * @file config_plant.h
 * @brief The configuration as a plant type's code sees it (plants/plant.h): its settings, the
 *        filter's block, the estimator section's type, the sampling, where keys were given.
 */
#ifndef EILC_CONFIG_PLANT_H
#define EILC_CONFIG_PLANT_H

#include "config/config.h"
#include "plants/plant.h"

/** c's plant view. Valid as long as c. */
eilc_plant_config eilc_config_plant(const eilc_config *c);

#endif

/**
 * @file cfg_plugin.h
 * @brief plant.type plugin (private to the loader): plant.library is loaded while the
 *        configuration is read, so that the sizes of the plugin (nx, ntau, ny, nz, nw) size the
 *        matrices of plant, controller and estimator, and its parameters check plant.params
 *        and model.params by name, type and range.
 */
#ifndef EILC_CFG_PLUGIN_H
#define EILC_CFG_PLUGIN_H

#include "config/cfg_schema.h"

/** Read plant, model, controller and estimator of a plugin plant (sec[s]: the value of
 *  section s) into c; file: the configuration file (the library's path resolves against its
 *  folder). Sets x->nu and x->nz. */
void cfg_read_plugin(cfg_ctx *x, const yt_node *const *sec, eilc_config *c, const char *file);

#endif

/**
 * @file cfg_override.h
 * @brief Command-line overrides, `--set PATH=VALUE` (private to the loader).
 */
#ifndef EILC_CFG_OVERRIDE_H
#define EILC_CFG_OVERRIDE_H

#include "schema/cfg_base.h"

/**
 * Apply one `PATH=VALUE` to the document root: walk PATH ("ilc.lambda", "cases[1].Wu"; list
 * indices from 0) from the root, creating missing mappings, and put VALUE (parsed as YAML; an
 * empty VALUE is null) at its end. origin is "--set PATH=VALUE": the mark of every node the
 * override makes, so messages name it (owned by the caller, alive as long as the tree).
 */
void cfg_apply_override(cfg_ctx *x, yt_node *root, const char *text, const char *origin);

#endif

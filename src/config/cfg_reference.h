/**
 * @file cfg_reference.h
 * @brief The reference section (private to the loader): the filtered step or reference.file.
 */
#ifndef EILC_CFG_REFERENCE_H
#define EILC_CFG_REFERENCE_H

#include "config/config.h"
#include "schema/cfg_rows.h"

/**
 * Read the reference section (map: its value, NULL if absent) into c. file: the configuration
 * file (NULL: none), against whose folder reference.file resolves; n: what reading sampling
 * found for N (c->N is the trial length when n->ok). The amplitude list and the file's columns
 * are sized by x->nz; the file must have exactly N rows.
 */
void cfg_read_reference(cfg_ctx *x, const yt_node *map, eilc_config *c, const char *file,
                        const cfg_value *n);

#endif

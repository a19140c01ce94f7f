/**
 * @file cfg_cases.h
 * @brief The cases (private to the loader): the list of cases, each inheriting what it leaves
 *        out from the ilc section, and the rules on the weights of a case.
 */
#ifndef EILC_CFG_CASES_H
#define EILC_CFG_CASES_H

#include "config/config.h"
#include "schema/cfg_rows.h"

/**
 * Read `cases` (list: its value; NULL when absent: one case "default", the ilc section's
 * values) into c, after the ilc section (ilc_node: its value; ilc: what reading it found).
 * Checks Wu + lambda > 0 per case, unique names, and `weighting: covariance` against the
 * estimator (etype: the estimator.type node, NULL for the default; etype_ok: it was valid).
 * root: where the document starts, for problems of defaults.
 */
void cfg_read_cases(cfg_ctx *x, const yt_node *list, const yt_node *ilc_node, const cfg_values *ilc,
                    eilc_config *c, const yt_node *etype, bool etype_ok, yt_mark root);

#endif

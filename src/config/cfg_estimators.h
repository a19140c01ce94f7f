/*
 * The rules of the ukf's and the pf's keys that involve the model (private to the loader): the
 * unscented transform needs n + kappa > 0, n the model's states (4 for the joint, the model's
 * nx for an LTI plant); and a case's own estimator (`cases[].estimator`). The keys themselves
 * are rows of the schema (cfg_schema.c).
 */
#ifndef EILC_CFG_ESTIMATORS_H
#define EILC_CFG_ESTIMATORS_H

#include "config/cfg_base.h"
#include "config/config.h"

/** Check the estimator section est (may be NULL; etype its type's node, NULL when left out) of
 *  c, read already: kappa, and estimator.smoother rts only with an estimator that has one. */
void cfg_check_estimator_params(cfg_ctx *x, const yt_node *est, const yt_node *etype,
                                const eilc_config *c);

/**
 * A case's own estimator (`cases[i].estimator`, node n; path "cases[i]") into k: a mapping with
 * `type` (an estimator of the plant type but `none`, whose measurement of z changes the plant's
 * noise) and the keys of that type (alpha ... ess_threshold); what it leaves out is the
 * estimator section's. The section's other keys (Q, R, P0, x0) are not per case. A type without
 * a covariance needs the case's weighting identity. With an LTI plant the section's estimator
 * must be a filter (its Q, R, P0, x0 are the case's). `smoother` is a case's key too; a case
 * inherits the section's, so a case whose type has no smoother under a section with
 * `smoother: rts` must say `smoother: none`.
 */
void cfg_read_case_estimator(cfg_ctx *x, const yt_node *n, const eilc_config *c, eilc_case *k,
                             const char *path);

#endif

/**
 * @file cfg_joint.h
 * @brief plant.type flexible_joint (private to the loader): the sections plant, model,
 *        estimator and controller of the joint (docs/definition.md §1-2).
 */
#ifndef EILC_CFG_JOINT_H
#define EILC_CFG_JOINT_H

#include "config/cfg_schema.h"

/** Read plant, model (what it leaves out is the plant's), estimator and controller of the
 *  flexible joint (sec[s]: the value of section s, NULL if absent) into c; the joint has one
 *  input and one output: x->nu = x->nz = 1. */
void cfg_read_joint(cfg_ctx *x, const yt_node *const *sec, eilc_config *c);

#endif

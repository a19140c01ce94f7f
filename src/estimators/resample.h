/**
 * @file resample.h
 * @brief Resampling of a weighted particle set (the particle filter's, est_pf.c): systematic,
 *        stratified, multinomial and residual, each O(Np) and drawing its uniforms from the
 *        caller's stream in a fixed order (docs/definition.md §8).
 *
 * Every scheme turns normalised weights w (sum 1) into Np ancestor indices, in ascending order
 * (the particles are copied in that order), with E[count_i] = Np w_i. The draws:
 *   systematic   one uniform u; positions (i + u) / Np, i = 0..Np-1
 *   stratified   Np uniforms u_i, in order of i; positions (i + u_i) / Np
 *   multinomial  Np + 1 uniforms; E_k = -log u_k, positions S_k / S_Np with S_k = E_0 + ... + E_k
 *                (k = 0..Np-1): the order statistics of Np uniforms, without a sort
 *   residual     floor(Np w_i) copies of i first; the R = Np - sum floor(Np w_i) others by the
 *                multinomial scheme (R + 1 uniforms) on the residual weights Np w_i - floor(Np w_i)
 *                (none drawn when R = 0)
 * Positions are matched against the running sum of the weights; a position beyond the last sum
 * (rounding) takes the last particle with a positive weight.
 */
#ifndef EILC_RESAMPLE_H
#define EILC_RESAMPLE_H

#include <stddef.h>

#include "base/rng.h"

/* X(ID, name) in the order messages list them; the first is the default */
#define EILC_RESAMPLING_LIST(X)                                                                    \
    X(SYSTEMATIC, "systematic")                                                                    \
    X(STRATIFIED, "stratified")                                                                    \
    X(MULTINOMIAL, "multinomial")                                                                  \
    X(RESIDUAL, "residual")

typedef enum {
#define EILC_X_RS_ENUM(id, name) EILC_RESAMPLING_##id,
    EILC_RESAMPLING_LIST(EILC_X_RS_ENUM)
#undef EILC_X_RS_ENUM
        EILC_RESAMPLING_COUNT
} eilc_resampling;

/** The names, in enum order (for the configuration). */
extern const char *const eilc_resampling_names[EILC_RESAMPLING_COUNT];

/** The scheme's name ("unknown" if invalid). */
const char *eilc_resampling_name(eilc_resampling r);

/**
 * Ancestor indices of np particles with normalised weights w (np entries, >= 0, sum 1) into idx
 * (np entries, ascending), drawing from g. work (np doubles) and counts (np longs): the
 * residual scheme's scratch.
 */
void eilc_resample(eilc_resampling scheme, long np, const double *w, eilc_rng *g, long *idx,
                   double *work, long *counts);

#endif

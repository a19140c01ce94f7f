/**
 * @file normest.h
 * @brief The 1-norm of a matrix known only through its products with vectors: Hager's method
 *        as refined by Higham (1988), the algorithm of LAPACK's dlacn2, here with a callback
 *        instead of reverse communication.
 *
 * For A n x n, ||A||_1 = max_j ||A e_j||_1 is the maximum of the convex function ||A x||_1 over
 * the unit 1-norm ball, attained at a vertex e_j. The method climbs towards it: from
 * x = e / n, y = A x, xi = sign(y), z = A' xi (a subgradient); the next vertex is e_j with
 * j = argmax |z_j|; it stops when the sign vector repeats, the estimate stops growing, the
 * index repeats, or after 5 vertices. A last product with the alternating vector
 * x_i = (-1)^i (1 + i / (n - 1)) guards against the matrices that fool the climb.
 * Every estimate is ||A x||_1 / ||x||_1 for some x, so a lower bound on ||A||_1 (in exact
 * arithmetic); in Higham's experiments it is within a factor of 3 and usually exact, but no factor
 * is guaranteed (there are matrices it underestimates arbitrarily). At most 11 products (6 with
 * A, 5 with A'), usually 4 or 5. Unlike dlacn2, an estimate that falls is not taken: the
 * larger of two lower bounds is kept.
 */
#ifndef EILC_NORMEST_H
#define EILC_NORMEST_H

#include <stdbool.h>

#include "eilc/error.h"

/** x := A x (transpose false) or A' x (true), x of n doubles, in place. ctx is the caller's.
 *  A status other than EILC_OK stops the estimate and is returned by it. */
typedef eilc_status (*eilc_matvec_fn)(void *ctx, bool transpose, double *x);

/**
 * Estimate ||A||_1 for an n x n matrix A applied by `apply`. work: 3 n doubles (the caller's;
 * no allocation). *est: the estimate (INFINITY if a product was not finite or its 1-norm
 * overflowed); *products (may be NULL): how many products were taken. Returns EILC_OK or the
 * status of `apply`.
 */
eilc_status eilc_norm1_estimate(int n, eilc_matvec_fn apply, void *ctx, double *work,
                                double *est, int *products);

#endif

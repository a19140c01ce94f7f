/**
 * @file rng.h
 * @brief Noise streams, docs/definition.md §5: one independent stream per (seed, run, iteration),
 *        and per tag within it, so that an estimator's own randomness is apart from the plant's.
 *
 * The generator is xoshiro256** (Blackman & Vigna), seeded through splitmix64 from a hash of
 * (seed, run, iteration); normals by the Box-Muller transform, or (the particle filter's) by
 * the ziggurat. A stream depends on nothing
 * else, so results do not depend on how runs are split over threads, processes or machines,
 * and every case sees the same noise (common random numbers).
 */
#ifndef EILC_RNG_H
#define EILC_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
    double spare; ///< second Box-Muller normal
    int has_spare;
} eilc_rng;

/** The stream of (seed, run, iteration). */
void eilc_rng_stream(eilc_rng *g, uint64_t seed, uint64_t run, uint64_t iteration);

/** The stream of (seed, run, iteration, tag): tag 0 is the plant's noise, eilc_rng_stream()
 *  itself; any other tag gives a stream independent of it (an estimator draws from its own, so
 *  the plant's noise is the same whatever estimator a case uses: common random numbers). */
void eilc_rng_stream_tagged(eilc_rng *g, uint64_t seed, uint64_t run, uint64_t iteration,
                            uint64_t tag);

/** Next 64 random bits. */
uint64_t eilc_rng_next(eilc_rng *g);

/** Uniform on (0, 1), never 0 or 1. */
double eilc_rng_uniform(eilc_rng *g);

/** Standard normal N(0, 1) (Box-Muller). */
double eilc_rng_normal(eilc_rng *g);

/** Layers of the ziggurat (docs/definition.md §8.1). */
#define EILC_ZIGGURAT_LAYERS 256

/** The tables of the 256-layer ziggurat for N(0, 1) (Marsaglia & Tsang 2000), computed by
 *  eilc_ziggurat_init: x[i] the layers' right edges (x[0] the base's virtual width, x[1] = r,
 *  x[256] = 0), xs[i] = x[i] 2^-53, fx[i] = exp(-x[i]^2 / 2). */
typedef struct {
    double x[EILC_ZIGGURAT_LAYERS + 1];
    double xs[EILC_ZIGGURAT_LAYERS];
    double fx[EILC_ZIGGURAT_LAYERS + 1];
} eilc_ziggurat;

/** Compute the tables (a few microseconds; the caller owns z). */
void eilc_ziggurat_init(eilc_ziggurat *z);

/** n standard normals into out[0 .. n-1] by the ziggurat z from the stream g, in order (one
 *  64-bit draw per normal but in the rare wedges and the tail, docs/definition.md §8.1). Does not
 *  touch g's Box-Muller spare. */
void eilc_rng_normals_zig(const eilc_ziggurat *z, eilc_rng *g, double *out, long n);

#endif

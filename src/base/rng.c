/* xoshiro256** streams keyed by (seed, run, iteration), Box-Muller normals (rng.h). */
#include "base/rng.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void eilc_rng_stream(eilc_rng *g, uint64_t seed, uint64_t run, uint64_t iteration)
{
    eilc_rng_stream_tagged(g, seed, run, iteration, 0);
}

void eilc_rng_stream_tagged(eilc_rng *g, uint64_t seed, uint64_t run, uint64_t iteration,
                            uint64_t tag)
{
    /* Hash the key: each component passes through the splitmix64 finaliser, so neighbouring
     * (run, iteration) pairs give unrelated states. */
    uint64_t h = seed;
    uint64_t key = splitmix64(&h);
    h = key ^ run;
    key = splitmix64(&h);
    h = key ^ iteration;
    key = splitmix64(&h);
    if (tag != 0) { /* one more mixing step, so that tag 0 is the untagged stream */
        h = key ^ tag;
        key = splitmix64(&h);
    }
    for (int i = 0; i < 4; i++)
        g->s[i] = splitmix64(&key);
    g->has_spare = 0;
    g->spare = 0.0;
}

uint64_t eilc_rng_next(eilc_rng *g)
{
    uint64_t *s = g->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double eilc_rng_uniform(eilc_rng *g)
{
    /* 53 random bits, shifted by half a step: (k + 0.5) / 2^53 in (0, 1) */
    return ((double)(eilc_rng_next(g) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double eilc_rng_normal(eilc_rng *g)
{
    if (g->has_spare) {
        g->has_spare = 0;
        return g->spare;
    }
    double u1 = eilc_rng_uniform(g), u2 = eilc_rng_uniform(g);
    double rad = sqrt(-2.0 * log(u1));
    double ang = 6.283185307179586476925286766559 * u2;
    g->spare = rad * sin(ang);
    g->has_spare = 1;
    return rad * cos(ang);
}

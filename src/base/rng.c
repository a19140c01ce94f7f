/* xoshiro256** streams keyed by (seed, run, iteration), Box-Muller and ziggurat normals (rng.h). */
#include "base/rng.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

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

/* One xoshiro256** step, inlined into the ziggurat's loop. */
static inline uint64_t next64(eilc_rng *g)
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

uint64_t eilc_rng_next(eilc_rng *g)
{
    return next64(g);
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

/* ------------------------------------------------------------------------------------------ */
/* The ziggurat, docs/definition.md §8.1                                                       */

/* f(x) = exp(-x^2 / 2), the unnormalised density (x^2 rounded, then halved exactly) */
static double zig_f(double x)
{
    return exp(-0.5 * x * x);
}

/* r: the base layer's right edge, the root of the closure of the 256 layers of equal area
 * (Marsaglia & Tsang 2000; tests/test_ziggurat.c finds it again by bisection) */
static const double zig_r = 3.6541528853610088;

void eilc_ziggurat_init(eilc_ziggurat *z)
{
    enum { L = EILC_ZIGGURAT_LAYERS };
    const double r = zig_r;
    /* the common area: r f(r) + the tail's integral sqrt(pi/2) erfc(r / sqrt 2) */
    const double v = r * zig_f(r) + 1.2533141373155003 * erfc(r / 1.4142135623730951);
    z->x[0] = v / zig_f(r);
    z->x[1] = r;
    /* x_{i+1} = f^-1(f(x_i) + v / x_i): layer i spans [f(x_i), f(x_{i+1})] at width x_i */
    for (int i = 1; i < L - 1; i++)
        z->x[i + 1] = sqrt(-2.0 * log(v / z->x[i] + zig_f(z->x[i])));
    z->x[L] = 0.0;
    for (int i = 0; i <= L; i++)
        z->fx[i] = zig_f(z->x[i]);
    z->fx[L] = 1.0;
    for (int i = 0; i < L; i++)
        z->xs[i] = z->x[i] * (1.0 / 9007199254740992.0);
}

/* x with its sign bit flipped when bit 8 of b is set (-0 for x = 0) */
static inline double with_sign(double x, uint64_t b)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    bits ^= (b & 0x100) << 55;
    memcpy(&x, &bits, sizeof bits);
    return x;
}

/* One normal beyond the fast path: layer i's candidate c (from the bits b) was outside its
 * core. The base layer (i = 0) draws from the tail beyond r (Marsaglia 1964), another layer
 * tests its wedge; 1 with *out set (signed by b) when accepted, 0 to start again with a new
 * draw. */
static int zig_slow(const eilc_ziggurat *z, eilc_rng *g, int i, double c, uint64_t b,
                    double *out)
{
    if (i == 0) {
        const double r = z->x[1];
        for (;;) {
            const double e1 = -log(eilc_rng_uniform(g)) / r, e2 = -log(eilc_rng_uniform(g));
            if (e2 + e2 > e1 * e1) {
                *out = with_sign(r + e1, b);
                return 1;
            }
        }
    }
    const double u = eilc_rng_uniform(g);
    if (z->fx[i] + u * (z->fx[i + 1] - z->fx[i]) < zig_f(c)) {
        *out = with_sign(c, b);
        return 1;
    }
    return 0;
}

/* Layer i's candidate from the bits b of one draw: bits 0-7 the layer, bit 8 the sign, bits
 * 11-63 the uniform j: c = j 2^-53 x_i, accepted at once when c < x_{i+1} (the layer's core). */
static inline double zig_candidate(const eilc_ziggurat *z, uint64_t b, size_t *i)
{
    *i = (size_t)(b & 0xff);
    return (double)(int64_t)(b >> 11) * z->xs[*i];
}

/* The normal of a draw whose fast path failed (layer i, candidate c, bits b): its slow path,
 * and while that rejects, new draws (fast path first) until one is accepted. Out of line, so
 * that the fast path's loop keeps its state and pointers in registers. */
static __attribute__((noinline)) double zig_rest(const eilc_ziggurat *z, eilc_rng *g, size_t i,
                                                 double c, uint64_t b)
{
    double out;
    while (!zig_slow(z, g, (int)i, c, b, &out)) {
        b = next64(g);
        c = zig_candidate(z, b, &i);
        if (c < z->x[i + 1])
            return with_sign(c, b);
    }
    return out;
}

void eilc_rng_normals_zig(const eilc_ziggurat *z, eilc_rng *g, double *out, long n)
{
    /* the state in a local whose address never escapes (registers) on the fast path; the slow
     * path works on a copy */
    eilc_rng s = *g;
    for (long k = 0; k < n; k++) {
        const uint64_t b = next64(&s);
        size_t i;
        const double c = zig_candidate(z, b, &i);
        if (c < z->x[i + 1]) {
            out[k] = with_sign(c, b);
        } else {
            eilc_rng t = s;
            out[k] = zig_rest(z, &t, i, c, b);
            s = t;
        }
    }
    *g = s;
}

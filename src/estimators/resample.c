/* Resampling schemes of the particle filter (resample.h): positions in [0, 1) matched in one
 * pass against the running sum of the weights, so every scheme is O(Np). */
#include "estimators/resample.h"

#include <math.h>

const char *const eilc_resampling_names[EILC_RESAMPLING_COUNT] = {
#define EILC_X_RS_NAME(id, name) name,
    EILC_RESAMPLING_LIST(EILC_X_RS_NAME)
#undef EILC_X_RS_NAME
};

const char *eilc_resampling_name(eilc_resampling r)
{
    return (unsigned)r < EILC_RESAMPLING_COUNT ? eilc_resampling_names[r] : "unknown";
}

/* The last index with a positive weight: where a position beyond the final running sum (the sum
 * of the weights rounds below 1) goes. */
static long last_positive(long np, const double *w)
{
    for (long i = np - 1; i > 0; i--)
        if (w[i] > 0.0)
            return i;
    return 0;
}

/* The ancestors of m ascending positions in [0, total): for each the index i with
 * c_{i-1} <= pos < c_i, c the running sum of w. Systematic and stratified positions are
 * (k + u) / m and (k + u_k) / m; multinomial ones the order statistics of m uniforms by
 * normalised exponential spacings S_k / S_m (m + 1 uniforms: E_0 .. E_m), the E_k summed first
 * for S_m from a copy of the stream and drawn again, so no array of m spacings is needed. */
static void match(const double *w, long np, long m, double total, eilc_rng *g,
                  eilc_resampling scheme, long *idx)
{
    const long last = last_positive(np, w);
    eilc_rng g2 = *g;
    double S = 0.0, Sm = 0.0, u = 0.0;
    if (scheme == EILC_RESAMPLING_MULTINOMIAL) {
        for (long k = 0; k <= m; k++)
            Sm += -log(eilc_rng_uniform(&g2));
    } else if (scheme == EILC_RESAMPLING_SYSTEMATIC) {
        u = eilc_rng_uniform(g);
    }
    long i = 0;
    double c = w[0];
    const double inv_m = 1.0 / (double)m;
    for (long k = 0; k < m; k++) {
        double pos;
        if (scheme == EILC_RESAMPLING_MULTINOMIAL) {
            S += -log(eilc_rng_uniform(g));
            pos = S / Sm;
        } else if (scheme == EILC_RESAMPLING_SYSTEMATIC) {
            pos = ((double)k + u) * inv_m;
        } else {
            pos = ((double)k + eilc_rng_uniform(g)) * inv_m;
        }
        pos *= total;
        while (pos >= c && i < last) {
            i++;
            c += w[i];
        }
        idx[k] = i;
    }
    if (scheme == EILC_RESAMPLING_MULTINOMIAL)
        (void)eilc_rng_uniform(g); /* E_m: drawn for S_m, consumed so the stream moves on */
}

/* Systematic position k, ((k + u) / m) total as match forms it: nondecreasing in k (each
 * rounding is monotone). */
static inline double systematic_pos(long k, double u, double inv_m, double total)
{
    double pos = ((double)k + u) * inv_m;
    return pos * total;
}

/* The number of systematic positions below c: the first k with pos_k >= c, from the estimate
 * floor(c m / total - u) + 1 (scale = m / total), corrected against the positions themselves
 * (usually two comparisons, both false). */
static inline long systematic_below(double c, long m, double u, double inv_m, double total,
                                    double scale)
{
    const double e = c * scale - u;
    long K = e < 0.0 ? 0 : e >= (double)m ? m : (long)e + 1;
    while (K > 0 && systematic_pos(K - 1, u, inv_m, total) >= c)
        K--;
    while (K < m && systematic_pos(K, u, inv_m, total) < c)
        K++;
    return K;
}

/* match's answer for the systematic scheme without its search's branch per step (which the
 * interleaving of positions and sums makes unpredictable): ancestor k is the first i with
 * pos_k < c_i, at most last, that is the number of i < last with c_i <= pos_k, the number of
 * i < last with K(c_i) <= k for K(c) the number of positions below c. counts (m entries) is
 * scratch. The same running sums c_i and positions, so the same indices as match. */
static void match_systematic(const double *w, long np, long m, double total, eilc_rng *g,
                             long *idx, long *counts)
{
    const long last = last_positive(np, w);
    const double u = eilc_rng_uniform(g), inv_m = 1.0 / (double)m, scale = (double)m / total;
    for (long k = 0; k < m; k++)
        counts[k] = 0;
    double c = w[0];
    for (long i = 0; i < last; i++) {
        if (i > 0)
            c += w[i];
        const long K = systematic_below(c, m, u, inv_m, total, scale);
        if (K < m)
            counts[K]++;
    }
    long run = 0;
    for (long k = 0; k < m; k++) {
        run += counts[k];
        idx[k] = run;
    }
}

void eilc_resample(eilc_resampling scheme, long np, const double *w, eilc_rng *g, long *idx,
                   double *work, long *counts)
{
    if (scheme == EILC_RESAMPLING_SYSTEMATIC) {
        match_systematic(w, np, np, 1.0, g, idx, counts);
        return;
    }
    if (scheme != EILC_RESAMPLING_RESIDUAL) {
        match(w, np, np, 1.0, g, scheme, idx);
        return;
    }
    /* residual: floor(Np w_i) copies of i, then R multinomial draws on what is left */
    long n = 0;
    double rsum = 0.0;
    for (long i = 0; i < np; i++) {
        double nw = (double)np * w[i], f = floor(nw);
        work[i] = nw - f;
        rsum += work[i];
        counts[i] = (long)f;
        n += counts[i];
    }
    const long R = np - n;
    if (R > 0) {
        match(work, np, R, rsum, g, EILC_RESAMPLING_MULTINOMIAL, idx);
        for (long k = 0; k < R; k++)
            counts[idx[k]]++;
    }
    for (long i = 0, k = 0; i < np; i++)
        for (long c = counts[i]; c > 0 && k < np; c--)
            idx[k++] = i;
}

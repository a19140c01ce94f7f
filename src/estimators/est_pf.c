/* The bootstrap (SIR) particle filter as an estimator (estimator.h): `pf`, for the flexible
 * joint and LTI plants. The exact order of its operations and draws is docs/definition.md §8;
 * in short, from the estimator's own stream g (EILC_STREAM_ESTIMATOR), the normals by the
 * ziggurat (§8.1):
 *   reset    particle i = 0..Np-1: nx normals n, x_i = x0 + L0 n (L0 L0' = P0), log w_i = 0
 *   update   log w_i += -1/2 |Lr^-1 (y - h(x_i))|^2 (Lr Lr' = R); normalise by log-sum-exp;
 *            ESS = 1 / sum w_i^2; if ESS < ess_threshold Np: resample (resample.h), w_i = 1/Np;
 *            x_hat = sum w_i x_i, P = sum w_i (x_i - x_hat)(x_i - x_hat)'
 *   predict  particle i = 0..Np-1: x_i = f(x_i, in) + G Lq n, n: nw normals (Lq Lq' = Q)
 * The particles are a structure of arrays (state component j of particle i at X[j Np + i]); all
 * storage is made by create, nothing per sample. */
#include "estimators/est_pf.h"
#include "estimators/estimator.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "math/linalg.h"
#include "math/vmath.h"

typedef struct {
    const eilc_est_settings *s;
    int nx, ny, nw;
    long np;
    eilc_resampling scheme;
    double threshold; /* resample when ESS < threshold */
    eilc_rng *g;      /* the trial's own stream, from reset */
    double *X, *Xn;   /* nx x Np each, structure of arrays */
    double *logw, *w, *work;
    double lsum; /* the last normalisation's log-sum, not yet subtracted from logw (0 after reset
                    and resampling): the next update's log-likelihoods subtract it first */
    double *L0, *Lr, *GLq; /* chol P0, chol R, G times the factor of Q (nx x nw) */
    double *mean, *P, *xi, *xo, *yi, *n;
    double *Y;   /* ny x Np: h of every particle */
    double *tri; /* nx (nx + 1) / 2: the covariance's sums when nx > PF_LOCAL */
    long *idx, *counts;
    double *block;
    double ess_sum;
    long steps, resamplings;
    eilc_ziggurat zig; /* the normals' tables (docs/definition.md §8.1) */
} pf;

enum { PF_NPARTS = 16 };

/* Dimensions up to PF_LOCAL keep their per-particle scratch on the stack (in registers when
 * they are compile-time constants); larger ones use the filter's own arrays. */
enum { PF_LOCAL = 8 };

/* The passes that produce and consume a per-particle array at once (h and the log-likelihoods,
 * f and the process noise) run block by block of PF_BLOCK particles, the block's arrays
 * staying in the L1 cache between the two (the whole set does not: 4 states x 1000 particles
 * in X and again in Xn are 64 KiB). Each particle's operations are the same. */
enum { PF_BLOCK = 256 };

/* The particle filter's own keys (est_pf.h). */
static const eilc_pf_settings *own_keys(const eilc_est_settings *s)
{
    return s->own;
}

static void part_sizes(const eilc_est_settings *s, size_t sizes[PF_NPARTS])
{
    const eilc_model *m = &s->model;
    const size_t nx = (size_t)m->nx, ny = (size_t)m->ny, nw = (size_t)m->nw;
    const size_t np = (size_t)own_keys(s)->particles, big = nx > nw ? nx : nw;
    const size_t v[PF_NPARTS] = {nx * np, nx * np, np, np, np,       nx * nx, ny * ny,
                                 nx * nw, nx,      nx * nx, nx, nx, ny, big * np,
                                 ny * np, nx * (nx + 1) / 2};
    memcpy(sizes, v, sizeof v);
}

static size_t pf_bytes(const eilc_est_settings *s)
{
    size_t sizes[PF_NPARTS], total = 0;
    part_sizes(s, sizes);
    for (int i = 0; i < PF_NPARTS; i++)
        total += sizes[i];
    return sizeof(pf) + sizeof(double) * total +
           2 * sizeof(long) * (size_t)own_keys(s)->particles;
}

/* The lower factor L L' = A of a symmetric positive semidefinite A (n x n, packed): Cholesky,
 * with a column whose pivot is not above n eps max_i A_ii (a direction without noise: Q may
 * be singular, or zero) set to zero. */
static void psd_factor(int n, const double *A, double *L)
{
    double dmax = 0.0;
    for (int i = 0; i < n; i++)
        if (EILC_AT(A, n, i, i) > dmax)
            dmax = EILC_AT(A, n, i, i);
    const double tol = (double)n * 2.220446049250313e-16 * dmax;
    memset(L, 0, sizeof(double) * (size_t)n * (size_t)n);
    for (int j = 0; j < n; j++) {
        double d = EILC_AT(A, n, j, j);
        for (int k = 0; k < j; k++)
            d -= EILC_AT(L, n, j, k) * EILC_AT(L, n, j, k);
        if (!(d > tol))
            continue;
        const double ljj = sqrt(d);
        EILC_AT(L, n, j, j) = ljj;
        for (int i = j + 1; i < n; i++) {
            double v = EILC_AT(A, n, i, j);
            for (int k = 0; k < j; k++)
                v -= EILC_AT(L, n, i, k) * EILC_AT(L, n, j, k);
            EILC_AT(L, n, i, j) = v / ljj;
        }
    }
}

static void pf_destroy(void *st)
{
    pf *p = st;
    if (!p)
        return;
    eilc_free(p->block);
    free(p->idx);
    free(p);
}

static eilc_status pf_create(const eilc_est_settings *s, const void *shared, void **st)
{
    (void)shared;
    const eilc_model *m = &s->model;
    pf *p = calloc(1, sizeof *p);
    if (!p)
        return EILC_ERR_NOMEM;
    size_t sizes[PF_NPARTS];
    part_sizes(s, sizes);
    double **const parts[PF_NPARTS] = {&p->X,  &p->Xn,  &p->logw, &p->w,  &p->work,
                                       &p->L0, &p->Lr,  &p->GLq,  &p->mean, &p->P,
                                       &p->xi, &p->xo,  &p->yi,   &p->n,  &p->Y, &p->tri};
    p->np = own_keys(s)->particles;
    p->block = eilc_alloc_parts(PF_NPARTS, sizes, parts);
    p->idx = malloc(2 * sizeof(long) * (size_t)p->np);
    if (!p->block || !p->idx) {
        pf_destroy(p);
        return EILC_ERR_NOMEM;
    }
    p->counts = p->idx + p->np;
    p->s = s;
    p->nx = m->nx;
    p->ny = m->ny;
    p->nw = m->nw;
    p->scheme = own_keys(s)->resampling;
    p->threshold = own_keys(s)->ess_threshold * (double)p->np;
    /* the factors, once: P0 and R positive definite (the configuration's rules), Q PSD */
    const int nx = p->nx, ny = p->ny, nw = p->nw;
    psd_factor(nx, s->P0, p->L0);
    psd_factor(ny, s->R, p->Lr);
    double *Lq = malloc(sizeof(double) * (size_t)(nw > 0 ? nw * nw : 1));
    if (!Lq) {
        pf_destroy(p);
        return EILC_ERR_NOMEM;
    }
    psd_factor(nw, s->Q, Lq);
    eilc_small_mul(nx, nw, nw, m->G, Lq, p->GLq);
    free(Lq);
    eilc_ziggurat_init(&p->zig);
    *st = p;
    return EILC_OK;
}

static void pf_reset(void *st, eilc_rng *g)
{
    pf *p = st;
    const int nx = p->nx;
    const long np = p->np;
    const double *x0 = p->s->x0, *L0 = p->L0;
    p->g = g;
    /* the nx normals of particle 0, then of particle 1, ...: normal k of particle i at
     * n[i nx + k] */
    eilc_rng_normals_zig(&p->zig, g, p->n, np * nx);
    for (long i = 0; i < np; i++) {
        const double *n = p->n + (size_t)i * (size_t)nx;
        for (int j = 0; j < nx; j++) {
            double v = x0[j];
            for (int k = 0; k <= j; k++)
                v += EILC_AT(L0, nx, j, k) * n[k];
            p->X[(size_t)j * (size_t)np + (size_t)i] = v;
        }
        p->logw[i] = 0.0;
    }
    p->lsum = 0.0;
    p->ess_sum = 0.0;
    p->steps = p->resamplings = 0;
}

/* The per-sample bodies take the dimensions as arguments and are inlined into dispatchers, so
 * that the common sizes (the joint: nx = 4, ny = 2, nw = 1; the 2-state benchmark: 2, 2, 2)
 * compile to unrolled loops; the operations and their order are the same for every size. Each
 * sum over the particles runs in the order of the particles (docs/definition.md §8); sums that
 * are independent of each other share one pass (one chain each), so that they overlap. */

/* x_hat = sum_i w_i x_i and P = sum_i w_i (x_i - x_hat)(x_i - x_hat)' (two passes; the upper
 * triangle, mirrored), each sum in its own chain over i ascending. For an even nx <= PF_LOCAL
 * the chains of components 2c and 2c + 1 are the two lanes of a pair (the same operations,
 * rounded the same); P's row a holds the chains (a, b) for b from 2 floor(a/2) on, the lane of
 * b = a - 1 (a odd) computed and unused. x_hat comes from normalise's pass unless the particles
 * were resampled since (mean_done = 0). */
/* w_i <- w_i (1/s); returns sum_i w_i^2 (log w_i <- log w_i - lsum is left to the next update's
 * first operation, p->lsum). With the means' chains (nx even, <= PF_LOCAL) also x_hat from the
 * normalised weights, in the same pass. */
EILC_SMALL_INLINE double normalise(pf *p, double inv, const int nx, int with_mean)
{
    const size_t np = (size_t)p->np;
    const double *X = p->X;
    double *w = p->w, s2 = 0.0;
    const int nh = with_mean ? nx / 2 : 0;
    eilc_pair m[PF_LOCAL / 2];
    for (int c = 0; c < nh; c++)
        m[c] = (eilc_pair){0.0, 0.0};
    for (size_t i = 0; i < np; i++) {
        const double wi = w[i] * inv;
        w[i] = wi;
        s2 += wi * wi;
        const eilc_pair wv = {wi, wi};
        for (int c = 0; c < nh; c++) {
            const eilc_pair xc = {X[(size_t)(2 * c) * np + i], X[(size_t)(2 * c + 1) * np + i]};
            m[c] += wv * xc;
        }
    }
    for (int c = 0; c < nh; c++) {
        p->mean[2 * c] = m[c][0];
        p->mean[2 * c + 1] = m[c][1];
    }
    return s2;
}

EILC_SMALL_INLINE void moments_pairs(pf *p, const int nx, int mean_done)
{
    const size_t np = (size_t)p->np;
    const double *w = p->w, *X = p->X;
    const int nh = nx / 2;
    eilc_pair m[PF_LOCAL / 2], acc[PF_LOCAL * PF_LOCAL / 2];
    if (!mean_done) {
        for (int c = 0; c < nh; c++)
            m[c] = (eilc_pair){0.0, 0.0};
        for (size_t i = 0; i < np; i++) {
            const eilc_pair wi = {w[i], w[i]};
            for (int c = 0; c < nh; c++) {
                const eilc_pair xc = {X[(size_t)(2 * c) * np + i],
                                      X[(size_t)(2 * c + 1) * np + i]};
                m[c] += wi * xc;
            }
        }
        for (int c = 0; c < nh; c++) {
            p->mean[2 * c] = m[c][0];
            p->mean[2 * c + 1] = m[c][1];
        }
    }
    for (int c = 0; c < nh; c++)
        m[c] = (eilc_pair){p->mean[2 * c], p->mean[2 * c + 1]};
    for (int k = 0; k < nx * nh; k++)
        acc[k] = (eilc_pair){0.0, 0.0};
    for (size_t i = 0; i < np; i++) {
        const eilc_pair wi = {w[i], w[i]};
        eilc_pair d[PF_LOCAL / 2], wd[PF_LOCAL / 2];
        for (int c = 0; c < nh; c++) {
            const eilc_pair xc = {X[(size_t)(2 * c) * np + i], X[(size_t)(2 * c + 1) * np + i]};
            d[c] = xc - m[c];
            wd[c] = wi * d[c];
        }
        for (int a = 0; a < nx; a++) {
            const double wda = wd[a / 2][a % 2];
            const eilc_pair s = {wda, wda};
            for (int c = a / 2; c < nh; c++)
                acc[a * nh + c] += s * d[c];
        }
    }
    for (int a = 0; a < nx; a++)
        for (int b = a; b < nx; b++)
            EILC_AT(p->P, nx, a, b) = EILC_AT(p->P, nx, b, a) = acc[a * nh + b / 2][b % 2];
}

/* The same sums for any nx, one scalar chain each (scratch in the filter's arrays). */
static void moments_any(pf *p)
{
    const int nx = p->nx;
    const size_t np = (size_t)p->np;
    const double *w = p->w, *X = p->X, *mu = p->mean;
    double *acc = p->tri, *d = p->xi;
    for (int j = 0; j < nx; j++)
        p->mean[j] = 0.0;
    for (size_t i = 0; i < np; i++)
        for (int j = 0; j < nx; j++)
            p->mean[j] += w[i] * X[(size_t)j * np + i];
    const int nt = nx * (nx + 1) / 2;
    for (int k = 0; k < nt; k++)
        acc[k] = 0.0;
    for (size_t i = 0; i < np; i++) {
        for (int a = 0; a < nx; a++)
            d[a] = X[(size_t)a * np + i] - mu[a];
        int k = 0;
        for (int a = 0; a < nx; a++)
            for (int b = a; b < nx; b++)
                acc[k++] += w[i] * d[a] * d[b];
    }
    int k = 0;
    for (int a = 0; a < nx; a++)
        for (int b = a; b < nx; b++, k++)
            EILC_AT(p->P, nx, a, b) = EILC_AT(p->P, nx, b, a) = acc[k];
}

static void resample(pf *p)
{
    const int nx = p->nx;
    const size_t np = (size_t)p->np;
    eilc_resample(p->scheme, p->np, p->w, p->g, p->idx, p->work, p->counts);
    for (int j = 0; j < nx; j++) {
        const double *src = p->X + (size_t)j * np;
        double *dst = p->Xn + (size_t)j * np;
        for (size_t k = 0; k < np; k++)
            dst[k] = src[p->idx[k]];
    }
    double *t = p->X;
    p->X = p->Xn;
    p->Xn = t;
    const double u = 1.0 / (double)np;
    for (size_t k = 0; k < np; k++) {
        p->w[k] = u;
        p->logw[k] = 0.0;
    }
    p->lsum = 0.0;
    p->resamplings++;
}

/* log w_i <- (log w_i - lsum) - 1/2 |Lr^-1 (y - h_i)|^2 (lsum the last normalisation's,
 * p->lsum) for h_i = h(x_i) at Y[a np + i] (forward substitution, the whitened residual a_r
 * reused by the later rows); a non-finite result is a zero weight. The terms of the particles
 * i0 <= i < i1; returns max(lmax, max_i log w_i). */
static double log_likelihoods_from(pf *p, const double *y, const double *Y, int ny, size_t i0,
                                   size_t i1, double lmax)
{
    const size_t np = (size_t)p->np;
    const double *Lr = p->Lr;
    double *logw = p->logw, *a = p->yi;
    const double ls = p->lsum;
    for (size_t i = i0; i < i1; i++) {
        double q = 0.0;
        for (int r = 0; r < ny; r++) {
            double v = y[r] - Y[(size_t)r * np + i];
            for (int k = 0; k < r; k++)
                v -= EILC_AT(Lr, ny, r, k) * a[k];
            v /= EILC_AT(Lr, ny, r, r);
            a[r] = v;
            q += v * v;
        }
        double lw = (logw[i] - ls) - 0.5 * q;
        lw = isfinite(lw) ? lw : -INFINITY;
        logw[i] = lw;
        lmax = lw > lmax ? lw : lmax;
    }
    return lmax;
}

/* Lanes' masks of a pair comparison (all ones where true), and the selection by one. */
typedef long long pf_mask __attribute__((vector_size(16)));

static inline eilc_pair pf_select(pf_mask m, eilc_pair a, eilc_pair b)
{
    return (eilc_pair)(((pf_mask)a & m) | ((pf_mask)b & ~m));
}

/* Lane by lane a > b ? a : b: one instruction (maxpd, whose result is that expression's for
 * every pair of operands, NaN and signed zeros included) where SSE2 is there, else the
 * comparison and the selection. The running maximum's chain of dependent operations. */
static inline eilc_pair pf_max(eilc_pair a, eilc_pair b)
{
#if defined(__SSE2__)
    return (eilc_pair)_mm_max_pd((__m128d)a, (__m128d)b);
#else
    return pf_select(a > b, a, b);
#endif
}

/* The same terms and max_i log w_i in one pass, two particles side by side (the same operations
 * in each lane, rounded as the scalars are; isfinite(v) as v - v == 0), for ny <= PF_LOCAL;
 * the maxima of the lanes combined at the end (no NaN: the order of the comparisons does not
 * matter). */
EILC_SMALL_INLINE double log_likelihoods(pf *p, const double *y, const double *Y, const int ny,
                                         size_t i0, size_t i1)
{
    if (ny > PF_LOCAL)
        return log_likelihoods_from(p, y, Y, ny, i0, i1, -INFINITY);
    const size_t np = (size_t)p->np;
    const double *Lr = p->Lr;
    double *logw = p->logw;
    const eilc_pair ls = {p->lsum, p->lsum};
    const eilc_pair ninf = {-INFINITY, -INFINITY}, half = {0.5, 0.5}, zero = {0.0, 0.0};
    eilc_pair m = ninf;
    size_t i = i0;
    for (; i + 2 <= i1; i += 2) {
        eilc_pair a[PF_LOCAL], q = zero;
        for (int r = 0; r < ny; r++) {
            eilc_pair v = (eilc_pair){y[r], y[r]} - (eilc_pair){Y[(size_t)r * np + i],
                                                                  Y[(size_t)r * np + i + 1]};
            for (int k = 0; k < r; k++)
                v -= (eilc_pair){EILC_AT(Lr, ny, r, k), EILC_AT(Lr, ny, r, k)} * a[k];
            v /= (eilc_pair){EILC_AT(Lr, ny, r, r), EILC_AT(Lr, ny, r, r)};
            a[r] = v;
            q += v * v;
        }
        eilc_pair lw = ((eilc_pair){logw[i], logw[i + 1]} - ls) - half * q;
        lw = pf_select(lw - lw == zero, lw, ninf);
        logw[i] = lw[0];
        logw[i + 1] = lw[1];
        m = pf_max(lw, m);
    }
    const double lmax = m[0] > m[1] ? m[0] : m[1];
    return log_likelihoods_from(p, y, Y, ny, i, i1, lmax);
}

EILC_SMALL_INLINE eilc_status update(pf *p, const eilc_est_sample *smp, long t, eilc_error *err,
                                      const int nx, const int ny)
{
    const eilc_model *m = &p->s->model;
    const size_t np = (size_t)p->np;

    /* h of every particle into Y: the model's batch form, or one call per particle */
    /* block by block (PF_BLOCK particles), so that each block's h is still in the L1 cache
     * when its log-likelihoods read it */
    double lmax = -INFINITY;
    for (size_t i0 = 0; i0 < np; i0 += PF_BLOCK) {
        const size_t i1 = np - i0 > PF_BLOCK ? i0 + PF_BLOCK : np;
        if (m->h_batch)
            m->h_batch(m->ctx, (long)(i1 - i0), p->X + i0, np, smp->in, p->Y + i0);
        else
            for (size_t i = i0; i < i1; i++) {
                for (int j = 0; j < nx; j++)
                    p->xi[j] = p->X[(size_t)j * np + i];
                m->h(m->ctx, p->xi, smp->in, p->yi);
                for (int a = 0; a < ny; a++)
                    p->Y[(size_t)a * np + i] = p->yi[a];
            }
        const double bmax = log_likelihoods(p, smp->y, p->Y, ny, i0, i1);
        lmax = bmax > lmax ? bmax : lmax;
    }
    if (!(lmax > -INFINITY))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: every particle's weight is zero or not finite (the "
                              "measurement is impossible under every particle: check "
                              "estimator.R, estimator.Q, estimator.P0 and x0, or use more "
                              "particles)",
                              t);
    p->lsum = 0.0; /* subtracted by the log-likelihoods */
    /* normalise by log-sum-exp; ESS = 1 / sum w^2 */
    for (size_t i = 0; i < np; i++)
        p->w[i] = p->logw[i] - lmax;
    const double sum = eilc_vmath_sum(EILC_VEXP, p->w, p->w, np); /* §8.2's exp; i ascending */
    const double lsum = lmax + log(sum), inv = 1.0 / sum;
    const int pairs = nx % 2 == 0 && nx <= PF_LOCAL;
    const double ess = 1.0 / normalise(p, inv, nx, pairs);
    p->lsum = lsum;
    p->ess_sum += ess;
    p->steps++;
    int mean_done = pairs;
    if (ess < p->threshold) {
        resample(p);
        mean_done = 0;
    }
    if (pairs)
        moments_pairs(p, nx, mean_done);
    else
        moments_any(p);
    if (!eilc_all_finite(p->mean, nx) || !eilc_all_finite(p->P, nx * nx))
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "t = %ld: the particle filter's estimate is not finite", t);
    return EILC_OK;
}

static eilc_status pf_update(void *st, const eilc_est_sample *smp, long t, eilc_error *err)
{
    pf *p = st;
    if (p->nx == 4 && p->ny == 2)
        return update(p, smp, t, err, 4, 2);
    if (p->nx == 2 && p->ny == 2)
        return update(p, smp, t, err, 2, 2);
    return update(p, smp, t, err, p->nx, p->ny);
}

EILC_SMALL_INLINE void predict(pf *p, const double *in, const int nx, const int nw)
{
    const eilc_model *m = &p->s->model;
    const size_t np = (size_t)p->np;
    /* the nw normals of particle 0, then of particle 1, ...: normal a of particle i at
     * n[i nw + a] (drawn before f, which draws nothing: the same stream) */
    const double *n = p->n;
    eilc_rng_normals_zig(&p->zig, p->g, p->n, p->np * nw);
    /* block by block: f of the block's particles into Xn (the model's batch form, or one call
     * per particle), then x_i = f(x_i) + GLq n_i */
    for (size_t i0 = 0; i0 < np; i0 += PF_BLOCK) {
        const size_t i1 = np - i0 > PF_BLOCK ? i0 + PF_BLOCK : np;
        if (m->f_batch)
            m->f_batch(m->ctx, (long)(i1 - i0), p->X + i0, np, in, p->Xn + i0);
        else
            for (size_t i = i0; i < i1; i++) {
                for (int j = 0; j < nx; j++)
                    p->xi[j] = p->X[(size_t)j * np + i];
                m->f(m->ctx, p->xi, in, p->xo);
                for (int j = 0; j < nx; j++)
                    p->Xn[(size_t)j * np + i] = p->xo[j];
            }
        for (int j = 0; j < nx; j++) {
            const double *xo = p->Xn + (size_t)j * np;
            double *x = p->X + (size_t)j * np;
            for (size_t i = i0; i < i1; i++) {
                double v = xo[i];
                for (int a = 0; a < nw; a++)
                    v += EILC_AT(p->GLq, nx, j, a) * n[i * (size_t)nw + (size_t)a];
                x[i] = v;
            }
        }
    }
}

static void pf_predict(void *st, const double *in)
{
    pf *p = st;
    if (p->nx == 4 && p->nw == 1)
        predict(p, in, 4, 1);
    else if (p->nx == 2 && p->nw == 2)
        predict(p, in, 2, 2);
    else
        predict(p, in, p->nx, p->nw);
}

static const double *pf_mean(const void *st)
{
    return ((const pf *)st)->mean;
}

static const double *pf_covariance(const void *st)
{
    return ((const pf *)st)->P;
}

static const double *pf_gain(const void *st)
{
    (void)st;
    return NULL;
}

static void pf_stats(const void *st, double *mean_ess, long *resamplings)
{
    const pf *p = st;
    *mean_ess = p->steps > 0 ? p->ess_sum / (double)p->steps : 0.0;
    *resamplings = p->resamplings;
}

/* Its own keys, estimator.particles, resampling, ess_threshold (docs/estimators.md). */
#define PF_KEY(k, ...)                                                                             \
    {.key = k, .section = CFG_S_ESTIMATOR, .base = CFG_IN_EST_OWN,                                 \
     .estimators = 1u << EILC_ESTIMATOR_PF, __VA_ARGS__},
static const cfg_key pf_keys[] = {
    PF_KEY("particles", .type = CFG_INTEGER, .offset = offsetof(eilc_pf_settings, particles),
           .lo = 1, .hi = 100000000, .def = "1000",
           .help = "`pf`: number of particles (bounded by the memory check)")
    PF_KEY("resampling", .type = CFG_ENUM, .offset = offsetof(eilc_pf_settings, resampling),
           .names = eilc_resampling_names, .nnames = EILC_RESAMPLING_COUNT, .def = "systematic",
           .help = "`pf`: the resampling scheme")
    PF_KEY("ess_threshold", .type = CFG_DOUBLE,
           .offset = offsetof(eilc_pf_settings, ess_threshold), .range = R_UNIT, .def = "0.5",
           .help = "`pf`: resample when the effective sample size < ess_threshold × particles")
};

const eilc_estimator_ops eilc_est_pf_ops = {
    .keys = pf_keys,
    .nkeys = sizeof pf_keys / sizeof pf_keys[0],
    .own_size = sizeof(eilc_pf_settings),
    .memory_key = "particles",
    .memory_what = "the particle filter",
    .bytes = pf_bytes,
    .create = pf_create,
    .destroy = pf_destroy,
    .reset = pf_reset,
    .update = pf_update,
    .predict = pf_predict,
    .mean = pf_mean,
    .covariance = pf_covariance,
    .gain = pf_gain,
    .stats = pf_stats,
};

/* Norm-optimal ILC update as LQ tracking: backward Riccati recursion + forward pass (riccati.h). */
#include "ilc/riccati.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/ilc.h"
#include "math/avx2.h"
#include "math/linalg.h"
#include "math/normest.h"

enum { NPARTS = 22 };

/* The update and its perturbed twin run in one recursion, as the two lanes of a pair: lane 0
 * is the update itself, lane 1 the same arithmetic on the perturbed quantities. Each lane does
 * exactly the operations of the plain recursion, in the same order (a pair's sum, product and
 * quotient are its lanes' own, rounded as the scalars are), so lane 0 is the scalar recursion's
 * answer to the bit and lane 1 the perturbed one's; the pair costs one pass over the system. */
typedef eilc_pair pair;

static inline pair pair_of(double a)
{
    return (pair){a, a};
}

/* The next count of the workspace's factors (1, 1 + eps xi), xi uniform in [-1, 1) (a relative
 * change of the size of one rounding error, eps = 2^-52), taken in turn from the table (*k
 * counts them): x (1 + eps xi) in lane 1, x 1 (exact) in lane 0. A table, not a generator per
 * draw, so that the draws do not chain one after the other through the generator's state. The
 * table repeats its first entries after its end (ptab_pairs), so a sample's draws are one run of
 * consecutive factors whatever *k is: f[i] = factor k + i. */
static inline const pair *draws(const pair *tab, uint32_t *k, int count)
{
    const pair *f = tab + (*k & (EILC_RICCATI_PERTURBATIONS - 1));
    *k += (uint32_t)count;
    return f;
}

/* acc + x 0: +0 while every x is finite, NaN (and so for good) from the first that is not
 * (Inf 0 and NaN 0 are NaN) — the lanes' finiteness checked with one test at the end. */
static inline pair finite_acc(pair acc, const pair *x, int n)
{
    for (int i = 0; i < n; i++)
        acc += x[i] * 0.0;
    return acc;
}

static inline bool lane_finite(pair acc, int lane)
{
    return acc[lane] == 0.0;
}

/* The scratch of one recursion (pairs); fixed sizes get it on the stack (kept in registers),
 * others from the workspace. */
typedef struct {
    pair *P, *Pn, *p, *pn, *PA, *PB, *g, *Lnum, *Lt, *rhs, *tmp, *xi, *xn, *du;
} pair_scratch;

/* The pairs of scratch a recursion of these dimensions needs. */
static size_t pair_scratch_size(int n, int nu)
{
    const size_t sn = (size_t)n, su = (size_t)nu;
    return 4 * sn * sn + 4 * sn + sn * su + su * su + 2 * su * sn + 2 * su;
}

static void pair_scratch_carve(pair *b, int n, int nu, pair_scratch *s)
{
    const size_t sn = (size_t)n, su = (size_t)nu;
    s->P = b;
    s->Pn = s->P + sn * sn;
    s->PA = s->Pn + sn * sn;
    s->tmp = s->PA + sn * sn;
    s->p = s->tmp + sn * sn;
    s->pn = s->p + sn;
    s->xi = s->pn + sn;
    s->xn = s->xi + sn;
    s->PB = s->xn + sn;
    s->g = s->PB + sn * su;
    s->Lnum = s->g + su * su;
    s->Lt = s->Lnum + su * sn;
    s->rhs = s->Lt + su * sn;
    s->du = s->rhs + su;
}

/* The perturbations one sample of the backward pass draws: L_t, l_t, P_t, p_t
 * (the forward pass draws fewer: du(t), xi(t+1)). */
static size_t draws_per_sample(int n, int nu)
{
    const size_t sn = (size_t)n, su = (size_t)nu;
    return su * sn + su + sn * sn + sn;
}

/* The perturbation table's pairs: the EILC_RICCATI_PERTURBATIONS factors, then its first
 * entries again for a sample's draws that run past its end (draws). */
static size_t ptab_pairs(int n, int nu)
{
    return EILC_RICCATI_PERTURBATIONS + draws_per_sample(n, nu);
}

/* The doubles of each array, in the order of the struct. */
static void part_sizes(long N, int n, int nu, int nz, size_t sizes[NPARTS])
{
    size_t sn = (size_t)n, su = (size_t)nu, sz = (size_t)nz, sN = (size_t)N;
    const size_t s[NPARTS] = {
        2 * pair_scratch_size(n, nu),       /* pairs: first, for their alignment */
        2 * ptab_pairs(n, nu),              /* ptab: pairs */
        su * sn * sN, su * sN,              /* L, l */
        sn * sn,      sn * sn, sn,      sn, /* P, Pn, p, pn */
        sz * sn,      sz * su, sz,          /* UC, UD, Ue */
        sn * sn,      sn * su, su * su,     /* PA, PB, g */
        su * sn,      su,      sn * sn,     /* Lnum, rhs, tmp */
        sn,           sn,      su,          /* xi, xn, du */
        su * su * sN,                       /* G */
        sn,                                 /* mu */
    };
    memcpy(sizes, s, sizeof s);
}

/* The perturbed recursion's gains L_t, l_t, kept as their differences from the update's in
 * single precision: nu n + nu per sample, each block (L_t's, l_t's) scaled by a power of two of
 * its own (ws->dE, two per sample) so that no difference overflows or underflows the float's
 * range whatever the size of u (1e160 included). */
static size_t pert_gains(long N, int n, int nu)
{
    return (size_t)N * (size_t)nu * ((size_t)n + 1);
}

/* d[0..m) = (float)(x[i][1] - x[i][0]) 2^-e, e the exponent of the largest finite difference
 * (a difference that is not finite is kept as it is: the guard's breakdown). Inlined, so that
 * the fixed sizes' blocks (the 4 of L_t, the 1 of l_t) are unrolled. */
EILC_SMALL_INLINE void store_differences(int m, const pair *x, float *d, int16_t *e)
{
    double big = 0.0;
    for (int i = 0; i < m; i++) {
        const double v = fabs(x[i][1] - x[i][0]);
        big = v > big && v <= DBL_MAX ? v : big; /* v <= DBL_MAX: finite (not NaN, not Inf) */
    }
    const int ex = eilc_frexp_exponent(big); /* of a finite double: -1073 .. 1024, an int16_t's */
    *e = (int16_t)ex;
    const double scale = eilc_pow2(-ex); /* exact: a power of two */
    for (int i = 0; i < m; i++)
        d[i] = (float)((x[i][1] - x[i][0]) * scale);
}

size_t eilc_riccati_ws_bytes(long N, int n, int nu, int nz)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(N, n, nu, nz, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total + sizeof(float) * pert_gains(N, n, nu) +
           sizeof(int16_t) * 2 * (size_t)N;
}

eilc_status eilc_riccati_ws_alloc(eilc_riccati_ws *ws, long N, int n, int nu, int nz)
{
    memset(ws, 0, sizeof *ws);
    if (n > EILC_SMALL_MAX || nu > EILC_SMALL_MAX || nz > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    size_t sizes[NPARTS];
    part_sizes(N, n, nu, nz, sizes);
    double *pairs = NULL;
    double **const parts[NPARTS] = {&pairs, &ws->ptab, &ws->L,    &ws->l,   &ws->P,   &ws->Pn, &ws->p,  &ws->pn,
                                    &ws->UC,   &ws->UD,  &ws->Ue,  &ws->PA, &ws->PB, &ws->g,
                                    &ws->Lnum, &ws->rhs, &ws->tmp, &ws->xi, &ws->xn, &ws->du,
                                    &ws->G,    &ws->mu};
    ws->block = eilc_alloc_parts(NPARTS, sizes, parts);
    ws->dL = malloc(sizeof(float) * pert_gains(N, n, nu));
    ws->dE = malloc(sizeof(int16_t) * 2 * (size_t)N);
    if (!ws->block || !ws->dL || !ws->dE) {
        eilc_riccati_ws_free(ws);
        return EILC_ERR_NOMEM;
    }
    ws->pairs = (void *)pairs;
    ws->avx2 = eilc_avx2_available();
    /* the perturbations' factors 1 + eps xi, xi = (r >> 11) 2^-52 - 1 from xorshift64 with a
     * fixed seed: the verdict is reproducible and the same for every worker */
    uint64_t s = 0x9E3779B97F4A7C15u;
    for (int i = 0; i < EILC_RICCATI_PERTURBATIONS; i++) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        ws->ptab[2 * i] = 1.0;
        ws->ptab[2 * i + 1] = 1.0 + ((double)(s >> 11) * 0x1p-52 - 1.0) * 0x1p-52;
    }
    /* and repeated after the end: entry i is factor i mod EILC_RICCATI_PERTURBATIONS */
    for (size_t i = EILC_RICCATI_PERTURBATIONS; i < ptab_pairs(n, nu); i++)
        memcpy(ws->ptab + 2 * i, ws->ptab + 2 * (i % EILC_RICCATI_PERTURBATIONS),
               2 * sizeof(double));
    ws->N = N;
    ws->n = n;
    ws->nu = nu;
    ws->nz = nz;
    return EILC_OK;
}

void eilc_riccati_ws_free(eilc_riccati_ws *ws)
{
    eilc_free(ws->block);
    free(ws->dL);
    free(ws->dE);
    memset(ws, 0, sizeof *ws);
}

/* With jp (the joint's loop, eilc_ltv_joint_pattern) the recursion leaves out the products
 * with the loop's exact zeros: the answer is the full recursion's to the bit (ilc.h). */
#define A_ZERO EILC_JOINT_A_ZERO
#define B_ZERO EILC_JOINT_B_ZERO
#define C_ZERO EILC_JOINT_C_ZERO

/* max_i |v_i| of lane 0 (the update's own recursion) */
static double max_abs0(const pair *v, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++)
        m = fabs(v[i][0]) > m ? fabs(v[i][0]) : m;
    return m;
}

/* g = R + B'P B not positive definite at t (lane 0): blame Wu + lambda only when it is the
 * cause. R >= Wu + lambda I and B'PB >= 0 in exact arithmetic, so with Wu + lambda I positive
 * definite g lost its definiteness to rounding in P (G's block of t is free scratch here). */
static eilc_status not_pd_error(eilc_riccati_ws *ws, long t, const double *Wu, double lambda,
                                const pair *Pn, int n, int nu, eilc_error *err)
{
    double *R = ws->G + (size_t)t * (size_t)nu * (size_t)nu;
    if (!eilc_ilc_input_weight_pd(nu, Wu, lambda, R))
        return eilc_error_set(err, EILC_STATUS_NOT_PD,
                              "Riccati recursion: g = R + B'PB is not positive definite at t = "
                              "%ld (Wu + lambda must be > 0)",
                              t);
    return eilc_error_set(err, EILC_STATUS_NOT_PD,
                          "Riccati recursion: g = R + B'PB is not positive definite at t = %ld "
                          "although Wu + lambda I is: P_t lost its definiteness to rounding "
                          "(|P_t+1|_max = %.3g next to Wu + lambda), as when the error weights "
                          "are large next to the input weights",
                          t, max_abs0(Pn, n * n));
}

/* lane 0's g (the update's) not finite at t */
static eilc_status g_nonfinite_error(long t, eilc_error *err)
{
    return eilc_error_set(err, EILC_STATUS_NONFINITE,
                          "Riccati recursion: g = R + B'PB is not finite at t = %ld (P "
                          "overflowed: an unstable model over a long trial?)",
                          t);
}

/* lane 0's P_t, p_t, L_t or l_t (the update's) not finite at t */
static eilc_status p_nonfinite_error(long t, eilc_error *err)
{
    return eilc_error_set(err, EILC_STATUS_NONFINITE,
                          "Riccati recursion: P_t is not finite at t = %ld (it grows with "
                          "the lifted system over the trial: an unstable model over a "
                          "long trial?)",
                          t);
}

/* The backward pass of the update. The body takes the dimensions as arguments and is inlined into the dispatcher below, so that
 * the common sizes (the joint's 4- and 8-state loops, scalar input and output) are unrolled.
 * Lane 0 is the update; in lane 1 every quantity the recursion carries from one sample to the
 * next (P_t, p_t, L_t, l_t, and xi(t+1), du(t) forward) is perturbed by one rounding error's
 * size (draws: the table's factors in turn, *pert counting them). Lane 0's gains go to ws->L,
 * ws->l; lane 1's as their differences from lane 0's in single precision to ws->dL (L's, then
 * l's): rounding a difference of the size of eps |L| to 24 bits changes lane 1's gains by
 * 2^-24 of their perturbation, nothing the estimate can see. *broke: lane 1 broke down. */
EILC_SMALL_INLINE eilc_status backward(eilc_riccati_ws *ws, const eilc_ltv *sys,
                                       const double *U, const double *e, const double *u,
                                       const double *Wu, double lambda, eilc_error *err,
                                       uint32_t *pert, const pair_scratch *sc, bool *broke,
                                       const int n, const int nu, const int nz, const bool jp)
{
    const long N = sys->N;
    const size_t snz = (size_t)nz * (size_t)nz;
    const int nd = (int)draws_per_sample(n, nu);
    const pair *ptab = (const pair *)(const void *)ws->ptab;
    pair *P = sc->P, *Pn = sc->Pn, *p = sc->p, *pn = sc->pn, *PA = sc->PA, *PB = sc->PB;
    pair *g = sc->g, *Lnum = sc->Lnum, *Lt = sc->Lt, *rhs = sc->rhs;
    double *UC = ws->UC, *UD = ws->UD, *Ue = ws->Ue;
    bool bad = false; /* lane 1 broke down */

    /* P_N = 0, p_N = 0 */
    for (int i = 0; i < n * n; i++)
        Pn[i] = pair_of(0.0);
    for (int i = 0; i < n; i++)
        pn[i] = pair_of(0.0);

    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab);
        const double *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *Ut = U ? U + (size_t)t * snz : NULL;
        const double *ut = u + (size_t)t * (size_t)nu;
        const size_t oL = (size_t)t * (size_t)nu * (size_t)n, ol = (size_t)t * (size_t)nu;
        /* this sample's perturbations: L_t's nu n, l_t's nu, P_t's n n, p_t's n */
        const pair *fL = draws(ptab, pert, nd), *fl = fL + nu * n, *fP = fl + nu;
        const pair *fp = fP + n * n;

        /* weighted output map: UC = U C, UD = U D, Ue = U e(t) (the same in both lanes) */
        eilc_small_upper_mul(nz, n, Ut, C, UC);
        eilc_small_upper_mul(nz, 1, Ut, e + (size_t)t * (size_t)nz, Ue);
        if (D)
            eilc_small_upper_mul(nz, nu, Ut, D, UD);

        /* g = R + B'P B, R = (UD)'(UD) + Wu + lambda I (P B only in the rows B' reads) */
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < n; i++) {
                if (jp && B_ZERO(i))
                    continue;
                pair s = pair_of(0.0);
                for (int k = 0; k < n; k++)
                    if (!(jp && B_ZERO(k)))
                        s += EILC_AT(Pn, n, i, k) * EILC_AT(B, n, k, j);
                EILC_AT(PB, n, i, j) = s;
            }
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++) {
                pair s = pair_of(0.0);
                for (int k = 0; k < n; k++)
                    if (!(jp && B_ZERO(k)))
                        s += EILC_AT(B, n, k, i) * EILC_AT(PB, n, k, j);
                EILC_AT(g, nu, i, j) = s;
            }
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++) {
                double r = EILC_AT(Wu, nu, i, j) + (i == j ? lambda : 0.0);
                if (D)
                    for (int k = 0; k < nz; k++)
                        r += EILC_AT(UD, nz, k, i) * EILC_AT(UD, nz, k, j);
                EILC_AT(g, nu, i, j) += r;
            }
        for (int j = 0; j < nu; j++)
            for (int i = j + 1; i < nu; i++) {
                pair s = 0.5 * (EILC_AT(g, nu, i, j) + EILC_AT(g, nu, j, i));
                EILC_AT(g, nu, i, j) = s;
                EILC_AT(g, nu, j, i) = s;
            }

        /* Lnum = B'P A + S', S' = (UD)'(UC); rhs = B'p + s, s = Wu u - (UD)'(Ue) */
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                pair s = pair_of(0.0);
                for (int k = 0; k < n; k++)
                    if (!(jp && A_ZERO(k, j)))
                        s += EILC_AT(Pn, n, i, k) * EILC_AT(A, n, k, j);
                EILC_AT(PA, n, i, j) = s;
            }
        for (int j = 0; j < n; j++)
            for (int i = 0; i < nu; i++) {
                pair s = pair_of(0.0);
                for (int k = 0; k < n; k++)
                    if (!(jp && B_ZERO(k)))
                        s += EILC_AT(B, n, k, i) * EILC_AT(PA, n, k, j);
                EILC_AT(Lnum, nu, i, j) = s;
            }
        for (int i = 0; i < nu; i++) {
            pair s = pair_of(0.0);
            for (int k = 0; k < n; k++)
                if (!(jp && B_ZERO(k)))
                    s += EILC_AT(B, n, k, i) * pn[k];
            for (int k = 0; k < nu; k++)
                s += EILC_AT(Wu, nu, i, k) * ut[k];
            if (D) {
                for (int k = 0; k < nz; k++)
                    s -= EILC_AT(UD, nz, k, i) * Ue[k];
                for (int j = 0; j < n; j++)
                    for (int k = 0; k < nz; k++)
                        EILC_AT(Lnum, nu, i, j) += EILC_AT(UD, nz, k, i) * EILC_AT(UC, nz, k, j);
            }
            rhs[i] = s;
        }

        /* L = g^-1 Lnum, l = g^-1 rhs */
        const pair gfin = finite_acc(pair_of(0.0), g, nu * nu);
        if (!lane_finite(gfin, 0))
            return g_nonfinite_error(t, err);
        bad = bad || !lane_finite(gfin, 1);
        double *Gt = ws->G + (size_t)t * (size_t)nu * (size_t)nu;
        if (nu == 1) {
            /* a scalar g (finite here): its Cholesky factor c = sqrt(g) (lane 0's kept for
             * solves with H), then L_t = Lnum / c / c and l_t = rhs / c / c, the two triangular
             * solves of eilc_small_chol_solve, both lanes in one */
            const pair g0 = g[0];
            if (!(g0[0] > 0.0))
                return not_pd_error(ws, t, Wu, lambda, Pn, n, nu, err);
            bad = bad || !(g0[1] > 0.0);
            const pair c = {sqrt(g0[0]), sqrt(g0[1])};
            Gt[0] = c[0];
            for (int i = 0; i < n; i++)
                Lt[i] = Lnum[i] / c / c;
            rhs[0] = rhs[0] / c / c;
        } else {
            /* each lane by the kernels of linalg.h, in the workspace's scalar scratch: g's
             * Cholesky factor (kept from lane 0 for solves with H, eilc_riccati_rcond), then
             * L_t and l_t by its solves */
            double *gs = ws->g, *Ls = ws->Lnum, *ls = ws->rhs;
            for (int lane = 0; lane < 2; lane++) {
                for (int i = 0; i < nu * nu; i++)
                    gs[i] = g[i][lane];
                if (eilc_small_chol(nu, gs) != EILC_OK) {
                    if (lane == 0)
                        return not_pd_error(ws, t, Wu, lambda, Pn, n, nu, err);
                    bad = true;
                    continue;
                }
                if (lane == 0)
                    memcpy(Gt, gs, sizeof(double) * (size_t)nu * (size_t)nu);
                for (int i = 0; i < nu * n; i++)
                    Ls[i] = Lnum[i][lane];
                for (int i = 0; i < nu; i++)
                    ls[i] = rhs[i][lane];
                eilc_small_chol_solve(nu, gs, n, Ls);
                eilc_small_chol_solve(nu, gs, 1, ls);
                for (int i = 0; i < nu * n; i++)
                    Lt[i][lane] = Ls[i];
                for (int i = 0; i < nu; i++)
                    rhs[i][lane] = ls[i];
            }
        }
        /* L_t, l_t (in rhs): perturbed in lane 1, then kept for the forward pass */
        for (int i = 0; i < nu * n; i++)
            Lt[i] *= fL[i];
        for (int i = 0; i < nu; i++)
            rhs[i] *= fl[i];
        float *dL = ws->dL + (size_t)t * (size_t)nu * (size_t)(n + 1), *dl = dL + nu * n;
        for (int i = 0; i < nu * n; i++)
            ws->L[oL + (size_t)i] = Lt[i][0];
        for (int i = 0; i < nu; i++)
            ws->l[ol + (size_t)i] = rhs[i][0];
        store_differences(nu * n, Lt, dL, &ws->dE[2 * t]);
        store_differences(nu, rhs, dl, &ws->dE[2 * t + 1]);

        /* P_t = (UC)'(UC) + A'P A - Lnum' L, perturbed in lane 1, then symmetrised */
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                pair s = pair_of(0.0);
                for (int k = 0; k < n; k++)
                    if (!(jp && A_ZERO(k, i)))
                        s += EILC_AT(A, n, k, i) * EILC_AT(PA, n, k, j);
                if (!(jp && (C_ZERO(i) || C_ZERO(j)))) {
                    double q = 0.0;
                    for (int k = 0; k < nz; k++)
                        q += EILC_AT(UC, nz, k, i) * EILC_AT(UC, nz, k, j);
                    s += q;
                }
                pair m = pair_of(0.0);
                for (int k = 0; k < nu; k++)
                    m += EILC_AT(Lnum, nu, k, i) * EILC_AT(Lt, nu, k, j);
                EILC_AT(P, n, i, j) = (s - m) * fP[j * n + i];
            }
        for (int j = 0; j < n; j++)
            for (int i = j + 1; i < n; i++) {
                pair s = 0.5 * (EILC_AT(P, n, i, j) + EILC_AT(P, n, j, i));
                EILC_AT(P, n, i, j) = s;
                EILC_AT(P, n, j, i) = s;
            }
        /* p_t = -(UC)'(Ue) + A'p - Lnum' l */
        for (int i = 0; i < n; i++) {
            pair s = pair_of(0.0);
            for (int k = 0; k < n; k++)
                if (!(jp && A_ZERO(k, i)))
                    s += EILC_AT(A, n, k, i) * pn[k];
            for (int k = 0; k < nz; k++)
                if (!(jp && C_ZERO(i)))
                    s -= EILC_AT(UC, nz, k, i) * Ue[k];
            for (int k = 0; k < nu; k++)
                s -= EILC_AT(Lnum, nu, k, i) * rhs[k];
            p[i] = s * fp[i];
        }
        /* the recursion must stay finite (it grows like the system over the trial: an unstable
         * model over a long trial overflows) */
        const pair fin = finite_acc(finite_acc(finite_acc(finite_acc(pair_of(0.0), P, n * n), p, n),
                                               Lt, nu * n),
                                    rhs, nu);
        if (!lane_finite(fin, 0))
            return p_nonfinite_error(t, err);
        bad = bad || !lane_finite(fin, 1);

        /* swap P_{t+1} <- P_t */
        pair *sw = Pn;
        Pn = P;
        P = sw;
        sw = pn;
        pn = p;
        p = sw;
    }
    *broke = bad;
    return EILC_OK;
}

/* The forward pass's account of u_next and of lane 1: the first u_next not finite, lane 1 not
 * finite (it broke down), dm = max|u_pert - u_next| (a NaN difference as the largest), um =
 * max|u_next|. */
typedef struct {
    double dm, um;
    long first_bad;
    bool bad;
} tally;

/* u_next(o) = u(o) + du (lane 0), and its account (both lanes of du) */
EILC_SMALL_INLINE void tally_input(tally *k, const double *u, double *u_next, size_t o, pair du)
{
    const double un = u[o] + du[0], up = u[o] + du[1];
    u_next[o] = un;
    if (!isfinite(un) && k->first_bad < 0)
        k->first_bad = (long)o;
    if (!isfinite(up))
        k->bad = true;
    const double dd = fabs(up - un);
    if (!(dd <= k->dm)) /* NaN counts as the largest */
        k->dm = isnan(dd) ? INFINITY : dd;
    k->um = fabs(un) > k->um ? fabs(un) : k->um; /* a NaN un is refused above */
}

/* the account's verdict at the end of the forward pass */
EILC_SMALL_INLINE eilc_status tally_end(const tally *k, eilc_error *err, bool *broke, double *dmax,
                                        double *umax)
{
    if (k->first_bad >= 0)
        return eilc_error_set(err, EILC_STATUS_NONFINITE,
                              "the Riccati update produced a non-finite u(%ld)", k->first_bad);
    *broke = k->bad;
    *dmax = k->dm;
    *umax = k->um;
    return EILC_OK;
}

/* The forward pass of the update, after backward (both lanes: lane 1's gains from ws->dL):
 * du(t) = -L_t xi(t) - l_t, xi(t+1) = A xi + B du into u_next (lane 0); *broke: lane 1 broke
 * down, in the backward pass (as it comes) or here. */
EILC_SMALL_INLINE eilc_status forward(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *u,
                                      double *u_next, eilc_error *err, uint32_t *pert,
                                      const pair_scratch *sc, bool *broke, double *dmax,
                                      double *umax, const int n, const int nu, const bool jp)
{
    const long N = sys->N;
    const pair *ptab = (const pair *)(const void *)ws->ptab;
    tally acc = {.dm = 0.0, .um = 0.0, .first_bad = -1, .bad = *broke};
    eilc_ltv_buf Ab;
    pair *xi = sc->xi, *xn = sc->xn, *du = sc->du;
    for (int i = 0; i < n; i++)
        xi[i] = pair_of(0.0);
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < N; t++) {
        const double *A = eilc_ltv_A(sys, t, &Ab);
        const double *B = sys->B + (size_t)t * sys->sB;
        const size_t oL = (size_t)t * (size_t)nu * (size_t)n, ol = (size_t)t * (size_t)nu;
        const float *dL = ws->dL + (size_t)t * (size_t)nu * (size_t)(n + 1), *dl = dL + nu * n;
        const double sL = eilc_pow2(ws->dE[2 * t]), sl = eilc_pow2(ws->dE[2 * t + 1]);
        /* this sample's perturbations: du(t)'s nu, xi(t+1)'s n */
        const pair *fu = draws(ptab, pert, nu + n), *fx = fu + nu;
        for (int i = 0; i < nu; i++) {
            const double li = ws->l[ol + (size_t)i];
            pair s = -(pair){li, li + (double)dl[i] * sl};
            for (int k = 0; k < n; k++) {
                const size_t o = oL + (size_t)k * (size_t)nu + (size_t)i;
                const double Lik = ws->L[o];
                s -= (pair){Lik, Lik + (double)dL[k * nu + i] * sL} * xi[k];
            }
            s *= fu[i];
            du[i] = s;
            tally_input(&acc, u, u_next, ol + (size_t)i, s);
        }
        for (int i = 0; i < n; i++) {
            pair s = pair_of(0.0);
            for (int k = 0; k < n; k++)
                if (!(jp && A_ZERO(i, k)))
                    s += EILC_AT(A, n, i, k) * xi[k];
            for (int k = 0; k < nu; k++)
                if (!(jp && B_ZERO(i)))
                    s += EILC_AT(B, n, i, k) * du[k];
            xn[i] = s;
        }
        for (int i = 0; i < n; i++)
            xi[i] = xn[i] * fx[i];
    }
    return tally_end(&acc, err, broke, dmax, umax);
}

/* The update: backward, then forward. Lane 1 failing (not finite, g not positive) sets
 * *broke; lane 0 failing is the update's fault. *dmax, *umax: max|u_pert - u_next|,
 * max|u_next|. */
EILC_SMALL_INLINE eilc_status update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                     const double *e, const double *u, const double *Wu,
                                     double lambda, double *u_next, eilc_error *err,
                                     uint32_t *pert, const pair_scratch *sc, bool *broke,
                                     double *dmax, double *umax, const int n, const int nu,
                                     const int nz, const bool jp)
{
    const eilc_status st = backward(ws, sys, U, e, u, Wu, lambda, err, pert, sc, broke, n, nu,
                                    nz, jp);
    if (st != EILC_OK)
        return st;
    return forward(ws, sys, u, u_next, err, pert, sc, broke, dmax, umax, n, nu, jp);
}

/* ------------------------------------------------------------------------------------------ */
/* How far u_{k+1} can be trusted: the condition of H from O(N) products and solves             */

/* x := H^-1 x (N nu, in place) with the factors of the last update: H du = x is the update's
 * problem with the linear terms q = 0, s_t = -x_t (du minimises du'H du - 2 x'du), so the same
 * backward pass with p_N = 0,
 *   r = B'p_{t+1} + s_t,  l_t = g_t^-1 r,  p_t = A'p_{t+1} - Lnum' l_t = A'p_{t+1} - L_t' r,
 * and forward pass, xi(0) = 0:  du(t) = -L_t xi(t) - l_t,  xi(t+1) = A xi + B du. */
EILC_SMALL_INLINE void solve_h(eilc_riccati_ws *ws, const eilc_ltv *sys, double *x, const int n,
                               const int nu)
{
    double *p = ws->p, *pn = ws->pn, *r = ws->rhs, *xi = ws->xi, *xn = ws->xn;
    memset(pn, 0, sizeof(double) * (size_t)n);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *Lt = ws->L + (size_t)t * (size_t)nu * (size_t)n;
        double *xt = x + (size_t)t * (size_t)nu;
        for (int i = 0; i < nu; i++) {
            double a = -xt[i];
            for (int k = 0; k < n; k++)
                a += EILC_AT(B, n, k, i) * pn[k];
            r[i] = a;
        }
        for (int i = 0; i < n; i++) {
            double a = 0.0;
            for (int k = 0; k < n; k++)
                a += EILC_AT(A, n, k, i) * pn[k];
            for (int k = 0; k < nu; k++)
                a -= EILC_AT(Lt, nu, k, i) * r[k];
            p[i] = a;
        }
        eilc_small_chol_solve(nu, ws->G + (size_t)t * (size_t)nu * (size_t)nu, 1, r);
        memcpy(xt, r, sizeof(double) * (size_t)nu); /* l_t */
        double *sw = p;
        p = pn;
        pn = sw;
    }
    memset(xi, 0, sizeof(double) * (size_t)n);
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < sys->N; t++) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *Lt = ws->L + (size_t)t * (size_t)nu * (size_t)n;
        double *xt = x + (size_t)t * (size_t)nu;
        for (int i = 0; i < nu; i++) {
            double a = -xt[i];
            for (int k = 0; k < n; k++)
                a -= EILC_AT(Lt, nu, i, k) * xi[k];
            xt[i] = a;
        }
        eilc_small_mul(n, n, 1, A, xi, xn);
        for (int i = 0; i < n; i++)
            for (int k = 0; k < nu; k++)
                xn[i] += EILC_AT(B, n, i, k) * xt[k];
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
}

/* x := H x (N nu, in place), H = T'U'U T + blockdiag(Wu) + lambda I, through the system: y = T x
 * by simulation (xi(0) = 0, y(t) = C xi + D x(t), xi(t+1) = A xi + B x(t)), v(t) = U'U y(t),
 * then T'v by the adjoint, backward from mu(N) = 0:
 *   (T'v)(t) = B'mu(t+1) + D'v(t),  mu(t) = A'mu(t+1) + C'v(t). */
EILC_SMALL_INLINE void mul_h(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                             const double *Wu, double lambda, double *x, const int n,
                             const int nu, const int nz)
{
    const size_t b = (size_t)nz * (size_t)nz;
    double *xi = ws->xi, *xn = ws->xn, *mu = ws->mu, *mn = ws->pn, *w = ws->Ue, *r = ws->rhs;
    memset(xi, 0, sizeof(double) * (size_t)n);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < sys->N; t++) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC, *Ut = U ? U + (size_t)t * b : NULL;
        const double *xt = x + (size_t)t * (size_t)nu;
        double *yt = ws->Tx + (size_t)t * (size_t)nz;
        eilc_small_mul(nz, n, 1, C, xi, yt);
        if (sys->D)
            for (int i = 0; i < nz; i++)
                for (int l = 0; l < nu; l++)
                    yt[i] += EILC_AT(sys->D + (size_t)t * sys->sD, nz, i, l) * xt[l];
        /* v = U'(U y) */
        eilc_small_upper_mul(nz, 1, Ut, yt, w);
        for (int i = 0; i < nz; i++) {
            double a = Ut ? 0.0 : w[i];
            if (Ut)
                for (int k = 0; k <= i; k++)
                    a += EILC_AT(Ut, nz, k, i) * w[k];
            yt[i] = a;
        }
        eilc_small_mul(n, n, 1, A, xi, xn);
        for (int i = 0; i < n; i++)
            for (int l = 0; l < nu; l++)
                xn[i] += EILC_AT(B, n, i, l) * xt[l];
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
    memset(mu, 0, sizeof(double) * (size_t)n);
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *vt = ws->Tx + (size_t)t * (size_t)nz;
        double *xt = x + (size_t)t * (size_t)nu;
        for (int i = 0; i < nu; i++) {
            double a = lambda * xt[i];
            for (int k = 0; k < nu; k++)
                a += EILC_AT(Wu, nu, i, k) * xt[k];
            for (int k = 0; k < n; k++)
                a += EILC_AT(B, n, k, i) * mu[k];
            if (D)
                for (int k = 0; k < nz; k++)
                    a += EILC_AT(D, nz, k, i) * vt[k];
            r[i] = a;
        }
        memcpy(xt, r, sizeof(double) * (size_t)nu);
        for (int i = 0; i < n; i++) {
            double a = 0.0;
            for (int k = 0; k < n; k++)
                a += EILC_AT(A, n, k, i) * mu[k];
            for (int k = 0; k < nz; k++)
                a += EILC_AT(C, nz, k, i) * vt[k];
            mn[i] = a;
        }
        memcpy(mu, mn, sizeof(double) * (size_t)n);
    }
}

/* hd = diag(H)^-1/2, the scaling to a unit diagonal. Column (j, l) of T is the response to
 * input l at sample j, so H_jl,jl = b'G(j+1) b + |U D(j) e_l|^2 + Wu_ll + lambda, b = B(j) e_l,
 * with the observability Gramian of the weighted output over the rest of the trial,
 *   G(N) = 0,  G(t) = (U C)'(U C) + A'G(t+1) A. False if an entry is not positive and finite. */
EILC_SMALL_INLINE bool diag_h(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                              const double *Wu, double lambda, const int n, const int nu,
                              const int nz)
{
    const size_t b = (size_t)nz * (size_t)nz;
    double *G = ws->P, *Gn = ws->Pn, *UC = ws->UC, *UD = ws->UD, *GA = ws->PA, *tmp = ws->tmp;
    memset(Gn, 0, sizeof(double) * (size_t)n * (size_t)n);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC, *Ut = U ? U + (size_t)t * b : NULL;
        if (sys->D)
            eilc_small_upper_mul(nz, nu, Ut, sys->D + (size_t)t * sys->sD, UD);
        for (int l = 0; l < nu; l++) {
            double h = EILC_AT(Wu, nu, l, l) + lambda;
            for (int k = 0; k < n; k++) {
                double a = 0.0;
                for (int i = 0; i < n; i++)
                    a += EILC_AT(Gn, n, k, i) * EILC_AT(B, n, i, l);
                h += EILC_AT(B, n, k, l) * a;
            }
            if (sys->D)
                for (int k = 0; k < nz; k++)
                    h += EILC_AT(UD, nz, k, l) * EILC_AT(UD, nz, k, l);
            if (!(h > 0.0) || !isfinite(h))
                return false;
            ws->hd[(size_t)t * (size_t)nu + (size_t)l] = 1.0 / sqrt(h);
        }
        eilc_small_upper_mul(nz, n, Ut, C, UC);
        eilc_small_mul(n, n, n, Gn, A, GA);
        eilc_small_mul_tn(n, n, n, A, GA, G);
        eilc_small_mul_tn(n, nz, n, UC, UC, tmp);
        for (int i = 0; i < n * n; i++)
            G[i] += tmp[i];
        eilc_small_symmetrize(n, G);
        double *sw = G;
        G = Gn;
        Gn = sw;
    }
    return true;
}

/* The operator the estimator sees: S = D H D (scaled) or H, or its inverse through the factors. */
typedef struct {
    eilc_riccati_ws *ws;
    const eilc_ltv *sys;
    const double *U, *Wu;
    double lambda;
    bool scaled, inverse;
} h_operator;

static eilc_status apply_h(void *ctx, bool transpose, double *x)
{
    (void)transpose; /* H is symmetric */
    const h_operator *h = ctx;
    eilc_riccati_ws *ws = h->ws;
    const eilc_ltv *sys = h->sys;
    const size_t m = (size_t)sys->N * (size_t)sys->nu;
    /* S = D H D, S^-1 = D^-1 H^-1 D^-1 */
    if (h->scaled)
        for (size_t i = 0; i < m; i++)
            x[i] = h->inverse ? x[i] / ws->hd[i] : x[i] * ws->hd[i];
    const bool joint4 = sys->n == 4 && sys->nu == 1 && sys->nz == 1;
    if (h->inverse) {
        if (joint4)
            solve_h(ws, sys, x, 4, 1);
        else
            solve_h(ws, sys, x, sys->n, sys->nu);
    } else {
        if (joint4)
            mul_h(ws, sys, h->U, h->Wu, h->lambda, x, 4, 1, 1);
        else
            mul_h(ws, sys, h->U, h->Wu, h->lambda, x, sys->n, sys->nu, sys->nz);
    }
    if (h->scaled)
        for (size_t i = 0; i < m; i++)
            x[i] = h->inverse ? x[i] / ws->hd[i] : x[i] * ws->hd[i];
    return EILC_OK;
}

/* eilc_riccati_rcond with its scratch in ws; *passes: the passes taken. */
static eilc_status rcond_estimate(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                  const double *Wu, double lambda, bool scaled, double *rcond,
                                  int *passes)
{
    const int m = (int)(sys->N * sys->nu);
    int pn = 0, pi = 0;
    if (scaled) {
        const bool ok = sys->n == 4 && sys->nu == 1 && sys->nz == 1
                            ? diag_h(ws, sys, U, Wu, lambda, 4, 1, 1)
                            : diag_h(ws, sys, U, Wu, lambda, sys->n, sys->nu, sys->nz);
        *passes = 1;
        if (!ok)
            return EILC_OK; /* a diagonal of H that overflows: nothing can be trusted */
    }
    /* rcond = 1 / (|S|_1 |S^-1|_1), both norms by Hager-Higham (each a lower bound) */
    h_operator h = {ws, sys, U, Wu, lambda, scaled, false};
    double norm = 0.0, inorm = 0.0;
    eilc_status st = eilc_norm1_estimate(m, apply_h, &h, ws->cwork, &norm, &pn);
    h.inverse = true;
    if (st == EILC_OK)
        st = eilc_norm1_estimate(m, apply_h, &h, ws->cwork, &inorm, &pi);
    *passes += pn + pi;
    if (st != EILC_OK)
        return st;
    if (norm > 0.0 && inorm > 0.0 && isfinite(norm) && isfinite(inorm))
        *rcond = 1.0 / norm / inorm;
    return EILC_OK;
}

eilc_status eilc_riccati_rcond(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                               const double *Wu, double lambda, bool scaled, double *rcond,
                               int *passes)
{
    const size_t m = (size_t)sys->N * (size_t)sys->nu;
    int taken = 0;
    *rcond = 0.0;
    if (passes)
        *passes = 0;
    /* its own scratch, made for the estimate (a refusal's diagnosis, or a test): diag(H)^-1/2,
     * the estimator's vectors and T x, 4 N nu + N nz doubles an accepted update never needs */
    double *scratch = eilc_alloc(4 * m + (size_t)sys->N * (size_t)sys->nz);
    if (!scratch)
        return EILC_ERR_NOMEM;
    ws->hd = scratch;
    ws->cwork = ws->hd + m;
    ws->Tx = ws->cwork + 3 * m;
    const eilc_status st = rcond_estimate(ws, sys, U, Wu, lambda, scaled, rcond, &taken);
    if (passes)
        *passes = taken;
    eilc_free(scratch);
    ws->hd = ws->cwork = ws->Tx = NULL;
    return st;
}

/* ------------------------------------------------------------------------------------------ */
/* The AVX2 kernels of the joint's backward and forward passes (ws->avx2)                    */

/* The backward pass of the joint's loop (jp) with two of its pairs in one quad (4 doubles): the
 * rows 2h and 2h + 1 of a column of P, P A, or of p, each with its two lanes, so that each quad
 * operation is two of the portable pass's pair operations. Each entry gets the portable pass's
 * operations, on the same operands in the same order: the sums start at +0 and add the
 * products the pattern keeps (A(k, i) != 0: the rows of a quad keep k = 0, 2, 3 and 1, 2, 3,
 * so they take their products in the same steps), a term one row of a quad has and the other
 * not (the output's C(0) in row 0) is added to the other as -0 (x + -0 is x for every x,
 * -0 and NaN included) or subtracted as +0, and each sum, product, quotient and square root is
 * rounded on its own (vector arithmetic rounds each lane as the scalar does; target "avx2" has
 * no fused multiply-add, so no a b + c can be contracted to one: objdump shows no vfmadd). The
 * perturbations are the same table factors on the same entries; the finiteness checks give the
 * same verdicts (a sum of x 0 is +-0 or NaN in any order). So the bits are the portable
 * pass's (tests/test_riccati_avx2.c). Built where __builtin_shufflevector is (GCC 12, Clang). */
#if EILC_HAVE_AVX2
#include <immintrin.h>

#define SHUFFLE __builtin_shufflevector

typedef eilc_quad quad;

/* A(t) for the kernels. A compact A(t) (eilc_ltv.Av) is formed in registers rather than by
 * eilc_ltv_A: column j is A0's column plus (sign v(t)[var]) in the entries that vary and -0 in
 * the others, a 4-lane sum each lane of which is the scalar term's A0[idx] + sign v[var] or
 * A0[idx] + -0 = A0[idx] (x + -0 is x for every x, -0 and NaN included): the bits of
 * eilc_ltv_A's A(t) (whose A_form gives the terms' very numbers, lifted.h). v(t)'s numbers (at
 * most 3) go to the lanes by one permutation per column, lane 3 of v holding the -0; an entry
 * named by several terms takes the last, as the loop over the terms. Other systems (dense A,
 * or more numbers per sample) go through eilc_ltv_A. */
typedef struct {
    const eilc_ltv *sys;
    bool vec;             /* formed in registers */
    quad A0[4], sign[4];  /* the columns of A0; each entry's sign (1 where it does not vary) */
    __m256i perm[4];      /* each entry's number of v(t) as two 32-bit lanes (3: the -0) */
    __m256i vmask;        /* the lanes of v(t) that are loaded (the first nAv) */
    eilc_ltv_buf buf;
} a_former;

EILC_AVX2_INLINE void a_former_begin(const eilc_ltv *sys, a_former *f)
{
    f->sys = sys;
    f->vec = sys->Av && sys->n == 4 && sys->nAv >= 0 && sys->nAv <= 3;
    for (int k = 0; f->vec && k < sys->nterms; k++)
        f->vec = sys->terms[k].idx >= 0 && sys->terms[k].idx < 16 && sys->terms[k].var >= 0 &&
                 sys->terms[k].var < sys->nAv;
    eilc_ltv_A_begin(sys, &f->buf);
    if (!f->vec)
        return;
    int var[16];
    double sign[16];
    for (int i = 0; i < 16; i++) {
        var[i] = 3;
        sign[i] = 1.0;
    }
    for (int k = 0; k < sys->nterms; k++) {
        var[sys->terms[k].idx] = sys->terms[k].var;
        sign[sys->terms[k].idx] = sys->terms[k].sign;
    }
    for (int j = 0; j < 4; j++) {
        f->A0[j] = eilc_quad_load(sys->A + 4 * j);
        f->sign[j] = eilc_quad_load(sign + 4 * j);
        const int *c = var + 4 * j;
        f->perm[j] = _mm256_setr_epi32(2 * c[0], 2 * c[0] + 1, 2 * c[1], 2 * c[1] + 1, 2 * c[2],
                                       2 * c[2] + 1, 2 * c[3], 2 * c[3] + 1);
    }
    const long long on = -1;
    f->vmask = _mm256_setr_epi64x(sys->nAv > 0 ? on : 0, sys->nAv > 1 ? on : 0,
                                  sys->nAv > 2 ? on : 0, 0);
}

/* A(t), column-major (valid until the next call) */
EILC_AVX2_INLINE const double *a_former_at(a_former *f, long t)
{
    if (!f->vec)
        return eilc_ltv_A(f->sys, t, &f->buf);
    const double *v = f->sys->Av + (size_t)t * (size_t)f->sys->nAv;
    /* (v0, .., v_{nAv-1}, +0 .., -0): the loaded lanes, then lane 3's sign bit set */
    const __m256d vq = _mm256_or_pd(_mm256_maskload_pd(v, f->vmask),
                                    _mm256_setr_pd(0.0, 0.0, 0.0, -0.0));
    for (int j = 0; j < 4; j++) {
        const quad w = (quad)_mm256_castps_pd(
            _mm256_permutevar8x32_ps(_mm256_castpd_ps(vq), f->perm[j]));
        eilc_quad_store(f->buf.a + 4 * j, f->A0[j] + f->sign[j] * w);
    }
    return f->buf.a;
}

/* two pairs at p */
EILC_AVX2_INLINE quad load_pairs(const pair *p)
{
    return eilc_quad_load((const double *)(const void *)p);
}

/* (a, a, b, b): the coefficients of two rows, each in both lanes */
EILC_AVX2_INLINE quad dup2(double a, double b)
{
    return (quad){a, a, b, b};
}

EILC_AVX2_INLINE pair lo(quad v)
{
    return SHUFFLE(v, v, 0, 1);
}

EILC_AVX2_INLINE pair hi(quad v)
{
    return SHUFFLE(v, v, 2, 3);
}

EILC_AVX2_INLINE quad join(pair a, pair b)
{
    return SHUFFLE(a, b, 0, 1, 2, 3);
}

/* (x, x), x the first or the second pair of v */
EILC_AVX2_INLINE quad lo_twice(quad v)
{
    return SHUFFLE(v, v, 0, 1, 0, 1);
}

EILC_AVX2_INLINE quad hi_twice(quad v)
{
    return SHUFFLE(v, v, 2, 3, 2, 3);
}

/* store_differences of four pairs, given as their lanes x0 = (x[i][0]) and x1 = (x[i][1]): the
 * differences x1 - x0 side by side, the largest finite one by a vector max (the largest of
 * non-negative doubles that are not NaN is one double whatever the order: the scalar loop's),
 * each difference scaled and rounded to a float as the scalar code does */
EILC_AVX2_INLINE void store_differences4(quad x0, quad x1, float *d, int16_t *e)
{
    const quad v = x1 - x0;
    const quad a = eilc_quad_abs(v);
    /* a <= DBL_MAX: finite (a NaN compares false); the others count as 0 */
    const quad f = (quad)((eilc_quad_mask)(a <= eilc_quad_splat(DBL_MAX)) & (eilc_quad_mask)a);
    double big = 0.0;
    for (int i = 0; i < 4; i++)
        big = f[i] > big ? f[i] : big;
    const int ex = eilc_frexp_exponent(big);
    *e = (int16_t)ex;
    eilc_quad_store_floats(d, v * eilc_quad_splat(eilc_pow2(-ex)));
}

/* backward for jp (n = 4, nu = 1, nz = 1, D = 0): P_{t+1} as Pq[2 j + h] (column j, rows 2h,
 * 2h + 1), p_{t+1} as pq[h]; the same outputs (ws->L, l, G, dL, dE, UC, Ue) and statuses */
EILC_AVX2_INLINE eilc_status backward_joint_avx2(eilc_riccati_ws *ws, const eilc_ltv *sys,
                                                    const double *U, const double *e,
                                                    const double *u, const double *Wu,
                                                    double lambda, eilc_error *err,
                                                    uint32_t *pert, bool *broke)
{
    const pair *ptab = (const pair *)(const void *)ws->ptab;
    const int nd = (int)draws_per_sample(4, 1);
    const quad zero = eilc_quad_splat(0.0);
    const pair zero2 = pair_of(0.0);
    double *UC = ws->UC, *Ue = ws->Ue;
    bool bad = false; /* lane 1 broke down */
    /* P_N = 0, p_N = 0 */
    quad Pq[8], pq[2] = {zero, zero};
    for (int i = 0; i < 8; i++)
        Pq[i] = zero;
    a_former Af;
    a_former_begin(sys, &Af);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = a_former_at(&Af, t);
        const double b = sys->B[(size_t)t * sys->sB + 3];
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *Ut = U ? U + t : NULL;
        const pair *fL = draws(ptab, pert, nd), *fl = fL + 4, *fP = fl + 1, *fp = fP + 16;
        /* UC = U C, Ue = U e(t) (eilc_small_upper_mul's 0 + U x, or x with no U) */
        const quad Cq = eilc_quad_load(C);
        eilc_quad_store(UC, Ut ? zero + eilc_quad_splat(Ut[0]) * Cq : Cq);
        Ue[0] = Ut ? 0.0 + Ut[0] * e[t] : e[t];

        /* g = R + B'P B = b (P(3, 3) b) + Wu + lambda (B's zeros left out) */
        const pair PB3 = zero2 + hi(Pq[7]) * b;
        pair g = zero2 + b * PB3;
        g += Wu[0] + lambda;
        /* P A, column j from the columns k of P with A(k, j) != 0: k = 0 or 1, then 2, 3 */
        quad PA[8];
        for (int j = 0; j < 4; j++) {
            const int k = j & 1;
            for (int h = 0; h < 2; h++)
                PA[2 * j + h] = ((zero + Pq[2 * k + h] * eilc_quad_splat(A[4 * j + k])) +
                                 Pq[4 + h] * eilc_quad_splat(A[4 * j + 2])) +
                                Pq[6 + h] * eilc_quad_splat(A[4 * j + 3]);
        }
        /* Lnum = B'P A = b (P A)(3, :); rhs = B'p + Wu u */
        const quad Ln[2] = {zero + b * join(hi(PA[1]), hi(PA[3])),
                            zero + b * join(hi(PA[5]), hi(PA[7]))};
        pair r = (zero2 + b * hi(pq[1])) + Wu[0] * u[t];

        /* L = Lnum / c / c, l = rhs / c / c, c = sqrt(g); perturbed in lane 1 */
        if (!lane_finite(zero2 + g * 0.0, 0))
            return g_nonfinite_error(t, err);
        bad = bad || !lane_finite(zero2 + g * 0.0, 1);
        if (!(g[0] > 0.0)) {
            pair Pn[16];
            memcpy(Pn, Pq, sizeof Pn);
            return not_pd_error(ws, t, Wu, lambda, Pn, 4, 1, err);
        }
        bad = bad || !(g[1] > 0.0);
        const pair c = {sqrt(g[0]), sqrt(g[1])};
        ws->G[t] = c[0];
        const quad cc = join(c, c);
        const quad Lq[2] = {Ln[0] / cc / cc * load_pairs(fL), Ln[1] / cc / cc * load_pairs(fL + 2)};
        r = r / c / c * fl[0];
        /* kept: lane 0's L_t, l_t; lane 1's as differences (store_differences) */
        const quad L0 = SHUFFLE(Lq[0], Lq[1], 0, 2, 4, 6), L1 = SHUFFLE(Lq[0], Lq[1], 1, 3, 5, 7);
        eilc_quad_store(ws->L + 4 * (size_t)t, L0);
        ws->l[t] = r[0];
        float *dL = ws->dL + 5 * (size_t)t;
        store_differences4(L0, L1, dL, &ws->dE[2 * t]);
        store_differences(1, &r, dL + 4, &ws->dE[2 * t + 1]);

        /* P_t = (UC)'(UC) + A'P A - Lnum' L, perturbed in lane 1: A'(P A) in the rows of a
         * quad (0, 1 or 2, 3) from the rows k of P A with A(k, i) != 0 */
        const quad c1[2] = {dup2(A[0], A[5]), dup2(A[8], A[13])};
        const quad c2[2] = {dup2(A[2], A[6]), dup2(A[10], A[14])};
        const quad c3[2] = {dup2(A[3], A[7]), dup2(A[11], A[15])};
        const double q = 0.0 + UC[0] * UC[0];
        quad P[8];
        for (int j = 0; j < 4; j++) {
            const quad x2 = lo_twice(PA[2 * j + 1]), x3 = hi_twice(PA[2 * j + 1]);
            const quad lj = j & 1 ? hi_twice(Lq[j >> 1]) : lo_twice(Lq[j >> 1]);
            for (int h = 0; h < 2; h++) {
                quad s = ((zero + c1[h] * PA[2 * j]) + c2[h] * x2) + c3[h] * x3;
                if (j == 0 && h == 0)
                    s += (quad){q, q, -0.0, -0.0}; /* C's only entry: P(0, 0) */
                const quad m = zero + Ln[h] * lj;
                P[2 * j + h] = (s - m) * load_pairs(fP + 4 * j + 2 * h);
            }
        }
        /* symmetrised: (P(i, j) + P(j, i)) / 2 from the entry below the diagonal, i > j */
        const pair s10 = 0.5 * (hi(P[0]) + lo(P[2])), s32 = 0.5 * (hi(P[5]) + lo(P[7]));
        const quad v1 = 0.5 * (P[1] + join(lo(P[4]), lo(P[6])));
        const quad v3 = 0.5 * (P[3] + join(hi(P[4]), hi(P[6])));
        Pq[0] = join(lo(P[0]), s10);
        Pq[1] = v1;
        Pq[2] = join(s10, hi(P[2]));
        Pq[3] = v3;
        Pq[4] = SHUFFLE(v1, v3, 0, 1, 4, 5);
        Pq[5] = join(lo(P[5]), s32);
        Pq[6] = SHUFFLE(v1, v3, 2, 3, 6, 7);
        Pq[7] = join(s32, hi(P[7]));
        /* p_t = -(UC)'(Ue) + A'p - Lnum' l, perturbed in lane 1 */
        const double cu = UC[0] * Ue[0];
        const quad rr = join(r, r), x01 = pq[0], x2 = lo_twice(pq[1]), x3 = hi_twice(pq[1]);
        for (int h = 0; h < 2; h++) {
            quad s = ((zero + c1[h] * x01) + c2[h] * x2) + c3[h] * x3;
            if (h == 0)
                s -= (quad){cu, cu, 0.0, 0.0}; /* C's only entry: p(0) */
            pq[h] = (s - Ln[h] * rr) * load_pairs(fp + 2 * h);
        }
        /* the recursion must stay finite */
        quad acc = zero;
        for (int i = 0; i < 8; i++)
            acc += Pq[i] * 0.0;
        acc = acc + pq[0] * 0.0 + pq[1] * 0.0 + Lq[0] * 0.0 + Lq[1] * 0.0;
        const pair fin = lo(acc) + hi(acc) + r * 0.0;
        if (!lane_finite(fin, 0))
            return p_nonfinite_error(t, err);
        bad = bad || !lane_finite(fin, 1);
    }
    *broke = bad;
    return EILC_OK;
}

/* forward for jp: xi(t) as xq[h] (rows 2h, 2h + 1, both lanes), du(t) a pair; the same u_next,
 * bookkeeping (dmax, umax, the first u not finite, lane 1's breakdown) and statuses. du(t) =
 * -L_t xi - l_t takes its products two in a quad and subtracts them one after the other, in the
 * portable order; xi(t+1) = A xi + B du in the rows 0, 1 (A(0, k) != 0 for k = 0, 2, A(1, k)
 * for k = 1, 3: the same steps) and 2, 3 (every k, then b du in row 3, -0 in row 2). */
EILC_AVX2_INLINE eilc_status forward_joint_avx2(eilc_riccati_ws *ws, const eilc_ltv *sys,
                                                   const double *u, double *u_next,
                                                   eilc_error *err, uint32_t *pert, bool *broke,
                                                   double *dmax, double *umax)
{
    const pair *ptab = (const pair *)(const void *)ws->ptab;
    const quad zero = eilc_quad_splat(0.0);
    tally acc = {.dm = 0.0, .um = 0.0, .first_bad = -1, .bad = *broke};
    quad x01 = zero, x23 = zero; /* xi(0) = 0 */
    a_former Af;
    a_former_begin(sys, &Af);
    for (long t = 0; t < sys->N; t++) {
        const double *A = a_former_at(&Af, t);
        const double b = sys->B[(size_t)t * sys->sB + 3];
        const float *dL = ws->dL + 5 * (size_t)t;
        const double sL = eilc_pow2(ws->dE[2 * t]), sl = eilc_pow2(ws->dE[2 * t + 1]);
        const pair *fu = draws(ptab, pert, 5), *fx = fu + 1;
        /* the gains: (L_k, L_k + dL_k sL) for k = 0, 1 and 2, 3 */
        const quad L0 = eilc_quad_load(ws->L + 4 * (size_t)t);
        const quad L1 = L0 + eilc_quad_load_floats(dL) * eilc_quad_splat(sL);
        const quad p01 = SHUFFLE(L0, L1, 0, 4, 1, 5) * x01, p23 = SHUFFLE(L0, L1, 2, 6, 3, 7) * x23;
        const double li = ws->l[t];
        pair s = -(pair){li, li + (double)dL[4] * sl};
        s = (((s - lo(p01)) - hi(p01)) - lo(p23)) - hi(p23);
        s *= fu[0];
        tally_input(&acc, u, u_next, (size_t)t, s);
        /* xi(t+1) = A xi + B du, perturbed */
        const quad y01 = (zero + dup2(A[0], A[5]) * x01) + dup2(A[8], A[13]) * x23;
        const quad y23 = ((((zero + dup2(A[2], A[3]) * lo_twice(x01)) +
                            dup2(A[6], A[7]) * hi_twice(x01)) +
                           dup2(A[10], A[11]) * lo_twice(x23)) +
                          dup2(A[14], A[15]) * hi_twice(x23)) +
                         join(pair_of(-0.0), b * s);
        x01 = y01 * load_pairs(fx);
        x23 = y23 * load_pairs(fx + 2);
    }
    return tally_end(&acc, err, broke, dmax, umax);
}

/* the update for jp with the AVX2 passes */
EILC_AVX2 eilc_status solve_joint_avx2(eilc_riccati_ws *ws, const eilc_ltv *sys,
                                          const double *U, const double *e, const double *u,
                                          const double *Wu, double lambda, double *u_next,
                                          eilc_error *err, uint32_t *pert, bool *broke,
                                          double *dmax, double *umax)
{
    const eilc_status st = backward_joint_avx2(ws, sys, U, e, u, Wu, lambda, err, pert, broke);
    if (st != EILC_OK)
        return st;
    return forward_joint_avx2(ws, sys, u, u_next, err, pert, broke, dmax, umax);
}
#endif

/* The recursion and its perturbed twin on the dimensions of sys: the fixed sizes with their
 * scratch on the stack, the others in the workspace's. */
#define RICCATI_FIXED(N_, NU_, NZ_, JP_)                                                            \
    do {                                                                                       \
        pair b_[4 * N_ * N_ + 4 * N_ + N_ * NU_ + NU_ * NU_ + 2 * NU_ * N_ + 2 * NU_];             \
        pair_scratch sc_;                                                                      \
        pair_scratch_carve(b_, N_, NU_, &sc_);                                                 \
        return update(ws, sys, U, e, u, Wu, lambda, u_next, err, pert, &sc_, broke, dmax,      \
                      umax, N_, NU_, NZ_, JP_);                                                \
    } while (0)

static eilc_status solve(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                         const double *e, const double *u, const double *Wu, double lambda,
                         double *u_next, eilc_error *err, uint32_t *pert, bool *broke,
                         double *dmax, double *umax)
{
    if (eilc_ltv_joint_pattern(sys)) {
#if EILC_HAVE_AVX2
        if (ws->avx2)
            return solve_joint_avx2(ws, sys, U, e, u, Wu, lambda, u_next, err, pert, broke, dmax,
                                    umax);
#endif
        RICCATI_FIXED(4, 1, 1, true);
    }
    if (sys->nu == 1 && sys->nz == 1 && sys->n == 4)
        RICCATI_FIXED(4, 1, 1, false);
    if (sys->nu == 1 && sys->nz == 1 && sys->n == 8)
        RICCATI_FIXED(8, 1, 1, false);
    pair_scratch sc;
    pair_scratch_carve(ws->pairs, sys->n, sys->nu, &sc);
    return update(ws, sys, U, e, u, Wu, lambda, u_next, err, pert, &sc, broke, dmax, umax,
                  sys->n, sys->nu, sys->nz, false);
}

eilc_status eilc_riccati_update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                const double *e, const double *u, const double *Wu, double lambda,
                                double *u_next, eilc_error *err)
{
    /* how far u_{k+1} can be trusted: the same recursion with everything it carries from
     * sample to sample perturbed by a rounding error's size, run beside it (lane 1); the change
     * it makes estimates the rounding error of u_next, whatever its source (the conditioning of
     * H, or the growth of the recursion's errors through the closed loop A - B L over a trial
     * whose weights span many decades). ws keeps the factors of u_next. */
    uint32_t state = 0;
    bool broke = false;
    double dmax = 0.0, umax = 0.0;
    eilc_status st = solve(ws, sys, U, e, u, Wu, lambda, u_next, err, &state, &broke, &dmax,
                           &umax);
    if (st != EILC_OK)
        return st;
    ws->error_estimate = broke          ? INFINITY
                         : dmax == 0.0  ? 0.0
                         : umax > 0.0   ? dmax / umax
                                        : INFINITY;
    if (ws->error_estimate <= EILC_RICCATI_ERROR_MAX)
        return EILC_OK;
    /* refused: say how ill-conditioned H is (the estimate overwrites only scratch) */
    double rcond = 0.0;
    if (eilc_riccati_rcond(ws, sys, U, Wu, lambda, false, &rcond, NULL) != EILC_OK)
        rcond = 0.0;
    char change[96];
    if (broke)
        snprintf(change, sizeof change, "makes the recursion break down");
    else
        snprintf(change, sizeof change, "changes u_{k+1} by %.2g of its size",
                 ws->error_estimate);
    return eilc_error_set(
        err, EILC_STATUS_ILL_CONDITIONED,
        "the Riccati recursion cannot solve the ILC update accurately in double precision: "
        "perturbing what it carries from sample to sample by one rounding error %s (at most "
        "%.2g is accepted, the lifted solver's bound), so u_{k+1} cannot be trusted; the "
        "condition number of H = T'WT + Wu + lambda I is about %.2g (Hager-Higham estimate); "
        "use " EILC_ILL_CONDITIONED_ADVICE,
        change, EILC_RICCATI_ERROR_MAX, rcond > 0.0 ? 1.0 / rcond : INFINITY);
}

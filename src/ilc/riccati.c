/* Norm-optimal ILC update as LQ tracking: backward Riccati recursion + forward pass (riccati.h). */
#include "ilc/riccati.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "ilc/ilc.h"
#include "math/linalg.h"
#include "math/normest.h"

enum { NPARTS = 24 };

/* The doubles of each array, in the order of the struct. */
static void part_sizes(long N, int n, int nu, int nz, size_t sizes[NPARTS])
{
    size_t sn = (size_t)n, su = (size_t)nu, sz = (size_t)nz, sN = (size_t)N;
    const size_t s[NPARTS] = {
        su * sn * sN, su * sN,              /* L, l */
        sn * sn,      sn * sn, sn,      sn, /* P, Pn, p, pn */
        sz * sn,      sz * su, sz,          /* UC, UD, Ue */
        sn * sn,      sn * su, su * su,     /* PA, PB, g */
        su * sn,      su,      sn * sn,     /* Lnum, rhs, tmp */
        sn,           sn,      su,          /* xi, xn, du */
        su * su * sN, su * sN,              /* G, hd */
        sz * sN,      3 * su * sN,          /* Tx, cwork */
        sn,           su * sN,              /* mu, up */
    };
    memcpy(sizes, s, sizeof s);
}

size_t eilc_riccati_ws_bytes(long N, int n, int nu, int nz)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(N, n, nu, nz, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total;
}

eilc_status eilc_riccati_ws_alloc(eilc_riccati_ws *ws, long N, int n, int nu, int nz)
{
    memset(ws, 0, sizeof *ws);
    if (n > EILC_SMALL_MAX || nu > EILC_SMALL_MAX || nz > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    size_t sizes[NPARTS];
    part_sizes(N, n, nu, nz, sizes);
    double **const parts[NPARTS] = {&ws->L,    &ws->l,   &ws->P,   &ws->Pn, &ws->p,  &ws->pn,
                                    &ws->UC,   &ws->UD,  &ws->Ue,  &ws->PA, &ws->PB, &ws->g,
                                    &ws->Lnum, &ws->rhs, &ws->tmp, &ws->xi, &ws->xn, &ws->du,
                                    &ws->G,    &ws->hd,  &ws->Tx,  &ws->cwork, &ws->mu, &ws->up};
    ws->block = eilc_alloc_parts(NPARTS, sizes, parts);
    if (!ws->block)
        return EILC_ERR_NOMEM;
    ws->N = N;
    ws->n = n;
    ws->nu = nu;
    ws->nz = nz;
    return EILC_OK;
}

void eilc_riccati_ws_free(eilc_riccati_ws *ws)
{
    eilc_free(ws->block);
    memset(ws, 0, sizeof *ws);
}

/* max_i |v_i| */
static double max_abs(const double *v, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++)
        m = fabs(v[i]) > m ? fabs(v[i]) : m;
    return m;
}

/* x (1 + eps xi), xi uniform in [-1, 1) from the xorshift64 state *s: a relative change of the
 * size of one rounding error (eps = 2^-52). */
static inline double perturb(uint64_t *s, double x)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    const double xi = (double)(*s >> 11) * 0x1p-52 - 1.0;
    return x * (1.0 + xi * 0x1p-52);
}

/* The body takes the dimensions as arguments and is inlined into the dispatcher below, so that
 * the common sizes (the joint's 4- and 8-state loops, scalar input and output) are unrolled.
 * pert: NULL for the update itself; else every quantity the recursion carries from one sample
 * to the next (P_t, p_t, L_t, l_t, and xi(t+1), du(t) forward) is perturbed by one rounding
 * error's size (perturb), from the random state *pert. The dispatcher passes a literal NULL,
 * so that path is the plain recursion. */
EILC_SMALL_INLINE eilc_status update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                     const double *e, const double *u, const double *Wu,
                                     double lambda, double *u_next, eilc_error *err,
                                     uint64_t *pert, const int n, const int nu, const int nz)
{
    const long N = sys->N;
    const size_t snz = (size_t)nz * (size_t)nz;
    double *P = ws->P, *Pn = ws->Pn, *p = ws->p, *pn = ws->pn;
    double *UC = ws->UC, *UD = ws->UD, *Ue = ws->Ue, *PA = ws->PA, *PB = ws->PB, *g = ws->g;
    double *Lnum = ws->Lnum, *rhs = ws->rhs, *tmp = ws->tmp;

    /* P_N = 0, p_N = 0 */
    memset(Pn, 0, sizeof(double) * (size_t)n * (size_t)n);
    memset(pn, 0, sizeof(double) * (size_t)n);

    for (long t = N - 1; t >= 0; t--) {
        const double *A = sys->A + (size_t)t * sys->sA;
        const double *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        const double *D = sys->D ? sys->D + (size_t)t * sys->sD : NULL;
        const double *Ut = U ? U + (size_t)t * snz : NULL;
        const double *ut = u + (size_t)t * (size_t)nu;
        double *Lt = ws->L + (size_t)t * (size_t)nu * (size_t)n;
        double *lt = ws->l + (size_t)t * (size_t)nu;

        /* weighted output map: UC = U C, UD = U D, Ue = U e(t) */
        eilc_small_upper_mul(nz, n, Ut, C, UC);
        eilc_small_upper_mul(nz, 1, Ut, e + (size_t)t * (size_t)nz, Ue);
        if (D)
            eilc_small_upper_mul(nz, nu, Ut, D, UD);

        /* g = R + B'P B, R = (UD)'(UD) + Wu + lambda I */
        eilc_small_mul(n, n, nu, Pn, B, PB);
        eilc_small_mul_tn(nu, n, nu, B, PB, g);
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++) {
                double r = EILC_AT(Wu, nu, i, j) + (i == j ? lambda : 0.0);
                if (D)
                    for (int k = 0; k < nz; k++)
                        r += EILC_AT(UD, nz, k, i) * EILC_AT(UD, nz, k, j);
                EILC_AT(g, nu, i, j) += r;
            }
        eilc_small_symmetrize(nu, g);

        /* Lnum = B'P A + S', S' = (UD)'(UC); rhs = B'p + s, s = Wu u - (UD)'(Ue) */
        eilc_small_mul(n, n, n, Pn, A, PA);
        eilc_small_mul_tn(nu, n, n, B, PA, Lnum);
        for (int i = 0; i < nu; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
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

        /* L = g^-1 Lnum, l = g^-1 rhs (Cholesky of g) */
        if (!eilc_all_finite(g, nu * nu))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "Riccati recursion: g = R + B'PB is not finite at t = %ld (P "
                                  "overflowed: an unstable model over a long trial?)",
                                  t);
        if (eilc_small_chol(nu, g) != EILC_OK) {
            /* blame Wu + lambda only when it is the cause: R >= Wu + lambda I and B'PB >= 0 in
             * exact arithmetic, so with Wu + lambda I positive definite g lost its definiteness
             * to rounding in P (G's block of t is free scratch here) */
            double *R = ws->G + (size_t)t * (size_t)nu * (size_t)nu;
            if (!eilc_ilc_input_weight_pd(nu, Wu, lambda, R))
                return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                      "Riccati recursion: g = R + B'PB is not positive definite "
                                      "at t = %ld (Wu + lambda must be > 0)",
                                      t);
            return eilc_error_set(err, EILC_STATUS_NOT_PD,
                                  "Riccati recursion: g = R + B'PB is not positive definite at "
                                  "t = %ld although Wu + lambda I is: P_t lost its definiteness "
                                  "to rounding (|P_t+1|_max = %.3g next to Wu + lambda), as when "
                                  "the error weights are large next to the input weights",
                                  t, max_abs(Pn, n * n));
        }
        /* keep g's factor for solves with H (eilc_riccati_rcond) */
        memcpy(ws->G + (size_t)t * (size_t)nu * (size_t)nu, g,
               sizeof(double) * (size_t)nu * (size_t)nu);
        memcpy(Lt, Lnum, sizeof(double) * (size_t)nu * (size_t)n);
        eilc_small_chol_solve(nu, g, n, Lt);
        memcpy(lt, rhs, sizeof(double) * (size_t)nu);
        eilc_small_chol_solve(nu, g, 1, lt);
        if (pert) {
            for (int i = 0; i < nu * n; i++)
                Lt[i] = perturb(pert, Lt[i]);
            for (int i = 0; i < nu; i++)
                lt[i] = perturb(pert, lt[i]);
        }

        /* P_t = (UC)'(UC) + A'P A - Lnum' L */
        eilc_small_mul_tn(n, n, n, A, PA, P);
        eilc_small_mul_tn(n, nz, n, UC, UC, tmp);
        for (int i = 0; i < n * n; i++)
            P[i] += tmp[i];
        eilc_small_mul_tn(n, nu, n, Lnum, Lt, tmp);
        for (int i = 0; i < n * n; i++)
            P[i] -= tmp[i];
        if (pert)
            for (int i = 0; i < n * n; i++)
                P[i] = perturb(pert, P[i]);
        eilc_small_symmetrize(n, P);

        /* p_t = -(UC)'(Ue) + A'p - Lnum' l */
        for (int i = 0; i < n; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, k, i) * pn[k];
            for (int k = 0; k < nz; k++)
                s -= EILC_AT(UC, nz, k, i) * Ue[k];
            for (int k = 0; k < nu; k++)
                s -= EILC_AT(Lnum, nu, k, i) * lt[k];
            p[i] = pert ? perturb(pert, s) : s;
        }
        /* the recursion must stay finite (it grows like the system over the trial: an unstable
         * model over a long trial overflows) */
        if (!eilc_all_finite(P, n * n) || !eilc_all_finite(p, n) || !eilc_all_finite(Lt, nu * n) ||
            !eilc_all_finite(lt, nu))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "Riccati recursion: P_t is not finite at t = %ld (it grows with "
                                  "the lifted system over the trial: an unstable model over a "
                                  "long trial?)",
                                  t);

        /* swap P_{t+1} <- P_t */
        double *sw = Pn;
        Pn = P;
        P = sw;
        sw = pn;
        pn = p;
        p = sw;
    }

    /* forward pass: du(t) = -L_t xi(t) - l_t, xi(t+1) = A xi + B du */
    double *xi = ws->xi, *xn = ws->xn, *du = ws->du;
    memset(xi, 0, sizeof(double) * (size_t)n);
    for (long t = 0; t < N; t++) {
        const double *A = sys->A + (size_t)t * sys->sA;
        const double *B = sys->B + (size_t)t * sys->sB;
        const double *Lt = ws->L + (size_t)t * (size_t)nu * (size_t)n;
        const double *lt = ws->l + (size_t)t * (size_t)nu;
        for (int i = 0; i < nu; i++) {
            double s = -lt[i];
            for (int k = 0; k < n; k++)
                s -= EILC_AT(Lt, nu, i, k) * xi[k];
            if (pert)
                s = perturb(pert, s);
            du[i] = s;
            u_next[(size_t)t * (size_t)nu + (size_t)i] = u[(size_t)t * (size_t)nu + (size_t)i] + s;
        }
        eilc_small_mul(n, n, 1, A, xi, xn);
        for (int i = 0; i < n; i++)
            for (int k = 0; k < nu; k++)
                xn[i] += EILC_AT(B, n, i, k) * du[k];
        if (pert)
            for (int i = 0; i < n; i++)
                xn[i] = perturb(pert, xn[i]);
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
    for (long i = 0; i < N * nu; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the Riccati update produced a non-finite u(%ld)", i);
    return EILC_OK;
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
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = sys->A + (size_t)t * sys->sA, *B = sys->B + (size_t)t * sys->sB;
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
    for (long t = 0; t < sys->N; t++) {
        const double *A = sys->A + (size_t)t * sys->sA, *B = sys->B + (size_t)t * sys->sB;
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
    for (long t = 0; t < sys->N; t++) {
        const double *A = sys->A + (size_t)t * sys->sA, *B = sys->B + (size_t)t * sys->sB;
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
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = sys->A + (size_t)t * sys->sA, *B = sys->B + (size_t)t * sys->sB;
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
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = sys->A + (size_t)t * sys->sA, *B = sys->B + (size_t)t * sys->sB;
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

eilc_status eilc_riccati_rcond(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                               const double *Wu, double lambda, bool scaled, double *rcond,
                               int *passes)
{
    const int m = (int)(sys->N * sys->nu);
    int pn = 0, pi = 0;
    *rcond = 0.0;
    if (passes)
        *passes = 0;
    if (scaled) {
        const bool ok = sys->n == 4 && sys->nu == 1 && sys->nz == 1
                            ? diag_h(ws, sys, U, Wu, lambda, 4, 1, 1)
                            : diag_h(ws, sys, U, Wu, lambda, sys->n, sys->nu, sys->nz);
        if (passes)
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
    if (passes)
        *passes += pn + pi;
    if (st != EILC_OK)
        return st;
    if (norm > 0.0 && inorm > 0.0 && isfinite(norm) && isfinite(inorm))
        *rcond = 1.0 / norm / inorm;
    return EILC_OK;
}

/* The recursion on the dimensions of sys, plain (pert NULL) or perturbed. */
static eilc_status solve(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                         const double *e, const double *u, const double *Wu, double lambda,
                         double *u_next, eilc_error *err, uint64_t *pert)
{
    if (!pert) {
        if (sys->nu == 1 && sys->nz == 1 && sys->n == 4)
            return update(ws, sys, U, e, u, Wu, lambda, u_next, err, NULL, 4, 1, 1);
        if (sys->nu == 1 && sys->nz == 1 && sys->n == 8)
            return update(ws, sys, U, e, u, Wu, lambda, u_next, err, NULL, 8, 1, 1);
        return update(ws, sys, U, e, u, Wu, lambda, u_next, err, NULL, sys->n, sys->nu, sys->nz);
    }
    if (sys->nu == 1 && sys->nz == 1 && sys->n == 4)
        return update(ws, sys, U, e, u, Wu, lambda, u_next, err, pert, 4, 1, 1);
    if (sys->nu == 1 && sys->nz == 1 && sys->n == 8)
        return update(ws, sys, U, e, u, Wu, lambda, u_next, err, pert, 8, 1, 1);
    return update(ws, sys, U, e, u, Wu, lambda, u_next, err, pert, sys->n, sys->nu, sys->nz);
}

eilc_status eilc_riccati_update(eilc_riccati_ws *ws, const eilc_ltv *sys, const double *U,
                                const double *e, const double *u, const double *Wu, double lambda,
                                double *u_next, eilc_error *err)
{
    const size_t m = (size_t)sys->N * (size_t)sys->nu;
    /* how far u_{k+1} can be trusted: the same recursion once more with everything it carries
     * from sample to sample perturbed by a rounding error's size (first, into ws->up, so that
     * ws keeps the factors of u_next); the change it makes estimates the rounding error of
     * u_next, whatever its source (the conditioning of H, or the growth of the recursion's
     * errors through the closed loop A - B L over a trial whose weights span many decades) */
    uint64_t state = 0x9E3779B97F4A7C15u;
    const bool broke = solve(ws, sys, U, e, u, Wu, lambda, ws->up, NULL, &state) != EILC_OK;
    eilc_status st = solve(ws, sys, U, e, u, Wu, lambda, u_next, err, NULL);
    if (st != EILC_OK)
        return st;
    double dmax = 0.0, umax = 0.0;
    for (size_t i = 0; i < m && !broke; i++) {
        const double d = fabs(ws->up[i] - u_next[i]);
        if (!(d <= dmax)) /* NaN counts as the largest */
            dmax = isnan(d) ? INFINITY : d;
        umax = fmax(umax, fabs(u_next[i]));
    }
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

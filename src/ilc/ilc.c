/* Norm-optimal ILC update on the lifted matrices, paper (33), docs/definition.md §3 (ilc.h). */
#include "ilc/ilc.h"

#include <cblas.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "math/avx2.h"
#include "math/linalg.h"

const char *const eilc_weighting_names[EILC_WEIGHTING_COUNT] = {"covariance", "identity"};
const char *const eilc_solver_names[EILC_SOLVER_COUNT] = {"lifted", "riccati"};

const char *eilc_weighting_name(eilc_weighting w)
{
    return (unsigned)w < EILC_WEIGHTING_COUNT ? eilc_weighting_names[w] : "unknown";
}

const char *eilc_solver_name(eilc_solver s)
{
    return (unsigned)s < EILC_SOLVER_COUNT ? eilc_solver_names[s] : "unknown";
}

eilc_status eilc_ilc_weights(eilc_weighting weighting, bool scale, long N, const double *var,
                             double *wsqrt)
{
    if (weighting == EILC_WEIGHTING_IDENTITY) {
        for (long t = 0; t < N; t++)
            wsqrt[t] = 1.0;
        return EILC_OK;
    }
    for (long t = 0; t < N; t++)
        if (!(var[t] > 0.0) || !isfinite(var[t]))
            return EILC_STATUS_NOT_PD;
    /* w(t) = Sigma_e(t)^-1 (20); scaled: w(t)/w(0) = var(0)/var(t) (Section 6) */
    for (long t = 0; t < N; t++) {
        double w = scale ? var[0] / var[t] : 1.0 / var[t];
        wsqrt[t] = sqrt(w);
    }
    return EILC_OK;
}

/* Upper-triangular R with S = R R' (the "reversed" Cholesky factor), by the Cholesky factor of
 * the flipped matrix: J S J = L L' gives S = (J L J)(J L J)', J L J upper triangular. */
static eilc_status reverse_cholesky(int n, const double *S, double *R)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            EILC_AT(R, n, i, j) = EILC_AT(S, n, n - 1 - i, n - 1 - j);
    if (eilc_small_chol(n, R) != EILC_OK)
        return EILC_STATUS_NOT_PD;
    for (int j = 0; j < n; j++) /* flip back: R(i, j) = L(n-1-i, n-1-j), in place */
        for (int i = 0; i < n; i++) {
            int a = n - 1 - i, b = n - 1 - j;
            if (j * n + i < b * n + a) {
                double tmp = EILC_AT(R, n, i, j);
                EILC_AT(R, n, i, j) = EILC_AT(R, n, a, b);
                EILC_AT(R, n, a, b) = tmp;
            }
        }
    return EILC_OK;
}

/* X = R^-1 (n x n, upper triangular) by back substitution on R X = I, column by column */
static void upper_solve_identity(int n, const double *R, double *X)
{
    for (int c = 0; c < n; c++)
        for (int i = n - 1; i >= 0; i--) {
            double s = i == c ? 1.0 : 0.0;
            for (int k = i + 1; k < n; k++)
                s -= EILC_AT(R, n, i, k) * EILC_AT(X, n, k, c);
            EILC_AT(X, n, i, c) = s / EILC_AT(R, n, i, i);
        }
}

/* The floored covariance of docs/definition.md §3.4: S = V diag(max(l_i, fl)) V' for
 * Sigma = V diag(l) V' (Sigma's lower triangle read). ev, work: nz and 3 nz doubles. */
static eilc_status floor_covariance(int nz, const double *Sigma, double fl, double *S, double *V,
                                    double *ev, double *work)
{
    const size_t b = (size_t)nz * (size_t)nz;
    memcpy(V, Sigma, sizeof(double) * b);
    eilc_status st = eilc_sym_eigen_work(nz, V, ev, work, 3 * nz);
    if (st != EILC_OK)
        return st;
    for (int i = 0; i < nz; i++)
        ev[i] = ev[i] > fl ? ev[i] : fl;
    for (int j = 0; j < nz; j++)
        for (int i = 0; i < nz; i++) {
            double a = 0.0;
            for (int k = 0; k < nz; k++)
                a += EILC_AT(V, nz, i, k) * ev[k] * EILC_AT(V, nz, j, k);
            EILC_AT(S, nz, i, j) = a;
        }
    return EILC_OK;
}

/* The smallest and largest eigenvalue of the symmetric nz x nz S (lower triangle read). */
static eilc_status extreme_eigenvalues(int nz, const double *S, double *lo, double *hi)
{
    if (nz == 1) {
        *lo = *hi = S[0];
        return isfinite(S[0]) ? EILC_OK : EILC_STATUS_NONFINITE;
    }
    if (!eilc_all_finite(S, nz * nz))
        return EILC_STATUS_NONFINITE;
    double C[EILC_SMALL_MAX * EILC_SMALL_MAX], ev[EILC_SMALL_MAX], work[3 * EILC_SMALL_MAX];
    memcpy(C, S, sizeof(double) * (size_t)nz * (size_t)nz);
    eilc_status st = eilc_sym_eigenvalues_work(nz, C, ev, work, 3 * EILC_SMALL_MAX);
    *lo = ev[0];
    *hi = ev[nz - 1];
    return st;
}

/* Covariance weights with a floor > 0 (docs/definition.md §3.4): Sigma_e(t) floored at
 * floor lambda_max(Sigma_e(0)) before the factors of eilc_ilc_weight_factors are formed. */
static eilc_status floored_factors(bool scale, long N, int nz, const double *Sigma, double floor,
                                   double *U, long *bad_t)
{
    const size_t b = (size_t)nz * (size_t)nz;
    double lo0, hi0;
    eilc_status st = extreme_eigenvalues(nz, Sigma, &lo0, &hi0);
    if (st != EILC_OK || !(hi0 > 0.0))
        return st == EILC_STATUS_NOT_CONVERGED ? st : EILC_STATUS_NOT_PD;
    const double fl = floor * hi0;
    /* ||S(0)^-1||_2 = 1 / lambda_min(S(0)), lambda_min(S(0)) = max(lambda_min(Sigma_e(0)), fl) */
    const double f = scale ? sqrt(lo0 > fl ? lo0 : fl) : 1.0;
    double S[EILC_SMALL_MAX * EILC_SMALL_MAX], V[EILC_SMALL_MAX * EILC_SMALL_MAX],
        R[EILC_SMALL_MAX * EILC_SMALL_MAX], ev[EILC_SMALL_MAX], work[3 * EILC_SMALL_MAX];
    for (long t = 0; t < N; t++) {
        const double *Sig = Sigma + (size_t)t * b;
        double *Ut = U + (size_t)t * b;
        if (!eilc_all_finite(Sig, nz * nz)) {
            *bad_t = t;
            return EILC_STATUS_NOT_PD;
        }
        if (nz == 1) { /* var(t) >= floor var(0) */
            Ut[0] = f / sqrt(Sig[0] > fl ? Sig[0] : fl);
            continue;
        }
        st = floor_covariance(nz, Sig, fl, S, V, ev, work);
        if (st != EILC_OK)
            return st;
        if (reverse_cholesky(nz, S, R) != EILC_OK) {
            *bad_t = t;
            return EILC_STATUS_NOT_PD;
        }
        upper_solve_identity(nz, R, Ut);
        for (size_t i = 0; i < b; i++)
            Ut[i] *= f;
    }
    return EILC_OK;
}

eilc_status eilc_ilc_weight_factors(eilc_weighting weighting, bool scale, double floor, long N,
                                    int nz, const double *Sigma, const double *We, double *U,
                                    long *bad_t)
{
    const size_t b = (size_t)nz * (size_t)nz;
    long bad_ignored = 0;
    if (!bad_t)
        bad_t = &bad_ignored;
    *bad_t = 0;
    if (nz > EILC_SMALL_MAX)
        return EILC_ERR_BUG;
    double R[EILC_SMALL_MAX * EILC_SMALL_MAX];
    if (weighting == EILC_WEIGHTING_IDENTITY) {
        /* W = We = U'U: U is the transpose of the lower Cholesky factor L of We = L L' */
        if (We) {
            memcpy(R, We, sizeof(double) * b);
            if (eilc_small_chol(nz, R) != EILC_OK)
                return EILC_STATUS_NOT_PD;
        }
        for (long t = 0; t < N; t++) {
            double *Ut = U + (size_t)t * b;
            for (int j = 0; j < nz; j++)
                for (int i = 0; i < nz; i++)
                    EILC_AT(Ut, nz, i, j) = We ? EILC_AT(R, nz, j, i) : (i == j ? 1.0 : 0.0);
        }
        return EILC_OK;
    }
    if (floor > 0.0)
        return floored_factors(scale, N, nz, Sigma, floor, U, bad_t);
    if (nz == 1) {
        eilc_status st = eilc_ilc_weights(weighting, scale, N, Sigma, U);
        if (st != EILC_OK)
            for (long t = 0; t < N; t++)
                if (!(Sigma[t] > 0.0) || !isfinite(Sigma[t])) {
                    *bad_t = t;
                    break;
                }
        return st;
    }
    /* ||Sigma_e(0)^-1||_2 = 1 / lambda_min(Sigma_e(0)) */
    double f = 1.0;
    if (scale) {
        double ev[EILC_SMALL_MAX], work[3 * EILC_SMALL_MAX];
        memcpy(R, Sigma, sizeof(double) * b); /* no allocation: this runs every iteration */
        eilc_status st = eilc_sym_eigenvalues_work(nz, R, ev, work, 3 * EILC_SMALL_MAX);
        if (st != EILC_OK)
            return st;
        if (!(ev[0] > 0.0))
            return EILC_STATUS_NOT_PD;
        f = sqrt(ev[0]);
    }
    for (long t = 0; t < N; t++) {
        double *Ut = U + (size_t)t * b;
        if (reverse_cholesky(nz, Sigma + (size_t)t * b, R) != EILC_OK) {
            *bad_t = t;
            return EILC_STATUS_NOT_PD;
        }
        upper_solve_identity(nz, R, Ut);
        for (size_t i = 0; i < b; i++)
            Ut[i] *= f;
    }
    return EILC_OK;
}

eilc_status eilc_ilc_weight_span(long N, int nz, const double *Sigma, double floor,
                                 eilc_weight_span *s)
{
    const size_t b = (size_t)nz * (size_t)nz;
    if (nz > EILC_SMALL_MAX || N < 1)
        return EILC_ERR_BUG;
    double lo, hi;
    eilc_status st = extreme_eigenvalues(nz, Sigma, &lo, &hi);
    if (st != EILC_OK)
        return st;
    const double fl = floor > 0.0 ? floor * hi : 0.0;
    s->at0 = lo > fl ? lo : fl;
    s->min = s->at0;
    s->max = hi;
    s->t_min = 0;
    for (long t = 1; t < N; t++) {
        st = extreme_eigenvalues(nz, Sigma + (size_t)t * b, &lo, &hi);
        if (st != EILC_OK)
            return st;
        if (lo < fl)
            lo = fl;
        if (lo < s->min) {
            s->min = lo;
            s->t_min = t;
        }
        if (hi > s->max)
            s->max = hi;
    }
    s->decades = s->min > 0.0 ? log10(s->max / s->min) : INFINITY;
    return EILC_OK;
}

bool eilc_ilc_input_weight_pd(int nu, const double *Wu, double lambda, double *work)
{
    for (int j = 0; j < nu; j++)
        for (int i = 0; i < nu; i++)
            EILC_AT(work, nu, i, j) = EILC_AT(Wu, nu, i, j) + (i == j ? lambda : 0.0);
    return eilc_small_chol(nu, work) == EILC_OK;
}

size_t eilc_ilc_ws_bytes(long n, long m, bool triangular)
{
    size_t sn = (size_t)n, sm = (size_t)m;
    return sizeof(double) * (sn * sn + (triangular ? 0 : sn * sm) + sm + sn + 3 * sn) +
           sizeof(int) * sn;
}

eilc_status eilc_ilc_ws_alloc(eilc_ilc_ws *ws, long n, long m, bool triangular)
{
    memset(ws, 0, sizeof *ws);
    if (triangular && m != n)
        return EILC_ERR_BUG;
    size_t sn = (size_t)n, sm = (size_t)m;
    ws->H = eilc_alloc(sn * sn);
    ws->Mt = triangular ? ws->H : eilc_alloc(sn * sm);
    ws->v = eilc_alloc(sm);
    ws->w = eilc_alloc(sn);
    ws->cwork = eilc_alloc(3 * sn);
    ws->iwork = malloc(sizeof(int) * (sn ? sn : 1));
    if (!ws->H || !ws->Mt || !ws->v || !ws->w || !ws->cwork || !ws->iwork) {
        eilc_ilc_ws_free(ws);
        return EILC_ERR_NOMEM;
    }
    ws->n = n;
    ws->m = m;
    ws->triangular = triangular;
    return EILC_OK;
}

void eilc_ilc_ws_free(eilc_ilc_ws *ws)
{
    if (ws->Mt != ws->H)
        eilc_free(ws->Mt);
    eilc_free(ws->H);
    eilc_free(ws->v);
    eilc_free(ws->w);
    eilc_free(ws->cwork);
    free(ws->iwork);
    memset(ws, 0, sizeof *ws);
}

eilc_status eilc_ilc_update_lifted(eilc_ilc_ws *ws, const double *we, const double *u, int nu,
                                   const double *Wu, double lambda, double *u_next, eilc_error *err)
{
    const int n = (int)ws->n, m = (int)ws->m;
    double *H = ws->H, *Mt = ws->Mt, *v = ws->v, *w = ws->w;
    eilc_status st;

    /* rhs = (lambda I + T'WT) u_k + T'W e_k = lambda u_k + Mt (Mt' u_k + W^(1/2) e_k) */
    if (ws->triangular) {
        memcpy(v, u, sizeof(double) * (size_t)n);
        cblas_dtrmv(CblasColMajor, CblasUpper, CblasTrans, CblasNonUnit, n, Mt, n, v, 1);
        for (int i = 0; i < m; i++)
            v[i] += we[i];
        memcpy(w, v, sizeof(double) * (size_t)n);
        cblas_dtrmv(CblasColMajor, CblasUpper, CblasNoTrans, CblasNonUnit, n, Mt, n, w, 1);
    } else {
        memcpy(v, we, sizeof(double) * (size_t)m);
        cblas_dgemv(CblasColMajor, CblasTrans, n, m, 1.0, Mt, n, u, 1, 1.0, v, 1);
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, m, 1.0, Mt, n, v, 1, 0.0, w, 1);
    }
    for (int i = 0; i < n; i++)
        u_next[i] = lambda * u[i] + w[i];
    if (ws->reuse && ws->factored)
        goto solve;

    /* H = Mt Mt' = T'WT (upper triangle): in place for a triangular Mt, else a rank-m update */
    if (ws->triangular) {
        st = eilc_dlauum('U', n, H, n);
        if (st != EILC_OK)
            return eilc_error_set(err, st, "dlauum rejected its arguments (n = %d)", n);
    } else {
        cblas_dsyrk(CblasColMajor, CblasUpper, CblasNoTrans, n, m, 1.0, Mt, n, 0.0, H, n);
    }
    /* + blockdiag(Wu) + lambda I */
    for (int b = 0; b < n; b += nu)
        for (int j = 0; j < nu; j++)
            for (int i = 0; i <= j; i++)
                EILC_AT(H, n, b + i, b + j) += EILC_AT(Wu, nu, i, j);
    for (int i = 0; i < n; i++)
        EILC_AT(H, n, i, i) += lambda;

    /* u_{k+1} = H^-1 rhs by Cholesky, H = R'R; how much the answer can be trusted: the
     * condition of H, estimated from the factor and the 1-norm (the solution's relative error
     * is bounded by about cond(H) eps) */
    double anorm = eilc_dlansy_1norm('U', n, H, n, ws->cwork);
    int pivot = 0;
    st = eilc_dpotrf('U', n, H, n, &pivot);
    if (st == EILC_STATUS_NOT_PD) {
        /* Wu + lambda is the cause only when Wu + lambda I is not positive definite (T'WT >= 0
         * in exact arithmetic); H's storage (n^2 >= nu^2) is scratch once its factor failed */
        if (!eilc_ilc_input_weight_pd(nu, Wu, lambda, H))
            return eilc_error_set(err, st,
                                  "the ILC Hessian H = T'WT + Wu + lambda I is not positive "
                                  "definite (dpotrf: leading minor %d); Wu + lambda must be > 0",
                                  pivot);
        return eilc_error_set(err, st,
                              "the ILC Hessian H = T'WT + Wu + lambda I is not positive definite "
                              "to rounding (dpotrf: leading minor %d) although Wu + lambda I is: "
                              "T'WT (|H|_1 = %.3g) is too large next to Wu + lambda for double "
                              "precision",
                              pivot, anorm);
    }
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrf rejected its arguments (n = %d)", n);
    ws->rcond = 0.0;
    st = isfinite(anorm) ? eilc_dpocon('U', n, H, n, anorm, &ws->rcond, ws->cwork, ws->iwork)
                         : EILC_OK;
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpocon rejected its arguments (n = %d)", n);
    if (!(ws->rcond >= EILC_RCOND_MIN))
        return eilc_error_set(
            err, EILC_STATUS_ILL_CONDITIONED,
            "the lifted normal equations are too ill-conditioned to solve in double precision: "
            "the condition number of H = T'WT + Wu + lambda I is about %.2g (LAPACK dpocon; "
            "|H|_1 = %.3g), so u_{k+1} could be wrong in every digit; use the Riccati solver "
            "(ilc.solver: riccati), " EILC_ILL_CONDITIONED_ADVICE,
            ws->rcond > 0.0 ? 1.0 / ws->rcond : INFINITY, anorm);
    ws->factored = ws->reuse && !ws->triangular;
solve:
    st = eilc_dpotrs('U', n, 1, H, n, u_next, n);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "dpotrs rejected its arguments (n = %d)", n);
    for (int i = 0; i < n; i++)
        if (!isfinite(u_next[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "the ILC update produced a non-finite u(%d)", i);
    return EILC_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Whether u_next solves the update: its optimality condition, sampled                         */

/* Impulse responses the check follows side by side, in one pass over the trial. */
enum { CHECK_GROUP = 8 };

size_t eilc_ilc_check_work_size(const eilc_ltv *sys)
{
    /* a and fl of one sample, the impulses' states (two each), and the simulation's n pairs
     * twice and nu pairs of inputs (+ 2: the pairs' alignment) */
    const size_t n = (size_t)sys->n, nz = (size_t)sys->nz;
    return 4 * nz + 2 * (size_t)CHECK_GROUP * n + 4 * n + 2 * (size_t)sys->nu + 2;
}

bool eilc_ltv_joint_pattern(const eilc_ltv *sys)
{
    if (sys->n != 4 || sys->nu != 1 || sys->nz != 1 || sys->D)
        return false;
    /* a compact A(t) has the zeros when A0 has them and no entry that varies is one of them */
    for (int k = 0; sys->Av && k < sys->nterms; k++)
        if (EILC_JOINT_A_ZERO(sys->terms[k].idx % 4, sys->terms[k].idx / 4))
            return false;
    const long NA = sys->sA ? sys->N : 1, NB = sys->sB ? sys->N : 1, NC = sys->sC ? sys->N : 1;
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < NA; t++) {
        const double *A = eilc_ltv_A(sys, t, &Ab);
        for (int j = 0; j < 4; j++)
            for (int i = 0; i < 2; i++)
                if (EILC_JOINT_A_ZERO(i, j) && EILC_AT(A, 4, i, j) != 0.0)
                    return false;
    }
    for (long t = 0; t < NB; t++)
        for (int i = 0; i < 4; i++)
            if (EILC_JOINT_B_ZERO(i) && sys->B[(size_t)t * sys->sB + (size_t)i] != 0.0)
                return false;
    for (long t = 0; t < NC; t++)
        for (int i = 0; i < 4; i++)
            if (EILC_JOINT_C_ZERO(i) && sys->C[(size_t)t * sys->sC + (size_t)i] != 0.0)
                return false;
    return true;
}

/* The sample j of check sample s of `samples` spread over the trial (j increases with s). */
static inline long check_sample(int s, long N, int samples)
{
    return (long)(((double)s + 0.5) * (double)N / (double)samples);
}

/* The simulation the check runs beside the impulses, at sample t, in two parts. Its outputs:
 * T u_k(t) and T u_next(t) (into tau, Utau) from xi(t), side by side, each lane the scalar
 * simulation's arithmetic; a(t) = U(t)(e(t) - T du(t)), du = u_next - u_k, the weighted
 * residual of the fit, and fl(t) = |U(t)| (|e(t)| + |T u_k(t)| + |T u_next(t)|), the size of
 * what a solver forms it from (the lifted one from T'W T u_k and T'W T u_next). jp: the joint
 * pattern's zeros left out (and D = 0). */
EILC_SMALL_INLINE void check_outputs(const eilc_ltv *sys, long t, const double *C,
                                     const double *Ut, const double *e, const double *u,
                                     const double *u_next, const eilc_pair *xi, double *tau,
                                     double *Utau, double *a, double *fl, const int n,
                                     const int nu, const int nz, const bool jp)
{
    const size_t ou = (size_t)t * (size_t)nu, o = (size_t)t * (size_t)nz;
    for (int i = 0; i < nz; i++) {
        eilc_pair q = {0.0, 0.0};
        for (int p = 0; p < n; p++)
            if (!(jp && EILC_JOINT_C_ZERO(p)))
                q += EILC_AT(C, nz, i, p) * xi[p];
        if (!jp && sys->D)
            for (int l = 0; l < nu; l++)
                q += EILC_AT(sys->D + (size_t)t * sys->sD, nz, i, l) *
                     (eilc_pair){u[ou + (size_t)l], u_next[ou + (size_t)l]};
        tau[i] = q[0];
        Utau[i] = q[1];
    }
    /* a(t), fl(t): components k >= i only (U upper triangular; with U = I the others are
     * multiplied by 0, finite or not as before) */
    for (int i = 0; i < nz; i++) {
        double q = 0.0, f = 0.0;
        for (int k = Ut ? i : 0; k < nz; k++) {
            double w = Ut ? EILC_AT(Ut, nz, i, k) : (k == i ? 1.0 : 0.0);
            q += w * (e[o + (size_t)k] - (Utau[k] - tau[k]));
            f += fabs(w) * (fabs(e[o + (size_t)k]) + fabs(tau[k]) + fabs(Utau[k]));
        }
        a[i] = q;
        fl[i] = f;
    }
}

/* Row i of the simulation's state step, xi(t+1)_i = A(t)(i, :) xi(t) + B(t)(i, :) (u_k(t),
 * u_next(t)), the pattern's zeros left out for jp. */
EILC_SMALL_INLINE eilc_pair check_state_row(const double *A, const double *B,
                                            const eilc_pair *xi, const eilc_pair *ut, int i,
                                            const int n, const int nu, const bool jp)
{
    eilc_pair q = {0.0, 0.0};
    for (int p = 0; p < n; p++)
        if (!(jp && EILC_JOINT_A_ZERO(i, p)))
            q += EILC_AT(A, n, i, p) * xi[p];
    if (!(jp && EILC_JOINT_B_ZERO(i)))
        for (int l = 0; l < nu; l++)
            q += EILC_AT(B, n, i, l) * ut[l];
    return q;
}

/* The ns samples s0 .. s0 + ns - 1 (at js, inputs ls) once their sums over t are in g and
 * floor_: the gradient's and the floor's remaining terms, and each ratio against the worst so
 * far (*worst, *at: the first sample of the largest, NaN counting as the largest). */
static void check_finish(const double *u, const double *u_next, const double *Wu, double lambda,
                         int nu, int ns, const long *js, const int *ls, double *g,
                         double *floor_, double *worst, long *at)
{
    const double eps = 2.220446049250313e-16;
    for (int k = 0; k < ns; k++) {
        const long j = js[k];
        const int l = ls[k];
        const size_t jl = (size_t)j * (size_t)nu + (size_t)l;
        g[k] += lambda * (u_next[jl] - u[jl]);
        floor_[k] += lambda * (fabs(u_next[jl]) + fabs(u[jl]));
        for (int m = 0; m < nu; m++) {
            double w = EILC_AT(Wu, nu, l, m) * u_next[(size_t)j * (size_t)nu + (size_t)m];
            g[k] += w;
            floor_[k] += fabs(w);
        }
        floor_[k] *= eps;
        double ratio = g[k] == 0.0       ? 0.0
                       : floor_[k] > 0.0 ? fabs(g[k]) / floor_[k]
                                         : INFINITY;
        if (!(ratio <= *worst)) { /* NaN counts as the worst */
            *worst = isnan(ratio) ? INFINITY : ratio;
            if (at)
                *at = j;
        }
    }
}

EILC_SMALL_INLINE double check_optimality(const eilc_ltv *sys, const double *U, const double *e,
                                          const double *u, const double *u_next, const double *Wu,
                                          double lambda, int samples, long *at, double *work,
                                          const int n, const int nu, const int nz, const bool jp)
{
    const long N = sys->N;
    const size_t snz = (size_t)nz, b = snz * snz, sn = (size_t)n;
    double *tau = work, *Utau = tau + snz, *a = Utau + snz, *fl = a + snz;
    double *xs = fl + snz; /* CHECK_GROUP impulses' states of n, two each (this and the next) */
    double *pw = xs + 2 * (size_t)CHECK_GROUP * sn;
    pw += ((uintptr_t)pw / sizeof(double)) % 2; /* 16-byte aligned: work is 8-byte aligned */
    eilc_pair *xi = (eilc_pair *)(void *)pw, *xp = xi + n, *ut = xp + n;
    double worst = 0.0;
    if (at)
        *at = 0;
    /* one pass over t per CHECK_GROUP samples, A(t) read once for what each step needs: the
     * simulation (check_outputs, check_state_row) and each sample's impulse response tau = T e_jl from sample
     * j on: tau(j) = D(j) e_l, then xi(j+1) = B(j) e_l, tau(t) = C(t) xi(t), xi(t+1) = A(t)
     * xi(t) (j increases with s). Each quantity is formed in the order it has alone. */
    for (int s0 = 0; s0 < samples; s0 += CHECK_GROUP) {
        const int ns = samples - s0 < CHECK_GROUP ? samples - s0 : CHECK_GROUP;
        long js[CHECK_GROUP];
        int ls[CHECK_GROUP];
        double g[CHECK_GROUP], floor_[CHECK_GROUP];
        for (int k = 0; k < ns; k++) {
            js[k] = check_sample(s0 + k, N, samples);
            ls[k] = (s0 + k) % nu;
            g[k] = floor_[k] = 0.0;
        }
        for (int i = 0; i < n; i++)
            xi[i] = (eilc_pair){0.0, 0.0};
        eilc_ltv_buf Ab;
        eilc_ltv_A_begin(sys, &Ab);
        for (long t = 0; t < N; t++) {
            const double *A = eilc_ltv_A(sys, t, &Ab);
            const double *B = sys->B + (size_t)t * sys->sB, *C = sys->C + (size_t)t * sys->sC;
            const double *Ut = U ? U + (size_t)t * b : NULL;
            check_outputs(sys, t, C, Ut, e, u, u_next, xi, tau, Utau, a, fl, n, nu, nz, jp);
            for (int l = 0; l < nu; l++)
                ut[l] = (eilc_pair){u[(size_t)t * (size_t)nu + (size_t)l],
                                    u_next[(size_t)t * (size_t)nu + (size_t)l]};
            for (int i = 0; i < n; i++)
                xp[i] = check_state_row(A, B, xi, ut, i, n, nu, jp);
            for (int i = 0; i < n; i++)
                xi[i] = xp[i];
            for (int k = 0; k < ns && js[k] <= t; k++) {
                const int l = ls[k];
                /* xi(t) in one of the impulse's two states, xi(t+1) into the other (no copy
                 * back: a copy would reload what was just stored, at a stall) */
                const long d = t - js[k];
                double *xk = xs + (size_t)(2 * k + (int)((d + 1) & 1)) * sn;
                double *xn = xs + (size_t)(2 * k + (int)(d & 1)) * sn;
                if (d == 0) {
                    for (int i = 0; i < nz; i++)
                        tau[i] = sys->D ? EILC_AT(sys->D + (size_t)t * sys->sD, nz, i, l) : 0.0;
                    for (int q = 0; q < n; q++)
                        xn[q] = EILC_AT(B, n, q, l);
                } else {
                    /* tau = C xi, xi = A xi (eilc_small_mul's order; jp: the zeros left out) */
                    for (int i = 0; i < nz; i++) {
                        double v = 0.0;
                        for (int p = 0; p < n; p++)
                            if (!(jp && EILC_JOINT_C_ZERO(p)))
                                v += EILC_AT(C, nz, i, p) * xk[p];
                        tau[i] = v;
                    }
                    for (int i = 0; i < n; i++) {
                        double v = 0.0;
                        for (int p = 0; p < n; p++)
                            if (!(jp && EILC_JOINT_A_ZERO(i, p)))
                                v += EILC_AT(A, n, i, p) * xk[p];
                        xn[i] = v;
                    }
                }
                eilc_small_upper_mul(nz, 1, Ut, tau, Utau);
                for (int i = 0; i < nz; i++) {
                    g[k] -= Utau[i] * a[i];
                    floor_[k] += fabs(Utau[i]) * fl[i];
                }
            }
        }
        check_finish(u, u_next, Wu, lambda, nu, ns, js, ls, g, floor_, &worst, at);
    }
    return worst;
}

/* The AVX2 kernel of the joint's check (eilc_ilc_check_optimality_kernel): check_optimality
 * for jp with its impulses in one quad, lane k the impulse of sample s0 + k, four at a time.
 * Each lane gets the portable pass's operations for its impulse, on the same operands in the
 * same order: the sums start at +0 and take the products the pattern keeps, in the same
 * order; an impulse's first sample j (t = j) takes tau = D e_l = 0 and xi(j+1) = B(j) e_l
 * by a select, not by arithmetic, and an impulse not begun (t < j) leaves its g and floor as
 * they are, by a select too (what its lane computes then, finite or not, is dropped, as the
 * portable pass never forms it); each sum and product is rounded on its own (vector
 * arithmetic rounds each lane as the scalar does; target "avx2" has no fused multiply-add, so
 * no a b + c can be contracted to one: objdump shows no vfmadd). The simulation beside it is
 * the portable one (check_outputs, check_state_row), and the samples are finished in the same order
 * (check_finish), so the ratio and *at are the portable pass's to the bit
 * (tests/test_check_avx2.c). */
#if EILC_HAVE_AVX2
enum { CHECK_LANES = 4, CHECK_BLOCK = 8 };

EILC_AVX2 double check_joint_avx2(const eilc_ltv *sys, const double *U, const double *e,
                                  const double *u, const double *u_next, const double *Wu,
                                  double lambda, int samples, long *at)
{
    const long N = sys->N;
    const eilc_quad zero = eilc_quad_splat(0.0);
    double worst = 0.0;
    if (at)
        *at = 0;
    for (int s0 = 0; s0 < samples; s0 += CHECK_LANES) {
        const int ns = samples - s0 < CHECK_LANES ? samples - s0 : CHECK_LANES;
        long js[CHECK_LANES];
        const int ls[CHECK_LANES] = {0, 0, 0, 0};
        for (int k = 0; k < CHECK_LANES; k++) /* a lane past the last sample never begins */
            js[k] = k < ns ? check_sample(s0 + k, N, samples) : N;
        const eilc_quad_mask jq = {js[0], js[1], js[2], js[3]};
        eilc_quad x[4] = {zero, zero, zero, zero}, gq = zero, fq = zero;
        eilc_pair xi[4] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}}, xp[4];
        double tau, Utau, a, fl;
        /* A(t) of CHECK_BLOCK samples first, each in its own buffer, then their steps: no call
         * among them (a call would spill every register the steps keep) */
        eilc_ltv_buf Ab[CHECK_BLOCK];
        for (int m = 0; m < CHECK_BLOCK; m++)
            eilc_ltv_A_begin(sys, &Ab[m]);
        for (long t0 = 0; t0 < N; t0 += CHECK_BLOCK) {
            const int nb = N - t0 < CHECK_BLOCK ? (int)(N - t0) : CHECK_BLOCK;
            const double *Ap[CHECK_BLOCK];
            for (int m = 0; m < nb; m++)
                Ap[m] = eilc_ltv_A(sys, t0 + m, &Ab[m]);
            for (int m = 0; m < nb; m++) {
                const long t = t0 + m;
                const double *A = Ap[m];
                const double *B = sys->B + (size_t)t * sys->sB;
                const double *C = sys->C + (size_t)t * sys->sC, *Ut = U ? U + t : NULL;
                check_outputs(sys, t, C, Ut, e, u, u_next, xi, &tau, &Utau, &a, &fl, 4, 1, 1,
                              true);
                /* the impulses: not begun (t < j), at their first sample (t = j), or after */
                const eilc_quad_mask tq = {t, t, t, t}, before = jq > tq, first = jq == tq;
                /* tau = C xi (C's zeros left out), D e_l = 0 at the first sample */
                eilc_quad tq1 = zero;
                for (int p = 0; p < 4; p++)
                    if (!EILC_JOINT_C_ZERO(p))
                        tq1 += eilc_quad_splat(C[p]) * x[p];
                tq1 = eilc_quad_select(first, zero, tq1);
                /* the simulation's xi(t+1) and the impulses' xi = A xi (A's zeros left out; B
                 * e_l at the first sample), row by row: A(i, :) read for both at once */
                const eilc_pair ut = {u[t], u_next[t]};
                eilc_quad xn[4];
                for (int i = 0; i < 4; i++) {
                    xp[i] = check_state_row(A, B, xi, &ut, i, 4, 1, true);
                    eilc_quad v = zero;
                    for (int p = 0; p < 4; p++)
                        if (!EILC_JOINT_A_ZERO(i, p))
                            v += eilc_quad_splat(EILC_AT(A, 4, i, p)) * x[p];
                    xn[i] = eilc_quad_select(first, eilc_quad_splat(B[i]), v);
                }
                for (int i = 0; i < 4; i++) {
                    xi[i] = xp[i];
                    x[i] = xn[i];
                }
                /* U tau (eilc_small_upper_mul's), then, once begun, g -= U tau a and
                 * floor += |U tau| fl */
                const eilc_quad uq = Ut ? zero + eilc_quad_splat(Ut[0]) * tq1 : tq1;
                gq = eilc_quad_select(before, gq, gq - uq * eilc_quad_splat(a));
                fq = eilc_quad_select(before, fq, fq + eilc_quad_abs(uq) * eilc_quad_splat(fl));
            }
        }
        double g[CHECK_LANES], floor_[CHECK_LANES];
        memcpy(g, &gq, sizeof g);
        memcpy(floor_, &fq, sizeof floor_);
        check_finish(u, u_next, Wu, lambda, 1, ns, js, ls, g, floor_, &worst, at);
    }
    return worst;
}
#endif

bool eilc_ilc_check_avx2(void)
{
    return eilc_avx2_available();
}

double eilc_ilc_check_optimality_kernel(const eilc_ltv *sys, const double *U, const double *e,
                                        const double *u, const double *u_next, const double *Wu,
                                        double lambda, int samples, long *at, double *work,
                                        bool avx2)
{
    if (eilc_ltv_joint_pattern(sys)) { /* the joint's loop */
#if EILC_HAVE_AVX2
        if (avx2 && eilc_avx2_available())
            return check_joint_avx2(sys, U, e, u, u_next, Wu, lambda, samples, at);
#else
        (void)avx2;
#endif
        return check_optimality(sys, U, e, u, u_next, Wu, lambda, samples, at, work, 4, 1, 1,
                                true);
    }
    if (sys->n == 4 && sys->nu == 1 && sys->nz == 1)
        return check_optimality(sys, U, e, u, u_next, Wu, lambda, samples, at, work, 4, 1, 1,
                                false);
    return check_optimality(sys, U, e, u, u_next, Wu, lambda, samples, at, work, sys->n, sys->nu,
                            sys->nz, false);
}

double eilc_ilc_check_optimality(const eilc_ltv *sys, const double *U, const double *e,
                                 const double *u, const double *u_next, const double *Wu,
                                 double lambda, int samples, long *at, double *work)
{
    return eilc_ilc_check_optimality_kernel(sys, U, e, u, u_next, Wu, lambda, samples, at, work,
                                            true);
}

/* Stationary Kalman filter: filter DARE by structured doubling, gain, Joseph update (dare.h).
 * LAPACK through linalg.h (LU, Cholesky, eigenvalues), BLAS directly. */
#include "math/dare.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

#include "math/linalg.h"

#define DARE_MAX_DOUBLINGS 60
#define DARE_STEP_TOL      1e-14 /* ||H_{k+1} - H_k||_F <= tol ||H_{k+1}||_F */
#define DARE_RESIDUAL_TOL  1e-9  /* accept */
#define DARE_POLISH_TOL    1e-12 /* polish by fixed-point steps above this */
#define DARE_POLISH_STEPS  2
#define DARE_RECURSION_MAX 200000 /* steps of the fallback Riccati recursion */
#define DARE_RECURSION_TOL 1e-15  /* its stopping rule: relative change per step */

_Static_assert(sizeof(int) <= sizeof(double), "ipiv is carved from the double block");

typedef struct {
    double *GQ, *GQG, *Ak, *Gk, *Hk, *Hn, *W, *X, *T, *CP, *M, *S, *Rf, *KR, *wr, *wi, *work, *ipiv;
} dare_ws;

/* C = alpha op(A) op(B) + beta C, all packed: op(A) m x k, op(B) k x n. */
static void gemm(char ta, char tb, int m, int n, int k, double alpha, const double *A,
                 const double *B, double beta, double *C)
{
    cblas_dgemm(CblasColMajor, ta == 'T' ? CblasTrans : CblasNoTrans,
                tb == 'T' ? CblasTrans : CblasNoTrans, m, n, k, alpha, A, ta == 'T' ? k : m, B,
                tb == 'T' ? n : k, beta, C, m);
}

static void set_identity(int n, double *X)
{
    memset(X, 0, sizeof(double) * (size_t)n * (size_t)n);
    for (int i = 0; i < n; i++)
        EILC_AT(X, n, i, i) = 1.0;
}

/* rhs(P) = A (P - P C' S^-1 C P) A' + G Q G', S = C P C' + R, into ws->Hn; leaves
 * M = S^-1 C P = K' and returns the relative residual ||P - rhs(P)||_F / max(1, ||P||_F). */
static eilc_status residual(int n, int m, const double *A, const double *C, const double *R,
                            const double *P, dare_ws *ws, double *res, eilc_error *err)
{
    size_t nn = (size_t)n * (size_t)n, mn = (size_t)m * (size_t)n;
    gemm('N', 'N', m, n, n, 1.0, C, P, 0.0, ws->CP); /* C P */
    memcpy(ws->S, R, sizeof(double) * (size_t)m * (size_t)m);
    gemm('N', 'T', m, m, n, 1.0, ws->CP, C, 1.0, ws->S); /* S = C P C' + R */
    eilc_small_symmetrize(m, ws->S);
    int piv = 0;
    eilc_status st = eilc_dpotrf('L', m, ws->S, m, &piv);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "eilc_dare_kf: C P C' + R not positive definite (pivot %d)",
                              piv);
    memcpy(ws->M, ws->CP, sizeof(double) * mn);
    if ((st = eilc_dpotrs('L', m, n, ws->S, m, ws->M, m)) != EILC_OK) /* M = S^-1 C P */
        return eilc_error_set(err, st, "eilc_dare_kf: dpotrs failed");
    memcpy(ws->T, P, sizeof(double) * nn);
    gemm('T', 'N', n, n, m, -1.0, ws->CP, ws->M, 1.0, ws->T); /* P - P C' S^-1 C P */
    gemm('N', 'N', n, n, n, 1.0, A, ws->T, 0.0, ws->W);
    memcpy(ws->Hn, ws->GQG, sizeof(double) * nn);
    gemm('N', 'T', n, n, n, 1.0, ws->W, A, 1.0, ws->Hn);
    eilc_small_symmetrize(n, ws->Hn);
    for (size_t i = 0; i < nn; i++)
        ws->T[i] = P[i] - ws->Hn[i];
    *res = cblas_dnrm2(n * n, ws->T, 1) / fmax(1.0, cblas_dnrm2(n * n, P, 1));
    return EILC_OK;
}

/* Verify P: the residual of (DARE), polishing by P <- rhs(P) if needed; then K, Pf (Joseph) and
 * the spectral radius of A (I - K C), which must be < 1. */
static eilc_status finish(int n, int m, const double *A, const double *C, const double *R,
                          double *P, double *K, double *Pf, dare_ws *ws, eilc_dare_info *infp,
                          eilc_error *err, size_t lwork)
{
    size_t nn = (size_t)n * (size_t)n;
    eilc_status st = EILC_OK;
    eilc_dare_info inf = *infp;
    /* verify by the residual of (DARE), polishing by P <- rhs(P) if needed */
    for (int polish = 0;; polish++) {
        if ((st = residual(n, m, A, C, R, P, ws, &inf.residual, err)) != EILC_OK)
            return st;
        if (inf.residual <= DARE_POLISH_TOL || polish == DARE_POLISH_STEPS)
            break;
        memcpy(P, ws->Hn, sizeof(double) * nn);
    }

    /* K = P C' S^-1 = M' (M = S^-1 C P from the Cholesky solve in residual()) */
    for (int j = 0; j < m; j++)
        for (int i = 0; i < n; i++)
            EILC_AT(K, n, i, j) = EILC_AT(ws->M, m, j, i);

    /* Joseph form: Pf = (I - K C) P (I - K C)' + K R K' */
    set_identity(n, ws->W);
    gemm('N', 'N', n, n, m, -1.0, K, C, 1.0, ws->W);
    gemm('N', 'N', n, n, n, 1.0, ws->W, P, 0.0, ws->T);
    gemm('N', 'T', n, n, n, 1.0, ws->T, ws->W, 0.0, Pf);
    gemm('N', 'N', n, m, m, 1.0, K, R, 0.0, ws->KR);
    gemm('N', 'T', n, n, m, 1.0, ws->KR, K, 1.0, Pf);
    eilc_small_symmetrize(n, Pf);

    /* spectral radius of the predictor's closed loop A (I - K C) */
    gemm('N', 'N', n, n, n, 1.0, A, ws->W, 0.0, ws->T);
    st = eilc_eigenvalues_general(n, ws->T, ws->wr, ws->wi, ws->work, (int)lwork);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "eilc_dare_kf: the eigenvalues of A (I - K C): %s",
                              eilc_strerror(st));
    inf.spectral_radius = 0.0;
    for (int i = 0; i < n; i++)
        inf.spectral_radius = fmax(inf.spectral_radius, hypot(ws->wr[i], ws->wi[i]));

    if (!(inf.residual <= DARE_RESIDUAL_TOL))
        st = eilc_error_set(err, EILC_STATUS_NO_SOLUTION,
                            "eilc_dare_kf: no stabilising solution: relative residual %.3g > %.0e "
                            "after %d doublings (spectral radius %.6g)",
                            inf.residual, DARE_RESIDUAL_TOL, inf.iterations, inf.spectral_radius);
    else if (!(inf.spectral_radius < 1.0))
        st = eilc_error_set(err, EILC_STATUS_NO_SOLUTION,
                            "eilc_dare_kf: no stabilising solution: spectral radius of A (I - K C) "
                            "is %.6g >= 1 (residual %.3g): (A, C) not detectable, or a mode of A "
                            "on or outside the unit circle not excited by G Q G' (not "
                            "stabilisable)",
                            inf.spectral_radius, inf.residual);
    *infp = inf;
    return st;
}

/* Fallback: the Kalman filter's covariance recursion P <- rhs(P) from P = I, to its limit — the
 * stabilising solution whenever (A, C) is detectable and the filter converges, also where the
 * doubling (which starts at P = 0) stops at a non-stabilising one (an unstable mode the noise
 * does not excite). Linear convergence: at most DARE_RECURSION_MAX steps. */
static eilc_status recursion(int n, int m, const double *A, const double *C, const double *R,
                             double *P, dare_ws *ws, int *steps, eilc_error *err)
{
    size_t nn = (size_t)n * (size_t)n;
    set_identity(n, P);
    for (*steps = 0; *steps < DARE_RECURSION_MAX; (*steps)++) {
        double change;
        eilc_status st = residual(n, m, A, C, R, P, ws, &change, err);
        if (st != EILC_OK)
            return st;
        if (!eilc_all_finite(ws->Hn, (int)nn) || !isfinite(change) || change > 1e150)
            return EILC_STATUS_NONFINITE;
        memcpy(P, ws->Hn, sizeof(double) * nn);
        if (change <= DARE_RECURSION_TOL)
            return EILC_OK;
    }
    return EILC_STATUS_NONFINITE;
}

eilc_status eilc_dare_kf(int nx, int ny, int nw, const double *A, const double *C, const double *G,
                         const double *Q, const double *R, double *P, double *K, double *Pf,
                         eilc_dare_info *info, eilc_error *err)
{
    const int n = nx, m = ny;
    eilc_dare_info inf = {NAN, NAN, 0};
    if (info)
        *info = inf;
    if (nx < 1 || ny < 1 || nw < 1 || !A || !C || !G || !Q || !R || !P || !K || !Pf)
        return eilc_error_set(err, EILC_ERR_BUG,
                              "eilc_dare_kf: bad arguments (nx %d, ny %d, nw %d, or a NULL matrix)",
                              nx, ny, nw);
    size_t nn = (size_t)n * (size_t)n, mn = (size_t)m * (size_t)n, pn = (size_t)nw * (size_t)n;
    const char *names[] = {"A", "C", "G", "Q", "R"};
    const double *mats[] = {A, C, G, Q, R};
    size_t lens[] = {nn, mn, pn, (size_t)nw * (size_t)nw, (size_t)m * (size_t)m};
    for (int i = 0; i < 5; i++)
        if (!eilc_all_finite(mats[i], (int)lens[i]))
            return eilc_error_set(err, EILC_STATUS_NONFINITE,
                                  "eilc_dare_kf: non-finite entry in %s", names[i]);

    dare_ws ws;
    size_t lwork = 4 * (size_t)n;
    size_t sizes[] = {pn,
                      nn,
                      nn,
                      nn,
                      nn,
                      nn,
                      nn,
                      2 * nn,
                      nn,
                      mn,
                      mn,
                      (size_t)m * (size_t)m,
                      (size_t)m * (size_t)m,
                      mn,
                      (size_t)n,
                      (size_t)n,
                      lwork,
                      (size_t)n};
    double **const parts[] = {&ws.GQ, &ws.GQG, &ws.Ak, &ws.Gk, &ws.Hk,   &ws.Hn,
                              &ws.W,  &ws.X,   &ws.T,  &ws.CP, &ws.M,    &ws.S,
                              &ws.Rf, &ws.KR,  &ws.wr, &ws.wi, &ws.work, &ws.ipiv};
    double *block = eilc_alloc_parts(sizeof sizes / sizeof sizes[0], sizes, parts);
    if (!block)
        return eilc_error_set(err, EILC_ERR_NOMEM, "eilc_dare_kf: no memory for scratch (nx %d)",
                              nx);
    int *ipiv = (int *)(void *)ws.ipiv;
    eilc_error sda = EILC_ERROR_INIT, rec = EILC_ERROR_INIT; /* the doubling's, the fallback's */
    eilc_status st = EILC_OK;
    int piv = 0;

    /* H_0 = G Q G' (the dual control problem's state weight) */
    gemm('N', 'N', n, nw, nw, 1.0, G, Q, 0.0, ws.GQ);
    gemm('N', 'T', n, n, nw, 1.0, ws.GQ, G, 0.0, ws.GQG);
    eilc_small_symmetrize(n, ws.GQG);
    memcpy(ws.Hk, ws.GQG, sizeof(double) * nn);

    /* G_0 = C' R^-1 C by a Cholesky solve (B = C' in the dual); A_0 = A' */
    memcpy(ws.Rf, R, sizeof(double) * (size_t)m * (size_t)m);
    if ((st = eilc_dpotrf('L', m, ws.Rf, m, &piv)) != EILC_OK) {
        st = eilc_error_set(err, st, "eilc_dare_kf: R is not positive definite (pivot %d)", piv);
        goto done;
    }
    memcpy(ws.M, C, sizeof(double) * mn);
    if ((st = eilc_dpotrs('L', m, n, ws.Rf, m, ws.M, m)) != EILC_OK) {
        st = eilc_error_set(err, st, "eilc_dare_kf: dpotrs on R failed");
        goto done;
    }
    gemm('T', 'N', n, n, m, 1.0, C, ws.M, 0.0, ws.Gk);
    eilc_small_symmetrize(n, ws.Gk);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            EILC_AT(ws.Ak, n, i, j) = EILC_AT(A, n, j, i);

    /* SDA (Chu, Fan & Lin 2005, eq. 2.4): with W = I + G_k H_k,
     *   A_{k+1} = A_k W^-1 A_k,  G_{k+1} = G_k + A_k W^-1 G_k A_k',  H_{k+1} = H_k + A_k' H_k W^-1
     * A_k H_k is the Riccati recursion from P = 0 after 2^k steps; H_k -> P quadratically. */
    double step = INFINITY;
    int converged = 0;
    while (!converged && inf.iterations < DARE_MAX_DOUBLINGS) {
        inf.iterations++;
        set_identity(n, ws.W);
        gemm('N', 'N', n, n, n, 1.0, ws.Gk, ws.Hk, 1.0, ws.W);
        double *X1 = ws.X, *X2 = ws.X + nn; /* [X1 X2] = W^-1 [A_k G_k] by LU */
        memcpy(X1, ws.Ak, sizeof(double) * nn);
        memcpy(X2, ws.Gk, sizeof(double) * nn);
        st = eilc_dgesv(n, 2 * n, ws.W, n, ipiv, ws.X, n);
        if (st != EILC_OK) {
            if (st == EILC_STATUS_SINGULAR)
                st = EILC_STATUS_NO_SOLUTION;
            st = eilc_error_set(&sda, st,
                                "eilc_dare_kf: no stabilising solution: I + G_k H_k singular "
                                "(dgesv) at doubling %d",
                                inf.iterations);
            goto fallback;
        }
        gemm('N', 'N', n, n, n, 1.0, ws.Hk, X1, 0.0, ws.T);
        memcpy(ws.Hn, ws.Hk, sizeof(double) * nn);
        gemm('T', 'N', n, n, n, 1.0, ws.Ak, ws.T, 1.0, ws.Hn); /* H_{k+1} */
        gemm('N', 'T', n, n, n, 1.0, X2, ws.Ak, 0.0, ws.T);
        gemm('N', 'N', n, n, n, 1.0, ws.Ak, ws.T, 1.0, ws.Gk); /* G_{k+1} */
        gemm('N', 'N', n, n, n, 1.0, ws.Ak, X1, 0.0, ws.T);
        memcpy(ws.Ak, ws.T, sizeof(double) * nn); /* A_{k+1} */
        eilc_small_symmetrize(n, ws.Gk);
        eilc_small_symmetrize(n, ws.Hn);
        cblas_daxpy(n * n, -1.0, ws.Hn, 1, ws.Hk, 1);
        double hnorm = cblas_dnrm2(n * n, ws.Hn, 1);
        step = cblas_dnrm2(n * n, ws.Hk, 1) / hnorm;
        memcpy(ws.Hk, ws.Hn, sizeof(double) * nn);
        if (!eilc_all_finite(ws.Hk, (int)nn) || !eilc_all_finite(ws.Ak, (int)nn) ||
            !eilc_all_finite(ws.Gk, (int)nn)) {
            st = eilc_error_set(&sda, EILC_STATUS_NO_SOLUTION,
                                "eilc_dare_kf: no stabilising solution: the doubling diverged at "
                                "step %d ((A, C) not detectable: an unstable mode of A is not "
                                "seen by C)",
                                inf.iterations);
            goto fallback;
        }
        converged = hnorm == 0.0 || step <= DARE_STEP_TOL;
    }
    if (!converged) {
        st = eilc_error_set(&sda, EILC_STATUS_NO_SOLUTION,
                            "eilc_dare_kf: no stabilising solution: no convergence in %d "
                            "doublings (relative change %.3g; a mode of A on the unit circle not "
                            "detectable from C or not stabilisable by G Q G')",
                            DARE_MAX_DOUBLINGS, step);
        goto fallback;
    }

    memcpy(P, ws.Hk, sizeof(double) * nn); /* X = H */
    st = finish(n, m, A, C, R, P, K, Pf, &ws, &inf, &sda, lwork);
fallback:
    if (st == EILC_STATUS_NO_SOLUTION) {
        /* no stabilising solution from the doubling: the filter's own recursion from P = I */
        eilc_dare_info rinf = inf;
        int steps = 0;
        if (recursion(n, m, A, C, R, P, &ws, &steps, &rec) == EILC_OK &&
            finish(n, m, A, C, R, P, K, Pf, &ws, &rinf, &rec, lwork) == EILC_OK) {
            inf = rinf;
            st = EILC_OK;
            goto done;
        }
        st = eilc_error_set(err, EILC_STATUS_NO_SOLUTION,
                            "%s; the Kalman filter's covariance recursion from P = I did not "
                            "reach one either (%d steps)",
                            eilc_error_text(&sda), steps);
    } else if (st != EILC_OK) {
        st = eilc_error_set(err, st, "%s", eilc_error_text(&sda));
    }
done:
    if (info)
        *info = inf;
    eilc_error_free(&sda);
    eilc_error_free(&rec);
    eilc_free(block);
    return st;
}

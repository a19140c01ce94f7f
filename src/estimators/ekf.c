/* Extended Kalman filter: measurement update (Joseph form) and time update (ekf.h). */
#include "estimators/ekf.h"

#include <string.h>

#include "math/avx2.h"
#include "math/linalg.h"


enum { NPARTS = 16 };

/* The doubles of each array, in the order of the struct:
 * x | P | K | Q | R | H | PHt | S | HP | IKH | T1 | T2 | KR | yhat | F | xn */
static void part_sizes(const eilc_model *model, size_t sizes[NPARTS])
{
    size_t nx = (size_t)model->nx, ny = (size_t)model->ny, nw = (size_t)model->nw;
    const size_t s[NPARTS] = {nx,      nx * nx, nx * ny, nw * nw, ny * ny, ny * nx,
                              nx * ny, ny * ny, ny * nx, nx * nx, nx * nx, nx * nx,
                              nx * ny, ny,      nx * nx, nx};
    memcpy(sizes, s, sizeof s);
}

size_t eilc_ekf_bytes(const eilc_model *model)
{
    size_t sizes[NPARTS], total = 0;
    part_sizes(model, sizes);
    for (int i = 0; i < NPARTS; i++)
        total += sizes[i];
    return sizeof(double) * total;
}

eilc_status eilc_ekf_alloc(eilc_ekf *ekf, const eilc_model *model)
{
    memset(ekf, 0, sizeof *ekf);
    ekf->model = *model;
    ekf->nx = model->nx;
    ekf->ny = model->ny;
    ekf->nw = model->nw;
    size_t sizes[NPARTS];
    part_sizes(model, sizes);
    double **const parts[NPARTS] = {&ekf->x,   &ekf->P,    &ekf->K,  &ekf->Q,   &ekf->R,  &ekf->H,
                                    &ekf->PHt, &ekf->S,    &ekf->HP, &ekf->IKH, &ekf->T1, &ekf->T2,
                                    &ekf->KR,  &ekf->yhat, &ekf->F,  &ekf->xn};
    ekf->block = eilc_alloc_parts(NPARTS, sizes, parts);
    if (!ekf->block)
        return EILC_ERR_NOMEM;
    ekf->avx2 = eilc_avx2_available();
    return EILC_OK;
}

void eilc_ekf_free(eilc_ekf *ekf)
{
    eilc_free(ekf->block);
    memset(ekf, 0, sizeof *ekf);
}

void eilc_ekf_reset(eilc_ekf *ekf, const double *x0, const double *P0)
{
    memcpy(ekf->x, x0, sizeof(double) * (size_t)ekf->nx);
    memcpy(ekf->P, P0, sizeof(double) * (size_t)ekf->nx * (size_t)ekf->nx);
}

/* The filter's arrays as one measurement or time update uses them. The full updates for the
 * joint's sizes (4 states, 2 outputs, 1 noise) get them on the stack, so that the compiler keeps
 * them in registers, and copy the state, covariance and outputs in and out; the other sizes work
 * in the filter's own arrays. (The joint's pattern updates, measure_joint and predict_cov_joint,
 * read and write the filter's arrays directly.) */
typedef struct {
    double *x, *P, *K, *S, *yhat;                /* the filter's state and what it shows */
    double *H, *PHt, *HP, *IKH, *T1, *T2, *KR, *F, *xn; /* scratch */
} ekf_arrays;

static ekf_arrays own_arrays(eilc_ekf *ekf)
{
    return (ekf_arrays){.x = ekf->x, .P = ekf->P, .K = ekf->K, .S = ekf->S, .yhat = ekf->yhat,
                        .H = ekf->H, .PHt = ekf->PHt, .HP = ekf->HP, .IKH = ekf->IKH,
                        .T1 = ekf->T1, .T2 = ekf->T2, .KR = ekf->KR, .F = ekf->F, .xn = ekf->xn};
}

/* H = dh/dx and yhat = h at x_hat(t|t-1) */
static void measure_model(const eilc_model *m, const double *x, const double *in, double *yhat,
                          double *H)
{
    if (m->h_jac)
        m->h_jac(m->ctx, x, in, yhat, H);
    else {
        m->jac_h(m->ctx, x, in, H);
        m->h(m->ctx, x, in, yhat);
    }
}

/* The bodies take the dimensions as arguments and are inlined into dispatchers, so that the
 * common sizes (the joint: nx = 4, ny = 2) compile to unrolled code. H and yhat are given. */
EILC_SMALL_INLINE eilc_status measure(const eilc_ekf *ekf, const ekf_arrays *a, const double *y,
                                      const int nx, const int ny)
{
    double *H = a->H, *PHt = a->PHt, *S = a->S, *HP = a->HP, *IKH = a->IKH;
    double *T1 = a->T1, *T2 = a->T2, *KR = a->KR, *yhat = a->yhat;
    double *P = a->P, *K = a->K, *x = a->x;

    /* innovation covariance S = H P H' + R */
    eilc_small_mul_nt(nx, nx, ny, P, H, PHt);
    eilc_small_mul(ny, nx, ny, H, PHt, S);
    for (int i = 0; i < ny * ny; i++)
        S[i] += ekf->R[i];
    eilc_small_symmetrize(ny, S);

    /* K = P H' S^-1: solve S K' = H P (S symmetric, H P = (P H')') by Cholesky */
    if (eilc_small_chol(ny, S) != EILC_OK)
        return EILC_STATUS_NOT_PD;
    for (int i = 0; i < ny; i++)
        for (int j = 0; j < nx; j++)
            EILC_AT(HP, ny, i, j) = EILC_AT(PHt, nx, j, i);
    eilc_small_chol_solve(ny, S, nx, HP);
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            EILC_AT(K, nx, i, j) = EILC_AT(HP, ny, j, i);

    /* x_hat(t|t) = x_hat(t|t-1) + K (y - h(x_hat(t|t-1))) */
    for (int j = 0; j < ny; j++) {
        double innov = y[j] - yhat[j];
        for (int i = 0; i < nx; i++)
            x[i] += EILC_AT(K, nx, i, j) * innov;
    }

    /* Joseph form: P = (I - K H) P (I - K H)' + K R K' */
    eilc_small_mul(nx, ny, nx, K, H, IKH);
    for (int i = 0; i < nx * nx; i++)
        IKH[i] = -IKH[i];
    for (int i = 0; i < nx; i++)
        EILC_AT(IKH, nx, i, i) += 1.0;
    eilc_small_mul(nx, nx, nx, IKH, P, T1);
    eilc_small_mul_nt(nx, nx, nx, T1, IKH, T2);
    eilc_small_mul(nx, ny, ny, K, ekf->R, KR);
    eilc_small_mul_nt(nx, ny, nx, KR, K, T1);
    for (int i = 0; i < nx * nx; i++)
        P[i] = T2[i] + T1[i];
    eilc_small_symmetrize(nx, P);
    return EILC_OK;
}

/* The joint's H (2 outputs, 4 states): its first row is (0, 1, 0, 0) (y0 = qm); with R
 * diagonal as well, measure_joint below leaves out the products with those exact zeros and
 * takes v for 1.0 v, keeping each remaining sum's operands and order. A sum that starts at +0
 * and only adds is never -0, so adding a +-0 product (of a finite factor) changes nothing: the
 * answer is the full update's to the bit. The pattern is checked on each H (h_pattern), never
 * assumed. */
static bool h_pattern(const double *H, const double *R)
{
    return EILC_AT(H, 2, 0, 0) == 0.0 && EILC_AT(H, 2, 0, 1) == 1.0 &&
           EILC_AT(H, 2, 0, 2) == 0.0 && EILC_AT(H, 2, 0, 3) == 0.0 &&
           EILC_AT(R, 2, 0, 1) == 0.0 && EILC_AT(R, 2, 1, 0) == 0.0;
}

/* Two rows of a column, loaded, stored and broadcast (eilc_pair: each lane's arithmetic is the
 * scalar's). The 4 x 4 matrices below are held as columns of two pairs, rows 0-1 and 2-3. */
typedef eilc_pair pair;

static inline pair load2(const double *p)
{
    pair v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline void store2(double *p, pair v)
{
    memcpy(p, &v, sizeof v);
}

static inline pair splat(double v)
{
    return (pair){v, v};
}

EILC_SMALL_INLINE void load_cov(const double *P, pair C[4][2])
{
    for (int j = 0; j < 4; j++)
        for (int h = 0; h < 2; h++)
            C[j][h] = load2(P + 4 * j + 2 * h);
}

EILC_SMALL_INLINE void store_cov(pair C[4][2], double *P)
{
    for (int j = 0; j < 4; j++)
        for (int h = 0; h < 2; h++)
            store2(P + 4 * j + 2 * h, C[j][h]);
}

/* eilc_small_symmetrize on column pairs: P(i, j) = P(j, i) = (P(i, j) + P(j, i))/2 off the
 * diagonal. The diagonal blocks (rows and columns 0-1, 2-3) have one such pair each; the block
 * of rows 0-1, columns 2-3 is averaged with the transpose of the one below, which becomes its
 * transpose. */
EILC_SMALL_INLINE void symmetrize_cov(pair A[4][2], pair S[4][2])
{
    for (int b = 0; b < 2; b++) {
        const pair *c0 = A[2 * b], *c1 = A[2 * b + 1];
        const double s = 0.5 * (c0[b][1] + c1[b][0]);
        S[2 * b][b] = (pair){c0[b][0], s};
        S[2 * b + 1][b] = (pair){s, c1[b][1]};
    }
    for (int c = 2; c < 4; c++) {
        const pair v = splat(0.5) * (A[c][0] + (pair){A[0][1][c - 2], A[1][1][c - 2]});
        S[c][0] = v;
        S[0][1][c - 2] = v[0];
        S[1][1][c - 2] = v[1];
    }
}

/* The 2 x 2 Cholesky factor (l00, l10, l11) of S = [s00 s01; s1(0) s1(1)] symmetrised, its
 * off-diagonal (s1(0) + s01)/2, as eilc_small_symmetrize and eilc_small_chol compute them;
 * false when a pivot is not positive or not finite. */
EILC_SMALL_INLINE bool chol2(double s00, double s01, eilc_pair s1, double L[3])
{
    const double sym = 0.5 * (s1[0] + s01);
    if (!(s00 > 0.0) || !isfinite(s00))
        return false;
    const double l00 = sqrt(s00), l10 = sym / l00, d = s1[1] - l10 * l10;
    if (!(d > 0.0) || !isfinite(d))
        return false;
    L[0] = l00;
    L[1] = l10;
    L[2] = sqrt(d);
    return true;
}

/* measure() for nx = 4, ny = 2 and h_pattern, written out in the operation order of
 * eilc_small_mul, _nt, _symmetrize, _chol and _chol_solve, two rows at a time. The products
 * left out are of P, P H' and K: exact only while those are finite. Each is, when the result is
 * (a non-finite P(a, b) makes column b of (I - K H) P and so all of the new P non-finite; a
 * non-finite column 1 of P H' makes S(1, 1) and the second pivot non-finite), so a failed pivot
 * or a non-finite K or P returns false with the filter untouched, and the caller runs the full
 * update, which gives the full update's status and arrays. On true, K, x, P, S (its factor)
 * and yhat are stored. */
EILC_SMALL_INLINE bool measure_joint(eilc_ekf *ekf, const double H[8], const double yhat[2],
                                     const double *y)
{
    const double *R = ekf->R;
    const pair zero = splat(0.0);
    pair P[4][2];
    load_cov(ekf->P, P);
    const double h1[4] = {EILC_AT(H, 2, 1, 0), EILC_AT(H, 2, 1, 1), EILC_AT(H, 2, 1, 2),
                          EILC_AT(H, 2, 1, 3)};
    /* P H': column 0 is P's column 1 (0 + P(i, 1)) */
    pair pht0[2], pht1[2];
    for (int h = 0; h < 2; h++) {
        pht0[h] = zero + P[1][h];
        pht1[h] = zero;
        for (int p = 0; p < 4; p++)
            pht1[h] += P[p][h] * splat(h1[p]);
    }
    /* S = H P H' + R, its row 0 that of P H'; (S(1, 0), S(1, 1)) side by side */
    const double s00 = (0.0 + pht0[0][1]) + R[0], s01 = (0.0 + pht1[0][1]) + R[2];
    pair s1 = zero;
    for (int p = 0; p < 4; p++)
        s1 += splat(h1[p]) * (pair){pht0[p / 2][p % 2], pht1[p / 2][p % 2]};
    s1 += (pair){R[1], R[3]};

    /* S = L L' (the 2 x 2 Cholesky), then K' = L'^-1 L^-1 H P, two columns of K' at a time */
    double L[3];
    if (!chol2(s00, s01, s1, L))
        return false;
    const double l00 = L[0], l10 = L[1], l11 = L[2];
    pair k0[2], k1[2];
    for (int h = 0; h < 2; h++) {
        pair b0 = pht0[h] / splat(l00);
        pair b1 = (pht1[h] - splat(l10) * b0) / splat(l11);
        b1 = b1 / splat(l11);
        k0[h] = (b0 - splat(l10) * b1) / splat(l00);
        k1[h] = b1;
    }

    /* x_hat(t|t) = x_hat(t|t-1) + K (y - h(x_hat(t|t-1))) */
    const double innov0 = y[0] - yhat[0], innov1 = y[1] - yhat[1];
    pair x[2];
    for (int h = 0; h < 2; h++)
        x[h] = (load2(ekf->x + 2 * h) + k0[h] * splat(innov0)) + k1[h] * splat(innov1);

    /* Joseph form: M = I - K H (K H's column 1 is K's column 0 plus K(:, 1) H(1, 1)); the 1 is
     * added to the diagonal lane and -0 (which changes nothing) to the other */
    pair M[4][2];
    for (int j = 0; j < 4; j++)
        for (int h = 0; h < 2; h++) {
            const pair kh = (j == 1 ? zero + k0[h] : zero) + k1[h] * splat(h1[j]);
            M[j][h] = -kh;
        }
    for (int j = 0; j < 4; j++)
        M[j][j / 2] += j % 2 ? (pair){-0.0, 1.0} : (pair){1.0, -0.0};
    /* P = M P M' + K R K' (K R = (K(:, 0) R(0, 0), K(:, 1) R(1, 1))) */
    pair T1[4][2], Pn[4][2];
    for (int j = 0; j < 4; j++)
        for (int h = 0; h < 2; h++) {
            pair s = zero;
            for (int p = 0; p < 4; p++)
                s += M[p][h] * splat(P[j][p / 2][p % 2]);
            T1[j][h] = s;
        }
    pair kr0[2], kr1[2];
    for (int h = 0; h < 2; h++) {
        kr0[h] = zero + k0[h] * splat(R[0]);
        kr1[h] = zero + k1[h] * splat(R[3]);
    }
    for (int j = 0; j < 4; j++)
        for (int h = 0; h < 2; h++) {
            pair s = zero;
            for (int p = 0; p < 4; p++)
                s += T1[p][h] * splat(M[p][j / 2][j % 2]);
            const pair krk = (zero + kr0[h] * splat(k0[j / 2][j % 2])) +
                             kr1[h] * splat(k1[j / 2][j % 2]);
            Pn[j][h] = s + krk;
        }
    pair Ps[4][2];
    symmetrize_cov(Pn, Ps);
    /* v 0 is +-0 for a finite v and NaN otherwise */
    pair finite = zero;
    for (int h = 0; h < 2; h++)
        finite += (k0[h] + k1[h]) * zero;
    for (int j = 0; j < 4; j++)
        finite += (Ps[j][0] + Ps[j][1]) * zero;
    if (!(finite[0] + finite[1] == 0.0))
        return false;

    /* what the filter shows: S (its factor), yhat, K, x_hat(t|t), P(t|t) */
    const double Lf[4] = {l00, l10, 0.0, l11};
    memcpy(ekf->S, Lf, sizeof Lf);
    memcpy(ekf->yhat, yhat, sizeof(double) * 2);
    for (int h = 0; h < 2; h++) {
        store2(ekf->K + 2 * h, k0[h]);
        store2(ekf->K + 4 + 2 * h, k1[h]);
        store2(ekf->x + 2 * h, x[h]);
    }
    store_cov(Ps, ekf->P);
    return true;
}

/* The AVX2 kernels: measure_joint and predict_cov_joint with a column of a 4 x 4 matrix in one
 * quad (4 doubles, lane i row i) instead of two pairs. Each lane's operations are the portable
 * kernels': the same operands in the same order, each sum, product, quotient and square root
 * rounded on its own (vector arithmetic rounds each lane as the scalar does; target "avx2"
 * has no fused multiply-add, so no a b + c can be contracted to one: objdump shows no
 * vfmadd), so both give the same bits. eilc_ekf_alloc chooses them once (ekf->avx2) when the processor has AVX2. They need
 * GCC 12 or Clang (__builtin_shufflevector); elsewhere the portable kernels alone are built. */
#if EILC_HAVE_AVX2
/* math/avx2.h's pieces under the kernels' short names */
#define SHUFFLE __builtin_shufflevector
typedef eilc_quad quad;
#define load4 eilc_quad_load
#define store4 eilc_quad_store
#define splat4 eilc_quad_splat

/* symmetrize_cov on columns: S = (A + A')/2 off the diagonal, A's diagonal kept. Entry (i, j)
 * is 0.5 (A(i, j) + A(j, i)), entry (j, i) 0.5 (A(j, i) + A(i, j)), the same number (a sum's
 * operands commute; a NaN's payload may not, which C fixes in neither kernel: the compiler
 * may swap a sum's operands. A NaN in P is an error to every caller). */
EILC_AVX2_INLINE void symmetrize_quad(const quad A[4], quad S[4])
{
    const quad u0 = SHUFFLE(A[0], A[1], 0, 4, 2, 6), u1 = SHUFFLE(A[0], A[1], 1, 5, 3, 7);
    const quad u2 = SHUFFLE(A[2], A[3], 0, 4, 2, 6), u3 = SHUFFLE(A[2], A[3], 1, 5, 3, 7);
    const quad At[4] = {SHUFFLE(u0, u2, 0, 1, 4, 5), SHUFFLE(u1, u3, 0, 1, 4, 5),
                        SHUFFLE(u0, u2, 2, 3, 6, 7), SHUFFLE(u1, u3, 2, 3, 6, 7)};
    quad v[4];
    for (int j = 0; j < 4; j++)
        v[j] = splat4(0.5) * (A[j] + At[j]);
    S[0] = SHUFFLE(v[0], A[0], 4, 1, 2, 3);
    S[1] = SHUFFLE(v[1], A[1], 0, 5, 2, 3);
    S[2] = SHUFFLE(v[2], A[2], 0, 1, 6, 3);
    S[3] = SHUFFLE(v[3], A[3], 0, 1, 2, 7);
}

/* True when the sum of the n quads' lanes, times 0, is +-0: every lane is finite then (an Inf
 * or NaN, or a sum that overflows, makes NaN; a false is safe: the callers then take a path
 * that gives the same bits). */
EILC_AVX2_INLINE bool sum_finite4(const quad *v, int n)
{
    quad acc = v[0];
    for (int i = 1; i < n; i++)
        acc += v[i];
    const eilc_pair a = SHUFFLE(acc, acc, 0, 1) + SHUFFLE(acc, acc, 2, 3);
    return (a[0] + a[1]) * 0.0 == 0.0;
}

/* measure_joint, a column a quad, with the same checks; the last (K and P(t|t) finite) as a
 * sum of them all, which may give up where measure_joint does not (a sum overflows): the full
 * update then gives the same answer. */
EILC_AVX2 bool measure_joint_avx2(eilc_ekf *ekf, const double H[8], const double yhat[2],
                                 const double *y)
{
    const double *R = ekf->R, *P = ekf->P;
    const quad zero = splat4(0.0);
    const eilc_pair zero2 = {0.0, 0.0};
    quad Pc[4];
    for (int j = 0; j < 4; j++)
        Pc[j] = load4(P + 4 * j);
    const quad Ha = load4(H), Hb = load4(H + 4);
    const double h1[4] = {H[1], H[3], H[5], H[7]};
    /* P H' */
    const quad pht0 = zero + Pc[1];
    quad pht1 = zero;
    for (int p = 0; p < 4; p++)
        pht1 += Pc[p] * splat4(h1[p]);
    /* S = H P H' + R: (S(1, 0), S(1, 1)) = sum over p of H(1, p) (P H'(p, 0), P H'(p, 1)),
     * p = 0, 2 in the low pair, p = 1, 3 in the high */
    const double s00 = (0.0 + pht0[1]) + R[0], s01 = (0.0 + pht1[1]) + R[2];
    const quad lo = SHUFFLE(Ha, Hb, 1, 1, 5, 5) * SHUFFLE(pht0, pht1, 0, 4, 2, 6);
    const quad hi = SHUFFLE(Ha, Hb, 3, 3, 7, 7) * SHUFFLE(pht0, pht1, 1, 5, 3, 7);
    eilc_pair s1 = zero2 + SHUFFLE(lo, lo, 0, 1);
    s1 += SHUFFLE(hi, hi, 0, 1);
    s1 += SHUFFLE(lo, lo, 2, 3);
    s1 += SHUFFLE(hi, hi, 2, 3);
    s1 += (eilc_pair){R[1], R[3]};

    /* S = L L', K' = L'^-1 L^-1 H P */
    double L[3];
    if (!chol2(s00, s01, s1, L))
        return false;
    const double l00 = L[0], l10 = L[1], l11 = L[2];
    const quad b0 = pht0 / splat4(l00);
    quad b1 = (pht1 - splat4(l10) * b0) / splat4(l11);
    b1 = b1 / splat4(l11);
    double K[8];
    const quad k0 = (b0 - splat4(l10) * b1) / splat4(l00), k1 = b1;
    store4(K, k0);
    store4(K + 4, k1);

    /* x_hat(t|t) = x_hat(t|t-1) + K (y - h(x_hat(t|t-1))) */
    const double innov0 = y[0] - yhat[0], innov1 = y[1] - yhat[1];
    const quad x = (load4(ekf->x) + k0 * splat4(innov0)) + k1 * splat4(innov1);

    /* Joseph form: M = I - K H, P = M P M' + K R K' */
    double M[16];
    for (int j = 0; j < 4; j++) {
        const quad kh = (j == 1 ? zero + k0 : zero) + k1 * splat4(h1[j]);
        quad one = splat4(-0.0);
        one[j] = 1.0;
        store4(M + 4 * j, -kh + one);
    }
    quad T1[4], Pn[4];
    for (int j = 0; j < 4; j++) {
        quad s = zero;
        for (int p = 0; p < 4; p++)
            s += load4(M + 4 * p) * splat4(P[4 * j + p]);
        T1[j] = s;
    }
    const quad kr0 = zero + k0 * splat4(R[0]), kr1 = zero + k1 * splat4(R[3]);
    for (int j = 0; j < 4; j++) {
        quad s = zero;
        for (int p = 0; p < 4; p++)
            s += T1[p] * splat4(M[4 * p + j]);
        const quad krk = (zero + kr0 * splat4(K[j])) + kr1 * splat4(K[4 + j]);
        Pn[j] = s + krk;
    }
    quad Ps[6];
    symmetrize_quad(Pn, Ps);
    Ps[4] = k0;
    Ps[5] = k1;
    if (!sum_finite4(Ps, 6))
        return false;

    /* what the filter shows: S (its factor), yhat, K, x_hat(t|t), P(t|t) */
    const double Lf[4] = {l00, l10, 0.0, l11};
    memcpy(ekf->S, Lf, sizeof Lf);
    memcpy(ekf->yhat, yhat, sizeof(double) * 2);
    memcpy(ekf->K, K, sizeof K);
    store4(ekf->x, x);
    for (int j = 0; j < 4; j++)
        store4(ekf->P + 4 * j, Ps[j]);
    return true;
}
#endif

/* The full updates kept out of line, so that the one around measure_joint stays small (its
 * registers saved and its stack frame are paid on every call). */
#if defined(__GNUC__)
#define EKF_OUT_OF_LINE static __attribute__((noinline))
#else
#define EKF_OUT_OF_LINE static
#endif

/* measure() for nx = 4, ny = 2 on the stack, H and yhat given */
EKF_OUT_OF_LINE eilc_status measure_fixed(eilc_ekf *ekf, double H[8], double yhat[2],
                                          const double *y)
{
    double x[4], P[16], K[8], S[4], PHt[8], HP[8], IKH[16], T1[16], T2[16], KR[8];
    memcpy(x, ekf->x, sizeof x);
    memcpy(P, ekf->P, sizeof P);
    const ekf_arrays a = {.x = x, .P = P, .K = K, .S = S, .yhat = yhat, .H = H, .PHt = PHt,
                          .HP = HP, .IKH = IKH, .T1 = T1, .T2 = T2, .KR = KR};
    const eilc_status st = measure(ekf, &a, y, 4, 2);
    /* what the filter shows: S (its factor), yhat, and on success K, x_hat(t|t), P(t|t) */
    memcpy(ekf->S, S, sizeof S);
    memcpy(ekf->yhat, yhat, sizeof(double) * 2);
    if (st == EILC_OK) {
        memcpy(ekf->K, K, sizeof K);
        memcpy(ekf->x, x, sizeof x);
        memcpy(ekf->P, P, sizeof P);
    }
    return st;
}

/* measure() for the other sizes, in the filter's own arrays */
EKF_OUT_OF_LINE eilc_status measure_general(eilc_ekf *ekf, const double *y, const double *in)
{
    const ekf_arrays a = own_arrays(ekf);
    measure_model(&ekf->model, a.x, in, a.yhat, a.H);
    return measure(ekf, &a, y, ekf->nx, ekf->ny);
}

/* measure_joint in the kernel eilc_ekf_alloc chose */
EILC_SMALL_INLINE bool joint_kernel(eilc_ekf *ekf, const double H[8], const double yhat[2],
                                    const double *y)
{
#if EILC_HAVE_AVX2
    if (ekf->avx2)
        return measure_joint_avx2(ekf, H, yhat, y);
#endif
    return measure_joint(ekf, H, yhat, y);
}

eilc_status eilc_ekf_measure(eilc_ekf *ekf, const double *y, const double *in)
{
    const eilc_model *m = &ekf->model;
    if (ekf->nx == 4 && ekf->ny == 2) {
        double H[8], yhat[2];
        measure_model(m, ekf->x, in, yhat, H);
        if (h_pattern(H, ekf->R) && joint_kernel(ekf, H, yhat, y))
            return EILC_OK;
        return measure_fixed(ekf, H, yhat, y);
    }
    return measure_general(ekf, y, in);
}

/* The joint's F (4 states): its first two rows are those of the Euler-discretised double
 * integrators (F(0, 1) = F(0, 3) = F(1, 0) = F(1, 2) = 0) and G = (0, 0, 0, g). With jp the
 * products with those exact zeros are left out: each is +-0, and adding +-0 to these sums
 * (each starts at +0 and only adds, so it is never -0) changes nothing; the answer is the full
 * product's to the bit. The zeros are checked on each F (f_pattern), never assumed. */
#define F_ZERO(i, j) (((i) == 0 && ((j) == 1 || (j) == 3)) || ((i) == 1 && ((j) == 0 || (j) == 2)))

static bool f_pattern(const double *F, const double *G)
{
    return EILC_AT(F, 4, 0, 1) == 0.0 && EILC_AT(F, 4, 0, 3) == 0.0 &&
           EILC_AT(F, 4, 1, 0) == 0.0 && EILC_AT(F, 4, 1, 2) == 0.0 && G[0] == 0.0 &&
           G[1] == 0.0 && G[2] == 0.0;
}

EILC_SMALL_INLINE void predict_cov(const eilc_ekf *ekf, const ekf_arrays *a, const int nx,
                                   const int nw, const bool jp)
{
    double *T1 = a->T1, *T2 = a->T2, *F = a->F, *P = a->P;
    const double *G = ekf->model.G;
    /* P(t+1|t) = F P F' + G Q G' (the products in the order of eilc_small_mul, _nt) */
    for (int j = 0; j < nx; j++)
        for (int i = 0; i < nx; i++) {
            double s = 0.0;
            for (int p = 0; p < nx; p++)
                if (!(jp && F_ZERO(i, p)))
                    s += EILC_AT(F, nx, i, p) * EILC_AT(P, nx, p, j);
            EILC_AT(T1, nx, i, j) = s;
        }
    for (int j = 0; j < nx; j++)
        for (int i = 0; i < nx; i++) {
            double s = 0.0;
            for (int p = 0; p < nx; p++)
                if (!(jp && F_ZERO(j, p)))
                    s += EILC_AT(T1, nx, i, p) * EILC_AT(F, nx, j, p);
            EILC_AT(T2, nx, i, j) = s;
        }
    for (int i = 0; i < nw; i++)
        for (int j = 0; j < nw; j++) {
            double q = EILC_AT(ekf->Q, nw, i, j);
            if (q == 0.0)
                continue;
            for (int c = 0; c < nx; c++)
                for (int r = 0; r < nx; r++)
                    if (!(jp && (r < 3 || c < 3)))
                        EILC_AT(T2, nx, r, c) += EILC_AT(G, nx, r, i) * q * EILC_AT(G, nx, c, j);
        }
    memcpy(P, T2, sizeof(double) * (size_t)nx * (size_t)nx);
    eilc_small_symmetrize(nx, P);
}

/* predict_cov(jp = true) for the joint's F with F(0, 0) = F(1, 1) = 1 (checked on each F, as
 * the zeros are; 1 v is v for every v), two rows at a time: rows 0-1 of F P are
 * P(0:1, j) + (F(0, 2), F(1, 3)) P(2:3, j), rows 2-3 the full sums; columns 0 and 1 of (F P) F'
 * take two terms each. The same operations as predict_cov, lane by lane. */
static bool f_ones(const double *F)
{
    return EILC_AT(F, 4, 0, 0) == 1.0 && EILC_AT(F, 4, 1, 1) == 1.0;
}

static void predict_cov_joint(eilc_ekf *ekf, const double F[16])
{
    const pair zero = splat(0.0);
    const pair f02_13 = {EILC_AT(F, 4, 0, 2), EILC_AT(F, 4, 1, 3)};
    pair P[4][2], T1[4][2], T2[4][2], Ps[4][2];
    load_cov(ekf->P, P);
    for (int j = 0; j < 4; j++) {
        T1[j][0] = (zero + P[j][0]) + f02_13 * P[j][1];
        pair s = zero;
        for (int p = 0; p < 4; p++)
            s += load2(F + 4 * p + 2) * splat(P[j][p / 2][p % 2]);
        T1[j][1] = s;
    }
    for (int h = 0; h < 2; h++) {
        T2[0][h] = (zero + T1[0][h]) + T1[2][h] * splat(EILC_AT(F, 4, 0, 2));
        T2[1][h] = (zero + T1[1][h]) + T1[3][h] * splat(EILC_AT(F, 4, 1, 3));
        for (int j = 2; j < 4; j++) {
            pair s = zero;
            for (int p = 0; p < 4; p++)
                s += T1[p][h] * splat(EILC_AT(F, 4, j, p));
            T2[j][h] = s;
        }
    }
    /* + G Q G': with G = (0, 0, 0, g) its entry (3, 3) alone, g q g */
    const double q = ekf->Q[0], g = ekf->model.G[3];
    if (q != 0.0)
        T2[3][1] += (pair){-0.0, g * q * g};
    symmetrize_cov(T2, Ps);
    store_cov(Ps, ekf->P);
}

#if EILC_HAVE_AVX2
/* predict_cov_joint, a column a quad: F P as the full product (((0 + F(:, 0) P(0, j)) +
 * F(:, 1) P(1, j)) + ...), which is predict_cov_joint's to the bit while P is finite: in rows
 * 0-1 the products with F's zeros are +-0 and the ones' 1 v is v, as predict_cov argues; so a
 * P that is not finite returns false, untouched, for predict_cov_joint. (F P) F' and G Q G' as
 * there. */
EILC_AVX2 bool predict_cov_joint_avx2(eilc_ekf *ekf, const double F[16])
{
    const double *P = ekf->P;
    const quad zero = splat4(0.0);
    quad Pc[4], Fc[4], T1[4], T2[4], Ps[4];
    for (int j = 0; j < 4; j++) {
        Pc[j] = load4(P + 4 * j);
        Fc[j] = load4(F + 4 * j);
    }
    if (!sum_finite4(Pc, 4))
        return false;
    for (int j = 0; j < 4; j++) {
        quad s = zero;
        for (int p = 0; p < 4; p++)
            s += Fc[p] * splat4(P[4 * j + p]);
        T1[j] = s;
    }
    T2[0] = (zero + T1[0]) + T1[2] * splat4(EILC_AT(F, 4, 0, 2));
    T2[1] = (zero + T1[1]) + T1[3] * splat4(EILC_AT(F, 4, 1, 3));
    for (int j = 2; j < 4; j++) {
        quad s = zero;
        for (int p = 0; p < 4; p++)
            s += T1[p] * splat4(EILC_AT(F, 4, j, p));
        T2[j] = s;
    }
    const double q = ekf->Q[0], g = ekf->model.G[3];
    if (q != 0.0)
        T2[3] += (quad){-0.0, -0.0, -0.0, g * q * g};
    symmetrize_quad(T2, Ps);
    for (int j = 0; j < 4; j++)
        store4(ekf->P + 4 * j, Ps[j]);
    return true;
}
#endif

/* F = df/dx at (x_hat(t|t), in), and x_hat(t+1|t) = f(x_hat(t|t), in) into xn */
static void predict_model(const eilc_model *m, const double *x, const double *in, double *xn,
                          double *F)
{
    if (m->f_jac)
        m->f_jac(m->ctx, x, in, xn, F);
    else {
        m->jac_f(m->ctx, x, in, F);
        m->f(m->ctx, x, in, xn);
    }
}

/* predict_cov for nx = 4, nw = 1 on the stack, F given */
EKF_OUT_OF_LINE void predict_fixed(eilc_ekf *ekf, double F[16])
{
    double P[16], T1[16], T2[16];
    memcpy(P, ekf->P, sizeof P);
    const ekf_arrays a = {.P = P, .F = F, .T1 = T1, .T2 = T2};
    if (f_pattern(F, ekf->model.G))
        predict_cov(ekf, &a, 4, 1, true);
    else
        predict_cov(ekf, &a, 4, 1, false);
    memcpy(ekf->P, P, sizeof P);
}

/* the time update for the other sizes, in the filter's own arrays */
EKF_OUT_OF_LINE void predict_general(eilc_ekf *ekf, const double *in)
{
    const ekf_arrays a = own_arrays(ekf);
    predict_model(&ekf->model, a.x, in, a.xn, a.F);
    memcpy(a.x, a.xn, sizeof(double) * (size_t)ekf->nx);
    predict_cov(ekf, &a, ekf->nx, ekf->nw, false);
}

void eilc_ekf_predict(eilc_ekf *ekf, const double *in)
{
    if (ekf->nx == 4 && ekf->nw == 1) {
        /* F straight into the filter's F (it shows it), x_hat(t+1|t) beside x_hat(t|t) */
        double *F = ekf->F, xn[4];
        predict_model(&ekf->model, ekf->x, in, xn, F);
        if (f_pattern(F, ekf->model.G) && f_ones(F)) {
#if EILC_HAVE_AVX2
            if (!ekf->avx2 || !predict_cov_joint_avx2(ekf, F))
#endif
                predict_cov_joint(ekf, F);
        } else
            predict_fixed(ekf, F);
        memcpy(ekf->x, xn, sizeof xn);
        return;
    }
    predict_general(ekf, in);
}

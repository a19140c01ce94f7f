/* The fast kernels give the plain products' answer to the bit (numerics.md, Performance): the
 * EKF of the 4-state joint (stack copies, f and F together, F's and G's zeros left out) and the
 * Riccati update (the guard's lane beside the update, the joint loop's zeros left out) are
 * compared with a plain transcription of their definitions here — plain loops in the operation
 * order linalg.h documents for its small kernels, each function of the model called on its
 * own, no lane, no pattern — by memcmp: no tolerance; the EKF also where its pattern updates
 * must hand over to the full one (non-finite and huge covariances, S not positive definite,
 * H, R, F, G off the patterns), double by double with NaN matching NaN; and the models' batch
 * forms (the particle filter's f and h of a whole particle set) with f and h of each state. */
#include "testutil.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "base/rng.h"
#include "estimators/ekf.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "plants/joint/closedloop.h"
#include "plants/joint/joint.h"
#include "plants/lti/lti.h"
#include "fixture_joint.h"


/* The EKF's measurement and time update, plain (docs/definition.md §2: Cholesky gain, Joseph
 * form), on 4 states, 2 measurements, 1 process noise, written here with plain loops: every
 * product a sum from +0 over its inner index ascending; the 2 x 2 Cholesky factorisation, its
 * solves and the symmetrisation are linalg.h's general kernels (eilc_small_chol,
 * eilc_small_chol_solve, eilc_small_symmetrize), which the pattern updates must equal. */

/* C = op(A) op(B), m x n, inner dimension k; op(A) = A' when at (A stored k x m), op(B) = B'
 * when bt (B stored n x k) */
static void ref_mul(int m, int k, int n, const double *A, bool at, const double *B, bool bt,
                    double *C)
{
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int p = 0; p < k; p++)
                s += (at ? EILC_AT(A, k, p, i) : EILC_AT(A, m, i, p)) *
                     (bt ? EILC_AT(B, n, j, p) : EILC_AT(B, k, p, j));
            EILC_AT(C, m, i, j) = s;
        }
}

/* The measurement update with H and yhat = h(x) given: S = H P H' + R (symmetrised), S = L L',
 * K' = S^-1 H P, x += K (y - yhat), P = (I - K H) P (I - K H)' + K R K' (symmetrised). S (its
 * factor, as far as the factorisation got) and yhat are written always; K, x and P only on
 * success. Returns 0, or the Cholesky pivot (1 or 2) that failed (the status NOT_PD). */
static int ref_measure(const double H[8], const double yh[2], const double R[4],
                       const double y[2], double x[4], double P[16], double K[8], double S[4],
                       double yhat[2])
{
    double PHt[8], HP[8], Kn[8], IKH[16], T1[16], T2[16], KR[8], KRK[16];
    ref_mul(4, 4, 2, P, false, H, true, PHt);
    ref_mul(2, 4, 2, H, false, PHt, false, S);
    for (int i = 0; i < 4; i++)
        S[i] += R[i];
    eilc_small_symmetrize(2, S);
    memcpy(yhat, yh, 2 * sizeof(double));
    /* the pivot that fails: the first when S(0,0) is not above 0 or not finite */
    const int first = !(S[0] > 0.0) || !isfinite(S[0]);
    if (eilc_small_chol(2, S) != EILC_OK)
        return first ? 1 : 2;
    for (int i = 0; i < 2; i++) /* H P = (P H')' */
        for (int j = 0; j < 4; j++)
            EILC_AT(HP, 2, i, j) = EILC_AT(PHt, 4, j, i);
    eilc_small_chol_solve(2, S, 4, HP);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 2; j++)
            EILC_AT(Kn, 4, i, j) = EILC_AT(HP, 2, j, i);
    for (int j = 0; j < 2; j++) {
        const double innov = y[j] - yh[j];
        for (int i = 0; i < 4; i++)
            x[i] += EILC_AT(Kn, 4, i, j) * innov;
    }
    ref_mul(4, 2, 4, Kn, false, H, false, IKH); /* I - K H: K H negated, then 1 added */
    for (int i = 0; i < 16; i++)
        IKH[i] = -IKH[i];
    for (int i = 0; i < 4; i++)
        EILC_AT(IKH, 4, i, i) += 1.0;
    ref_mul(4, 4, 4, IKH, false, P, false, T1);
    ref_mul(4, 4, 4, T1, false, IKH, true, T2);
    ref_mul(4, 2, 2, Kn, false, R, false, KR);
    ref_mul(4, 2, 4, KR, false, Kn, true, KRK);
    for (int i = 0; i < 16; i++)
        P[i] = T2[i] + KRK[i];
    eilc_small_symmetrize(4, P);
    memcpy(K, Kn, sizeof Kn);
    return 0;
}

/* ref_measure with H and yhat from the model (jac_h and h apart) */
static int plain_measure(const eilc_model *m, double *x, double *P, const double *R,
                         const double *y, double *K)
{
    double H[8], yh[2], S[4], yhat[2];
    m->jac_h(m->ctx, x, NULL, H);
    m->h(m->ctx, x, NULL, yh);
    return ref_measure(H, yh, R, y, x, P, K, S, yhat);
}

/* The time update: F = df/dx and x = f(x, in) (jac_f and f apart), P = F P F' + G q G'
 * (symmetrised); F is returned. */
static void plain_predict(const eilc_model *m, double *x, double *P, double q, const double *in,
                          double F[16])
{
    double xn[4], T1[16], T2[16];
    m->jac_f(m->ctx, x, in, F);
    m->f(m->ctx, x, in, xn);
    memcpy(x, xn, sizeof xn);
    ref_mul(4, 4, 4, F, false, P, false, T1);
    ref_mul(4, 4, 4, T1, false, F, true, T2);
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++)
            EILC_AT(T2, 4, i, j) += m->G[i] * q * m->G[j];
    memcpy(P, T2, sizeof T2);
    eilc_small_symmetrize(4, P);
}

/* 3000 samples of the joint's EKF on measurements of a trajectory that sweeps the motor
 * velocity through the friction's steep region, with the default noise: x, P, K identical. */
static void test_ekf_joint_bitwise(void **state)
{
    (void)state;
    eilc_joint joint;
    eilc_joint_init(&joint, &fixture_params, 1e-3);
    const eilc_model m = eilc_joint_model(&joint);
    assert_non_null(m.f_jac);
    eilc_ekf ekf;
    assert_int_equal(eilc_ekf_alloc(&ekf, &m), EILC_OK);
    const double q = 1e-6, R[4] = {1e-4, 0.0, 0.0, 1e-4};
    const double x0[4] = {0.01, 0.0, -0.02, 0.0}, P0[16] = {1e-4, 0, 0, 0, 0, 1e-4, 0, 0,
                                                           0,    0, 1e-4, 0, 0, 0, 0, 1e-4};
    ekf.Q[0] = q;
    memcpy(ekf.R, R, sizeof R);
    eilc_ekf_reset(&ekf, x0, P0);
    double x[4], P[16], K[8], F[16], truth[4] = {0, 0, 0, 0};
    memcpy(x, x0, sizeof x);
    memcpy(P, P0, sizeof P);
    eilc_rng g;
    eilc_rng_stream(&g, 7, 0, 0);
    for (long t = 0; t < 3000; t++) {
        double y[2];
        eilc_joint_meas(&joint, truth, y);
        y[0] += 1e-2 * eilc_rng_normal(&g);
        y[1] += 1e-2 * eilc_rng_normal(&g);
        assert_int_equal(eilc_ekf_measure(&ekf, y, NULL), EILC_OK);
        assert_int_equal(plain_measure(&m, x, P, R, y, K), 0);
        if (memcmp(x, ekf.x, sizeof x) || memcmp(P, ekf.P, sizeof P) || memcmp(K, ekf.K, sizeof K))
            fail_msg("t = %ld: the measurement update differs from the plain products", t);
        const double tau = 0.2 * sin(2e-3 * (double)t) + 1e-3 * eilc_rng_normal(&g);
        eilc_ekf_predict(&ekf, &tau);
        plain_predict(&m, x, P, q, &tau, F);
        if (memcmp(x, ekf.x, sizeof x) || memcmp(P, ekf.P, sizeof P) || memcmp(F, ekf.F, sizeof F))
            fail_msg("t = %ld: the time update differs from the plain products", t);
        eilc_joint_step(&joint, truth, tau, truth);
    }
    eilc_ekf_free(&ekf);
}

/* The test model of test_ekf_fallback_bitwise: x+ = F x + a + G w, y = H x + b, every matrix
 * set by the test (F and G to hit the joint's time-update pattern or not, H and R its
 * measurement pattern or not). */
typedef struct {
    double F[16], a[4], H[8], b[2], G[4];
} affine_model;

/* out = M x + off, M rows x 4 */
static void affine_map(int rows, const double *M, const double *off, const double *x,
                       double *out)
{
    for (int i = 0; i < rows; i++) {
        double s = off[i];
        for (int k = 0; k < 4; k++)
            s += EILC_AT(M, rows, i, k) * x[k];
        out[i] = s;
    }
}

static void affine_f(const void *ctx, const double *x, const double *in, double *xn)
{
    (void)in;
    const affine_model *am = ctx;
    affine_map(4, am->F, am->a, x, xn);
}

static void affine_jac_f(const void *ctx, const double *x, const double *in, double *F)
{
    (void)x;
    (void)in;
    memcpy(F, ((const affine_model *)ctx)->F, 16 * sizeof(double));
}

static void affine_h(const void *ctx, const double *x, const double *in, double *y)
{
    (void)in;
    const affine_model *am = ctx;
    affine_map(2, am->H, am->b, x, y);
}

static void affine_jac_h(const void *ctx, const double *x, const double *in, double *H)
{
    (void)x;
    (void)in;
    memcpy(H, ((const affine_model *)ctx)->H, 8 * sizeof(double));
}

/* Equal for this comparison: both NaN (any payload), or the same bits (so +0 and -0 differ). */
static bool same_double(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

static void assert_same(const char *what, long c, int step, const double *got, const double *want,
                        int n)
{
    for (int i = 0; i < n; i++)
        if (!same_double(got[i], want[i]))
            fail_msg("case %ld, step %d: %s[%d] = %.17g, the plain update's %.17g", c, step, what,
                     i, got[i], want[i]);
}

/* A random symmetric 4 x 4: A A' + 1e-6 I scaled (positive definite), or A + A' (indefinite
 * as a rule) */
static void random_cov(eilc_rng *g, double scale, bool definite, double P[16])
{
    double A[16];
    for (int i = 0; i < 16; i++)
        A[i] = eilc_rng_normal(g);
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++) {
            double s = 0.0;
            if (definite) {
                for (int k = 0; k < 4; k++)
                    s += EILC_AT(A, 4, i, k) * EILC_AT(A, 4, j, k);
                s += i == j ? 1e-6 : 0.0;
            } else
                s = EILC_AT(A, 4, i, j) + EILC_AT(A, 4, j, i);
            EILC_AT(P, 4, i, j) = scale * s;
        }
}

static long pick(eilc_rng *g, long n)
{
    return (long)(eilc_rng_uniform(g) * (double)n) % n;
}

/* The joint-size EKF (4 states, 2 outputs, 1 noise) where its pattern updates must hand over
 * to the full one. 20000 cases: P(0|-1) positive definite, or with +-Inf, NaN or +-1e308 in one
 * entry or a symmetric pair, indefinite (S not positive definite at the first or the second
 * pivot), scaled to 1e306 .. 1e308 (the Joseph form overflows), with -0 off the diagonal, or
 * with one variance near 1e308 seen through a subnormal H(1, a) and R(1, 1) (K overflows); H's
 * row 0 (0, 1, 0, 0), with -0 for its zeros, one entry off, or random; R diagonal, with -0 off
 * the diagonal, or correlated; F with the joint's zeros and ones, its zeros with at most one
 * of the ones, the joint's but for one zero, or full; G = (0, 0, 0, g) or fuller; q = 0 or
 * not. Up to three measurement and time updates per case against ref_measure and
 * plain_predict, each double the same (both NaN, or the same bits):
 *   - measurement update: the status (EILC_OK, or EILC_STATUS_NOT_PD exactly when the plain
 *     factorisation fails) and x, P, K, S, yhat; on NOT_PD the filter's contract is S (the
 *     factor as far as it got) and yhat written, x, P, K as they were (K, S, yhat are set to
 *     markers before each update);
 *   - time update (only after EILC_OK with x, P, K finite, as est_kalman.c runs it): x and F;
 *     P the same when the plain P(t+1|t) is finite. When F P overflows (P finite, huge) the
 *     plain products' 0 (+-Inf) = NaN, which the pattern update leaves out, can stand where
 *     the filter has a number: then every entry where the plain one is not NaN is the same,
 *     and the filter's P is not finite either (the next measurement update reports it).
 * The case counts (fixed seed) show each outcome was met. */
static void test_ekf_fallback_bitwise(void **state)
{
    (void)state;
    enum { CASES = 20000, STEPS = 3 };
    affine_model am;
    memset(&am, 0, sizeof am);
    const eilc_model m = {.nx = 4, .ny = 2, .nw = 1, .nin = 0, .ctx = &am, .f = affine_f,
                          .jac_f = affine_jac_f, .h = affine_h, .jac_h = affine_jac_h, .G = am.G};
    eilc_ekf ekf;
    assert_int_equal(eilc_ekf_alloc(&ekf, &m), EILC_OK);
    eilc_rng g;
    eilc_rng_stream(&g, 11, 5, 0);
    long notpd[3] = {0, 0, 0}, ok_nonfinite = 0, ok_finite = 0, predicted = 0, overflowed = 0,
         fallback = 0;
    for (long c = 0; c < CASES; c++) {
        /* H: row 1 random, row 0 (0, 1, 0, 0), with -0 zeros, one entry off, or random */
        const long hk = pick(&g, 4);
        for (int j = 0; j < 4; j++) {
            EILC_AT(am.H, 2, 1, j) = eilc_rng_normal(&g);
            EILC_AT(am.H, 2, 0, j) = hk == 3 ? eilc_rng_normal(&g)
                                   : j == 1  ? 1.0
                                   : hk == 1 ? -0.0
                                             : 0.0;
        }
        if (hk == 2) {
            const int j = (int)pick(&g, 4);
            EILC_AT(am.H, 2, 0, j) = j == 1 ? 1.0 + 0x1p-52 : 1e-3;
        }
        am.b[0] = 0.1 * eilc_rng_normal(&g);
        am.b[1] = 0.1 * eilc_rng_normal(&g);
        /* R: diagonal, -0 off the diagonal, or correlated */
        const long rk = pick(&g, 3);
        double R[4];
        R[0] = pow(10.0, -6.0 * eilc_rng_uniform(&g));
        R[3] = pow(10.0, -6.0 * eilc_rng_uniform(&g));
        R[1] = R[2] = rk == 0 ? 0.0 : rk == 1 ? -0.0 : 0.3 * sqrt(R[0] * R[3]);
        memcpy(ekf.R, R, sizeof R);
        /* F: the joint's (rows 0-1 (1 0 dt 0), (0 1 0 dt)), its zeros with at most one of
         * its ones, full, or the joint's but for one zero; G */
        const long fk = pick(&g, 4);
        for (int i = 0; i < 16; i++)
            am.F[i] = (i % 5 == 0 ? 0.9 : 0.0) + 0.2 * eilc_rng_normal(&g);
        if (fk != 2) { /* fk = 3: the zeros, the ones, but for one of the zeros */
            const long off = fk == 3 ? pick(&g, 4) : -1;
            EILC_AT(am.F, 4, 0, 1) = off == 0 ? 1e-3 : 0.0;
            EILC_AT(am.F, 4, 0, 3) = off == 1 ? 1e-3 : 0.0;
            EILC_AT(am.F, 4, 1, 0) = off == 2 ? 1e-3 : 0.0;
            EILC_AT(am.F, 4, 1, 2) = off == 3 ? 1e-3 : 0.0;
        }
        if (fk == 1) { /* the zeros, at most one of the ones */
            const long one = pick(&g, 3);
            if (one)
                EILC_AT(am.F, 4, one - 1, one - 1) = 1.0;
        }
        if (fk == 0 || fk == 3) {
            EILC_AT(am.F, 4, 0, 0) = EILC_AT(am.F, 4, 1, 1) = 1.0;
            EILC_AT(am.F, 4, 0, 2) = EILC_AT(am.F, 4, 1, 3) = 1e-3;
        }
        for (int i = 0; i < 4; i++) {
            am.a[i] = 0.01 * eilc_rng_normal(&g);
            am.G[i] = i == 3 || pick(&g, 4) == 0 ? eilc_rng_normal(&g) : 0.0;
        }
        const double q = pick(&g, 5) == 0 ? 0.0 : 1e-4 * eilc_rng_uniform(&g);
        ekf.Q[0] = q;
        /* P(0|-1) and its damage */
        double x[4], P[16], K[8], S[4], yhat[2], F[16];
        const long pk = pick(&g, 11);
        random_cov(&g, pow(10.0, 4.0 * eilc_rng_uniform(&g) - 4.0), pk != 6, P);
        if (pk >= 1 && pk <= 5) {
            const double bad[5] = {INFINITY, -INFINITY, NAN, 1e308, -1e308};
            const int a = (int)pick(&g, 4), b = (int)pick(&g, 4);
            EILC_AT(P, 4, a, b) = bad[pk - 1];
            if (pick(&g, 2))
                EILC_AT(P, 4, b, a) = bad[pk - 1];
        } else if (pk == 7 || pk == 9) {
            const double huge = pow(10.0, 306.0 + 2.0 * eilc_rng_uniform(&g) - log10(P[0]));
            for (int i = 0; i < 16; i++)
                P[i] *= huge;
        } else if (pk == 8) {
            for (int j = 0; j < 4; j++)
                for (int i = 0; i < 4; i++)
                    if (i != j)
                        EILC_AT(P, 4, i, j) = -0.0;
        }
        if (pk == 10) { /* S(1, 1) subnormal, P(a, a) huge, H(1, a) subnormal: K may overflow */
            const int a = (int)pick(&g, 4);
            for (int i = 0; i < 16; i++)
                if (i / 4 == a || i % 4 == a)
                    P[i] *= pick(&g, 2) ? 0.0 : 1e-3;
            EILC_AT(P, 4, a, a) = pow(10.0, 300.0 + 8.0 * eilc_rng_uniform(&g));
            for (int i = 0; i < 4; i++)
                EILC_AT(am.H, 2, 1, i) = i == a || pick(&g, 2)
                                             ? pow(10.0, -323.0 + 15.0 * eilc_rng_uniform(&g))
                                             : 0.0;
            R[3] = ekf.R[3] = pow(10.0, -323.0 + 15.0 * eilc_rng_uniform(&g));
        }
        for (int i = 0; i < 4; i++)
            x[i] = 0.1 * eilc_rng_normal(&g);
        eilc_ekf_reset(&ekf, x, P);
        for (int step = 0; step < STEPS; step++) {
            for (int i = 0; i < 8; i++) /* markers: what NOT_PD must leave */
                K[i] = ekf.K[i] = 1000.0 + i;
            for (int i = 0; i < 4; i++)
                S[i] = ekf.S[i] = 2000.0 + i;
            yhat[0] = ekf.yhat[0] = 3000.0;
            yhat[1] = ekf.yhat[1] = 3001.0;
            double y[2] = {0.1 * eilc_rng_normal(&g), 0.1 * eilc_rng_normal(&g)}, yh[2];
            affine_h(&am, x, NULL, yh);
            const eilc_status st = eilc_ekf_measure(&ekf, y, NULL);
            const int pivot = ref_measure(am.H, yh, R, y, x, P, K, S, yhat);
            if (st != (pivot ? EILC_STATUS_NOT_PD : EILC_OK))
                fail_msg("case %ld, step %d: status %d, the plain update's pivot %d", c, step,
                         (int)st, pivot);
            assert_same("x", c, step, ekf.x, x, 4);
            assert_same("P", c, step, ekf.P, P, 16);
            assert_same("K", c, step, ekf.K, K, 8);
            assert_same("S", c, step, ekf.S, S, 4);
            assert_same("yhat", c, step, ekf.yhat, yhat, 2);
            if (pivot) {
                notpd[pivot]++;
                break;
            }
            if (!eilc_all_finite(x, 4) || !eilc_all_finite(P, 16) || !eilc_all_finite(K, 8)) {
                ok_nonfinite++;
                fallback += hk < 2 && rk < 2; /* the pattern update gave up */
                break;
            }
            ok_finite++;
            eilc_ekf_predict(&ekf, NULL);
            plain_predict(&m, x, P, q, NULL, F);
            assert_same("x after predict", c, step, ekf.x, x, 4);
            assert_same("F after predict", c, step, ekf.F, F, 16);
            predicted++;
            if (eilc_all_finite(P, 16)) {
                assert_same("P after predict", c, step, ekf.P, P, 16);
                continue;
            }
            /* F P overflowed: the plain products' 0 (+-Inf) = NaN, which the joint's pattern
             * update leaves out, can stand where the filter has a number; every other entry
             * is the same, and the filter's P is not finite either */
            overflowed++;
            for (int i = 0; i < 16; i++)
                if (!isnan(P[i]) && !same_double(ekf.P[i], P[i]))
                    fail_msg("case %ld, step %d: P after predict[%d] = %.17g, the plain's %.17g",
                             c, step, i, ekf.P[i], P[i]);
            assert_false(eilc_all_finite(ekf.P, 16));
            break;
        }
    }
    print_message("NOT_PD at pivot 1: %ld, at pivot 2: %ld; OK not finite: %ld (H, R of the "
                  "pattern: %ld); OK finite: %ld; "
                  "time updates: %ld, of which F P overflowed: %ld\n",
                  notpd[1], notpd[2], ok_nonfinite, fallback, ok_finite, predicted, overflowed);
    /* every kind of outcome was met, often (the counts of this seed: 10176, 4505, 371, 216,
     * 18727, 9) */
    assert_true(notpd[1] >= 1000 && notpd[2] >= 1000 && ok_nonfinite >= 100 && fallback >= 40);
    assert_true(ok_finite >= 5000 && overflowed >= 1);
    eilc_ekf_free(&ekf);
}

/* The Riccati update without its guard (riccati.h's recursion, general sizes, scalar). */
static void plain_riccati(const eilc_ltv *sys, const double *U, const double *e, const double *u,
                          double Wu, double lambda, double *u_next, double *L, double *l)
{
    const int n = sys->n;
    double P[64], Pn[64], p[8], pn[8], UC[8], PA[64], PB[8], Lnum[8], tmp[64];
    memset(Pn, 0, sizeof Pn);
    memset(pn, 0, sizeof pn);
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = sys->N - 1; t >= 0; t--) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        const double *C = sys->C + (size_t)t * sys->sC;
        double *Lt = L + (size_t)t * (size_t)n, Ue, g, rhs = 0.0;
        eilc_small_upper_mul(1, n, U + t, C, UC);
        eilc_small_upper_mul(1, 1, U + t, e + t, &Ue);
        eilc_small_mul(n, n, 1, Pn, B, PB);
        eilc_small_mul_tn(1, n, 1, B, PB, &g);
        g += Wu + lambda;
        eilc_small_mul(n, n, n, Pn, A, PA);
        eilc_small_mul_tn(1, n, n, B, PA, Lnum);
        for (int k = 0; k < n; k++)
            rhs += B[k] * pn[k];
        rhs += Wu * u[t];
        assert_int_equal(eilc_small_chol(1, &g), EILC_OK);
        memcpy(Lt, Lnum, sizeof(double) * (size_t)n);
        eilc_small_chol_solve(1, &g, n, Lt);
        l[t] = rhs;
        eilc_small_chol_solve(1, &g, 1, l + t);
        eilc_small_mul_tn(n, n, n, A, PA, P);
        eilc_small_mul_tn(n, 1, n, UC, UC, tmp);
        for (int i = 0; i < n * n; i++)
            P[i] += tmp[i];
        eilc_small_mul_tn(n, 1, n, Lnum, Lt, tmp);
        for (int i = 0; i < n * n; i++)
            P[i] -= tmp[i];
        eilc_small_symmetrize(n, P);
        for (int i = 0; i < n; i++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += EILC_AT(A, n, k, i) * pn[k];
            s -= UC[i] * Ue;
            s -= Lnum[i] * l[t];
            p[i] = s;
        }
        memcpy(Pn, P, sizeof P);
        memcpy(pn, p, sizeof p);
    }
    double xi[8] = {0}, xn[8];
    eilc_ltv_A_begin(sys, &Ab);
    for (long t = 0; t < sys->N; t++) {
        const double *A = eilc_ltv_A(sys, t, &Ab), *B = sys->B + (size_t)t * sys->sB;
        double s = -l[t];
        for (int k = 0; k < n; k++)
            s -= L[(size_t)t * (size_t)n + (size_t)k] * xi[k];
        u_next[t] = u[t] + s;
        eilc_small_mul(n, n, 1, A, xi, xn);
        for (int i = 0; i < n; i++)
            xn[i] += B[i] * s;
        memcpy(xi, xn, sizeof(double) * (size_t)n);
    }
}

/* u_next, L and l of eilc_riccati_update against the plain recursion, to the bit, on sys. */
static void riccati_bitwise(const eilc_ltv *sys, bool joint_loop)
{
    const long N = sys->N;
    assert_int_equal(eilc_ltv_joint_pattern(sys), joint_loop);
    double *U = eilc_alloc((size_t)N), *e = eilc_alloc((size_t)N), *u = eilc_alloc((size_t)N);
    double *un = eilc_alloc((size_t)N), *un_ref = eilc_alloc((size_t)N);
    double *L = eilc_alloc((size_t)N * (size_t)sys->n), *l = eilc_alloc((size_t)N);
    eilc_rng g;
    eilc_rng_stream(&g, 3, 1, 4);
    for (long t = 0; t < N; t++) { /* weights spanning two decades, as covariance weights do */
        U[t] = exp(2.3 * eilc_rng_uniform(&g));
        e[t] = 1e-2 * eilc_rng_normal(&g);
        u[t] = 1e-2 * eilc_rng_normal(&g);
    }
    eilc_riccati_ws ws;
    assert_int_equal(eilc_riccati_ws_alloc(&ws, N, sys->n, 1, 1), EILC_OK);
    eilc_error err = EILC_ERROR_INIT;
    const double Wu = 0.1, lambda = 1.0;
    assert_int_equal(eilc_riccati_update(&ws, sys, U, e, u, &Wu, lambda, un, &err), EILC_OK);
    plain_riccati(sys, U, e, u, Wu, lambda, un_ref, L, l);
    assert_memory_equal(un, un_ref, sizeof(double) * (size_t)N);
    assert_memory_equal(ws.L, L, sizeof(double) * (size_t)N * (size_t)sys->n);
    assert_memory_equal(ws.l, l, sizeof(double) * (size_t)N);
    /* the guard ran and found the answer accurate: its estimate is of rounding's size */
    assert_true(ws.error_estimate > 0.0 && ws.error_estimate < 1e-12);
    eilc_riccati_ws_free(&ws);
    eilc_free(U);
    eilc_free(e);
    eilc_free(u);
    eilc_free(un);
    eilc_free(un_ref);
    eilc_free(L);
    eilc_free(l);
}

/* The joint's linearised loop along a trajectory through the friction's steep region. */
static void test_riccati_joint_bitwise(void **state)
{
    (void)state;
    const long N = 1500;
    eilc_joint joint;
    eilc_joint_init(&joint, &fixture_params, 1e-3);
    double *x = eilc_alloc(4 * (size_t)N), *store = eilc_alloc(eilc_closedloop4_size(N));
    double xt[4] = {0, 0, 0, 0};
    for (long t = 0; t < N; t++) {
        memcpy(x + 4 * t, xt, sizeof xt);
        eilc_joint_step(&joint, xt, 0.3 * sin(4e-3 * (double)t), xt);
    }
    eilc_ltv sys;
    eilc_closedloop4(&joint, 5.0, N, x, 0, store, &sys);
    riccati_bitwise(&sys, true);
    /* the same loop with the motor angle as output (C = e2): not the pattern, the general
     * 4-state kernel */
    eilc_closedloop4(&joint, 5.0, N, x, 1, store, &sys);
    riccati_bitwise(&sys, false);
    eilc_free(x);
    eilc_free(store);
}

/* The joint's compact A(t) (eilc_ltv.Av: 3 numbers per sample), formed by its own code
 * (A_form) and by the loop over its terms, against the dense eilc_joint_jac_state - kp B e2'
 * at each state, bit for bit: states through the friction's
 * steep region, velocities of +0 and -0, large deflections, and kp = 0 (where the (3,1) entry
 * is the linearisation's own). */
static void test_closedloop_compact_bitwise(void **state)
{
    (void)state;
    const long N = 4000;
    eilc_joint joint;
    eilc_joint_init(&joint, &fixture_params, 1e-3);
    double *x = eilc_alloc(4 * (size_t)N), *store = eilc_alloc(eilc_closedloop4_size(N));
    eilc_rng g;
    eilc_rng_stream(&g, 7, 3, 0);
    for (long t = 0; t < N; t++)
        for (int i = 0; i < 4; i++) {
            const double scale = (t % 4 == 0) ? 1e-3 : (t % 4 == 1) ? 0.1 : 2.0;
            x[4 * t + i] = scale * eilc_rng_normal(&g);
        }
    const double zeros[4][4] = {{0.0, 0.0, 0.0, 0.0}, {-0.0, -0.0, -0.0, -0.0},
                                {0.3, 0.3, 0.0, -0.0}, {-0.2, 0.25, 1e-300, -1e-300}};
    memcpy(x, zeros, sizeof zeros);
    const double gains[2] = {5.0, 0.0};
    for (int k = 0; k < 4; k++) {
        eilc_ltv sys;
        eilc_closedloop4(&joint, gains[k % 2], N, x, 0, store, &sys);
        assert_non_null(sys.Av);
        assert_non_null(sys.A_form);
        if (k >= 2) /* the loop over the terms, without the system's own code */
            sys.A_form = NULL;
        assert_true(eilc_ltv_A_varies(&sys));
        eilc_ltv_buf buf;
        eilc_ltv_A_begin(&sys, &buf);
        for (long t = 0; t < N; t++) {
            double dense[16];
            eilc_joint_jac_state(&joint, x + 4 * t, dense);
            EILC_AT(dense, 4, 3, 1) -= gains[k % 2] * joint.G[3];
            assert_memory_equal(eilc_ltv_A(&sys, t, &buf), dense, sizeof dense);
        }
    }
    eilc_free(x);
    eilc_free(store);
}

/* A general 3-state time-varying system (no pattern, no fixed size). */
static void test_riccati_general_bitwise(void **state)
{
    (void)state;
    const long N = 800;
    double *A = eilc_alloc(9 * (size_t)N), B[3] = {0.2, -0.1, 1.0}, C[3] = {1.0, 0.5, 0.0};
    eilc_rng g;
    eilc_rng_stream(&g, 5, 2, 0);
    for (long t = 0; t < N; t++)
        for (int i = 0; i < 9; i++)
            A[9 * t + i] = (i % 4 == 0 ? 0.9 : 0.0) + 0.05 * eilc_rng_normal(&g);
    const eilc_ltv sys = {.N = N, .n = 3, .nu = 1, .nz = 1, .A = A, .sA = 9, .B = B, .C = C};
    riccati_bitwise(&sys, false);
    eilc_free(A);
}

/* A model's f_batch and h_batch (the particle filter's) against f and h of each state on its
 * own, bit for bit, but for row `loose` of f (-1: none) within tol·max(1, |x'|): the joint's
 * motor velocity, whose friction takes cosh and tanh from docs/definition.md §8.2 in the batch
 * (within 2 ulp of the C library's, test_vmath) and from the C library per state; np odd so
 * that the vector loops' remainders run too. */
static void batch_bitwise(const eilc_model *m, const double *in, double spread, int loose,
                          double tol)
{
    enum { NP = 37 };
    const size_t nx = (size_t)m->nx, ny = (size_t)m->ny;
    double *X = eilc_alloc(nx * NP), *Xn = eilc_alloc(nx * NP), *Y = eilc_alloc(ny * NP);
    double x[16], xn[16], y[16];
    eilc_rng g;
    eilc_rng_stream(&g, 9, 1, 2);
    for (size_t i = 0; i < nx * NP; i++)
        X[i] = spread * eilc_rng_normal(&g);
    m->f_batch(m->ctx, NP, X, NP, in, Xn);
    m->h_batch(m->ctx, NP, X, NP, in, Y);
    for (size_t k = 0; k < NP; k++) {
        for (size_t j = 0; j < nx; j++)
            x[j] = X[j * NP + k];
        m->f(m->ctx, x, in, xn);
        m->h(m->ctx, x, in, y);
        for (size_t j = 0; j < nx; j++)
            if ((int)j == loose) {
                const double d = fabs(xn[j] - Xn[j * NP + k]);
                if (!(d <= tol * fmax(1.0, fabs(xn[j]))))
                    fail_msg("state %zu, row %zu: f %a, f_batch %a", k, j, xn[j],
                             Xn[j * NP + k]);
            } else {
                assert_memory_equal(&xn[j], &Xn[j * NP + k], sizeof(double));
            }
        for (size_t j = 0; j < ny; j++)
            assert_memory_equal(&y[j], &Y[j * NP + k], sizeof(double));
    }
    eilc_free(X);
    eilc_free(Xn);
    eilc_free(Y);
}

static void test_model_batch_bitwise(void **state)
{
    (void)state;
    eilc_joint joint;
    eilc_joint_init(&joint, &fixture_params, 1e-3);
    const eilc_model mj = eilc_joint_model(&joint);
    const double tau = 0.37;
    /* x3' = x3 + Ts (tau - tau_s - F)/Jm: F = fv v + fc level tanh moves by at most 4 fc ulp
     * (level <= 1, |tanh| <= 1), x3' by Ts/Jm times that and by its own rounding: 4 ulp of
     * max(1, |x3'|) bound both here (Ts/Jm fc = 2e-3) */
    const double tol = 4 * DBL_EPSILON;
    batch_bitwise(&mj, &tau, 0.05, 3, tol); /* qm' of 0.05 rad/s: the friction's steep region */
    batch_bitwise(&mj, &tau, 3.0, 3, tol);
    /* 3 states, nu = 2, nz = 1, ny = 2, every matrix full (feedthrough included) */
    static double A[9] = {0.9, 0.1, -0.2, 0.05, 0.8, 0.3, -0.1, 0.2, 0.7};
    static double Bu[6] = {1, 0.5, -0.3, 0.2, -1, 0.4}, Br[3] = {0.1, -0.2, 0.3};
    static double G[3] = {1, 0, 0.5}, Cy[6] = {1, 0.2, -0.4, 1.1, 0.3, -0.7};
    static double Dyu[4] = {0.1, -0.2, 0.3, 0.05}, Dyr[2] = {-0.6, 0.25};
    static double Cz[3] = {1, 0, 0}, Dzu[2] = {0, 0}, Dzr[1] = {0};
    const eilc_lti_matrices lm = {.nx = 3, .nu = 2, .ny = 2, .nz = 1, .nw = 1, .A = A,
                                  .Bu = Bu, .Br = Br, .G = G, .Cy = Cy, .Dyu = Dyu,
                                  .Dyr = Dyr, .Cz = Cz, .Dzu = Dzu, .Dzr = Dzr};
    const eilc_model ml = eilc_lti_model(&lm);
    const double in[3] = {0.7, -1.3, 0.45};
    batch_bitwise(&ml, in, 2.0, -1, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ekf_joint_bitwise),
        cmocka_unit_test(test_ekf_fallback_bitwise),
        cmocka_unit_test(test_riccati_joint_bitwise),
        cmocka_unit_test(test_riccati_general_bitwise),
        cmocka_unit_test(test_closedloop_compact_bitwise),
        cmocka_unit_test(test_model_batch_bitwise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

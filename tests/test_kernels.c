/* The fast kernels give the plain products' answer to the bit (numerics.md, Performance): the
 * EKF of the 4-state joint (stack copies, f and F together, F's and G's zeros left out) and the
 * Riccati update (the guard's lane beside the update, the joint loop's zeros left out) are
 * compared with a plain transcription of their definitions here — the general small kernels
 * of linalg.h in the documented order, each function of the model called on its own, no lane,
 * no pattern — by memcmp: no tolerance; and the models' batch forms (the particle filter's f
 * and h of a whole particle set) with f and h of each state. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "base/rng.h"
#include "estimators/ekf.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "plants/joint/closedloop.h"
#include "plants/joint/joint.h"
#include "plants/lti/lti.h"

static const eilc_joint_params params = {.Jm = 5.0e-3,
                                         .Ja = 0.042,
                                         .k1 = 16.7,
                                         .k3 = 1.5e4,
                                         .d = 0.1,
                                         .fv = 6.0e-3,
                                         .fc = 0.01,
                                         .mu_k = 0.5,
                                         .alpha = 100,
                                         .beta = 10,
                                         .arm_length = 1.53,
                                         .gear_ratio = 220};

/* The EKF's measurement and time update, plain (docs/definition.md §2: Cholesky gain, Joseph
 * form), on 4 states, 2 measurements, 1 process noise. */
static int plain_measure(const eilc_model *m, double *x, double *P, const double *R,
                         const double *y, double *K)
{
    double H[8], PHt[8], S[4], HP[8], IKH[16], T1[16], T2[16], KR[8], yhat[2];
    m->jac_h(m->ctx, x, NULL, H);
    eilc_small_mul_nt(4, 4, 2, P, H, PHt);
    eilc_small_mul(2, 4, 2, H, PHt, S);
    for (int i = 0; i < 4; i++)
        S[i] += R[i];
    eilc_small_symmetrize(2, S);
    if (eilc_small_chol(2, S) != EILC_OK)
        return 1;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 4; j++)
            EILC_AT(HP, 2, i, j) = EILC_AT(PHt, 4, j, i);
    eilc_small_chol_solve(2, S, 4, HP);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 2; j++)
            EILC_AT(K, 4, i, j) = EILC_AT(HP, 2, j, i);
    m->h(m->ctx, x, NULL, yhat);
    for (int j = 0; j < 2; j++) {
        double innov = y[j] - yhat[j];
        for (int i = 0; i < 4; i++)
            x[i] += EILC_AT(K, 4, i, j) * innov;
    }
    eilc_small_mul(4, 2, 4, K, H, IKH);
    for (int i = 0; i < 16; i++)
        IKH[i] = -IKH[i];
    for (int i = 0; i < 4; i++)
        EILC_AT(IKH, 4, i, i) += 1.0;
    eilc_small_mul(4, 4, 4, IKH, P, T1);
    eilc_small_mul_nt(4, 4, 4, T1, IKH, T2);
    eilc_small_mul(4, 2, 2, K, R, KR);
    eilc_small_mul_nt(4, 2, 4, KR, K, T1);
    for (int i = 0; i < 16; i++)
        P[i] = T2[i] + T1[i];
    eilc_small_symmetrize(4, P);
    return 0;
}

static void plain_predict(const eilc_model *m, double *x, double *P, double q, double tau)
{
    double F[16], xn[4], T1[16], T2[16];
    m->jac_f(m->ctx, x, &tau, F);
    m->f(m->ctx, x, &tau, xn);
    memcpy(x, xn, sizeof xn);
    eilc_small_mul(4, 4, 4, F, P, T1);
    eilc_small_mul_nt(4, 4, 4, T1, F, T2);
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
    eilc_joint_init(&joint, &params, 1e-3);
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
    double x[4], P[16], K[8], truth[4] = {0, 0, 0, 0};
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
        plain_predict(&m, x, P, q, tau);
        if (memcmp(x, ekf.x, sizeof x) || memcmp(P, ekf.P, sizeof P))
            fail_msg("t = %ld: the time update differs from the plain products", t);
        eilc_joint_step(&joint, truth, tau, truth);
    }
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
    eilc_joint_init(&joint, &params, 1e-3);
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

/* The joint's compact A(t) (eilc_ltv.Av: 3 numbers per sample) against the dense
 * eilc_joint_jac_state - kp B e2' at each state, bit for bit: states through the friction's
 * steep region, velocities of +0 and -0, large deflections, and kp = 0 (where the (3,1) entry
 * is the linearisation's own). */
static void test_closedloop_compact_bitwise(void **state)
{
    (void)state;
    const long N = 4000;
    eilc_joint joint;
    eilc_joint_init(&joint, &params, 1e-3);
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
    for (int k = 0; k < 2; k++) {
        eilc_ltv sys;
        eilc_closedloop4(&joint, gains[k], N, x, 0, store, &sys);
        assert_non_null(sys.Av);
        assert_true(eilc_ltv_A_varies(&sys));
        eilc_ltv_buf buf;
        eilc_ltv_A_begin(&sys, &buf);
        for (long t = 0; t < N; t++) {
            double dense[16];
            eilc_joint_jac_state(&joint, x + 4 * t, dense);
            EILC_AT(dense, 4, 3, 1) -= gains[k] * joint.G[3];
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
 * own, bit for bit; np odd so that the vector loops' remainders run too. */
static void batch_bitwise(const eilc_model *m, const double *in, double spread)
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
            assert_memory_equal(&xn[j], &Xn[j * NP + k], sizeof(double));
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
    eilc_joint_init(&joint, &params, 1e-3);
    const eilc_model mj = eilc_joint_model(&joint);
    const double tau = 0.37;
    batch_bitwise(&mj, &tau, 0.05); /* qm' of 0.05 rad/s: the friction's steep region */
    batch_bitwise(&mj, &tau, 3.0);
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
    batch_bitwise(&ml, in, 2.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ekf_joint_bitwise),
        cmocka_unit_test(test_riccati_joint_bitwise),
        cmocka_unit_test(test_riccati_general_bitwise),
        cmocka_unit_test(test_closedloop_compact_bitwise),
        cmocka_unit_test(test_model_batch_bitwise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

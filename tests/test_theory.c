/*
 * The paper's theory on random stable LTI systems (Section 4), through the tool's own modules:
 * the LTI trial with its Kalman filter (lti.h), the weights, the lifted matrix and the update.
 *   - Theorem 2 (separation lemma): the map u -> z_hat through plant and filter, measured by
 *     impulses on the trial, equals T_zu, the lifted matrix of (A, Bu, Cz, Dzu), to round-off —
 *     with the stationary and with the time-varying filter, and a nonzero initial error;
 *   - Theorems 1 and 3: the update's iteration matrix, measured by applying the update to unit
 *     vectors, has sigma_max = lambda / lambda_min(H) (eq. (10)) < 1;
 *   - [23, Thm 9]: on a noise-free plant with an exact model, |u_k - u_inf| and |e_k - e_inf|_W
 *     fall monotonically, at most by that factor per iteration;
 *   - the fixed point of (9)/(27) in closed form, (T'WT + Wu) u_inf = T'W (r - z_free), equals the
 *     limit of the iterations to 1e-8.
 */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "math/linalg.h"
#include "config/config.h"
#include "plants/lti/lti.h"
#include "plants/plant.h"
#include "testutil.h"
#include "fixture_trial.h"
#include "testcfg.h"

/* A random stable system in an eilc_config with only the LTI fields set (the test owns them). */
typedef struct {
    eilc_config cfg;
    eilc_lti_settings lti; /* cfg.plant */
    eilc_lti_matrices m;
    double *store;
} lti_case;

static double *take(double **next, size_t n)
{
    double *p = *next;
    *next += n;
    return p;
}

static void make_system(lti_case *lc, uint64_t seed, int nx, int nu, int nz, int ny,
                        eilc_estimator_type est, int with_d)
{
    memset(lc, 0, sizeof *lc);
    uint64_t s = seed;
    size_t X = (size_t)nx;
    size_t total = X * X + X * nu + X * nz + X * X + ny * X + ny * nu + ny * nz + nz * X + nz * nu +
                   nz * nz + X * X /*Qw*/ + ny * ny /*Rv*/ + X /*x0*/ + X * X /*Q*/ +
                   ny * ny /*R*/ + X * X /*P0*/ + X /*xhat0*/;
    lc->store = eilc_alloc(total);
    double *next = lc->store;
    eilc_lti_matrices *m = &lc->m;
    *m = (eilc_lti_matrices){.nx = nx, .nu = nu, .ny = ny, .nz = nz, .nw = nx};
    m->A = take(&next, X * X);
    m->Bu = take(&next, X * nu);
    m->Br = take(&next, X * nz);
    m->G = take(&next, X * X);
    m->Cy = take(&next, (size_t)ny * X);
    m->Dyu = take(&next, (size_t)ny * nu);
    m->Dyr = take(&next, (size_t)ny * nz);
    m->Cz = take(&next, (size_t)nz * X);
    m->Dzu = take(&next, (size_t)nz * nu);
    m->Dzr = take(&next, (size_t)nz * nz);
    /* A = 0.9 M / |M|_F: spectral radius < 0.9 */
    double fro = 0.0;
    for (size_t i = 0; i < X * X; i++) {
        m->A[i] = tu_uniform(&s);
        fro += m->A[i] * m->A[i];
    }
    for (size_t i = 0; i < X * X; i++)
        m->A[i] *= 0.9 / sqrt(fro);
    for (size_t i = 0; i < X * nu; i++)
        m->Bu[i] = tu_uniform(&s);
    for (size_t i = 0; i < (size_t)ny * X; i++)
        m->Cy[i] = tu_uniform(&s);
    for (size_t i = 0; i < (size_t)nz * X; i++)
        m->Cz[i] = tu_uniform(&s);
    /* a dominant feedthrough keeps the zeros inside the unit circle: T well conditioned */
    for (size_t i = 0; with_d && i < (size_t)nz * nu; i++)
        m->Dzu[i] = 0.3 * tu_uniform(&s) + (i % ((size_t)nz + 1) == 0 ? 2.0 : 0.0);
    for (int i = 0; i < nx; i++)
        EILC_AT(m->G, nx, i, i) = 1.0;

    eilc_config *c = &lc->cfg;
    c->plant_type = EILC_PLANT_LTI;
    c->plant = &lc->lti;
    c->estimator.type = est;
    c->filter.nx = nx;
    c->filter.nw = nx;
    c->filter.ny = ny;
    tu_lti(c)->plant = *m;
    tu_lti(c)->model = *m;
    tu_lti(c)->process_cov = take(&next, X * X); /* zero: a noise-free plant */
    tu_lti(c)->meas_cov = take(&next, (size_t)ny * ny);
    tu_lti(c)->x0 = take(&next, X);
    c->filter.Q = take(&next, X * X);
    c->filter.R = take(&next, (size_t)ny * ny);
    c->filter.P0 = take(&next, X * X);
    c->filter.x0 = take(&next, X);
    for (int i = 0; i < nx; i++) {
        EILC_AT(c->filter.Q, nx, i, i) = 0.01;
        EILC_AT(c->filter.P0, nx, i, i) = 0.5;
        tu_lti(c)->x0[i] = 0.2 * tu_uniform(&s); /* the filter starts with an error */
    }
    for (int i = 0; i < ny; i++)
        EILC_AT(c->filter.R, ny, i, i) = 0.02;
}

static void free_system(lti_case *lc)
{
    eilc_free(lc->store);
}

/* One noise-free trial: z_hat (and z, Sigma) for input u (N nu) and reference r (N nz). */
/* The LTI plant through the plant interface, as the experiment runs it. */
typedef struct {
    trial_fixture ft;
    eilc_trial_record tr; /* ft's record */
} runner;

static void runner_init(runner *rn, lti_case *lc, long N)
{
    eilc_error err = EILC_ERROR_INIT;
    lc->cfg.N = N;
    if (ft_init(&rn->ft, &lc->cfg, EILC_RECORD_MEASUREMENTS, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    rn->tr = rn->ft.rec;
    eilc_error_free(&err);
}

static void runner_run(runner *rn, const double *r, const double *u)
{
    eilc_error err = EILC_ERROR_INIT;
    if (ft_run(&rn->ft, r, u, 0, 0, &err) != EILC_OK)
        fail_msg("%s", eilc_error_text(&err));
    eilc_error_free(&err);
}

static void runner_free(runner *rn)
{
    ft_free(&rn->ft);
}

/* T (N nz x N nu, column-major) from the tool's lifted builder, unweighted. */
static double *lifted_T(const eilc_lti_matrices *m, long N)
{
    eilc_ltv sys;
    eilc_lti_lifted_system(m, N, &sys);
    size_t n = (size_t)N * m->nu, q = (size_t)N * m->nz;
    double *Mt = eilc_alloc(n * q), *T = eilc_alloc(n * q);
    double *work = eilc_alloc(eilc_lifted_work_size(&sys));
    eilc_lifted_build_transposed(&sys, NULL, Mt, n, work);
    for (size_t i = 0; i < q; i++)
        for (size_t j = 0; j < n; j++)
            T[j * q + i] = Mt[i * n + j];
    eilc_free(Mt);
    eilc_free(work);
    return T;
}

/* Theorem 2: impulse responses of u -> z_hat through the filter equal T_zu. */
static void check_separation(eilc_estimator_type est, int with_d)
{
    const long N = 40;
    const int nx = 4, nu = 2, nz = 2, ny = 2;
    lti_case lc;
    make_system(&lc, 11 + (uint64_t)est, nx, nu, nz, ny, est, with_d);
    runner rn;
    runner_init(&rn, &lc, N);
    size_t n = (size_t)N * nu, q = (size_t)N * nz;
    double *r = eilc_alloc(q), *u = eilc_alloc(n), *free_resp = eilc_alloc(q);
    double *Tu = eilc_alloc(n * q);
    for (size_t i = 0; i < q; i++)
        r[i] = sin(0.1 * (double)i);
    runner_run(&rn, r, u);
    memcpy(free_resp, rn.tr.zhat, sizeof(double) * q);
    for (size_t j = 0; j < n; j++) {
        memset(u, 0, sizeof(double) * n);
        u[j] = 1.0;
        runner_run(&rn, r, u);
        for (size_t i = 0; i < q; i++)
            Tu[j * q + i] = rn.tr.zhat[i] - free_resp[i];
    }
    double *Tzu = lifted_T(&lc.m, N);
    double dev = tu_rel_diff(Tu, Tzu, n * q);
    print_message("separation (%s, D %s): max |T_u - T_zu| / max |T_zu| = %.2e\n",
                  est == EILC_ESTIMATOR_KF ? "kf" : "stationary_kf", with_d ? "!= 0" : "= 0", dev);
    assert_true(dev < 1e-12);
    eilc_free(r);
    eilc_free(u);
    eilc_free(free_resp);
    eilc_free(Tu);
    eilc_free(Tzu);
    runner_free(&rn);
    free_system(&lc);
}

static void test_separation_stationary_kf(void **state)
{
    (void)state;
    check_separation(EILC_ESTIMATOR_STATIONARY_KF, 0);
    check_separation(EILC_ESTIMATOR_STATIONARY_KF, 1);
}

static void test_separation_time_varying_kf(void **state)
{
    (void)state;
    check_separation(EILC_ESTIMATOR_KF, 0);
    check_separation(EILC_ESTIMATOR_KF, 1);
}

/* The ILC loop on a noise-free plant with an exact model (kf, covariance weights). */
typedef struct {
    long N;
    int nu, nz;
    double Wu, lambda;
    double *U;  /* weight factors from the first trial's Sigma_e (the same every trial) */
    double *Mt; /* (U T)' */
    eilc_ilc_ws ws;
    double *we, *Wu_m;
} ilc_loop;

static void loop_init(ilc_loop *L, lti_case *lc, runner *rn, long N, double Wu, double lambda,
                      const double *r)
{
    L->N = N;
    L->nu = lc->m.nu;
    L->nz = lc->m.nz;
    L->Wu = Wu;
    L->lambda = lambda;
    size_t n = (size_t)N * L->nu, q = (size_t)N * L->nz, b = (size_t)L->nz * L->nz;
    double *u0 = eilc_alloc(n);
    runner_run(rn, r, u0);
    eilc_free(u0);
    L->U = eilc_alloc((size_t)N * b);
    long bad;
    assert_int_equal(eilc_ilc_weight_factors(EILC_WEIGHTING_COVARIANCE, true, 0.0, N, L->nz,
                                             rn->tr.Sigma, NULL, L->U, &bad),
                     EILC_OK);
    assert_int_equal(eilc_ilc_ws_alloc(&L->ws, (long)n, (long)q, false), EILC_OK);
    L->ws.reuse = true;
    eilc_ltv sys;
    eilc_lti_lifted_system(&lc->m, N, &sys);
    double *work = eilc_alloc(eilc_lifted_work_size(&sys));
    eilc_lifted_build_transposed(&sys, L->U, L->ws.Mt, n, work);
    eilc_free(work);
    L->we = eilc_alloc(q);
    L->Wu_m = eilc_alloc((size_t)L->nu * L->nu);
    for (int i = 0; i < L->nu; i++)
        EILC_AT(L->Wu_m, L->nu, i, i) = Wu;
}

/* u_next from u and the estimated error e = r - z_hat */
static void loop_update(ilc_loop *L, const double *e, const double *u, double *u_next)
{
    const int nz = L->nz;
    for (long t = 0; t < L->N; t++)
        for (int i = 0; i < nz; i++) {
            double s = 0.0;
            for (int k = i; k < nz; k++)
                s += EILC_AT(L->U + t * nz * nz, nz, i, k) * e[t * nz + k];
            L->we[t * nz + i] = s;
        }
    eilc_error err = EILC_ERROR_INIT;
    eilc_error_clear(&err);
    assert_int_equal(
        eilc_ilc_update_lifted(&L->ws, L->we, u, L->nu, L->Wu_m, L->lambda, u_next, &err), EILC_OK);
    eilc_error_free(&err);
}

static void loop_free(ilc_loop *L)
{
    eilc_free(L->U);
    eilc_free(L->we);
    eilc_free(L->Wu_m);
    eilc_ilc_ws_free(&L->ws);
}

/* largest singular value of an m x n matrix (copied) */
static double sigma_max(int m, int n, const double *A)
{
    double *a = eilc_alloc((size_t)m * n), *s = eilc_alloc((size_t)(m < n ? m : n));
    double *superb = eilc_alloc((size_t)(m < n ? m : n));
    memcpy(a, A, sizeof(double) * (size_t)m * n);
    assert_int_equal(
        LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'N', m, n, a, m, s, NULL, 1, NULL, 1, superb), 0);
    double v = s[0];
    eilc_free(a);
    eilc_free(s);
    eilc_free(superb);
    return v;
}

/* Theorems 1, 3 and the fixed point, for one system and case. */
static void check_convergence(uint64_t seed, int nx, int nuz, double Wu, double lambda, int with_d)
{
    const long N = 30;
    lti_case lc;
    make_system(&lc, seed, nx, nuz, nuz, nuz, EILC_ESTIMATOR_KF, with_d);
    runner rn;
    runner_init(&rn, &lc, N);
    const size_t n = (size_t)N * nuz, q = (size_t)N * nuz;
    double *r = eilc_alloc(q);
    for (size_t i = 0; i < q; i++)
        r[i] = 0.5 * (1.0 - cos(0.2 * (double)i)) * (i % 2 ? -1.0 : 1.0);
    ilc_loop L;
    loop_init(&L, &lc, &rn, N, Wu, lambda, r);

    /* T, W = U'U, the unweighted free response of z_hat and of z */
    double *T = lifted_T(&lc.m, N);
    double *u = eilc_alloc(n), *un = eilc_alloc(n), *e = eilc_alloc(q), *zf = eilc_alloc(q);
    double *ztrue_f = eilc_alloc(q);
    runner_run(&rn, r, u);
    memcpy(zf, rn.tr.zhat, sizeof(double) * q);
    memcpy(ztrue_f, rn.tr.z, sizeof(double) * q);

    /* H = T'WT + Wu + lambda I, formed here independently: WT = blockdiag(U'U) T */
    double *WT = eilc_alloc(q * n), *H = eilc_alloc(n * n);
    for (size_t j = 0; j < n; j++)
        for (long t = 0; t < N; t++) {
            const double *Ut = L.U + (size_t)t * nuz * nuz;
            for (int i = 0; i < nuz; i++) {
                double s = 0.0; /* (U'U T)(t nz + i, j) */
                for (int a = 0; a < nuz; a++) {
                    double ut = 0.0; /* (U T)(t nz + a, j) */
                    for (int k = a; k < nuz; k++)
                        ut += EILC_AT(Ut, nuz, a, k) * T[j * q + (size_t)t * nuz + k];
                    s += EILC_AT(Ut, nuz, a, i) * ut;
                }
                WT[j * q + (size_t)t * nuz + i] = s;
            }
        }
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double s = 0.0;
            for (size_t k = 0; k < q; k++)
                s += T[i * q + k] * WT[j * q + k];
            H[j * n + i] = s + (i == j ? Wu + lambda : 0.0);
        }
    double *ev = eilc_alloc(n);
    assert_int_equal(eilc_sym_eigenvalues((int)n, H, ev), EILC_OK);
    const double bound = lambda / ev[0]; /* sigma_max(lambda H^-1) = lambda / lambda_min(H) */

    /* the iteration matrix, column j = update(e_j, e = -T e_j) - update(0, 0) (linear part) */
    double *M = eilc_alloc(n * n), *zero = eilc_alloc(q), *base = eilc_alloc(n);
    loop_update(&L, zero, zero, base);
    for (size_t j = 0; j < n; j++) {
        memset(u, 0, sizeof(double) * n);
        u[j] = 1.0;
        for (size_t i = 0; i < q; i++)
            e[i] = -T[j * q + i];
        loop_update(&L, e, u, un);
        for (size_t i = 0; i < n; i++)
            M[j * n + i] = un[i] - base[i];
    }
    double smax = sigma_max((int)n, (int)n, M);
    print_message("nx %d, nu = nz = %d, Wu %g, lambda %g: sigma_max(Q(I - LT)) = %.15f, "
                  "lambda/lambda_min(H) = %.15f\n",
                  nx, nuz, Wu, lambda, smax, bound);
    assert_true(fabs(smax - bound) <= 1e-10 * bound);
    assert_true(smax < 1.0);
    if (with_d) /* Theorem 4: lambda_min(T'WT) > 0 makes the bound strictly smaller */
        assert_true(smax < lambda / (lambda + Wu) - 1e-6);

    /* fixed point: (T'WT + Wu I) u_inf = T'W (r - z_free), by Cholesky (dposv) */
    double *u_inf = eilc_alloc(n), *G = eilc_alloc(n * n);
    memcpy(G, H, sizeof(double) * n * n);
    for (size_t i = 0; i < n; i++) {
        G[i * n + i] -= lambda;
        double s = 0.0;
        for (size_t k = 0; k < q; k++)
            s += WT[i * q + k] * (r[k] - zf[k]);
        u_inf[i] = s;
    }
    assert_int_equal(LAPACKE_dposv(LAPACK_COL_MAJOR, 'U', (int)n, 1, G, (int)n, u_inf, (int)n), 0);

    /* iterate on the real trial: |u_k - u_inf| and |e_k - e_inf|_W fall monotonically */
    double unorm = 0.0;
    for (size_t i = 0; i < n; i++)
        unorm = fmax(unorm, fabs(u_inf[i]));
    /* u_inf itself carries rounding (about 1e-13 here): below this floor the measured
     * distances are dominated by it, and the monotonicity is not checked */
    const double floor_u = 1e-9 * (1.0 + unorm);
    memset(u, 0, sizeof(double) * n);
    double prev_u = INFINITY, prev_e = INFINITY, last_e_dev = 0.0;
    const int K = 400;
    for (int k = 0; k <= K; k++) {
        runner_run(&rn, r, u);
        double du = 0.0, de = 0.0;
        for (size_t i = 0; i < n; i++)
            du += (u[i] - u_inf[i]) * (u[i] - u_inf[i]);
        /* true error e_k - e_inf = -T (u_k - u_inf), measured as z_k - z(u_inf) */
        for (long t = 0; t < N; t++) {
            const double *Ut = L.U + (size_t)t * nuz * nuz;
            for (int a = 0; a < nuz; a++) {
                double s = 0.0;
                for (int kk = a; kk < nuz; kk++) {
                    double zinf = ztrue_f[t * nuz + kk];
                    for (size_t j = 0; j < n; j++)
                        zinf += T[j * q + (size_t)t * nuz + kk] * u_inf[j];
                    s += EILC_AT(Ut, nuz, a, kk) * (rn.tr.z[t * nuz + kk] - zinf);
                }
                de += s * s;
            }
        }
        du = sqrt(du);
        de = sqrt(de);
        if (getenv("THEORY_DEBUG"))
            print_message("k %d du %.17g de %.17g\n", k, du, de);
        if (k > 0 && prev_u > floor_u) {
            assert_true(du <= prev_u * bound * (1.0 + 1e-5));
            assert_true(de <= prev_e * bound * (1.0 + 1e-5) + floor_u);
        }
        prev_u = du;
        prev_e = de;
        last_e_dev = de;
        for (size_t i = 0; i < q; i++)
            e[i] = r[i] - rn.tr.zhat[i];
        if (k < K) {
            loop_update(&L, e, u, un);
            memcpy(u, un, sizeof(double) * n);
        }
    }
    print_message("  after %d iterations: max |u_k - u_inf| / max |u_inf| = %.2e, "
                  "|e_k - e_inf|_W = %.2e\n",
                  K, prev_u / unorm, last_e_dev);
    assert_true(tu_rel_diff(u, u_inf, n) < 1e-8);

    eilc_free(r);
    eilc_free(T);
    eilc_free(u);
    eilc_free(un);
    eilc_free(e);
    eilc_free(zf);
    eilc_free(ztrue_f);
    eilc_free(WT);
    eilc_free(H);
    eilc_free(ev);
    eilc_free(M);
    eilc_free(zero);
    eilc_free(base);
    eilc_free(u_inf);
    eilc_free(G);
    loop_free(&L);
    runner_free(&rn);
    free_system(&lc);
}

static void test_convergence_siso(void **state)
{
    (void)state;
    check_convergence(101, 3, 1, 0.1, 1.0, 0);
    /* feedthrough: T has full rank, sigma_max < lambda / (lambda + Wu), even with Wu = 0 */
    check_convergence(103, 3, 1, 0.0, 0.2, 1);
    check_convergence(102, 5, 1, 0.05, 0.3, 0);
}

static void test_convergence_mimo(void **state)
{
    (void)state;
    check_convergence(201, 4, 2, 0.1, 1.0, 0);
    check_convergence(202, 6, 2, 0.05, 0.5, 1);
}

/*
 * Appendix A: the KF in batch form. With A~(t) = (I - K(t+1) Cy) A, B~(t) = (I - K(t+1) Cy) Bu,
 * D~(j) = K(j) Dyu and phi~(t, j) = A~(t-1)...A~(j),
 *   x_hat(t|t) = phi~(t,0) x_hat(0|0) + sum_{j<t} phi~(t,j+1) B~(j) u(j)
 *                - sum_{0<j<=t} phi~(t,j) D~(j) u(j) + sum_{0<j<=t} phi~(t,j) K(j) y(j),
 * i.e. x_hat = Phi~ x_hat(0|0) + (Psi~ B~ - Psi~2 D~) u + Psi~2 K y, with the gains K(t) from the
 * textbook recursion (standard form P(t|t) = (I - K Cy) P(t|t-1)) computed here, independently
 * of the tool's Joseph-form filter. Compared with the trial's x_hat(t|t).
 */
static void test_kf_batch_form(void **state)
{
    (void)state;
    const long N = 25;
    const int nx = 3, nu = 1, nz = 1, ny = 2;
    lti_case lc;
    make_system(&lc, 77, nx, nu, nz, ny, EILC_ESTIMATOR_KF, 0);
    eilc_lti_matrices *m = &lc.m;
    for (int i = 0; i < ny * nu; i++)
        m->Dyu[i] = 0.4 * (i + 1); /* a feedthrough to the measurement */
    runner rn;
    runner_init(&rn, &lc, N);
    double *r = eilc_alloc((size_t)N), *u = eilc_alloc((size_t)N);
    for (long t = 0; t < N; t++)
        u[t] = sin(0.3 * (double)t);
    runner_run(&rn, r, u);

    /* y(t), the measurement the filter was given (a noise-free plant: Cy x(t) + Dyu u(t)), and
     * the gains K(t) */
    double *y = eilc_alloc((size_t)N * ny), *K = eilc_alloc((size_t)N * nx * ny);
    double P[9], Pn[9], S[4], PCt[6], tmp[9];
    memcpy(P, lc.cfg.filter.P0, sizeof P);
    for (long t = 0; t < N; t++) {
        for (int i = 0; i < ny; i++)
            y[t * ny + i] = rn.tr.y[t * ny + i];
        /* K = P Cy' (Cy P Cy' + R)^-1 with a 2 x 2 closed-form inverse (test only) */
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < ny; j++) {
                double v = 0.0;
                for (int k = 0; k < nx; k++)
                    v += EILC_AT(P, nx, i, k) * EILC_AT(m->Cy, ny, j, k);
                EILC_AT(PCt, nx, i, j) = v;
            }
        for (int i = 0; i < ny; i++)
            for (int j = 0; j < ny; j++) {
                double v = EILC_AT(lc.cfg.filter.R, ny, i, j);
                for (int k = 0; k < nx; k++)
                    v += EILC_AT(m->Cy, ny, i, k) * EILC_AT(PCt, nx, k, j);
                EILC_AT(S, ny, i, j) = v;
            }
        double det = S[0] * S[3] - S[1] * S[2];
        double Si[4] = {S[3] / det, -S[1] / det, -S[2] / det, S[0] / det};
        double *Kt = K + (size_t)t * nx * ny;
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < ny; j++)
                EILC_AT(Kt, nx, i, j) = EILC_AT(PCt, nx, i, 0) * EILC_AT(Si, ny, 0, j) +
                                        EILC_AT(PCt, nx, i, 1) * EILC_AT(Si, ny, 1, j);
        /* P(t|t) = (I - K Cy) P, P(t+1|t) = A P A' + G Q G' */
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < nx; j++) {
                double v = EILC_AT(P, nx, i, j);
                for (int k = 0; k < ny; k++)
                    v -= EILC_AT(Kt, nx, i, k) * EILC_AT(PCt, nx, j, k);
                EILC_AT(Pn, nx, i, j) = v;
            }
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < nx; j++) {
                double v = 0.0;
                for (int k = 0; k < nx; k++)
                    v += EILC_AT(m->A, nx, i, k) * EILC_AT(Pn, nx, k, j);
                EILC_AT(tmp, nx, i, j) = v;
            }
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < nx; j++) {
                double v = EILC_AT(lc.cfg.filter.Q, nx, i, j);
                for (int k = 0; k < nx; k++)
                    v += EILC_AT(tmp, nx, i, k) * EILC_AT(m->A, nx, j, k);
                EILC_AT(P, nx, i, j) = v;
            }
    }

    /* A~(t) = (I - K(t+1) Cy) A and B~(t) = (I - K(t+1) Cy) Bu, t = 0..N-2 */
    double *At = eilc_alloc((size_t)N * nx * nx), *Bt = eilc_alloc((size_t)N * nx);
    for (long t = 0; t + 1 < N; t++) {
        const double *Kn = K + (size_t)(t + 1) * nx * ny;
        double IKC[9];
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < nx; j++) {
                double v = i == j ? 1.0 : 0.0;
                for (int k = 0; k < ny; k++)
                    v -= EILC_AT(Kn, nx, i, k) * EILC_AT(m->Cy, ny, k, j);
                EILC_AT(IKC, nx, i, j) = v;
            }
        for (int i = 0; i < nx; i++) {
            double b = 0.0;
            for (int k = 0; k < nx; k++)
                b += EILC_AT(IKC, nx, i, k) * m->Bu[k];
            Bt[t * nx + i] = b;
            for (int j = 0; j < nx; j++) {
                double v = 0.0;
                for (int k = 0; k < nx; k++)
                    v += EILC_AT(IKC, nx, i, k) * EILC_AT(m->A, nx, k, j);
                EILC_AT(At + t * nx * nx, nx, i, j) = v;
            }
        }
    }
    /* the sum formula for each t, phi~(t, j) accumulated from j = t down */
    double maxdev = 0.0, scale = 0.0;
    for (long t = 0; t < N; t++) {
        double xb[3] = {0, 0, 0}, phi[9], nphi[9];
        memset(phi, 0, sizeof phi);
        for (int i = 0; i < nx; i++)
            EILC_AT(phi, nx, i, i) = 1.0; /* phi~(t, t) */
        for (long j = t; j >= 0; j--) {
            /* here phi = phi~(t, j) */
            if (j >= 1) {
                const double *Kj = K + (size_t)j * nx * ny;
                for (int i = 0; i < nx; i++)
                    for (int k = 0; k < nx; k++) {
                        double kin = 0.0; /* (K(j) (y(j) - Dyu u(j)))_k */
                        for (int a = 0; a < ny; a++)
                            kin += EILC_AT(Kj, nx, k, a) *
                                   (y[j * ny + a] - EILC_AT(m->Dyu, ny, a, 0) * u[j]);
                        xb[i] += EILC_AT(phi, nx, i, k) * kin;
                    }
            } else {
                for (int i = 0; i < nx; i++)
                    for (int k = 0; k < nx; k++)
                        xb[i] += EILC_AT(phi, nx, i, k) * rn.tr.xhat[k]; /* x_hat(0|0) */
            }
            if (j == 0)
                break;
            /* + phi~(t, j) B~(j-1) u(j-1), then phi~(t, j-1) = phi~(t, j) A~(j-1) */
            for (int i = 0; i < nx; i++)
                for (int k = 0; k < nx; k++)
                    xb[i] += EILC_AT(phi, nx, i, k) * Bt[(j - 1) * nx + k] * u[j - 1];
            for (int i = 0; i < nx; i++)
                for (int c = 0; c < nx; c++) {
                    double v = 0.0;
                    for (int k = 0; k < nx; k++)
                        v += EILC_AT(phi, nx, i, k) * EILC_AT(At + (j - 1) * nx * nx, nx, k, c);
                    EILC_AT(nphi, nx, i, c) = v;
                }
            memcpy(phi, nphi, sizeof phi);
        }
        for (int i = 0; i < nx; i++) {
            maxdev = fmax(maxdev, fabs(xb[i] - rn.tr.xhat[t * nx + i]));
            scale = fmax(scale, fabs(rn.tr.xhat[t * nx + i]));
        }
    }
    print_message("KF batch form (Appendix A) vs the trial's filter: max |dx_hat| / max |x_hat| = "
                  "%.2e\n",
                  maxdev / scale);
    assert_true(maxdev <= 1e-12 * scale);
    eilc_free(r);
    eilc_free(u);
    eilc_free(y);
    eilc_free(K);
    eilc_free(At);
    eilc_free(Bt);
    runner_free(&rn);
    free_system(&lc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_separation_stationary_kf),
        cmocka_unit_test(test_separation_time_varying_kf),
        cmocka_unit_test(test_convergence_siso),
        cmocka_unit_test(test_convergence_mimo),
        cmocka_unit_test(test_kf_batch_form),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

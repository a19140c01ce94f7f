/* The constrained ILC update (issue 20; ilc/qp.h, qp_riccati.h, qp_lifted.h):
 * - the KKT conditions of every answer, checked by a routine of this file on a dense T
 *   simulated by the test fixture (fixture_qp.h; not the solvers' check): feasibility <= 1e-9
 *   of the rows' scale, stationarity <= 1e-8 of its terms, complementarity (the duality gap
 *   sum |y_i| dist_i <= 1e-8 J, and a row whose multiplier moves the gradient by 1e-4 of its
 *   scale at its bound to 1e-7), the multipliers' signs;
 * - the Riccati and lifted solvers agree to 1e-8 with each bound type alone and all together,
 *   on the flexible joint's 4-state loop (SISO) and on a random LTV system with feedthrough
 *   (nu = nz = 2), and the bound that the unconstrained update breaks becomes active;
 * - inactive bounds: the answer equals the unconstrained update (riccati.h) to 1e-10, and the
 *   interior-point iterations alone, started from du = 0, reach it to 1e-9;
 * - du_max = 0 (a constant input): the closed-form best constant, with and without u_max;
 * - infeasible output bounds are refused with the bound and the first t where they fail, both
 *   worked out here independently; bad bounds are refused before any work; a method out of
 *   iterations and a wrong answer fed to the check are reported;
 * - the Riccati workspace grows linearly in N. */
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plants/joint/closedloop.h"
#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "ilc/qp.h"
#include "ilc/qp_lifted.h"
#include "ilc/qp_riccati.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "fixture_qp.h"

/* ------------------------------------------------------------------------------------------ */
/* An independent KKT check on a dense T (fixture_qp.h)                                        */

typedef struct {
    double feas, stat, comp, comp_row;
    int sign_errors;
} kkt;

/* W(t) = U'U applied to x (nz) */
static void apply_W(const double *U, int nz, const double *x, double *out)
{
    double ux[16];
    for (int i = 0; i < nz; i++) {
        ux[i] = 0.0;
        for (int k = i; k < nz; k++)
            ux[i] += (U ? U[k * nz + i] : (i == k)) * x[k];
    }
    for (int j = 0; j < nz; j++) {
        out[j] = 0.0;
        for (int k = 0; k <= j; k++)
            out[j] += (U ? U[j * nz + k] : (k == j)) * ux[k];
    }
}

/* The KKT conditions of qp.h's problem at (u_next, y), every product with the dense T. */
static kkt check_kkt(const eilc_qp_problem *qp, const double *T, const double *u_next,
                     const double *y)
{
    const eilc_ltv *s = qp->sys;
    const long N = s->N;
    const int nu = s->nu, nz = s->nz;
    const size_t Nu = (size_t)N * nu, Nz = (size_t)N * nz;
    const eilc_qp_bounds *b = &qp->bounds;
    double *du = calloc(Nu, sizeof(double)), *z = calloc(Nz, sizeof(double));
    double *a = calloc(Nz, sizeof(double)), *g1 = calloc(Nu, sizeof(double));
    double *gy = calloc(Nu, sizeof(double)), *gb = calloc(Nu, sizeof(double));
    double *rownorm = calloc(Nz, sizeof(double));
    kkt r = {0, 0, 0, 0, 0};
    for (size_t i = 0; i < Nu; i++)
        du[i] = u_next[i] - qp->u[i];
    for (size_t i = 0; i < Nz; i++)
        for (size_t j = 0; j < Nu; j++) {
            z[i] += T[j * Nz + i] * du[j];
            rownorm[i] += fabs(T[j * Nz + i]);
        }
    /* rows: value, bounds, |grad c|_1 */
    const long nr = N * (2 * nu + nz);
    double *val = calloc(nr, sizeof(double)), *lo = calloc(nr, sizeof(double));
    double *hi = calloc(nr, sizeof(double)), *gn = calloc(nr, sizeof(double));
    int *kind = calloc(nr, sizeof(int));
    for (long t = 0; t < N; t++)
        for (int l = 0; l < nu; l++) {
            long i = t * nu + l, j = N * nu + i;
            val[i] = u_next[i];
            lo[i] = b->u_min ? b->u_min[l] : -INFINITY;
            hi[i] = b->u_max ? b->u_max[l] : INFINITY;
            gn[i] = 1.0;
            kind[i] = 0;
            val[j] = t ? u_next[i] - u_next[i - nu] : 0.0;
            lo[j] = t && b->du_max ? -b->du_max[l] * b->Ts : -INFINITY;
            hi[j] = t && b->du_max ? b->du_max[l] * b->Ts : INFINITY;
            gn[j] = 2.0;
            kind[j] = 1;
        }
    for (long t = 0; t < N; t++)
        for (int i = 0; i < nz; i++) {
            long j = 2 * N * nu + t * nz + i;
            val[j] = (qp->zhat ? qp->zhat[t * nz + i] : 0.0) + z[t * nz + i];
            lo[j] = t && b->z_min ? b->z_min[i] : -INFINITY;
            hi[j] = t && b->z_max ? b->z_max[i] : INFINITY;
            gn[j] = rownorm[t * nz + i];
            kind[j] = 2;
        }
    double scale[3] = {1e-300, 1e-300, 1e-300}, J = 0.0, gap = 0.0;
    for (long i = 0; i < nr; i++) {
        if (!isfinite(lo[i]) && !isfinite(hi[i]))
            continue;
        scale[kind[i]] = fmax(scale[kind[i]], fabs(val[i]));
        if (isfinite(lo[i]))
            scale[kind[i]] = fmax(scale[kind[i]], fabs(lo[i]));
        if (isfinite(hi[i]))
            scale[kind[i]] = fmax(scale[kind[i]], fabs(hi[i]));
    }
    for (size_t i = 0; i < Nu; i++) /* a rate is rounded as the inputs it is made of */
        scale[1] = fmax(scale[1], fabs(u_next[i]));
    /* stationarity: T'W(T du - e) + Wu u_next + lambda du + y_u + D'y_du + T'y_z */
    for (long t = 0; t < N; t++) {
        double d[16];
        for (int i = 0; i < nz; i++)
            d[i] = z[t * nz + i] - qp->e[t * nz + i];
        apply_W(qp->U ? qp->U + t * nz * nz : NULL, nz, d, a + t * nz);
        for (int i = 0; i < nz; i++)
            J += 0.5 * d[i] * a[t * nz + i];
    }
    for (long t = 0; t < N; t++)
        for (int l = 0; l < nu; l++) {
            J += 0.5 * qp->lambda * du[t * nu + l] * du[t * nu + l];
            for (int k = 0; k < nu; k++)
                J += 0.5 * u_next[t * nu + l] * qp->Wu[k * nu + l] * u_next[t * nu + k];
        }
    const double *yu = y, *ydu = y + Nu, *yz = y + 2 * Nu;
    for (size_t j = 0; j < Nu; j++) {
        for (size_t i = 0; i < Nz; i++) {
            g1[j] += T[j * Nz + i] * a[i];
            gy[j] += T[j * Nz + i] * yz[i];
        }
        gy[j] += yu[j] + ydu[j] - (j + nu < Nu ? ydu[j + nu] : 0.0);
        const long t = (long)j / nu;
        const int l = (int)(j % (size_t)nu);
        gb[j] = qp->lambda * du[j];
        for (int k = 0; k < nu; k++)
            gb[j] += qp->Wu[k * nu + l] * u_next[t * nu + k];
    }
    double D = 0.0;
    for (size_t j = 0; j < Nu; j++)
        D = fmax(D, fmax(fabs(g1[j]), fmax(fabs(gb[j]), fabs(gy[j]))));
    for (size_t j = 0; j < Nu; j++)
        r.stat = fmax(r.stat, fabs(g1[j] + gb[j] + gy[j]) / D);
    /* feasibility, signs, complementarity */
    for (long i = 0; i < nr; i++) {
        r.feas = fmax(r.feas, fmax(fmax(lo[i] - val[i], val[i] - hi[i]), 0.0) / scale[kind[i]]);
        if ((y[i] > 0 && !isfinite(hi[i])) || (y[i] < 0 && !isfinite(lo[i])))
            r.sign_errors++;
        if (y[i] == 0.0)
            continue;
        double dist = y[i] > 0 ? hi[i] - val[i] : val[i] - lo[i];
        gap += fabs(y[i]) * fabs(dist);
        /* a row whose multiplier moves the gradient by 1e-4 of its scale is at its bound (to
         * 1e-7 of the rows' scale: an interior-point answer's active rows are a slack ~ mu/z
         * inside) */
        if (fabs(y[i]) * gn[i] > 1e-4 * D)
            r.comp_row = fmax(r.comp_row, fabs(dist) / scale[kind[i]]);
    }
    /* and the duality gap sum |y_i| dist_i, relative to the objective (it bounds J - J*) */
    r.comp = gap / J;
    free(du);
    free(z);
    free(a);
    free(g1);
    free(gy);
    free(gb);
    free(rownorm);
    free(val);
    free(lo);
    free(hi);
    free(gn);
    free(kind);
    return r;
}

static void assert_kkt(const eilc_qp_problem *qp, const double *T, const double *u_next,
                       const double *y, const char *what, const char *solver)
{
    kkt r = check_kkt(qp, T, u_next, y);
    if (!(r.feas <= 1e-9) || !(r.stat <= 1e-8) || !(r.comp <= 1e-8) || !(r.comp_row <= 1e-7) ||
        r.sign_errors)
        fail_msg("%s, %s: KKT feasibility %.3g, stationarity %.3g, complementarity: gap %.3g, "
                 "rows %.3g; %d signs",
                 what, solver, r.feas, r.stat, r.comp, r.comp_row, r.sign_errors);
}

/* Solve with both solvers; KKT of each, agreement; returns the Riccati answer's info. */
static eilc_qp_info solve_both(const problem *p, const eilc_qp_problem *q,
                               const eilc_qp_settings *set, double *ur, double tol_agree,
                               const char *what)
{
    const long N = p->sys.N;
    const int n = p->sys.n, nu = p->sys.nu, nz = p->sys.nz;
    eilc_qp_riccati_ws rw;
    eilc_qp_lifted_ws lw;
    assert_int_equal(eilc_qp_riccati_ws_alloc(&rw, N, n, nu, nz), EILC_OK);
    assert_int_equal(eilc_qp_lifted_ws_alloc(&lw, N, n, nu, nz), EILC_OK);
    double *ul = eilc_alloc((size_t)N * nu);
    eilc_qp_info ir, il;
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_qp_riccati_solve(&rw, q, set, ur, &ir, &err);
    if (st != EILC_OK)
        fail_msg("%s: riccati: %s", what, eilc_error_text(&err));
    assert_kkt(q, p->T, ur, rw.ipm.y, what, "riccati");
    st = eilc_qp_lifted_solve(&lw, q, set, ul, &il, &err);
    if (st != EILC_OK)
        fail_msg("%s: lifted: %s", what, eilc_error_text(&err));
    assert_kkt(q, p->T, ul, lw.ipm.y, what, "lifted");
    double d = tu_rel_diff(ur, ul, (size_t)N * nu);
    print_message("%s: riccati - lifted %.2g\n", what, d);
    if (!(d <= tol_agree))
        fail_msg("%s: riccati and lifted differ by %.3g (relative)", what, d);
    /* the solver's own report agrees with what was found */
    assert_true(ir.feas <= set->tol_feas && ir.stat <= set->tol_stat && ir.gap <= set->tol_gap);
    assert_int_equal(ir.active, ir.active_u + ir.active_du + ir.active_z);
    eilc_error_free(&err);
    eilc_free(ul);
    eilc_qp_riccati_ws_free(&rw);
    eilc_qp_lifted_ws_free(&lw);
    return ir;
}

/* ------------------------------------------------------------------------------------------ */

static void check_each_bound(problem *p, const char *name)
{
    const long N = p->sys.N;
    const int nu = p->sys.nu;
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    double *ur = eilc_alloc((size_t)N * nu);
    const int cases[] = {B_U, B_DU, B_Z, B_U | B_DU | B_Z};
    const char *names[] = {"u", "du", "z", "all"};
    for (int c = 0; c < 4; c++) {
        bound_store bs;
        eilc_qp_problem q = make_qp(p, cases[c], c == 3 ? 0.1 : 0.2, &bs);
        char what[64];
        snprintf(what, sizeof what, "%s, %s bounds", name, names[c]);
        eilc_qp_info info = solve_both(p, &q, &set, ur, 1e-8, what);
        /* the unconstrained update broke the bounds, so the method ran and bounds are active */
        if (!(info.iterations > 0))
            fail_msg("%s: no iterations", what);
        if ((cases[c] & B_U) && !(info.active_u > 0))
            fail_msg("%s: no u bound active", what);
        if ((cases[c] & B_DU) && !(info.active_du > 0))
            fail_msg("%s: no du bound active", what);
        if ((cases[c] & B_Z) && !(info.active_z > 0))
            fail_msg("%s: no z bound active", what);
        if (!(cases[c] & B_U))
            assert_int_equal(info.active_u, 0);
        print_message("%s: %d iterations, %ld active (u %ld, du %ld, z %ld), checked feas %.1e "
                      "stat %.1e gap %.1e\n",
                      what, info.iterations, info.active, info.active_u, info.active_du,
                      info.active_z, info.feas, info.stat, info.gap);
    }
    eilc_free(ur);
}

static void test_joint_each_bound_and_all(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 300);
    check_each_bound(&p, "joint N = 300");
    problem_free(&p);
}

static void test_mimo_each_bound_and_all(void **state)
{
    (void)state;
    problem p;
    mimo_problem(&p, 80, 31);
    check_each_bound(&p, "mimo nu = nz = 2, N = 80");
    problem_free(&p);
}

/* Bounds the unconstrained update meets: its answer, unchanged; and the iterations alone. */
static void check_inactive(problem *p, const char *name)
{
    const long N = p->sys.N;
    const int nu = p->sys.nu;
    bound_store bs;
    eilc_qp_problem q = make_qp(p, B_U | B_DU | B_Z, -0.5, &bs); /* widened by half the range */
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    double *ur = eilc_alloc((size_t)N * nu);
    eilc_qp_info info = solve_both(p, &q, &set, ur, 1e-10, name);
    assert_int_equal(info.iterations, 0);
    assert_int_equal(info.active, 0);
    double d = tu_rel_diff(ur, p->u0, (size_t)N * nu);
    if (!(d <= 1e-10))
        fail_msg("%s: inactive bounds: %.3g from the unconstrained update", name, d);
    /* the interior-point method from du = 0, without the unconstrained start */
    set.unconstrained_first = false;
    info = solve_both(p, &q, &set, ur, 1e-9, name);
    assert_true(info.iterations > 0);
    d = tu_rel_diff(ur, p->u0, (size_t)N * nu);
    if (!(d <= 1e-9))
        fail_msg("%s: inactive bounds, iterations alone: %.3g from the unconstrained update",
                 name, d);
    print_message("%s: inactive bounds; the iterations alone: %d, %.2g from the unconstrained\n",
                  name, info.iterations, d);
    eilc_free(ur);
}

static void test_inactive_bounds_equal_unconstrained(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 300);
    check_inactive(&p, "joint");
    problem_free(&p);
    mimo_problem(&p, 80, 32);
    check_inactive(&p, "mimo");
    problem_free(&p);
}

/* du_max = 0: u_{k+1} = c for all t, c the minimiser of the scalar quadratic
 * J(c) = 1/2 |U(e - T(c 1 - u_k))|^2 + 1/2 Wu c^2 N + 1/2 lambda |c 1 - u_k|^2, i.e.
 * c = (g'W(e + T u_k) + lambda sum u_k) / (g'W g + (Wu + lambda) N), g = T 1; with u_max below
 * it, c = u_max (J is convex in c). */
static void test_rate_zero_closed_form(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 200);
    const long N = p.sys.N;
    double num = 0.0, den = 0.0, su = 0.0;
    for (long t = 0; t < N; t++) {
        double g = 0.0, tu = 0.0;
        for (long j = 0; j < N; j++) {
            g += p.T[j * N + t];
            tu += p.T[j * N + t] * p.u[j];
        }
        const double w = p.U[t] * p.U[t];
        num += g * w * (p.e[t] + tu);
        den += g * w * g;
        su += p.u[t];
    }
    const double c = (num + p.lambda * su) / (den + (p.Wu[0] + p.lambda) * (double)N);
    double zero = 0.0, umax = 0.5 * c, *ur = eilc_alloc(N);
    eilc_qp_problem q = {.sys = &p.sys, .U = p.U, .e = p.e, .zhat = p.zhat, .u = p.u,
                         .Wu = p.Wu, .lambda = p.lambda,
                         .bounds = {.du_max = &zero, .Ts = p.Ts}};
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    solve_both(&p, &q, &set, ur, 1e-8, "du_max = 0");
    for (long t = 0; t < N; t++)
        if (!(fabs(ur[t] - c) <= 1e-8 * fabs(c)))
            fail_msg("du_max = 0: u(%ld) = %.17g, the best constant is %.17g", t, ur[t], c);
    assert_true(c > 0.0);
    q.bounds.u_max = &umax;
    solve_both(&p, &q, &set, ur, 1e-8, "du_max = 0, u_max = c/2");
    for (long t = 0; t < N; t++)
        if (!(fabs(ur[t] - umax) <= 1e-8 * fabs(umax)))
            fail_msg("du_max = 0, u_max: u(%ld) = %.17g, expected u_max = %.17g", t, ur[t], umax);
    eilc_free(ur);
    problem_free(&p);
}

/* ------------------------------------------------------------------------------------------ */
/* Refusals                                                                                    */

static void expect_status(const problem *p, const eilc_qp_problem *q, const eilc_qp_settings *set,
                          eilc_status want, const char *needle1, const char *needle2)
{
    const long N = p->sys.N;
    const int n = p->sys.n, nu = p->sys.nu, nz = p->sys.nz;
    eilc_qp_riccati_ws rw;
    eilc_qp_lifted_ws lw;
    assert_int_equal(eilc_qp_riccati_ws_alloc(&rw, N, n, nu, nz), EILC_OK);
    assert_int_equal(eilc_qp_lifted_ws_alloc(&lw, N, n, nu, nz), EILC_OK);
    double *un = eilc_alloc((size_t)N * nu);
    for (int s = 0; s < 2; s++) {
        eilc_error err = EILC_ERROR_INIT;
        eilc_status st = s == 0 ? eilc_qp_riccati_solve(&rw, q, set, un, NULL, &err)
                                : eilc_qp_lifted_solve(&lw, q, set, un, NULL, &err);
        const char *msg = eilc_error_text(&err);
        if (st != want || !strstr(msg, needle1) || (needle2 && !strstr(msg, needle2)))
            fail_msg("%s: status %d (%s), wanted %d with '%s' and '%s': %s",
                     s ? "lifted" : "riccati", st, eilc_strerror(st), want, needle1,
                     needle2 ? needle2 : "", msg);
        print_message("%s: %s\n", s ? "lifted" : "riccati", msg);
        eilc_error_free(&err);
    }
    eilc_free(un);
    eilc_qp_riccati_ws_free(&rw);
    eilc_qp_lifted_ws_free(&lw);
}

/* The joint's predicted output cannot be moved where T's row is zero (the input reaches it
 * three samples later): a z_min above z_hat there fails at the first such t. */
static void test_infeasible_unreachable_output(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 200);
    const long N = p.sys.N;
    double zmin = fmax(p.zhat[1], p.zhat[2]) + 1e-3;
    /* the first t >= 1 with a zero row of T and z_hat below z_min, found here */
    long expect = -1;
    for (long t = 1; t < N && expect < 0; t++) {
        double row = 0.0;
        for (long j = 0; j < N; j++)
            row += fabs(p.T[j * N + t]);
        if (row == 0.0 && p.zhat[t] < zmin)
            expect = t;
    }
    assert_true(expect >= 1);
    eilc_qp_problem q = {.sys = &p.sys, .U = p.U, .e = p.e, .zhat = p.zhat, .u = p.u,
                         .Wu = p.Wu, .lambda = p.lambda, .bounds = {.z_min = &zmin}};
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    char where[32];
    snprintf(where, sizeof where, "t = %ld ", expect);
    expect_status(&p, &q, &set, EILC_STATUS_INFEASIBLE, where, "z_min[0]");
    problem_free(&p);
}

/* Two lags in series (impulse response > 0, so the smallest output the input box allows at
 * every t is that of u = u_min throughout): with z_max below it from some t0 on, the bounds
 * first fail at t0, z_max with u_min before it. */
static void test_infeasible_with_input_box(void **state)
{
    (void)state;
    const long N = 150;
    problem p;
    memset(&p, 0, sizeof p);
    double *A = eilc_alloc(4), *B = eilc_alloc(2), *C = eilc_alloc(2);
    A[0] = 0.9;
    A[1] = 0.1;
    A[2] = 0.0;
    A[3] = 0.8; /* [0.9 0; 0.1 0.8] column-major */
    B[0] = 0.2;
    B[1] = 0.0;
    C[0] = 0.0;
    C[1] = 1.0;
    p.sys = (eilc_ltv){.N = N, .n = 2, .nu = 1, .nz = 1, .A = A, .B = B, .C = C};
    p.e = eilc_alloc(N);
    p.zhat = eilc_alloc(N);
    p.u = eilc_alloc(N);
    for (long t = 0; t < N; t++) {
        p.zhat[t] = 1.0 - exp(-0.03 * (double)t); /* a rising output */
        p.e[t] = 1.0 - p.zhat[t];
        p.u[t] = 0.5;
    }
    p.Wu[0] = 0.01;
    p.lambda = 0.1;
    p.Ts = 1.0;
    p.T = dense_T(&p.sys);
    const double umin = 0.2, umax = 1.0, zmax = 0.55;
    long t0 = -1;
    for (long t = 1; t < N && t0 < 0; t++) {
        double z = p.zhat[t], row = 0.0;
        for (long j = 0; j < N; j++) {
            assert_true(p.T[j * N + t] >= 0.0);
            z += p.T[j * N + t] * (umin - p.u[j]);
            row += p.T[j * N + t];
        }
        (void)row;
        if (z > zmax)
            t0 = t;
    }
    assert_true(t0 > 10 && t0 < N - 10);
    eilc_qp_problem q = {.sys = &p.sys, .e = p.e, .zhat = p.zhat, .u = p.u, .Wu = p.Wu,
                         .lambda = p.lambda,
                         .bounds = {.u_min = &umin, .u_max = &umax, .z_max = &zmax}};
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    char where[32];
    snprintf(where, sizeof where, "t = %ld ", t0);
    expect_status(&p, &q, &set, EILC_STATUS_INFEASIBLE, where, "z_max[0]");
    eilc_error err = EILC_ERROR_INIT;
    /* the input's lower bound holds it: named among the bounds before */
    eilc_qp_riccati_ws rw;
    assert_int_equal(eilc_qp_riccati_ws_alloc(&rw, N, 2, 1, 1), EILC_OK);
    double *un = eilc_alloc(N);
    assert_int_equal(eilc_qp_riccati_solve(&rw, &q, &set, un, NULL, &err), EILC_STATUS_INFEASIBLE);
    assert_non_null(strstr(eilc_error_text(&err), "u_min"));
    /* with z_max just above that least output, the bounds can be met */
    double zmax2 = 0.0;
    for (long t = 1; t < N; t++) {
        double z = p.zhat[t];
        for (long j = 0; j < N; j++)
            z += p.T[j * N + t] * (umin - p.u[j]);
        zmax2 = fmax(zmax2, z);
    }
    zmax2 += 1e-3;
    q.bounds.z_max = &zmax2;
    eilc_error_clear(&err);
    solve_both(&p, &q, &set, un, 1e-8, "two lags, z_max just met");
    eilc_error_free(&err);
    eilc_free(un);
    eilc_qp_riccati_ws_free(&rw);
    eilc_free(A);
    eilc_free(B);
    eilc_free(C);
    p.sys.A = p.sys.B = p.sys.C = NULL;
    problem_free(&p);
}

static void test_bad_bounds_refused(void **state)
{
    (void)state;
    double lo[2] = {1.0, 0.0}, hi[2] = {0.5, 1.0}, r[2] = {-1.0, 1.0}, nan_[2] = {NAN, 0.0};
    eilc_qp_bounds b = {.u_min = lo, .u_max = hi};
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_qp_bounds_check(&b, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "u_min[0] = 1 is above u_max[0] = 0.5"));
    eilc_error_clear(&err);
    b = (eilc_qp_bounds){.du_max = r, .Ts = 0.01};
    assert_int_equal(eilc_qp_bounds_check(&b, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "du_max[0] = -1"));
    eilc_error_clear(&err);
    r[0] = 1.0;
    b = (eilc_qp_bounds){.du_max = r};
    assert_int_equal(eilc_qp_bounds_check(&b, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "sample time Ts > 0"));
    eilc_error_clear(&err);
    b = (eilc_qp_bounds){.z_max = nan_};
    assert_int_equal(eilc_qp_bounds_check(&b, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "z_max[0] is NaN"));
    eilc_error_clear(&err);
    /* every rule broken is a line of its own */
    lo[1] = 2.0;
    b = (eilc_qp_bounds){.u_min = lo, .u_max = hi, .z_min = lo, .z_max = hi};
    assert_int_equal(eilc_qp_bounds_check(&b, 2, 2, &err), EILC_ERR_CONFIG);
    assert_non_null(strstr(eilc_error_text(&err), "u_min[1] = 2 is above u_max[1] = 1"));
    assert_non_null(strstr(eilc_error_text(&err), "z_min[1] = 2 is above z_max[1] = 1"));
    eilc_error_free(&err);
    b = (eilc_qp_bounds){.u_min = hi, .u_max = hi, .du_max = r, .Ts = 1.0};
    assert_int_equal(eilc_qp_bounds_check(&b, 2, 2, NULL), EILC_OK);
    assert_true(eilc_qp_bounds_any(&b, 2, 2));
    b = (eilc_qp_bounds){0};
    assert_false(eilc_qp_bounds_any(&b, 2, 2));
    /* a solve refuses them before any work */
    problem p;
    mimo_problem(&p, 20, 33);
    lo[0] = 1.0;
    lo[1] = 0.0;
    eilc_qp_problem q = {.sys = &p.sys, .U = p.U, .e = p.e, .zhat = p.zhat, .u = p.u,
                         .Wu = p.Wu, .lambda = p.lambda, .bounds = {.u_min = lo, .u_max = hi}};
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    expect_status(&p, &q, &set, EILC_ERR_CONFIG, "u_min[0] = 1 is above u_max[0] = 0.5", NULL);
    problem_free(&p);
}

/* Out of iterations: a distinct status that names a bound and t. */
static void test_not_converged(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 200);
    bound_store bs;
    eilc_qp_problem q = make_qp(&p, B_U | B_DU | B_Z, 0.1, &bs);
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    set.max_iter = 2;
    expect_status(&p, &q, &set, EILC_STATUS_QP_NOT_CONVERGED, "did not converge in 2", "t = ");
    problem_free(&p);
}

/* The check refuses a wrong answer: u_max broken at one t, and a multiplier of a bound that
 * is not there. */
static void test_check_refuses_wrong_answers(void **state)
{
    (void)state;
    problem p;
    joint_problem(&p, 200);
    const long N = p.sys.N;
    bound_store bs;
    eilc_qp_problem q = make_qp(&p, B_U, 0.2, &bs);
    eilc_qp_settings set;
    eilc_qp_settings_default(&set);
    eilc_qp_riccati_ws rw;
    assert_int_equal(eilc_qp_riccati_ws_alloc(&rw, N, 4, 1, 1), EILC_OK);
    double *un = eilc_alloc(N), *work = eilc_alloc(eilc_qp_check_work_size(N, 4, 1, 1));
    assert_int_equal(eilc_qp_riccati_solve(&rw, &q, &set, un, NULL, NULL), EILC_OK);
    eilc_qp_info info;
    assert_int_equal(eilc_qp_check(&q, un, rw.ipm.y, &set, &info, work, NULL), EILC_OK);
    long t = 0;
    while (!(fabs(un[t] - bs.u_max[0]) < 1e-9)) /* an active u_max */
        t++;
    un[t] += 1e-6;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_qp_check(&q, un, rw.ipm.y, &set, &info, work, &err),
                     EILC_STATUS_QP_NOT_CONVERGED);
    char want[48];
    snprintf(want, sizeof want, "t = %ld: u_max[0]", t);
    if (!strstr(eilc_error_text(&err), want))
        fail_msg("wanted '%s': %s", want, eilc_error_text(&err));
    un[t] -= 1e-6;
    eilc_error_clear(&err);
    /* a multiplier on a rate row (no rate bound given) */
    rw.ipm.y[N + 5] = 1e-3;
    assert_int_equal(eilc_qp_check(&q, un, rw.ipm.y, &set, &info, work, &err),
                     EILC_STATUS_QP_NOT_CONVERGED);
    assert_non_null(strstr(eilc_error_text(&err), "t = 5: a multiplier"));
    assert_non_null(strstr(eilc_error_text(&err), "du_max[0], a bound that is not given"));
    eilc_error_clear(&err);
    /* stationarity: an input moved off its optimum inside the bounds */
    rw.ipm.y[N + 5] = 0.0;
    for (t = 0; t < N; t++)
        if (un[t] < bs.u_max[0] - 1e-3 && un[t] > bs.u_min[0] + 1e-3)
            break;
    un[t] += 1e-4;
    assert_int_equal(eilc_qp_check(&q, un, rw.ipm.y, &set, &info, work, &err),
                     EILC_STATUS_QP_NOT_CONVERGED);
    assert_non_null(strstr(eilc_error_text(&err), "stationarity"));
    eilc_error_free(&err);
    eilc_free(un);
    eilc_free(work);
    eilc_qp_riccati_ws_free(&rw);
    problem_free(&p);
}

/* The Riccati workspace is O(N): bytes(N) = a + b N exactly; the lifted one grows as N^2. */
static void test_workspace_linear(void **state)
{
    (void)state;
    const long Ns[] = {250, 1000, 4000, 100000};
    const size_t b1 = eilc_qp_riccati_ws_bytes(1000, 4, 1, 1),
                 b2 = eilc_qp_riccati_ws_bytes(2000, 4, 1, 1),
                 b4 = eilc_qp_riccati_ws_bytes(4000, 4, 1, 1);
    assert_true(b4 - b2 == 2 * (b2 - b1));
    for (int i = 0; i < 4; i++) {
        size_t b = eilc_qp_riccati_ws_bytes(Ns[i], 4, 1, 1);
        print_message("riccati workspace at N = %ld: %zu bytes (%.0f per sample)\n", Ns[i], b,
                      (double)b / (double)Ns[i]);
        assert_true(b < 1000 * (size_t)Ns[i] + 4096);
    }
    assert_true(eilc_qp_lifted_ws_bytes(2000, 4, 1, 1) > 3 * eilc_qp_lifted_ws_bytes(1000, 4, 1, 1));
    eilc_qp_riccati_ws ws;
    assert_int_equal(eilc_qp_riccati_ws_alloc(&ws, 100000, 4, 1, 1), EILC_OK);
    eilc_qp_riccati_ws_free(&ws);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_joint_each_bound_and_all),
        cmocka_unit_test(test_mimo_each_bound_and_all),
        cmocka_unit_test(test_inactive_bounds_equal_unconstrained),
        cmocka_unit_test(test_rate_zero_closed_form),
        cmocka_unit_test(test_infeasible_unreachable_output),
        cmocka_unit_test(test_infeasible_with_input_box),
        cmocka_unit_test(test_bad_bounds_refused),
        cmocka_unit_test(test_not_converged),
        cmocka_unit_test(test_check_refuses_wrong_answers),
        cmocka_unit_test(test_workspace_linear),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

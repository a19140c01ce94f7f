/* Test fixture: problems of the constrained update (ilc/qp.h) — the flexible joint after one
 * update and a random MIMO LTV system — with their unconstrained update, a dense T simulated
 * here, and bounds the unconstrained update breaks. Header-only, for tests/test_qp.c and
 * tests/qp_dump.c. */
#ifndef EILC_FIXTURE_QP_H
#define EILC_FIXTURE_QP_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "ilc/qp.h"
#include "ilc/riccati.h"
#include "math/linalg.h"
#include "plants/joint/closedloop.h"
#include "fixture_joint.h"
#include "fixture_ltv.h"

/* T (N nz x N nu, ld N nz) column by column: the response to a unit impulse, simulated here. */
static inline double *dense_T(const eilc_ltv *s)
{
    const long N = s->N;
    const int n = s->n, nu = s->nu, nz = s->nz;
    const size_t rows = (size_t)N * nz, cols = (size_t)N * nu;
    double *T = calloc(rows * cols, sizeof(double)), x[64], xn[64];
    for (size_t c = 0; c < cols; c++) {
        const long j = (long)c / nu;
        const int l = (int)(c % (size_t)nu);
        memset(x, 0, sizeof x);
        eilc_ltv_buf Ab;
        eilc_ltv_A_begin(s, &Ab);
        for (long t = j; t < N; t++) {
            const double *A = eilc_ltv_A(s, (long)t, &Ab), *B = s->B + t * s->sB, *C = s->C + t * s->sC;
            for (int i = 0; i < nz; i++) {
                double z = 0.0;
                for (int k = 0; k < n; k++)
                    z += C[k * nz + i] * x[k];
                if (t == j && s->D)
                    z += s->D[t * s->sD + (size_t)l * nz + i];
                T[c * rows + (size_t)t * nz + i] = z;
            }
            for (int i = 0; i < n; i++) {
                double v = t == j ? B[l * n + i] : 0.0;
                for (int k = 0; k < n; k++)
                    v += A[k * n + i] * x[k];
                xn[i] = v;
            }
            memcpy(x, xn, sizeof(double) * n);
        }
    }
    return T;
}

/* ------------------------------------------------------------------------------------------ */
/* Problems                                                                                    */

typedef struct {
    eilc_ltv sys;
    double *store, *U, *e, *zhat, *u, *u0, *z0, *T;
    double Wu[4], lambda, Ts;
    fixture_joint f;
    int joint;
} problem;

/* The unconstrained update u0 = u + du0 (riccati.h) and its predicted output z0 = zhat + T du0. */
static inline void problem_unconstrained(problem *p)
{
    const long N = p->sys.N;
    const int nu = p->sys.nu, nz = p->sys.nz;
    eilc_riccati_ws r;
    assert_int_equal(eilc_riccati_ws_alloc(&r, N, p->sys.n, nu, nz), EILC_OK);
    p->u0 = eilc_alloc((size_t)N * nu);
    p->z0 = eilc_alloc((size_t)N * nz);
    assert_int_equal(
        eilc_riccati_update(&r, &p->sys, p->U, p->e, p->u, p->Wu, p->lambda, p->u0, NULL),
        EILC_OK);
    eilc_riccati_ws_free(&r);
    p->T = dense_T(&p->sys);
    for (long t = 0; t < N * nz; t++) {
        double s = p->zhat[t];
        for (long j = 0; j < N * nu; j++)
            s += p->T[j * N * nz + t] * (p->u0[j] - p->u[j]);
        p->z0[t] = s;
    }
}

/* The flexible joint after one update: trial 0 with u = 0, u_1 = the unconstrained update,
 * trial 1 with u_1; the 4-state loop linearised along trial 1, u_k = u_1, e = r - z_hat. */
static inline void joint_problem(problem *p, long N)
{
    memset(p, 0, sizeof *p);
    p->joint = 1;
    fixture_init(&p->f, N, 1, 0.0);
    p->Wu[0] = 0.1;
    p->lambda = 1.0;
    p->Ts = 1e-3;
    p->store = eilc_alloc(eilc_closedloop4_size(N));
    p->U = eilc_alloc(N);
    p->e = eilc_alloc(N);
    p->zhat = eilc_alloc(N);
    p->u = eilc_alloc(N);
    eilc_riccati_ws r;
    assert_int_equal(eilc_riccati_ws_alloc(&r, N, 4, 1, 1), EILC_OK);
    for (int k = 0; k < 2; k++) {
        assert_int_equal(fixture_trial(&p->f, p->u, (uint64_t)k), EILC_OK);
        eilc_closedloop4(&p->f.model, 1.0, N, p->f.tr.xhat, 0, p->store, &p->sys);
        assert_int_equal(
            eilc_ilc_weights(EILC_WEIGHTING_COVARIANCE, true, N, p->f.tr.Sigma, p->U), EILC_OK);
        for (long t = 0; t < N; t++) {
            p->zhat[t] = p->f.tr.xhat[4 * t];
            p->e[t] = p->f.r[t] - p->zhat[t];
        }
        if (k == 0) {
            double *un = eilc_alloc(N);
            assert_int_equal(
                eilc_riccati_update(&r, &p->sys, p->U, p->e, p->u, p->Wu, 1.0, un, NULL), EILC_OK);
            memcpy(p->u, un, sizeof(double) * N);
            eilc_free(un);
        }
    }
    eilc_riccati_ws_free(&r);
    problem_unconstrained(p);
}

/* A random time-varying system with feedthrough, nu = nz = 2, random weights, data. */
static inline void mimo_problem(problem *p, long N, uint64_t seed)
{
    memset(p, 0, sizeof *p);
    uint64_t s = seed;
    p->store = fixture_random_ltv(&s, N, 3, 2, 2, 1, 1.2 / 3, &p->sys);
    p->U = fixture_random_weights(&s, N, 2, 2.0, 0.5);
    p->e = eilc_alloc(2 * N);
    p->zhat = eilc_alloc(2 * N);
    p->u = eilc_alloc(2 * N);
    for (long i = 0; i < 2 * N; i++) {
        p->e[i] = tu_uniform(&s);
        p->zhat[i] = 0.5 * tu_uniform(&s);
        p->u[i] = 0.3 * tu_uniform(&s);
    }
    p->Wu[0] = 0.06;
    p->Wu[1] = p->Wu[2] = 0.01;
    p->Wu[3] = 0.04;
    p->lambda = 0.3;
    p->Ts = 0.01;
    problem_unconstrained(p);
}

static inline void problem_free(problem *p)
{
    if (p->joint)
        fixture_free(&p->f);
    eilc_free(p->store);
    eilc_free(p->U);
    eilc_free(p->e);
    eilc_free(p->zhat);
    eilc_free(p->u);
    eilc_free(p->u0);
    eilc_free(p->z0);
    free(p->T);
}

/* Bounds derived from the unconstrained update, each pulled in by `frac` of its range (the
 * unconstrained update then breaks them); storage for up to nu = nz = 2. */
typedef struct {
    double u_min[2], u_max[2], du_max[2], z_min[2], z_max[2];
} bound_store;

enum { B_U = 1, B_DU = 2, B_Z = 4 };

static inline eilc_qp_problem make_qp(const problem *p, int which, double frac, bound_store *bs)
{
    const long N = p->sys.N;
    const int nu = p->sys.nu, nz = p->sys.nz;
    eilc_qp_problem q = {.sys = &p->sys, .U = p->U, .e = p->e, .zhat = p->zhat, .u = p->u,
                         .Wu = p->Wu, .lambda = p->lambda};
    for (int l = 0; l < nu; l++) {
        double lo = INFINITY, hi = -INFINITY, rate = 0.0;
        for (long t = 0; t < N; t++) {
            lo = fmin(lo, p->u0[t * nu + l]);
            hi = fmax(hi, p->u0[t * nu + l]);
            if (t)
                rate = fmax(rate, fabs(p->u0[t * nu + l] - p->u0[(t - 1) * nu + l]));
        }
        bs->u_min[l] = lo + frac * (hi - lo);
        bs->u_max[l] = hi - frac * (hi - lo);
        bs->du_max[l] = (1.0 - 2.0 * frac) * rate / p->Ts;
    }
    for (int i = 0; i < nz; i++) {
        double lo = INFINITY, hi = -INFINITY;
        for (long t = 1; t < N; t++) {
            lo = fmin(lo, p->z0[t * nz + i]);
            hi = fmax(hi, p->z0[t * nz + i]);
        }
        /* the joint's output cannot be moved in its first samples (T's rows 1, 2 are 0): only
         * an upper bound, on the overshoot */
        bs->z_min[i] = p->joint ? -INFINITY : lo + 0.5 * frac * (hi - lo);
        bs->z_max[i] = hi - 0.5 * frac * (hi - lo);
    }
    if (which & B_U) {
        q.bounds.u_min = bs->u_min;
        q.bounds.u_max = bs->u_max;
    }
    if (which & B_DU) {
        q.bounds.du_max = bs->du_max;
        q.bounds.Ts = p->Ts;
    }
    if (which & B_Z) {
        q.bounds.z_min = bs->z_min;
        q.bounds.z_max = bs->z_max;
    }
    return q;
}

#endif

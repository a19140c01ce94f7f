/* Linearised closed loops of the flexible joint (closedloop.h, docs/definition.md §3). */
#include "plants/joint/closedloop.h"

#include <string.h>

#include "math/linalg.h"

size_t eilc_closedloop4_size(long N)
{
    return 3 * (size_t)N + 16 + 8;
}

/* Where A(t) = I + Ts J(x) - kp B e2' (jac_with) varies, column-major: (2,0) = 0 + (-a),
 * (2,1) = 0 + a, a = Ts ks/Ja; (3,0) = 0 + c, (3,1) = (0 + (-c)) - kp b = (-kp b) + (-c),
 * c = Ts ks/Jm; (3,3) = 1 + (-Ts (d + F')/Jm), kept whole. v(t) = (A(2,1), A(3,0), A(3,3)) of
 * the dense A(t): A0 + sign v gives each entry back to the bit (x + (-y) = x - y, the sums
 * commute, and 0 + v = v but for v = -0, where both give +0). */
static const eilc_ltv_term joint_terms[] = {
    {.idx = 2, .var = 0, .sign = -1.0},  /* (2,0) */
    {.idx = 6, .var = 0, .sign = 1.0},   /* (2,1) */
    {.idx = 3, .var = 1, .sign = 1.0},   /* (3,0) */
    {.idx = 7, .var = 1, .sign = -1.0},  /* (3,1) */
    {.idx = 15, .var = 2, .sign = 1.0},  /* (3,3) */
};

/* joint_terms written out: x + (-y) is x - y, and 1 v is v, to the bit */
static void joint_A_form(const double *A0, const double *v, double *a)
{
    a[2] = A0[2] - v[0];
    a[6] = A0[6] + v[0];
    a[3] = A0[3] + v[1];
    a[7] = A0[7] - v[1];
    a[15] = A0[15] + v[2];
}

void eilc_closedloop4_take(double *store, long t, const double *F)
{
    /* the loop's A(t) differs from F in (3,1) alone, which is not among the numbers kept */
    double *v = store + 3 * (size_t)t;
    v[0] = F[6];
    v[1] = F[3];
    v[2] = F[15];
}

void eilc_closedloop4_finish(const eilc_joint *model, double kp, long N, const double *x0,
                             int output, double *store, eilc_ltv *sys)
{
    double *v = store, *A0 = store + 3 * (size_t)N, *B = A0 + 16, *C = B + 4;
    const double b = model->G[3]; /* df/dtau = (0, 0, 0, Ts/Jm) */
    /* the entries that do not vary, from the loop at any state (x0) */
    eilc_joint_jac_state(model, x0, A0);
    A0[2] = A0[6] = A0[3] = A0[15] = 0.0;
    A0[7] = 0.0 - kp * b;
    B[0] = B[1] = B[2] = 0.0;
    B[3] = kp * b;
    C[0] = C[1] = C[2] = C[3] = 0.0;
    C[output] = 1.0;
    *sys = (eilc_ltv){.N = N,
                      .n = 4,
                      .nu = 1,
                      .nz = 1,
                      .A = A0,
                      .sA = 0,
                      .Av = v,
                      .nAv = 3,
                      .nterms = (int)(sizeof joint_terms / sizeof joint_terms[0]),
                      .terms = joint_terms,
                      .A_form = joint_A_form,
                      .B = B,
                      .sB = 0,
                      .C = C,
                      .sC = 0,
                      .D = NULL,
                      .sD = 0};
}

void eilc_closedloop4(const eilc_joint *model, double kp, long N, const double *x, int output,
                      double *store, eilc_ltv *sys)
{
    for (long t = 0; t < N; t++) {
        double F[16];
        eilc_joint_jac_state(model, x + 4 * t, F);
        eilc_closedloop4_take(store, t, F);
    }
    eilc_closedloop4_finish(model, kp, N, x, output, store, sys);
}

size_t eilc_closedloop8_size(long N)
{
    return 64 * (size_t)N + 8 + 8 * (size_t)N;
}

void eilc_closedloop8(const eilc_joint *model, double kp, long N, const double *xhat,
                      const double *K8, double *store, eilc_ltv *sys)
{
    double *Abar = store, *bbar = store + 64 * (size_t)N, *cbar = bbar + 8;
    const double b = model->G[3];
    for (long t = 0; t < N; t++) {
        const double *xt = xhat + 4 * t;
        const double *K = K8 + 8 * t; /* 4 x 2 */
        double A[16], C[8], KC[16], IKC[16], AKC[16], AIKC[16];
        eilc_joint_jac_state(model, xt, A);
        eilc_joint_jac_meas(model, xt, C);
        eilc_small_mul(4, 2, 4, K, C, KC);
        for (int i = 0; i < 16; i++)
            IKC[i] = -KC[i];
        for (int i = 0; i < 4; i++)
            EILC_AT(IKC, 4, i, i) += 1.0;
        eilc_small_mul(4, 4, 4, A, KC, AKC);
        eilc_small_mul(4, 4, 4, A, IKC, AIKC);

        double *At = Abar + 64 * (size_t)t;
        memset(At, 0, 64 * sizeof(double));
        for (int j = 0; j < 4; j++)
            for (int i = 0; i < 4; i++) {
                EILC_AT(At, 8, i, j) = EILC_AT(A, 4, i, j);            /* plant block */
                EILC_AT(At, 8, 4 + i, j) = EILC_AT(AKC, 4, i, j);      /* A K C */
                EILC_AT(At, 8, 4 + i, 4 + j) = EILC_AT(AIKC, 4, i, j); /* A (I - K C) */
            }
        /* feedback on the true motor angle dqm = xi(1): -kp B e2' in both block rows */
        EILC_AT(At, 8, 3, 1) -= kp * b;
        EILC_AT(At, 8, 7, 1) -= kp * b;

        /* c' = e1' [K C, I - K C] */
        double *ct = cbar + 8 * (size_t)t;
        for (int j = 0; j < 4; j++) {
            ct[j] = EILC_AT(KC, 4, 0, j);
            ct[4 + j] = EILC_AT(IKC, 4, 0, j);
        }
    }
    memset(bbar, 0, 8 * sizeof(double));
    bbar[3] = kp * b;
    bbar[7] = kp * b;
    *sys = (eilc_ltv){.N = N,
                      .n = 8,
                      .nu = 1,
                      .nz = 1,
                      .A = Abar,
                      .sA = 64,
                      .B = bbar,
                      .sB = 0,
                      .C = cbar,
                      .sC = 8,
                      .D = NULL,
                      .sD = 0};
}

/* Linearised closed loops of the flexible joint (closedloop.h, docs/definition.md §3). */
#include "plants/joint/closedloop.h"

#include <string.h>

#include "math/linalg.h"

size_t eilc_closedloop4_size(long N)
{
    return 16 * (size_t)N + 8;
}

void eilc_closedloop4(const eilc_joint *model, double kp, long N, const double *x, int output,
                      double *store, eilc_ltv *sys)
{
    double *A = store, *B = store + 16 * (size_t)N, *C = B + 4;
    const double b = model->G[3]; /* df/dtau = (0, 0, 0, Ts/Jm) */
    for (long t = 0; t < N; t++) {
        double *At = A + 16 * (size_t)t;
        eilc_joint_jac_state(model, x + 4 * t, At);
        /* dtau = kp (du - dqm): A - kp B e2' */
        EILC_AT(At, 4, 3, 1) -= kp * b;
    }
    B[0] = B[1] = B[2] = 0.0;
    B[3] = kp * b;
    C[0] = C[1] = C[2] = C[3] = 0.0;
    C[output] = 1.0;
    *sys = (eilc_ltv){.N = N,
                      .n = 4,
                      .nu = 1,
                      .nz = 1,
                      .A = A,
                      .sA = 16,
                      .B = B,
                      .sB = 0,
                      .C = C,
                      .sC = 0,
                      .D = NULL,
                      .sD = 0};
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

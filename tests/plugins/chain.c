/*
 * A test plugin of the largest size a plugin may have (issue 24, tests/sizes/sizes.sh): a chain of
 * K = 16 masses, each on a cubic spring to the ground and coupled to its neighbours,
 *   m q_i'' = tau_i + w_i - c q_i' - k q_i - k3 q_i^3 - kc (2 q_i - q_{i-1} - q_{i+1})
 * (q_0 = q_{K+1} = 0), continuous, explicit Euler. x = (q_1..q_K, q_1'..q_K'): nx = 32; ntau =
 * nw = 16; the whole state is measured and controlled: ny = nz = 32 (EILC_PLUGIN_DIM_MAX).
 */
#include <stdio.h>

#include "eilc/plugin.h"

enum { K = 16, NX = 2 * K };
enum { PM, PC, PK, PK3, PKC, NP };

static const eilc_plugin_param params[NP] = {
    {"m", 1.0, "kg", 1e-6, 1e6, "mass"},
    {"c", 2.0, "N s/m", 0.0, 1e6, "damping"},
    {"k", 4.0, "N/m", 0.0, 1e6, "spring to the ground"},
    {"k3", 1.0, "N/m^3", 0.0, 1e6, "cubic spring to the ground"},
    {"kc", 1.0, "N/m", 0.0, 1e6, "coupling spring"},
};

static void f(const double *x, const double *tau, const double *w, const double *p, double Ts,
              double *xdot)
{
    (void)Ts;
    for (int i = 0; i < K; i++) {
        const double q = x[i], left = i > 0 ? x[i - 1] : 0.0, right = i < K - 1 ? x[i + 1] : 0.0;
        xdot[i] = x[K + i];
        xdot[K + i] = (tau[i] + w[i] - p[PC] * x[K + i] - p[PK] * q - p[PK3] * q * q * q -
                       p[PKC] * (2.0 * q - left - right)) /
                      p[PM];
    }
}

/* df/dx, nx x nx column-major */
static void f_x(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *A)
{
    (void)tau;
    (void)w;
    (void)Ts;
    for (int i = 0; i < NX * NX; i++)
        A[i] = 0.0;
    for (int i = 0; i < K; i++) {
        A[(K + i) * NX + i] = 1.0; /* dq_i'/dv_i */
        A[i * NX + K + i] = -(p[PK] + 3.0 * p[PK3] * x[i] * x[i] + 2.0 * p[PKC]) / p[PM];
        if (i > 0)
            A[(i - 1) * NX + K + i] = p[PKC] / p[PM];
        if (i < K - 1)
            A[(i + 1) * NX + K + i] = p[PKC] / p[PM];
        A[(K + i) * NX + K + i] = -p[PC] / p[PM];
    }
}

/* df/dtau = df/dw, nx x K */
static void f_tau(const double *x, const double *tau, const double *w, const double *p, double Ts,
                  double *B)
{
    (void)x;
    (void)tau;
    (void)w;
    (void)Ts;
    for (int i = 0; i < NX * K; i++)
        B[i] = 0.0;
    for (int i = 0; i < K; i++)
        B[i * NX + K + i] = 1.0 / p[PM];
}

static void state(const double *x, const double *p, double *y)
{
    (void)p;
    for (int i = 0; i < NX; i++)
        y[i] = x[i];
}

static void state_x(const double *x, const double *p, double *C)
{
    (void)x;
    (void)p;
    for (int i = 0; i < NX * NX; i++)
        C[i] = 0.0;
    for (int i = 0; i < NX; i++)
        C[i * NX + i] = 1.0;
}

static char names[NX + K][8];
static const char *state_names[NX], *input_names[K];

__attribute__((constructor)) static void make_names(void)
{
    for (int i = 0; i < K; i++) {
        snprintf(names[i], sizeof names[i], "q%d", i + 1);
        snprintf(names[K + i], sizeof names[K + i], "v%d", i + 1);
        snprintf(names[NX + i], sizeof names[NX + i], "tau%d", i + 1);
        state_names[i] = names[i];
        state_names[K + i] = names[K + i];
        input_names[i] = names[NX + i];
    }
}

const eilc_plugin eilc_plugin_v1 = {
    .abi_version = EILC_PLUGIN_ABI_VERSION,
    .name = "test_chain",
    .nx = NX, .ntau = K, .ny = NX, .nz = NX, .nw = K, .np = NP,
    .state_names = state_names, .input_names = input_names, .meas_names = state_names,
    .output_names = state_names,
    .params = params,
    .time = EILC_PLUGIN_CONTINUOUS, .integrator = EILC_PLUGIN_EULER,
    .f = f, .h = state, .g = state,
    .f_x = f_x, .f_tau = f_tau, .f_w = f_tau, .h_x = state_x, .g_x = state_x,
};

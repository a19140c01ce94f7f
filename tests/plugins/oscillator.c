/*
 * Test plugins (tests/plugins/plugins.sh): one small model, a nonlinear
 * oscillator m x'' = tau + w - c x' - k sin(x), built in variants selected by VARIANT:
 *   GOOD        correct analytic Jacobians (continuous, explicit Euler)
 *   WRONG_JAC   f_x with the sign of d(x'')/dx flipped: check-model must catch it
 *   BAD_ABI     abi_version 2
 *   BAD_SIZES   nx = 0
 *   NO_SYMBOL   the descriptor under another name
 *   NO_F        f missing
 *   NAN         f returns NaN once x > p.nan_above (a runtime error naming f)
 *   BAD_DEFAULT a parameter whose default lies outside its range
 *   BAD_NAME    a state name with a comma (names stand in CSV columns)
 *   LOG_CLASH   the measurement named "u", as the ILC input's column of a log (step, simulate)
 */
#include <math.h>

#include "eilc/plugin.h"

#define GOOD 1
#define WRONG_JAC 2
#define BAD_ABI 3
#define BAD_SIZES 4
#define NO_SYMBOL 5
#define NO_F 6
#define NAN_F 7
#define BAD_DEFAULT 8
#define BAD_NAME 9
#define LOG_CLASH 10

#ifndef VARIANT
#define VARIANT GOOD
#endif

enum { PM, PC, PK, PNAN, NP };

static const eilc_plugin_param params[NP] = {
    {"m", 1.0, "kg", 1e-6, 1e6, "mass"},
    {"c", 0.5, "N s/m", 0.0, 1e6, "damping"},
    {"k", 4.0, "N", 0.0, 1e6, "spring"},
#if VARIANT == BAD_DEFAULT
    {"nan_above", -1.0, "m", 0.0, HUGE_VAL, "f gives NaN above this x"},
#else
    {"nan_above", 1e300, "m", -HUGE_VAL, HUGE_VAL, "f gives NaN above this x"},
#endif
};

static void f(const double *x, const double *tau, const double *w, const double *p, double Ts,
              double *xdot)
{
    (void)Ts;
    xdot[0] = x[1];
    xdot[1] = (tau[0] + w[0] - p[PC] * x[1] - p[PK] * sin(x[0])) / p[PM];
#if VARIANT == NAN_F
    if (x[0] > p[PNAN])
        xdot[1] = NAN;
#endif
}

static void f_x(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *A)
{
    (void)tau;
    (void)w;
    (void)Ts;
    A[0] = 0.0;
    A[1] = -p[PK] * cos(x[0]) / p[PM];
#if VARIANT == WRONG_JAC
    A[1] = -A[1];
#endif
    A[2] = 1.0;
    A[3] = -p[PC] / p[PM];
}

static void f_u(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *B)
{
    (void)x;
    (void)tau;
    (void)w;
    (void)Ts;
    B[0] = 0.0;
    B[1] = 1.0 / p[PM];
}

static void pos(const double *x, const double *p, double *y)
{
    (void)p;
    y[0] = x[0];
}

static void pos_x(const double *x, const double *p, double *H)
{
    (void)x;
    (void)p;
    H[0] = 1.0;
    H[1] = 0.0;
}

#if VARIANT == BAD_NAME
static const char *const states[] = {"x,1", "v"}, *const inputs[] = {"tau"},
#else
static const char *const states[] = {"x", "v"}, *const inputs[] = {"tau"},
#endif
#if VARIANT == LOG_CLASH
                         *const meas[] = {"u"}, *const outputs[] = {"x"};
#else
                         *const meas[] = {"x"}, *const outputs[] = {"x"};
#endif

#if VARIANT == NO_SYMBOL
const eilc_plugin eilc_plugin_v0 = {
#else
const eilc_plugin eilc_plugin_v1 = {
#endif
#if VARIANT == BAD_ABI
    .abi_version = 2,
#else
    .abi_version = EILC_PLUGIN_ABI_VERSION,
#endif
    .name = "test_oscillator",
#if VARIANT == BAD_SIZES
    .nx = 0,
#else
    .nx = 2,
#endif
    .ntau = 1, .ny = 1, .nz = 1, .nw = 1, .np = NP,
    .state_names = states, .input_names = inputs, .meas_names = meas, .output_names = outputs,
    .params = params,
    .time = EILC_PLUGIN_CONTINUOUS, .integrator = EILC_PLUGIN_EULER,
#if VARIANT != NO_F
    .f = f,
#endif
    .h = pos, .g = pos,
    .f_x = f_x, .f_tau = f_u, .f_w = f_u, .h_x = pos_x, .g_x = pos_x,
};

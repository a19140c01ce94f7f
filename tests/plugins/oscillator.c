/*
 * Test plugins (tests/plugins/plugins.sh): one small model, a nonlinear
 * oscillator m x'' = tau + w - c x' - k sin(x), built in variants selected by VARIANT:
 *   GOOD        correct analytic Jacobians (continuous, explicit Euler)
 *   WRONG_JAC   f_x with the sign of d(x'')/dx flipped: check-model must catch it
 *   BAD_ABI     abi_version 2
 *   BAD_SIZES   nx = 0
 *   NO_SYMBOL   the descriptor under another name
 *   NO_F        f missing
 *   NAN         the function named by p.nan_fn (1 f, 4 f_x, 5 f_tau, 7 h_x) returns NaN once
 *               x > p.nan_above (a runtime error naming that function)
 *   BAD_DEFAULT a parameter whose default lies outside its range
 *   BAD_NAME    a state name with a comma (names stand in CSV columns)
 *   LOG_CLASH   the measurement named "u", as the ILC input's column of a log (step, simulate)
 *   MISBEHAVE   the function named by p.bad_fn (1 f, 2 h, 3 g, 4 f_x, 5 f_tau, 6 f_w, 7 h_x,
 *               8 g_x, 9 check) does what p.bad_how says (0 exit(p.bad_status), 1 quick_exit,
 *               2 SIGSEGV, 3 SIGFPE, 4 SIGBUS, 5 SIGILL, 6 abort, 7 a stack overflow,
 *               8 pthread_exit, 9 _exit(p.bad_status), 10 _Exit(p.bad_status)) once it has
 *               been called p.bad_after times; its constructor and destructor do what the
 *               environment's OSC_CTOR and OSC_DTOR say (a bad_how, status 3)
 *   INTEGRATOR  x1' = (tau + w)/m, x2' = 0: dF/dx = I exactly (check-model's scale floor), with
 *               p.jac_err added to df1/dx1 of its f_x (0: the exact Jacobian)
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
#define MISBEHAVE 11
#define INTEGRATOR 12

#ifndef VARIANT
#define VARIANT GOOD
#endif

enum {
    PM, PC, PK, PNAN,
#if VARIANT == MISBEHAVE
    PBAD_FN, PBAD_HOW, PBAD_STATUS, PBAD_AFTER,
#endif
#if VARIANT == INTEGRATOR
    PJAC,
#endif
#if VARIANT == NAN_F
    PNAN_FN,
#endif
    NP
};

static const eilc_plugin_param params[NP] = {
    {"m", 1.0, "kg", 1e-6, 1e6, "mass"},
    {"c", 0.5, "N s/m", 0.0, 1e6, "damping"},
    {"k", 4.0, "N", 0.0, 1e6, "spring"},
#if VARIANT == BAD_DEFAULT
    {"nan_above", -1.0, "m", 0.0, HUGE_VAL, "f gives NaN above this x"},
#else
    {"nan_above", 1e300, "m", -HUGE_VAL, HUGE_VAL, "f gives NaN above this x"},
#endif
#if VARIANT == MISBEHAVE
    {"bad_fn", 0, "", 0, 9, "the function that misbehaves (0: none)"},
    {"bad_how", 0, "", 0, 10, "how it misbehaves"},
    {"bad_status", 0, "", 0, 255, "the status of exit"},
    {"bad_after", 0, "", 0, 1e15, "calls of that function before it misbehaves"},
#endif
#if VARIANT == INTEGRATOR
    {"jac_err", 0, "1/s", -1e6, 1e6, "an error added to df1/dx1 of f_x"},
#endif
#if VARIANT == NAN_F
    {"nan_fn", 1, "", 1, 7, "the function that gives NaN: 1 f, 4 f_x, 5 f_tau, 7 h_x"},
#endif
};

/* NAN: does function fn (1 f, 4 f_x, 5 f_tau, 7 h_x) give NaN at x? */
#if VARIANT == NAN_F
#define NAN_IN(p, fn, x) ((int)(p)[PNAN_FN] == (fn) && (x)[0] > (p)[PNAN])
#else
#define NAN_IN(p, fn, x) 0
#endif

#if VARIANT == MISBEHAVE
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

enum { B_NONE, B_F, B_H, B_G, B_FX, B_FTAU, B_FW, B_HX, B_GX, B_CHECK };
static atomic_ulong calls;
static volatile int sink;
static int *volatile nowhere;
static volatile int zero, one = 1;

/* a frame that cannot be folded away, then the next one */
static int deep(int n)
{
    volatile char pad[512];
    pad[0] = (char)n;
    if (n < (1 << 30))
        return deep(n + 1) + pad[0];
    return pad[0];
}

static void act(int how, int status)
{
    switch (how) {
    case 0: exit(status);
    case 1: quick_exit(status);
    case 2: sink = *nowhere; break;
    case 3: sink = one / zero; break;
    case 4: { /* a page of a mapped file past its end */
        FILE *t = tmpfile();
        const volatile char *m = t ? mmap(NULL, 4096, PROT_READ, MAP_PRIVATE, fileno(t), 0) : NULL;
        if (m && m != MAP_FAILED)
            sink = m[0];
        break;
    }
    case 5: __builtin_trap();
    case 6: abort();
    case 7: sink = deep(0); break;
    case 8: pthread_exit(NULL);
    case 9: _exit(status);
    case 10: _Exit(status);
    default: break;
    }
}

static void misbehave(const double *p, int fn)
{
    if ((int)p[PBAD_FN] == fn && (double)atomic_fetch_add(&calls, 1) >= p[PBAD_AFTER])
        act((int)p[PBAD_HOW], (int)p[PBAD_STATUS]);
}

__attribute__((constructor)) static void ctor(void)
{
    const char *e = getenv("OSC_CTOR");
    if (e)
        act(atoi(e), 3);
}

__attribute__((destructor)) static void dtor(void)
{
    const char *e = getenv("OSC_DTOR");
    if (e)
        act(atoi(e), 3);
}
#define MISBEHAVE_IN(p, fn) misbehave(p, fn)
#else
#define MISBEHAVE_IN(p, fn) ((void)0)
#endif

static void f(const double *x, const double *tau, const double *w, const double *p, double Ts,
              double *xdot)
{
    (void)Ts;
    MISBEHAVE_IN(p, B_F);
#if VARIANT == INTEGRATOR
    xdot[0] = (tau[0] + w[0]) / p[PM];
    xdot[1] = 0.0;
    return;
#endif
    xdot[0] = x[1];
    xdot[1] = (tau[0] + w[0] - p[PC] * x[1] - p[PK] * sin(x[0])) / p[PM];
    if (NAN_IN(p, 1, x))
        xdot[1] = NAN;
}

static void f_x(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *A)
{
    (void)tau;
    (void)w;
    (void)Ts;
    MISBEHAVE_IN(p, B_FX);
#if VARIANT == INTEGRATOR
    A[0] = p[PJAC];
    A[1] = A[2] = A[3] = 0.0;
    return;
#endif
    A[0] = 0.0;
    A[1] = -p[PK] * cos(x[0]) / p[PM];
#if VARIANT == WRONG_JAC
    A[1] = -A[1];
#endif
    A[2] = 1.0;
    A[3] = -p[PC] / p[PM];
    if (NAN_IN(p, 4, x))
        A[1] = NAN;
}

static void f_u(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *B)
{
    (void)x;
    (void)tau;
    (void)w;
    (void)Ts;
    MISBEHAVE_IN(p, B_FTAU);
#if VARIANT == INTEGRATOR
    B[0] = 1.0 / p[PM];
    B[1] = 0.0;
    return;
#endif
    B[0] = 0.0;
    B[1] = NAN_IN(p, 5, x) ? NAN : 1.0 / p[PM];
}

#if VARIANT == MISBEHAVE || VARIANT == NAN_F
static void f_noise(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *G)
{
    (void)x;
    (void)tau;
    (void)w;
    (void)Ts;
    MISBEHAVE_IN(p, B_FW);
    G[0] = 0.0;
    G[1] = 1.0 / p[PM];
}
#else
#define f_noise f_u
#endif

static void pos(const double *x, const double *p, double *y)
{
    (void)p;
    MISBEHAVE_IN(p, B_H);
    y[0] = x[0];
}

static void pos_x(const double *x, const double *p, double *H)
{
    (void)x;
    (void)p;
    MISBEHAVE_IN(p, B_HX);
    H[0] = NAN_IN(p, 7, x) ? NAN : 1.0;
    H[1] = 0.0;
}

#if VARIANT == MISBEHAVE
static void out_z(const double *x, const double *p, double *z)
{
    MISBEHAVE_IN(p, B_G);
    z[0] = x[0];
}

static void out_zx(const double *x, const double *p, double *G)
{
    (void)x;
    MISBEHAVE_IN(p, B_GX);
    G[0] = 1.0;
    G[1] = 0.0;
}

static int check(const double *x, const double *p, double Ts, char *msg, unsigned long cap)
{
    (void)x;
    (void)Ts;
    (void)msg;
    (void)cap;
    MISBEHAVE_IN(p, B_CHECK);
    return 0;
}
#else
#define out_z pos
#define out_zx pos_x
#endif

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
    .h = pos, .g = out_z,
    .f_x = f_x, .f_tau = f_u, .f_w = f_noise, .h_x = pos_x, .g_x = out_zx,
#if VARIANT == MISBEHAVE
    .check = check,
#endif
};

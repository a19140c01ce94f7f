/*
 * The built-in flexible joint (docs/definition.md §1, src/joint.c) as a plugin: the same equations
 * and the same floating-point operations, so that configs/plugins/flexible_joint.yaml reproduces
 * configs/paper.yaml (tests: plugin_equals_builtin). A discrete plugin: f is the explicit Euler
 * step x(t+1) = x + Ts xdot(x, tau + w), written out as joint.c writes it.
 *
 * State (qa, qm, qa', qm') [rad, rad/s, motor side]; input tau [Nm]; process noise w [Nm] a
 * torque disturbance added to tau; y = (qm, (arm_length/gear_ratio) qa'') [rad, m/s^2];
 * z = qa. Parameters and their sources: docs/definition.md §1 (Moberg & Öhr 2005 benchmark, reduced
 * to two masses).
 */
#include <math.h>
#include <stdio.h>

#include "eilc/plugin.h"

enum { JM, JA, K1, K3, D, FV, FC, MU_K, ALPHA, BETA, ARM, GEAR, NP };

static const eilc_plugin_param params[NP] = {
    {"Jm", 5.0e-3, "kg m²", 1e-300, HUGE_VAL, "motor inertia"},
    {"Ja", 0.042, "kg m²", 1e-300, HUGE_VAL, "arm inertia (motor side)"},
    {"k1", 16.7, "Nm/rad", 0.0, HUGE_VAL, "linear spring coefficient"},
    {"k3", 1.5e4, "Nm/rad³", 0.0, HUGE_VAL, "cubic spring coefficient"},
    {"d", 0.1, "Nm s/rad", 1e-300, HUGE_VAL, "spring damping"},
    {"fv", 6.0e-3, "Nm s/rad", 0.0, HUGE_VAL, "viscous motor friction"},
    {"fc", 0.01, "Nm", 0.0, HUGE_VAL, "Coulomb friction level"},
    {"mu_k", 0.5, "", 0.0, 1.0, "kinetic/static friction ratio"},
    {"alpha", 100, "s/rad", 0.0, HUGE_VAL, "tanh slope of Coulomb friction"},
    {"beta", 10, "s/rad", 0.0, HUGE_VAL, "Stribeck decay"},
    {"arm_length", 1.53, "m", 1e-300, HUGE_VAL, "lever of the accelerometer"},
    {"gear_ratio", 220, "", 1e-300, HUGE_VAL, "motor/arm"},
};

/* F(v) = fv v + fc (mu_k + (1 - mu_k)/cosh(beta v)) tanh(alpha v), and dF/dv */
static double friction(const double *p, double v, double *dF_dv)
{
    double ch = cosh(p[BETA] * v);
    double th = tanh(p[ALPHA] * v);
    double level = p[MU_K] + (1.0 - p[MU_K]) / ch;
    if (dF_dv) {
        double dlevel = -(1.0 - p[MU_K]) * p[BETA] * tanh(p[BETA] * v) / ch;
        *dF_dv = p[FV] + p[FC] * (dlevel * th + level * p[ALPHA] * (1.0 - th * th));
    }
    return p[FV] * v + p[FC] * level * th;
}

/* spring + damper torque on the arm */
static double coupling(const double *p, const double *x)
{
    double delta = x[1] - x[0];
    double ddelta = x[3] - x[2];
    return p[K1] * delta + p[K3] * delta * delta * delta + p[D] * ddelta;
}

static double tangent_stiffness(const double *p, double delta)
{
    return p[K1] + 3.0 * p[K3] * delta * delta;
}

static void f(const double *x, const double *tau, const double *w, const double *p, double Ts,
              double *xn)
{
    double c = coupling(p, x), fr = friction(p, x[3], NULL), t = tau[0] + w[0];
    double xdot[4] = {x[2], x[3], c / p[JA], (t - c - fr) / p[JM]};
    for (int i = 0; i < 4; i++)
        xn[i] = x[i] + Ts * xdot[i];
}

#define AT(a, ld, i, j) ((a)[(j) * (ld) + (i)])

static void f_x(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *A)
{
    (void)tau;
    (void)w;
    double ks = tangent_stiffness(p, x[1] - x[0]), dF;
    friction(p, x[3], &dF);
    for (int i = 0; i < 16; i++)
        A[i] = 0.0;
    for (int i = 0; i < 4; i++)
        AT(A, 4, i, i) = 1.0;
    AT(A, 4, 0, 2) += Ts;
    AT(A, 4, 1, 3) += Ts;
    AT(A, 4, 2, 0) += -Ts * ks / p[JA];
    AT(A, 4, 2, 1) += Ts * ks / p[JA];
    AT(A, 4, 2, 2) += -Ts * p[D] / p[JA];
    AT(A, 4, 2, 3) += Ts * p[D] / p[JA];
    AT(A, 4, 3, 0) += Ts * ks / p[JM];
    AT(A, 4, 3, 1) += -Ts * ks / p[JM];
    AT(A, 4, 3, 2) += Ts * p[D] / p[JM];
    AT(A, 4, 3, 3) += -Ts * (p[D] + dF) / p[JM];
}

/* df/dtau = df/dw = (0, 0, 0, Ts/Jm) */
static void f_tau(const double *x, const double *tau, const double *w, const double *p,
                  double Ts, double *B)
{
    (void)x;
    (void)tau;
    (void)w;
    B[0] = B[1] = B[2] = 0.0;
    B[3] = Ts / p[JM];
}

static void h(const double *x, const double *p, double *y)
{
    y[0] = x[1];
    y[1] = (p[ARM] / p[GEAR]) * coupling(p, x) / p[JA];
}

static void h_x(const double *x, const double *p, double *C)
{
    double ks = tangent_stiffness(p, x[1] - x[0]);
    double g = p[ARM] / (p[GEAR] * p[JA]);
    AT(C, 2, 0, 0) = 0.0;
    AT(C, 2, 0, 1) = 1.0;
    AT(C, 2, 0, 2) = 0.0;
    AT(C, 2, 0, 3) = 0.0;
    AT(C, 2, 1, 0) = -g * ks;
    AT(C, 2, 1, 1) = g * ks;
    AT(C, 2, 1, 2) = -g * p[D];
    AT(C, 2, 1, 3) = g * p[D];
}

static void g(const double *x, const double *p, double *z)
{
    (void)p;
    z[0] = x[0];
}

static void g_x(const double *x, const double *p, double *Gz)
{
    (void)x;
    (void)p;
    Gz[0] = 1.0;
    Gz[1] = Gz[2] = Gz[3] = 0.0;
}

/* explicit Euler of the spring-damper is stable while k1 + 3 k3 Delta^2 < d/Ts
 * (docs/definition.md §1) */
static int check(const double *x, const double *p, double Ts, char *msg, unsigned long cap)
{
    double delta = x[1] - x[0], ks = tangent_stiffness(p, delta), limit = p[D] / Ts;
    if (ks < limit)
        return 0;
    snprintf(msg, cap,
             "deflection Delta = qm - qa = %.6g rad gives a tangent stiffness k1 + 3 k3 "
             "Delta^2 = %.6g Nm/rad >= d/Ts = %.6g Nm/rad: explicit Euler is unstable there",
             delta, ks, limit);
    return 1;
}

static const char *const states[] = {"qa", "qm", "qa_dot", "qm_dot"};
static const char *const inputs[] = {"tau"};
static const char *const meas[] = {"qm", "tool_acc"};
static const char *const outputs[] = {"qa"};

const eilc_plugin eilc_plugin_v1 = {
    .abi_version = EILC_PLUGIN_ABI_VERSION,
    .name = "flexible_joint",
    .nx = 4, .ntau = 1, .ny = 2, .nz = 1, .nw = 1, .np = NP,
    .state_names = states, .input_names = inputs, .meas_names = meas, .output_names = outputs,
    .params = params,
    .time = EILC_PLUGIN_DISCRETE,
    .f = f, .h = h, .g = g,
    .f_x = f_x, .f_tau = f_tau, .f_w = f_tau, .h_x = h_x, .g_x = g_x,
    .check = check,
};

/*
 * A two-link manipulator with elastic joints in a vertical plane (Spong 1987, "Modeling and
 * control of elastic joint robots", ASME J. Dyn. Syst. Meas. Control 109: the link dynamics
 * M(q) q'' + c(q, q') + gravity(q) = r o tau_c, each motor driving its link through a gearbox
 * of ratio r_i and a spring), with the built-in joint's nonlinear spring, damping and motor
 * friction per axis (docs/definition.md §1).
 *
 * State x = (q1, q2, qm1, qm2, q1', q2', qm1', qm2'): link angles [rad, link side, q1 from the
 * downward vertical, q2 relative to link 1] and motor angles [rad, motor side]; inputs: the two
 * motor torques [Nm]; process noise: torque disturbances on the motors [Nm]. Per axis i, with
 * Delta_i = qm_i - r_i q_i (the gearbox deflection, motor side):
 *   tau_c,i = k1 Delta_i + k3 Delta_i^3 + d Delta_i'                 spring + damping [Nm]
 *   Jm qm_i'' = tau_i + w_i - tau_c,i - F(qm_i')                     motor
 *   M(q) q'' = r o tau_c - c(q, q') - gravity(q)                      links
 * with uniform rods (mass m_i, length l_i, centre lc_i = l_i/2, inertia I_i = m_i l_i^2/12):
 *   M11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I1 + I2,
 *   M12 = m2 (lc2^2 + l1 lc2 cos q2) + I2,  M22 = m2 lc2^2 + I2,
 *   c = a sin q2 (-(2 q1' q2' + q2'^2), q1'^2),  a = m2 l1 lc2,
 *   gravity = g ((m1 lc1 + m2 l1) sin q1 + m2 lc2 sin(q1 + q2), m2 lc2 sin(q1 + q2)).
 * Measurements y = (qm1, qm2, a_t, a_n): the motor encoders and a 2-D accelerometer at the tool
 * (the end of link 2), the specific force p'' - g_vec in the tool frame (a_t along the motion
 * of the tool when link 2 turns, a_n along link 2 towards the joint; +9.81 m/s^2 at rest
 * hanging). Controlled output z = (q1, q2).
 *
 * Parameters: the drives are the built-in joint's (Moberg & Öhr 2005 single-axis benchmark,
 * docs/definition.md §1: Jm, k1, k3, d, fv, fc, mu_k, alpha, beta); the links are uniform
 * aluminium-like rods of a small laboratory arm (m = 2 kg, l = 0.5 m) and the gear ratio r = 5 is
 * chosen so that the links' inertia reflected to the motors (M11/r^2 = 0.053, M22/r^2 = 0.0067 kg
 * m^2) is of the order of the built-in joint's Ja = 0.042 kg m^2. Continuous dynamics, RK4 with 2
 * steps per sample; `check` stops a run whose gearbox deflection would make RK4 unstable.
 * Jacobians: f_x, f_tau, f_w, g_x analytic; h_x by eilc's central differences.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "eilc/plugin.h"

enum { JM, K1, K3, D, FV, FC, MU_K, ALPHA, BETA, R1, R2, M1, M2, L1, L2, GRAV, NP };

static const eilc_plugin_param params[NP] = {
    {"Jm", 5.0e-3, "kg m²", 1e-9, 1e3, "motor inertia (each axis)"},
    {"k1", 16.7, "Nm/rad", 0.0, 1e9, "linear spring coefficient (motor side)"},
    {"k3", 1.5e4, "Nm/rad³", 0.0, 1e12, "cubic spring coefficient (motor side)"},
    {"d", 0.1, "Nm s/rad", 0.0, 1e6, "spring damping (motor side)"},
    {"fv", 6.0e-3, "Nm s/rad", 0.0, 1e6, "viscous motor friction"},
    {"fc", 0.01, "Nm", 0.0, 1e6, "Coulomb friction level"},
    {"mu_k", 0.5, "", 0.0, 1.0, "kinetic/static friction ratio"},
    {"alpha", 100, "s/rad", 0.0, 1e6, "tanh slope of Coulomb friction"},
    {"beta", 10, "s/rad", 0.0, 1e6, "Stribeck decay"},
    {"r1", 5.0, "", 1e-3, 1e4, "gear ratio, axis 1 (motor/link)"},
    {"r2", 5.0, "", 1e-3, 1e4, "gear ratio, axis 2"},
    {"m1", 2.0, "kg", 1e-6, 1e6, "mass of link 1"},
    {"m2", 2.0, "kg", 1e-6, 1e6, "mass of link 2 (with the tool)"},
    {"l1", 0.5, "m", 1e-3, 100, "length of link 1"},
    {"l2", 0.5, "m", 1e-3, 100, "length of link 2"},
    {"g", 9.81, "m/s²", 0.0, 100, "gravity"},
};

#define AT(a, ld, i, j) ((a)[(j) * (ld) + (i)])

static double friction(const double *p, double v, double *dF)
{
    double ch = cosh(p[BETA] * v), th = tanh(p[ALPHA] * v);
    double level = p[MU_K] + (1.0 - p[MU_K]) / ch;
    if (dF) {
        double dlevel = -(1.0 - p[MU_K]) * p[BETA] * tanh(p[BETA] * v) / ch;
        *dF = p[FV] + p[FC] * (dlevel * th + level * p[ALPHA] * (1.0 - th * th));
    }
    return p[FV] * v + p[FC] * level * th;
}

/* Solve M q = b for the SPD 2 x 2 M by its Cholesky factor. */
static void solve2(const double M[3], const double b[2], double q[2])
{
    double l11 = sqrt(M[0]), l21 = M[1] / l11, l22 = sqrt(M[2] - l21 * l21);
    double y0 = b[0] / l11, y1 = (b[1] - l21 * y0) / l22;
    q[1] = y1 / l22;
    q[0] = (y0 - l21 * q[1]) / l11;
}

/* Everything f, f_x and h share at x: M (M11, M12, M22), the link accelerations, the coupling
 * torques and the spring's tangent stiffness per axis. */
typedef struct {
    double M[3], qdd[2], tc[2], ks[2], a, s2, c2, grav_d[3]; /* grav_d: dG1/dq1, dG1/dq2 = dG2/d* */
} link_state;

static void links(const double *x, const double *p, link_state *s)
{
    const double r[2] = {p[R1], p[R2]};
    const double lc1 = 0.5 * p[L1], lc2 = 0.5 * p[L2];
    const double I1 = p[M1] * p[L1] * p[L1] / 12.0, I2 = p[M2] * p[L2] * p[L2] / 12.0;
    s->a = p[M2] * p[L1] * lc2;
    s->s2 = sin(x[1]);
    s->c2 = cos(x[1]);
    s->M[0] = p[M1] * lc1 * lc1 + p[M2] * (p[L1] * p[L1] + lc2 * lc2) + 2.0 * s->a * s->c2 + I1 + I2;
    s->M[1] = p[M2] * lc2 * lc2 + s->a * s->c2 + I2;
    s->M[2] = p[M2] * lc2 * lc2 + I2;
    double b[2];
    const double g1 = (p[M1] * lc1 + p[M2] * p[L1]) * p[GRAV], g2 = p[M2] * lc2 * p[GRAV];
    const double s1 = sin(x[0]), s12 = sin(x[0] + x[1]), c12 = cos(x[0] + x[1]);
    const double grav[2] = {g1 * s1 + g2 * s12, g2 * s12};
    const double cor[2] = {-s->a * s->s2 * (2.0 * x[4] * x[5] + x[5] * x[5]),
                           s->a * s->s2 * x[4] * x[4]};
    s->grav_d[0] = g1 * cos(x[0]) + g2 * c12;
    s->grav_d[1] = g2 * c12;
    for (int i = 0; i < 2; i++) {
        double delta = x[2 + i] - r[i] * x[i], ddelta = x[6 + i] - r[i] * x[4 + i];
        s->tc[i] = p[K1] * delta + p[K3] * delta * delta * delta + p[D] * ddelta;
        s->ks[i] = p[K1] + 3.0 * p[K3] * delta * delta;
        b[i] = r[i] * s->tc[i] - cor[i] - grav[i];
    }
    solve2(s->M, b, s->qdd);
}

static void f(const double *x, const double *tau, const double *w, const double *p, double Ts,
              double *xdot)
{
    (void)Ts;
    link_state s;
    links(x, p, &s);
    for (int i = 0; i < 4; i++)
        xdot[i] = x[4 + i];
    xdot[4] = s.qdd[0];
    xdot[5] = s.qdd[1];
    for (int i = 0; i < 2; i++)
        xdot[6 + i] = (tau[i] + w[i] - s.tc[i] - friction(p, x[6 + i], NULL)) / p[JM];
}

/* d xdot / dx: the links' row from M q'' = b: dq''/dx_k = M^-1 (db/dx_k - dM/dx_k q'') */
static void f_x(const double *x, const double *tau, const double *w, const double *p, double Ts,
                double *A)
{
    (void)tau;
    (void)w;
    (void)Ts;
    const double r[2] = {p[R1], p[R2]};
    link_state s;
    links(x, p, &s);
    for (int i = 0; i < 64; i++)
        A[i] = 0.0;
    for (int i = 0; i < 4; i++)
        AT(A, 8, i, 4 + i) = 1.0;
    const double v1 = x[4], v2 = x[5];
    for (int k = 0; k < 8; k++) {
        double db[2] = {0.0, 0.0};
        /* r o tau_c */
        for (int i = 0; i < 2; i++) {
            if (k == i)
                db[i] += r[i] * s.ks[i] * -r[i];
            if (k == 2 + i)
                db[i] += r[i] * s.ks[i];
            if (k == 4 + i)
                db[i] += r[i] * p[D] * -r[i];
            if (k == 6 + i)
                db[i] += r[i] * p[D];
        }
        /* - c(q, q') */
        if (k == 1) {
            db[0] -= -s.a * s.c2 * (2.0 * v1 * v2 + v2 * v2);
            db[1] -= s.a * s.c2 * v1 * v1;
        } else if (k == 4) {
            db[0] -= -s.a * s.s2 * 2.0 * v2;
            db[1] -= 2.0 * s.a * s.s2 * v1;
        } else if (k == 5) {
            db[0] -= -s.a * s.s2 * (2.0 * v1 + 2.0 * v2);
        }
        /* - gravity(q) */
        if (k == 0) {
            db[0] -= s.grav_d[0];
            db[1] -= s.grav_d[1];
        } else if (k == 1) {
            db[0] -= s.grav_d[1];
            db[1] -= s.grav_d[1];
        }
        /* - dM/dq2 q'' */
        if (k == 1) {
            const double dM11 = -2.0 * s.a * s.s2, dM12 = -s.a * s.s2;
            db[0] -= dM11 * s.qdd[0] + dM12 * s.qdd[1];
            db[1] -= dM12 * s.qdd[0];
        }
        double dq[2];
        solve2(s.M, db, dq);
        AT(A, 8, 4, k) = dq[0];
        AT(A, 8, 5, k) = dq[1];
    }
    for (int i = 0; i < 2; i++) {
        double dF;
        friction(p, x[6 + i], &dF);
        AT(A, 8, 6 + i, i) = s.ks[i] * r[i] / p[JM];
        AT(A, 8, 6 + i, 2 + i) = -s.ks[i] / p[JM];
        AT(A, 8, 6 + i, 4 + i) = p[D] * r[i] / p[JM];
        AT(A, 8, 6 + i, 6 + i) = -(p[D] + dF) / p[JM];
    }
}

/* d xdot / dtau = d xdot / dw: 1/Jm on the motor accelerations */
static void f_tau(const double *x, const double *tau, const double *w, const double *p,
                  double Ts, double *B)
{
    (void)x;
    (void)tau;
    (void)w;
    (void)Ts;
    for (int i = 0; i < 16; i++)
        B[i] = 0.0;
    AT(B, 8, 6, 0) = 1.0 / p[JM];
    AT(B, 8, 7, 1) = 1.0 / p[JM];
}

static void h(const double *x, const double *p, double *y)
{
    link_state s;
    links(x, p, &s);
    const double q1 = x[0], q12 = x[0] + x[1], v1 = x[4], v12 = x[4] + x[5];
    const double s1 = sin(q1), c1 = cos(q1), s12 = sin(q12), c12 = cos(q12);
    /* p = (l1 s1 + l2 s12, -l1 c1 - l2 c12); p'' = J q'' + (centripetal terms) */
    const double ax = (p[L1] * c1 + p[L2] * c12) * s.qdd[0] + p[L2] * c12 * s.qdd[1] -
                      p[L1] * s1 * v1 * v1 - p[L2] * s12 * v12 * v12;
    const double ay = (p[L1] * s1 + p[L2] * s12) * s.qdd[0] + p[L2] * s12 * s.qdd[1] +
                      p[L1] * c1 * v1 * v1 + p[L2] * c12 * v12 * v12 + p[GRAV];
    y[0] = x[2];
    y[1] = x[3];
    y[2] = ax * c12 + ay * s12;    /* tangential: e_t = (cos q12, sin q12) */
    y[3] = -(ax * s12 - ay * c12); /* towards the joint: -e_r, e_r = (sin q12, -cos q12) */
}

static void g(const double *x, const double *p, double *z)
{
    (void)p;
    z[0] = x[0];
    z[1] = x[1];
}

static void g_x(const double *x, const double *p, double *Gz)
{
    (void)x;
    (void)p;
    for (int i = 0; i < 16; i++)
        Gz[i] = 0.0;
    Gz[0] = 1.0;
    Gz[3] = 1.0;
}

/* RK4 is stable for an undamped oscillation while omega h < 2 sqrt(2); per axis the two-mass
 * spring's omega^2 = ks (1/Jm + r^2/M_ii) at the spring's tangent stiffness ks, h = Ts/2 */
static int check(const double *x, const double *p, double Ts, char *msg, unsigned long cap)
{
    link_state s;
    links(x, p, &s);
    const double r[2] = {p[R1], p[R2]}, Mii[2] = {s.M[0], s.M[2]}, h = 0.5 * Ts;
    for (int i = 0; i < 2; i++) {
        double omega = sqrt(s.ks[i] * (1.0 / p[JM] + r[i] * r[i] / Mii[i]));
        if (omega * h >= 2.5) {
            snprintf(msg, cap,
                     "axis %d: gearbox deflection %.4g rad, tangent stiffness %.4g Nm/rad: the "
                     "spring's frequency %.4g rad/s times the RK4 step %.3g s is %.3g >= 2.5, "
                     "past RK4's stability (2.83)",
                     i + 1, x[2 + i] - r[i] * x[i], s.ks[i], omega, h, omega * h);
            return 1;
        }
    }
    return 0;
}

static const char *const states[] = {"q1", "q2", "qm1", "qm2", "q1_dot", "q2_dot", "qm1_dot",
                                     "qm2_dot"};
static const char *const inputs[] = {"tau1", "tau2"};
static const char *const meas[] = {"qm1", "qm2", "acc_t", "acc_n"};
static const char *const outputs[] = {"q1", "q2"};

const eilc_plugin eilc_plugin_v1 = {
    .abi_version = EILC_PLUGIN_ABI_VERSION,
    .name = "two_link_flexible",
    .nx = 8, .ntau = 2, .ny = 4, .nz = 2, .nw = 2, .np = NP,
    .state_names = states, .input_names = inputs, .meas_names = meas, .output_names = outputs,
    .params = params,
    .time = EILC_PLUGIN_CONTINUOUS, .integrator = EILC_PLUGIN_RK4, .substeps = 2,
    .f = f, .h = h, .g = g,
    .f_x = f_x, .f_tau = f_tau, .f_w = f_tau, .g_x = g_x,
    .check = check,
};

/* The flexible joint, docs/definition.md §1: two inertias, nonlinear spring, damping, motor friction. */
#include "plants/joint/joint.h"

#include <math.h>

#include "math/avx2.h"
#include "math/linalg.h"
#include "math/vmath.h"

void eilc_joint_init(eilc_joint *m, const eilc_joint_params *p, double Ts)
{
    m->p = *p;
    m->Ts = Ts;
    m->G[0] = m->G[1] = m->G[2] = 0.0;
    m->G[3] = Ts / p->Jm;
}

double eilc_joint_tangent_stiffness(const eilc_joint_params *p, double delta)
{
    return p->k1 + 3.0 * p->k3 * delta * delta;
}

/* F(v) = fv v + fc (mu_k + (1 - mu_k)/cosh(beta v)) tanh(alpha v) from ch = cosh(beta v) and
 * th = tanh(alpha v); level = mu_k + (1 - mu_k)/ch */
static double friction_from(const eilc_joint_params *p, double v, double ch, double th,
                            double *level)
{
    *level = p->mu_k + (1.0 - p->mu_k) / ch;
    return p->fv * v + p->fc * *level * th;
}

double eilc_joint_friction(const eilc_joint_params *p, double v, double *dF_dv)
{
    double ch = cosh(p->beta * v);
    double th = tanh(p->alpha * v);
    double level;
    const double F = friction_from(p, v, ch, th, &level);
    if (dF_dv) {
        /* d/dv [1/cosh(beta v)] = -beta tanh(beta v)/cosh(beta v); d/dv tanh(alpha v) = alpha (1 -
         * tanh^2) */
        double dlevel = -(1.0 - p->mu_k) * p->beta * tanh(p->beta * v) / ch;
        *dF_dv = p->fv + p->fc * (dlevel * th + level * p->alpha * (1.0 - th * th));
    }
    return F;
}

/* Spring + damper torque tau_s + tau_d on the arm. */
static double coupling_torque(const eilc_joint_params *p, const double x[4])
{
    double delta = x[1] - x[0];
    double ddelta = x[3] - x[2];
    return p->k1 * delta + p->k3 * delta * delta * delta + p->d * ddelta;
}

/* xdot with the motor friction F(qm') given. */
static void deriv_with(const eilc_joint *m, const double x[4], double tau, double friction,
                       double xdot[4])
{
    const eilc_joint_params *p = &m->p;
    double coupling = coupling_torque(p, x);
    xdot[0] = x[2];
    xdot[1] = x[3];
    xdot[2] = coupling / p->Ja;                    /* qa'' = (tau_s + tau_d)/Ja */
    xdot[3] = (tau - coupling - friction) / p->Jm; /* qm'' = (tau - tau_s - tau_d - F)/Jm */
}

void eilc_joint_deriv(const eilc_joint *m, const double x[4], double tau, double xdot[4])
{
    deriv_with(m, x, tau, eilc_joint_friction(&m->p, x[3], NULL), xdot);
}

/* The Euler step with the friction given. x_next may alias x. */
static void step_with(const eilc_joint *m, const double x[4], double tau, double friction,
                      double x_next[4])
{
    double xdot[4];
    deriv_with(m, x, tau, friction, xdot);
    for (int i = 0; i < 4; i++)
        x_next[i] = x[i] + m->Ts * xdot[i];
}

void eilc_joint_step(const eilc_joint *m, const double x[4], double tau, double x_next[4])
{
    step_with(m, x, tau, eilc_joint_friction(&m->p, x[3], NULL), x_next);
}

/* A = df/dx with the friction's slope dF/dv at qm' given. */
static void jac_with(const eilc_joint *m, const double x[4], double dF, double A[16])
{
    const eilc_joint_params *p = &m->p;
    double ks = eilc_joint_tangent_stiffness(p, x[1] - x[0]);
    double Ts = m->Ts;
    /* A = I + Ts J, J = d xdot / dx; rows: qa, qm, qa', qm'. Each entry is written once as
     * I(i, j) + Ts J(i, j); (-Ts) k / J is -(Ts k / J) exactly, one division for both signs. */
    /* d qa''/dx = (-ks, ks, -d, d)/Ja, d qm''/dx = (ks, -ks, d, -d - F'(qm'))/Jm */
    const double ka = Ts * ks / p->Ja, da = Ts * p->d / p->Ja;
    const double km = Ts * ks / p->Jm, dm = Ts * p->d / p->Jm;
    const double fm = Ts * (p->d + dF) / p->Jm;
    EILC_AT(A, 4, 0, 0) = 1.0;
    EILC_AT(A, 4, 1, 0) = 0.0;
    EILC_AT(A, 4, 2, 0) = 0.0 + -ka;
    EILC_AT(A, 4, 3, 0) = 0.0 + km;
    EILC_AT(A, 4, 0, 1) = 0.0;
    EILC_AT(A, 4, 1, 1) = 1.0;
    EILC_AT(A, 4, 2, 1) = 0.0 + ka;
    EILC_AT(A, 4, 3, 1) = 0.0 + -km;
    EILC_AT(A, 4, 0, 2) = 0.0 + Ts;
    EILC_AT(A, 4, 1, 2) = 0.0;
    EILC_AT(A, 4, 2, 2) = 1.0 + -da;
    EILC_AT(A, 4, 3, 2) = 0.0 + dm;
    EILC_AT(A, 4, 0, 3) = 0.0;
    EILC_AT(A, 4, 1, 3) = 0.0 + Ts;
    EILC_AT(A, 4, 2, 3) = 0.0 + da;
    EILC_AT(A, 4, 3, 3) = 1.0 + -fm;
}

void eilc_joint_jac_state(const eilc_joint *m, const double x[4], double A[16])
{
    double dF;
    eilc_joint_friction(&m->p, x[3], &dF);
    jac_with(m, x, dF, A);
}

void eilc_joint_meas(const eilc_joint *m, const double x[4], double y[2])
{
    const eilc_joint_params *p = &m->p;
    y[0] = x[1];
    y[1] = (p->arm_length / p->gear_ratio) * coupling_torque(p, x) / p->Ja;
}

void eilc_joint_jac_meas(const eilc_joint *m, const double x[4], double C[8])
{
    const eilc_joint_params *p = &m->p;
    double ks = eilc_joint_tangent_stiffness(p, x[1] - x[0]);
    double g = p->arm_length / (p->gear_ratio * p->Ja);
    EILC_AT(C, 2, 0, 0) = 0.0;
    EILC_AT(C, 2, 0, 1) = 1.0;
    EILC_AT(C, 2, 0, 2) = 0.0;
    EILC_AT(C, 2, 0, 3) = 0.0;
    EILC_AT(C, 2, 1, 0) = -g * ks;
    EILC_AT(C, 2, 1, 1) = g * ks;
    EILC_AT(C, 2, 1, 2) = -g * p->d;
    EILC_AT(C, 2, 1, 3) = g * p->d;
}

/* Adapters to the generic model interface (input = torque). */
static void joint_f(const void *ctx, const double *x, const double *in, double *x_next)
{
    eilc_joint_step(ctx, x, in[0], x_next);
}

static void joint_jac_f(const void *ctx, const double *x, const double *in, double *F)
{
    (void)in;
    eilc_joint_jac_state(ctx, x, F);
}

/* f and F at one point share the friction's evaluation (its value is the same with or without
 * the slope: one expression) */
static void joint_f_jac(const void *ctx, const double *x, const double *in, double *x_next,
                        double *F)
{
    const eilc_joint *m = ctx;
    double dF;
    const double friction = eilc_joint_friction(&m->p, x[3], &dF);
    jac_with(m, x, dF, F);
    step_with(m, x, in[0], friction, x_next);
}

static void joint_h_jac(const void *ctx, const double *x, const double *in, double *y, double *H)
{
    (void)in;
    eilc_joint_meas(ctx, x, y);
    eilc_joint_jac_meas(ctx, x, H);
}

/* f and h over a particle set (structure of arrays): the expressions per state of
 * eilc_joint_step and eilc_joint_meas, without a call per state. f in two passes: cosh and tanh
 * of every state's friction by the particle filter's array functions (math/vmath.h,
 * docs/definition.md §8.2: within 2 units in the last place of the C library's, which the
 * single-state f calls; test_kernels holds the two to that) into Xn's last two rows, then the friction and the Euler step of every
 * state, a loop of arithmetic alone that the compiler vectorises. */
/* The Euler step of np states by rows (x0 .. x3 in, n0 .. n3 out; n2 and n3 hold cosh(beta qm')
 * and tanh(alpha qm') on entry): rows that do not overlap, so the loop vectorises. */
EILC_AVX2_CLONES static void euler_rows(const eilc_joint *m, size_t np, double tau, const double *restrict x0,
                       const double *restrict x1, const double *restrict x2,
                       const double *restrict x3, double *restrict n0, double *restrict n1,
                       double *restrict n2, double *restrict n3)
{
    const eilc_joint mc = *m; /* a copy the stores cannot alias */
    for (size_t i = 0; i < np; i++) {
        const double x[4] = {x0[i], x1[i], x2[i], x3[i]};
        double xn[4], level;
        step_with(&mc, x, tau, friction_from(&mc.p, x[3], n2[i], n3[i], &level), xn);
        n0[i] = xn[0];
        n1[i] = xn[1];
        n2[i] = xn[2];
        n3[i] = xn[3];
    }
}

static void joint_f_batch(const void *ctx, long np, const double *X, size_t ld, const double *in,
                          double *Xn)
{
    const eilc_joint *m = ctx;
    double *ch = Xn + 2 * ld, *th = Xn + 3 * ld;
    for (size_t i = 0; i < (size_t)np; i++) {
        const double v = X[3 * ld + i];
        ch[i] = m->p.beta * v;
        th[i] = m->p.alpha * v;
    }
    eilc_vmath(EILC_VCOSH, ch, ch, (size_t)np);
    eilc_vmath(EILC_VTANH, th, th, (size_t)np);
    euler_rows(m, (size_t)np, in[0], X, X + ld, X + 2 * ld, X + 3 * ld, Xn, Xn + ld, Xn + 2 * ld,
               Xn + 3 * ld);
}

/* The measurements of np states by rows (x0 .. x3 in, y0 and y1 out), vectorised. */
EILC_AVX2_CLONES static void meas_rows(const eilc_joint_params *par, size_t np, const double *restrict x0,
                      const double *restrict x1, const double *restrict x2,
                      const double *restrict x3, double *restrict y0, double *restrict y1)
{
    const eilc_joint_params p = *par;
    const double lever = p.arm_length / p.gear_ratio;
    for (size_t i = 0; i < np; i++) {
        const double x[4] = {x0[i], x1[i], x2[i], x3[i]};
        y0[i] = x[1];
        y1[i] = lever * coupling_torque(&p, x) / p.Ja;
    }
}

static void joint_h_batch(const void *ctx, long np, const double *X, size_t ld, const double *in,
                          double *Y)
{
    (void)in;
    meas_rows(&((const eilc_joint *)ctx)->p, (size_t)np, X, X + ld, X + 2 * ld, X + 3 * ld, Y,
              Y + ld);
}

static void joint_h(const void *ctx, const double *x, const double *in, double *y)
{
    (void)in;
    eilc_joint_meas(ctx, x, y);
}

static void joint_jac_h(const void *ctx, const double *x, const double *in, double *H)
{
    (void)in;
    eilc_joint_jac_meas(ctx, x, H);
}

eilc_model eilc_joint_model(const eilc_joint *m)
{
    eilc_model model = {
        .nx = 4,
        .ny = 2,
        .nw = 1,
        .nin = 1,
        .ctx = m,
        .f = joint_f,
        .jac_f = joint_jac_f,
        .h = joint_h,
        .jac_h = joint_jac_h,
        .G = m->G,
        .f_jac = joint_f_jac,
        .h_jac = joint_h_jac,
        .f_batch = joint_f_batch,
        .h_batch = joint_h_batch,
    };
    return model;
}

/**
 * @file model.h
 * @brief The flexible joint of SPEC.md §1 (paper Section 6), discretised by explicit Euler,
 *        and the generic model interface the EKF uses (STYLE.md practice 9).
 *
 * State x = (qa, qm, qa', qm') in motor-side radians; input: motor torque tau [Nm].
 * Measurements y = (qm, (arm_length/gear_ratio) qa'') [rad, m/s^2].
 */
#ifndef EILC_MODEL_H
#define EILC_MODEL_H

#include "eilc/config.h"

/**
 * A discrete-time model x(t+1) = f(x, in) + G w, y = h(x, in) + v, as the EKF sees it.
 * All matrices column-major, packed. `ctx` is passed back to every function.
 */
typedef struct {
    int nx;  ///< state dimension
    int ny;  ///< measurement dimension
    int nw;  ///< process-noise dimension
    int nin; ///< input dimension (the known signal, e.g. the torque)
    const void *ctx;
    /** x_next = f(x, in) */
    void (*f)(const void *ctx, const double *x, const double *in, double *x_next);
    /** F = df/dx at (x, in), nx x nx */
    void (*jac_f)(const void *ctx, const double *x, const double *in, double *F);
    /** y = h(x, in) */
    void (*h)(const void *ctx, const double *x, const double *in, double *y);
    /** H = dh/dx at (x, in), ny x nx */
    void (*jac_h)(const void *ctx, const double *x, const double *in, double *H);
    const double *G; ///< df/dw, nx x nw, constant
} eilc_model;

/** The flexible joint with its sample time. */
typedef struct {
    eilc_joint_params p;
    double Ts;   ///< sample time [s]
    double G[4]; ///< df/dw = df/dtau = (0, 0, 0, Ts/Jm)
} eilc_joint;

/** Set up a joint from parameters and sample time. */
void eilc_joint_init(eilc_joint *m, const eilc_joint_params *p, double Ts);

/** The EKF's view of the joint: f, F, h, H with input = torque. m must outlive the result. */
eilc_model eilc_joint_model(const eilc_joint *m);

/** Continuous-time derivative xdot = f~(x, tau) [rad/s, rad/s^2]. */
void eilc_joint_deriv(const eilc_joint *m, const double x[4], double tau, double xdot[4]);

/** Explicit Euler step x_next = x + Ts f~(x, tau). x_next may alias x. */
void eilc_joint_step(const eilc_joint *m, const double x[4], double tau, double x_next[4]);

/** A = df/dx (4 x 4, column-major) of the Euler step at x (independent of tau). */
void eilc_joint_jac_state(const eilc_joint *m, const double x[4], double A[16]);

/** y = h(x): motor angle and tool acceleration (no tau term). */
void eilc_joint_meas(const eilc_joint *m, const double x[4], double y[2]);

/** C = dh/dx (2 x 4, column-major). */
void eilc_joint_jac_meas(const eilc_joint *m, const double x[4], double C[8]);

/** Motor friction F(v) [Nm] and its derivative dF/dv [Nm s/rad]. */
double eilc_joint_friction(const eilc_joint_params *p, double v, double *dF_dv);

/** Tangent stiffness k1 + 3 k3 Delta^2 [Nm/rad] at deflection Delta = qm - qa. */
double eilc_joint_tangent_stiffness(const eilc_joint_params *p, double delta);

#endif

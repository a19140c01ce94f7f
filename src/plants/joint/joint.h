/**
 * @file joint.h
 * @brief The flexible joint of docs/definition.md §1 (paper Section 6), discretised by explicit
 *        Euler: its parameters, equations and Jacobians.
 *
 * State x = (qa, qm, qa', qm') in motor-side radians; input: motor torque tau [Nm].
 * Measurements y = (qm, (arm_length/gear_ratio) qa'') [rad, m/s^2].
 */
#ifndef EILC_JOINT_H
#define EILC_JOINT_H

#include "estimators/model.h"

/** Parameters of the flexible joint, docs/definition.md §1. All angles motor side. */
typedef struct {
    double Jm;         ///< motor inertia [kg m^2], > 0
    double Ja;         ///< arm inertia, motor side [kg m^2], > 0
    double k1;         ///< linear spring coefficient [Nm/rad], >= 0
    double k3;         ///< cubic spring coefficient [Nm/rad^3], >= 0
    double d;          ///< spring damping [Nm s/rad], > 0
    double fv;         ///< viscous motor friction [Nm s/rad], >= 0
    double fc;         ///< Coulomb friction level [Nm], >= 0
    double mu_k;       ///< kinetic/static friction ratio [-], in [0, 1]
    double alpha;      ///< tanh slope of Coulomb friction [s/rad], >= 0
    double beta;       ///< Stribeck decay [s/rad], >= 0
    double arm_length; ///< lever of the accelerometer [m], > 0
    double gear_ratio; ///< motor/arm ratio [-], > 0
} eilc_joint_params;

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

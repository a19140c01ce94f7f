/**
 * @file trial.h
 * @brief One trial of the P-stabilised flexible joint with the EKF running along (SPEC.md §2).
 *
 * Per sample t = 0..N-1, in this order: draw v(t) (two normals) then w(t); measure
 * y = h(x) + v; EKF measurement update; tau = kp (r + u - y1); plant step x(t+1) = f(x, tau + w);
 * EKF time update with tau. Before each plant step the true state is checked: a non-finite
 * value, or a tangent stiffness k1 + 3 k3 Delta^2 >= d/Ts (explicit Euler unstable), ends the
 * trial with a status naming t and Delta.
 */
#ifndef EILC_TRIAL_H
#define EILC_TRIAL_H

#include "eilc/ekf.h"
#include "eilc/joint.h"
#include "eilc/rng.h"

/** What a trial needs besides r and u. Plain data, filled from the configuration. */
typedef struct {
    const eilc_joint *plant; ///< the simulated joint
    const eilc_joint *model; ///< what the EKF assumes (the EKF's model must be built on it)
    double kp;               ///< P gain [Nm/rad]
    double x0[4];            ///< plant initial state
    double w_sd;             ///< standard deviation of the plant's torque noise [Nm]
    double v_sd[2];          ///< standard deviations of the plant's measurement noise
    double xhat0[4];         ///< x_hat(0|-1)
    double P0[16];           ///< P(0|-1), 4 x 4
} eilc_trial_setup;

/** The record of one trial: N samples of each signal (allocated by eilc_trial_alloc). */
typedef struct {
    long N;
    double *x;    ///< true state x(t), 4 x N
    double *xhat; ///< x_hat(t|t), 4 x N
    double *P11;  ///< P11(t|t) = variance of the arm-angle estimate, N
    double *K;    ///< EKF gain K(t), 4 x 2 per sample (8 x N)
    double *tau;  ///< motor torque tau(t) [Nm], N
    double *y1;   ///< measured motor angle y1(t) = qm + v1 [rad], N
    double *block;
} eilc_trial;

eilc_status eilc_trial_alloc(eilc_trial *tr, long N);
void eilc_trial_free(eilc_trial *tr);

/**
 * Run one trial with reference r and ILC input u (N samples each), noise from g. ekf must have
 * been allocated on eilc_joint_model(setup->model) with its Q and R filled in.
 * Returns EILC_OK, EILC_STATUS_UNSTABLE, EILC_STATUS_NONFINITE or EILC_STATUS_NOT_PD (S not
 * positive definite), with the sample index and the cause in err.
 */
eilc_status eilc_trial_run(const eilc_trial_setup *setup, eilc_ekf *ekf, const double *r,
                           const double *u, eilc_rng *g, eilc_trial *out, eilc_error *err);

#endif

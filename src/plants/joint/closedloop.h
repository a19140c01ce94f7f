/**
 * @file closedloop.h
 * @brief The linearised closed loop whose lifted matrix is T_u,k (docs/definition.md §3, paper
 *        Section 4.2 and 5.1): plant, P controller and EKF linearised along the trial just run.
 *
 * With A(t) = df/dx, B = df/dtau, C(t) = dh/dx at x_hat_k(t|t) and the gains K(t) of trial k:
 *   8-state loop xi = (dx, dx_hat(t|t-1)):
 *     Abar = [A - kp B e2',  0; A K C - kp B e2',  A (I - K C)],  bbar = kp [B; B],
 *     c' = e1' [K C, I - K C]
 *   4-state loop of plant and P controller alone (equal T, by separation along the
 *   linearisation): A - kp B e2', kp B, e1'.
 */
#ifndef EILC_CLOSEDLOOP_H
#define EILC_CLOSEDLOOP_H

#include "plants/joint/joint.h"
#include "ilc/lifted.h"

/** Storage for the 4-state loop: A compact (eilc_ltv.Av), 3 N numbers and A0's 16, then B 4
 *  and C 4 doubles (caller allocates with eilc_closedloop4_size). */
size_t eilc_closedloop4_size(long N);

/** Linearise the 4-state loop of model + P controller along the state trajectory x (4 x N:
 *  the estimate x_hat(t|t), or the true state for the oracle and motor-only ILC), with output
 *  component `output` (0: qa, 1: qm, the motor angle motor-only ILC learns); sys points into
 *  store. A(t) is compact: of its 16 entries only (2,0), (2,1), (3,0), (3,1) and (3,3) depend
 *  on the state, through the tangent stiffness and the friction's slope; eilc_ltv_A gives each
 *  A(t) equal to the bit to the dense eilc_joint_jac_state - kp B e2'. */
void eilc_closedloop4(const eilc_joint *model, double kp, long N, const double *x, int output,
                      double *store, eilc_ltv *sys);

/** The same in two steps, for a caller that has the model's F = df/dx (eilc_joint_jac_state)
 *  along x already (the EKF's time update computes it at x_hat(t|t)): take F(t) for each t,
 *  then finish, with x0 any state (the entries that do not vary). The same sys to the bit. */
void eilc_closedloop4_take(double *store, long t, const double *F);
void eilc_closedloop4_finish(const eilc_joint *model, double kp, long N, const double *x0,
                             int output, double *store, eilc_ltv *sys);

/** Storage for the 8-state loop: A 64 N, B 8, C 8 N doubles. */
size_t eilc_closedloop8_size(long N);

/** Linearise the 8-state loop of model + P controller + EKF along the estimate xhat (4 x N),
 *  with the EKF's gains K (4 x 2 per sample). */
void eilc_closedloop8(const eilc_joint *model, double kp, long N, const double *xhat,
                      const double *K, double *store, eilc_ltv *sys);

#endif

/**
 * @file controller.h
 * @brief The feedback controller that stabilises the loop of a plugin plant (paper Section
 *        4.2): a discrete PID on chosen measurements, and where the ILC signal u enters.
 *
 *   e(t)     = r(t) + u(t) - Cy y(t)          (injection reference: u is added to r; nz entries)
 *            = r(t) - Cy y(t)                 (injection input)
 *   s(t)     = s(t-1) + Ts e(t),  s(-1) = 0   (the integral)
 *   tau(t)   = Kp e(t) + Ki s(t) + Kd (e(t) - e(t-1)) / Ts  [+ u(t) with injection input],
 *              e(-1) = 0
 *
 * Cy (nz x ny) picks the measurements compared with the reference; Kp, Ki, Kd are ntau x nz.
 * The built-in joint's controller is Cy = [1, 0] (the motor encoder), Kp = kp, Ki = Kd = 0,
 * injection reference: tau = kp (r + u - y1) (docs/definition.md §1).
 */
#ifndef EILC_CONTROLLER_H
#define EILC_CONTROLLER_H

#include <stdbool.h>

typedef enum { EILC_INJECT_REFERENCE, EILC_INJECT_INPUT, EILC_INJECTION_COUNT } eilc_injection;

extern const char *const eilc_injection_names[EILC_INJECTION_COUNT];

/** The controller's matrices (the configuration's, column-major). */
typedef struct {
    int ny, nz, ntau;
    const double *Cy;                   ///< nz x ny
    const double *Kp, *Ki, *Kd;         ///< ntau x nz each
    double Ts;                          ///< [s]
    eilc_injection injection;
    bool has_i, has_d;                  ///< Ki, Kd not zero: the controller has states
} eilc_controller;

enum { EILC_CONTROLLER_DIM_MAX = 32 };

/** The controller's memory within a trial. */
typedef struct {
    double e_prev[EILC_CONTROLLER_DIM_MAX], s[EILC_CONTROLLER_DIM_MAX];
} eilc_controller_state;

/** Set has_i and has_d from the matrices. */
void eilc_controller_init(eilc_controller *c);

/** The ILC input's size: nz (reference) or ntau (input). */
int eilc_controller_nu(const eilc_controller *c);

/** States of the controller in the linearised loop: 0 (P), else 2 nz (e(t-1) and s(t-1)). */
int eilc_controller_states(const eilc_controller *c);

void eilc_controller_reset(eilc_controller_state *st);

/** tau(t) from r(t) (nz), u(t) and y(t) (ny); updates st. */
void eilc_controller_step(const eilc_controller *c, eilc_controller_state *st, const double *r,
                          const double *u, const double *y, double *tau);

/**
 * The closed loop of a plant linearised at one sample, dx(t+1) = A dx + B dtau, dy = H dx,
 * dz = Gz dx, under this controller: state xi = (dx, de(t-1), ds(t-1)) of n = nx +
 * eilc_controller_states(c), input du:
 *   de  = Su du - Cy H dx            (Su = I with injection reference, else 0)
 *   dtau = Ke de - (Kd/Ts) de(t-1) + Ki ds(t-1) [+ du],  Ke = Kp + Ts Ki + Kd/Ts
 *   xi(t+1) = Abar xi + bbar du:  dx+ = A dx + B dtau,  de(t-1)+ = de,  ds(t-1)+ = ds + Ts de
 * Abar n x n, bbar n x nu, cbar = [Gz 0] nz x n.
 */
void eilc_controller_loop(const eilc_controller *c, int nx, const double *A, const double *B,
                          const double *H, const double *Gz, double *Abar, double *bbar,
                          double *cbar);

#endif

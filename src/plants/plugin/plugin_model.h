/**
 * @file plugin_model.h
 * @brief A plugin's model as a discrete-time system (plugin.h): the step x(t+1) = F(x, tau, w)
 *        through the plugin's integrator, its Jacobians (the plugin's, carried through the
 *        integrator, or central differences), and the estimators' view (model.h).
 *
 * Nothing here allocates: every buffer is on the stack, sized by EILC_PLUGIN_DIM_MAX.
 */
#ifndef EILC_PLUGIN_MODEL_H
#define EILC_PLUGIN_MODEL_H

#include <stdbool.h>

#include "estimators/model.h"
#include "eilc/plugin.h"

/** How Jacobians are taken: the plugin's where it gives them (else central differences), central
 *  differences always, or Richardson's extrapolation of two central differences (steps h_j
 *  and h_j/2: (4 D(h/2) - D(h))/3, truncation O(h^4); check-model's reference). */
enum { EILC_PMODEL_ANALYTIC = 0, EILC_PMODEL_FD_CENTRAL = 1, EILC_PMODEL_FD_RICHARDSON = 2 };

/** A plugin with parameter values and a sample time. */
typedef struct {
    const eilc_plugin *d;
    const double *p; ///< np values (the owner's)
    double Ts;       ///< [s]
    int fd;          ///< EILC_PMODEL_FD_*: central differences even where the plugin gives one
    const double *G; ///< nx x nw, df/dw at (x0, 0, 0): the estimators' constant G (owner's)
} eilc_pmodel;

/** The discrete step xn = F(x, tau, w) (xn may not alias x). */
void eilc_pmodel_step(const eilc_pmodel *m, const double *x, const double *tau, const double *w,
                      double *xn);

/** The Jacobians of the step at (x, tau, w): A = dF/dx (nx x nx), B = dF/dtau (nx x ntau),
 *  G = dF/dw (nx x nw); any may be NULL. */
void eilc_pmodel_jac(const eilc_pmodel *m, const double *x, const double *tau, const double *w,
                     double *A, double *B, double *G);

/** y = h(x) and H = dh/dx (ny x nx); z = g(x) and Gz = dg/dx (nz x nx). */
void eilc_pmodel_h(const eilc_pmodel *m, const double *x, double *y);
void eilc_pmodel_hx(const eilc_pmodel *m, const double *x, double *H);
void eilc_pmodel_g(const eilc_pmodel *m, const double *x, double *z);
void eilc_pmodel_gx(const eilc_pmodel *m, const double *x, double *Gz);

/** A continuous plugin's own partial derivative of f = dx/dt (not of the step), nx x n:
 *  which 0: df/dx (nx x nx), 1: df/dtau (nx x ntau), 2: df/dw (nx x nw). With m->fd
 *  EILC_PMODEL_ANALYTIC the plugin's f_x, f_tau or f_w where it gives one; otherwise (or when
 *  it gives none) central differences of f, Richardson-extrapolated with
 *  EILC_PMODEL_FD_RICHARDSON, as eilc_pmodel_jac. For check-model. */
void eilc_pmodel_rate_jac(const eilc_pmodel *m, const double *x, const double *tau,
                          const double *w, int which, double *J);

/** Has the plugin every Jacobian itself (no central differences needed)? */
bool eilc_pmodel_analytic(const eilc_plugin *d);

/** The estimators' view: f(x, tau) = F(x, tau, 0), F = dF/dx there, h, H, G = m->G. m must
 *  outlive the result. */
eilc_model eilc_pmodel_model(const eilc_pmodel *m);

/** The central-difference step for a component of value v: cbrt(DBL_EPSILON) max(|v|, 1). */
double eilc_pmodel_fd_step(double v);

#endif

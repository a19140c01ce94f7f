/**
 * @file model.h
 * @brief The model interface the estimators use (STYLE.md practice 9): a discrete-time model
 *        given by its functions, so that a filter knows nothing of the system it estimates.
 */
#ifndef EILC_MODEL_H
#define EILC_MODEL_H

#include <stddef.h>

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
    /** optional (NULL: f and jac_f apart): x_next = f(x, in) and F = df/dx together, the same
     *  values as the two, for a model whose f and F share work (the joint's friction) */
    void (*f_jac)(const void *ctx, const double *x, const double *in, double *x_next, double *F);
    /** optional (NULL: h and jac_h apart): y = h(x, in) and H = dh/dx together */
    void (*h_jac)(const void *ctx, const double *x, const double *in, double *y, double *H);
    /** optional (NULL: f per state): f of np states at once, the same values as f; structure
     *  of arrays, component j of state i at X[j ld + i] and x_next at Xn[j ld + i] */
    void (*f_batch)(const void *ctx, long np, const double *X, size_t ld, const double *in,
                    double *Xn);
    /** optional (NULL: h per state): h of np states at once, y component j at Y[j ld + i] */
    void (*h_batch)(const void *ctx, long np, const double *X, size_t ld, const double *in,
                    double *Y);
} eilc_model;

#endif

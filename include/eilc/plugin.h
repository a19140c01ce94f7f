/**
 * @file plugin.h
 * @brief The plugin interface, version 1: a plant model in C, compiled to a shared library
 *        and loaded at run time by `plant: {type: plugin, library: PATH}`.
 *
 * This header is the whole contract; a plugin includes it and nothing else of eilc, and links
 * against nothing of eilc. It exports one object,
 *
 *     const eilc_plugin eilc_plugin_v1 = { .abi_version = EILC_PLUGIN_ABI_VERSION, ... };
 *
 * (the symbol EILC_PLUGIN_SYMBOL), which describes the model:
 *   - sizes: nx states, ntau plant inputs (the torques the feedback controller applies), ny
 *     measurements, nz controlled outputs, nw process-noise inputs, np parameters, each
 *     1..EILC_PLUGIN_DIM_MAX (np 0..EILC_PLUGIN_PARAM_MAX);
 *   - names of the states, inputs, measurements and outputs (messages, the traces' columns;
 *     1 to 63 letters, digits and '_'), and of each parameter (the same rule)
 *     with its default, unit and allowed range [lo, hi] (checked by the loader: the
 *     configuration's `plant.params` and `model.params` give values by name);
 *   - the functions, all pure (no global state, no allocation, no I/O): p is the parameter
 *     vector (np values in descriptor order), Ts the sample time [s]; matrices are column-major
 *     and packed (entry (i, j) of an m x n matrix at [j*m + i]); eilc owns every buffer.
 *
 *     dynamics  EILC_PLUGIN_DISCRETE:   f gives x(t+1) = f(x, tau, w; p)
 *               EILC_PLUGIN_CONTINUOUS: f gives dx/dt = f(x, tau, w; p), which eilc integrates
 *                 over one sample with tau and w held: explicit Euler (the paper's choice) or
 *                 classical RK4 with `substeps` steps of Ts/substeps
 *     h(x; p)   the measurement y (ny), taken before the controller acts at t (docs/definition.md
 *               §2: y(t) feeds tau(t), so y cannot depend on tau(t): no feedthrough in version 1)
 *     g(x; p)   the controlled output z (nz), what the ILC makes follow the reference
 *
 *   - optionally their Jacobians (NULL: eilc uses central differences, see below): f_x = df/dx
 *     (nx x nx), f_tau = df/dtau (nx x ntau), f_w = df/dw (nx x nw), each of the function f
 *     as given (for a continuous plugin the derivative of dx/dt, which eilc carries through
 *     the integrator), h_x = dh/dx (ny x nx), g_x = dg/dx (nz x nx);
 *   - optionally `check`: the model's region of validity (e.g. the stability limit of an
 *     explicit discretisation). Called before every step of the simulated plant; a nonzero
 *     return stops the run with a runtime error carrying the message the plugin wrote.
 *
 * Process noise enters f: x(t+1) = f(x, tau, w). The estimators assume w enters linearly
 * through G = df/dw, which eilc evaluates once at (x = plant.x0, tau = 0, w = 0) and takes as
 * constant (`eilc check-model` reports how far it varies along a trial).
 *
 * Central differences (when a Jacobian is missing): component j of the argument v (x, tau or
 * w) is perturbed by h_j = cbrt(eps) * max(|v_j|, 1), eps = DBL_EPSILON (h_j about 6e-6 for
 * |v_j| <= 1), the step that balances the O(h^2) truncation against the O(eps/h) rounding of
 * a central difference; column j is (F(v + h_j e_j) - F(v - h_j e_j)) / (2 h_j).
 *
 * Memory and threads: eilc calls the functions from several threads at once (--jobs), with
 * distinct buffers; a plugin must not keep state between calls.
 *
 * Security: a plugin is native code and runs with the user's rights. eilc loads exactly the
 * path the configuration names (resolved against the configuration's folder; dlopen with a
 * path containing '/', so no directory is ever searched), and nothing else.
 *
 * Before dlopen, eilc reads the file and refuses one the dynamic loader could not map safely: a
 * file cut short (a copy that stopped, a build still being written), another class, byte order
 * or machine, tables that point outside the library. The descriptor, its names and its
 * parameters must be static data of a loaded library, its functions their code. The functions
 * must return: a plugin that calls exit(), _exit(), quick_exit(), pthread_exit() or abort(), or
 * that crashes, ends the run as a failure whose message names the plugin and the function it
 * was in (a run keeps its completed runs in OUT.csv.partial).
 *
 * Versioning: a change to this struct or to the meaning of a field gives a new
 * EILC_PLUGIN_ABI_VERSION and a new symbol name; eilc refuses a descriptor of another version.
 */
#ifndef EILC_PLUGIN_H
#define EILC_PLUGIN_H

#define EILC_PLUGIN_ABI_VERSION 1
#define EILC_PLUGIN_SYMBOL "eilc_plugin_v1"
#define EILC_PLUGIN_DIM_MAX 32   ///< largest nx, ntau, ny, nz, nw
#define EILC_PLUGIN_PARAM_MAX 64 ///< largest np

/** How f is to be read. */
enum { EILC_PLUGIN_DISCRETE = 0, EILC_PLUGIN_CONTINUOUS = 1 };
/** The integrator of a continuous plugin. */
enum { EILC_PLUGIN_EULER = 0, EILC_PLUGIN_RK4 = 1 };

/** A parameter: its name in `plant.params`, default, unit and allowed range lo <= v <= hi
 *  (use -HUGE_VAL / HUGE_VAL for no bound). */
typedef struct {
    const char *name;
    double def;
    const char *unit;
    double lo, hi;
    const char *help;
} eilc_plugin_param;

typedef void (*eilc_plugin_dyn_fn)(const double *x, const double *tau, const double *w,
                                   const double *p, double Ts, double *out);
typedef void (*eilc_plugin_out_fn)(const double *x, const double *p, double *out);

/** The descriptor a plugin exports as EILC_PLUGIN_SYMBOL. */
typedef struct {
    int abi_version;         ///< EILC_PLUGIN_ABI_VERSION
    const char *name;        ///< the model's name (messages)
    int nx, ntau, ny, nz, nw; ///< sizes, each 1..EILC_PLUGIN_DIM_MAX
    int np;                  ///< parameters, 0..EILC_PLUGIN_PARAM_MAX
    const char *const *state_names;  ///< nx names
    const char *const *input_names;  ///< ntau names
    const char *const *meas_names;   ///< ny names
    const char *const *output_names; ///< nz names
    const eilc_plugin_param *params; ///< np parameters (NULL when np is 0)
    int time;       ///< EILC_PLUGIN_DISCRETE or EILC_PLUGIN_CONTINUOUS
    int integrator; ///< continuous: EILC_PLUGIN_EULER or EILC_PLUGIN_RK4
    int substeps;   ///< RK4 steps per sample (>= 1; Euler: ignored)
    eilc_plugin_dyn_fn f;     ///< required: x(t+1) or dx/dt
    eilc_plugin_out_fn h;     ///< required: y
    eilc_plugin_out_fn g;     ///< required: z
    eilc_plugin_dyn_fn f_x;   ///< optional: df/dx, nx x nx
    eilc_plugin_dyn_fn f_tau; ///< optional: df/dtau, nx x ntau
    eilc_plugin_dyn_fn f_w;   ///< optional: df/dw, nx x nw
    eilc_plugin_out_fn h_x;   ///< optional: dh/dx, ny x nx
    eilc_plugin_out_fn g_x;   ///< optional: dg/dx, nz x nx
    /** optional: 0 while x is inside the model's region of validity; else nonzero, with the
     *  reason in msg (at most cap bytes, NUL-terminated) */
    int (*check)(const double *x, const double *p, double Ts, char *msg, unsigned long cap);
} eilc_plugin;

#endif

/* The least a plugin needs (include/eilc/plugin.h): a damped pendulum driven by a torque,
 * continuous dynamics integrated by eilc (RK4, 2 steps per sample), no Jacobians (eilc takes
 * central differences). State (theta, omega) [rad, rad/s] from the hanging position; input and
 * process noise: torques [Nm]; y = theta (an encoder); z = theta.
 * Build: cc -shared -fPIC -I include examples/plugins/pendulum.c -o libpendulum.so -lm */
#include <math.h>

#include "eilc/plugin.h"

enum { M, L, B, G, NP };

static const eilc_plugin_param params[NP] = {
    {"m", 1.0, "kg", 1e-6, 1e6, "bob mass"},
    {"l", 0.5, "m", 1e-6, 1e3, "rod length (massless rod)"},
    {"b", 0.05, "Nm s/rad", 0.0, 1e3, "viscous friction at the pivot"},
    {"g", 9.81, "m/s²", 0.0, 100.0, "gravity"},
};

/* m l^2 theta'' = tau + w - b omega - m g l sin(theta) */
static void f(const double *x, const double *tau, const double *w, const double *p, double Ts,
              double *xdot)
{
    (void)Ts;
    const double ml2 = p[M] * p[L] * p[L];
    xdot[0] = x[1];
    xdot[1] = (tau[0] + w[0] - p[B] * x[1] - p[M] * p[G] * p[L] * sin(x[0])) / ml2;
}

static void angle(const double *x, const double *p, double *out)
{
    (void)p;
    out[0] = x[0];
}

static const char *const states[] = {"theta", "omega"}, *const inputs[] = {"tau"},
                         *const meas[] = {"theta"}, *const outputs[] = {"theta"};

const eilc_plugin eilc_plugin_v1 = {
    .abi_version = EILC_PLUGIN_ABI_VERSION,
    .name = "pendulum",
    .nx = 2, .ntau = 1, .ny = 1, .nz = 1, .nw = 1, .np = NP,
    .state_names = states, .input_names = inputs, .meas_names = meas, .output_names = outputs,
    .params = params,
    .time = EILC_PLUGIN_CONTINUOUS, .integrator = EILC_PLUGIN_RK4, .substeps = 2,
    .f = f, .h = angle, .g = angle,
};

/* `eilc check-model` (check_model.h): provided Jacobians against central differences along a
 * noise-free trial of the configured loop. */
#include "cli/check_model.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "experiment/experiment.h"
#include "math/linalg.h"
#include "plants/plant.h"
#include "plants/plugin/controller.h"
#include "plants/plugin/plugin_load.h"
#include "plants/plugin/plugin_model.h"
#include "plants/plugin/plugin_settings.h"

enum { DIM = EILC_PLUGIN_DIM_MAX };

/* Fold the comparison of M (provided) with R (reference) at sample t into e. step: M and R are
 * the Jacobian of a step x + ..., whose identity would hide an error in the rest: the scale is
 * that of R - I, but at least EILC_CHECK_STEP_FLOOR of R's (check_model.h). floor: a least
 * scale (0: none). */
static void compare(eilc_check_entry *e, const double *M, const double *R, int rows, int cols,
                    long t, bool step, double floor)
{
    double scale = 0.0, full = 0.0, diff = 0.0;
    int wi = 0, wj = 0;
    for (int j = 0; j < cols; j++)
        for (int i = 0; i < rows; i++) {
            full = fmax(full, fabs(EILC_AT(R, rows, i, j)));
            scale = fmax(scale, fabs(EILC_AT(R, rows, i, j) - (step && i == j ? 1.0 : 0.0)));
            double dd = fabs(EILC_AT(M, rows, i, j) - EILC_AT(R, rows, i, j));
            if (dd > diff || isnan(dd)) {
                diff = isnan(dd) ? HUGE_VAL : dd;
                wi = i;
                wj = j;
            }
        }
    if (step)
        scale = fmax(scale, EILC_CHECK_STEP_FLOOR * full);
    scale = fmax(scale, floor);
    double rel = diff / fmax(scale, DBL_MIN);
    if (rel > e->worst || e->t < 0) {
        e->worst = rel;
        e->t = t;
        e->i = wi;
        e->j = wj;
        e->got = EILC_AT(M, rows, wi, wj);
        e->want = EILC_AT(R, rows, wi, wj);
    }
}

eilc_status eilc_check_model(const eilc_config *cfg, eilc_check_entry res[EILC_CHECK_COUNT],
                             int *samples, eilc_error *err)
{
    static const char *const names[EILC_CHECK_COUNT] = {
        "A = dF/dx (-I)", "B = dF/dtau", "G = dF/dw",     "H = dh/dx",    "Gz = dg/dx",
        "f_x = df/dx",    "f_tau = df/dtau", "f_w = df/dw", "G(t) vs G(x0)"};
    const eilc_plugin_settings *ps = cfg->plant;
    if (eilc_plant_class_of(cfg->plant_type) != &eilc_plant_plugin || !ps->lib)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "check-model: plant.type is %s; check-model checks the Jacobians "
                              "of a plugin plant (plant.type plugin)",
                              eilc_plant_type_name(cfg->plant_type));
    const eilc_plugin *d = ps->lib->d;
    const int nx = d->nx, ntau = d->ntau, ny = d->ny, nz = d->nz, nw = d->nw;
    const bool continuous_rk4 =
        d->time == EILC_PLUGIN_CONTINUOUS && d->integrator == EILC_PLUGIN_RK4;
    const bool continuous = d->time == EILC_PLUGIN_CONTINUOUS;
    const int provided[EILC_CHECK_COUNT] = {d->f_x != NULL,
                                            d->f_tau != NULL && (!continuous_rk4 || d->f_x),
                                            d->f_w != NULL && (!continuous_rk4 || d->f_x),
                                            d->h_x != NULL,
                                            d->g_x != NULL,
                                            d->f_x != NULL,
                                            d->f_tau != NULL,
                                            d->f_w != NULL,
                                            1};
    for (int k = 0; k < EILC_CHECK_COUNT; k++) {
        const bool applies = continuous || k < EILC_CHECK_FX || k > EILC_CHECK_FW;
        res[k] = (eilc_check_entry){
            .name = applies ? names[k] : NULL, .provided = applies && provided[k], .t = -1};
    }

    eilc_pmodel plant = {.d = d, .p = ps->params, .Ts = cfg->Ts};
    eilc_pmodel an = {.d = d, .p = ps->model_params, .Ts = cfg->Ts};
    eilc_pmodel fd = an;
    fd.fd = EILC_PMODEL_FD_RICHARDSON;
    eilc_controller ctl = {.ny = ny, .nz = nz, .ntau = ntau, .Cy = ps->Cy,
                           .Kp = ps->Kp, .Ki = ps->Ki, .Kd = ps->Kd,
                           .Ts = cfg->Ts, .injection = ps->injection};
    eilc_controller_init(&ctl);
    const int nu = eilc_controller_nu(&ctl);
    const size_t N = (size_t)cfg->N;
    double *r = eilc_alloc(N * (size_t)nz + (size_t)nu);
    if (!r || eilc_experiment_reference(cfg, nz, r) != EILC_OK) {
        eilc_free(r);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the reference");
    }
    const double *u = r + N * (size_t)nz; /* u = 0 */
    const double zero[DIM] = {0};
    double x[DIM], xn[DIM], y[DIM], tau[DIM], M[DIM * DIM], R[DIM * DIM], G0[DIM * DIM];
    eilc_pmodel_jac(&fd, ps->x0, zero, zero, NULL, NULL, G0);
    eilc_controller_state cs;
    eilc_controller_reset(&cs);
    memcpy(x, ps->x0, sizeof(double) * (size_t)nx);
    const long S = cfg->N < EILC_CHECK_MODEL_SAMPLES ? cfg->N : EILC_CHECK_MODEL_SAMPLES;
    long next = 0, s = 0;
    eilc_status st = EILC_OK;
    for (long t = 0; t < cfg->N && st == EILC_OK; t++) {
        eilc_pmodel_h(&plant, x, y);
        eilc_controller_step(&ctl, &cs, r + (size_t)nz * (size_t)t, u, y, tau);
        if (!eilc_all_finite(y, ny) || !eilc_all_finite(tau, ntau)) {
            st = eilc_error_set(err, EILC_STATUS_NONFINITE,
                                "t = %ld: h or the controller gave a non-finite value", t);
            break;
        }
        if (t == next) {
            /* the sampled state: every matrix, provided and by central differences */
            const int rows[5] = {nx, nx, nx, ny, nz}, cols[5] = {nx, ntau, nw, nx, nx};
            for (int k = 0; k < 5; k++) {
                if (k < 3) {
                    double *outs_a[3] = {NULL, NULL, NULL}, *outs_f[3] = {NULL, NULL, NULL};
                    outs_a[k] = M;
                    outs_f[k] = R;
                    eilc_pmodel_jac(&fd, x, tau, zero, outs_f[0], outs_f[1], outs_f[2]);
                    if (k == EILC_CHECK_G)
                        compare(&res[EILC_CHECK_GVAR], R, G0, nx, nw, t, false, 0.0);
                    if (!res[k].provided)
                        continue;
                    eilc_pmodel_jac(&an, x, tau, zero, outs_a[0], outs_a[1], outs_a[2]);
                } else {
                    if (!res[k].provided)
                        continue;
                    if (k == EILC_CHECK_H) {
                        eilc_pmodel_hx(&an, x, M);
                        eilc_pmodel_hx(&fd, x, R);
                    } else {
                        eilc_pmodel_gx(&an, x, M);
                        eilc_pmodel_gx(&fd, x, R);
                    }
                }
                compare(&res[k], M, R, rows[k], cols[k], t, k == EILC_CHECK_A, 0.0);
            }
            /* a continuous plugin's own partials of f, against central differences of f */
            for (int k = EILC_CHECK_FX; k <= EILC_CHECK_FW; k++) {
                if (!res[k].provided)
                    continue;
                const int which = k - EILC_CHECK_FX;
                eilc_pmodel_rate_jac(&an, x, tau, zero, which, M);
                eilc_pmodel_rate_jac(&fd, x, tau, zero, which, R);
                compare(&res[k], M, R, nx, cols[which], t, false,
                        k == EILC_CHECK_FX ? EILC_CHECK_STEP_FLOOR / cfg->Ts : 0.0);
            }
            s++;
            next = S > 1 ? (s * (cfg->N - 1)) / (S - 1) : cfg->N;
        }
        eilc_pmodel_step(&plant, x, tau, zero, xn);
        if (!eilc_all_finite(xn, nx))
            st = eilc_error_set(err, EILC_STATUS_NONFINITE,
                                "t = %ld: the plugin '%s' returned a non-finite value from f", t,
                                d->name);
        memcpy(x, xn, sizeof(double) * (size_t)nx);
    }
    *samples = (int)s;
    eilc_free(r);
    return st;
}

eilc_status eilc_check_model_command(int argc, char **argv)
{
    eilc_check_args a = {.tolerance = EILC_CHECK_MODEL_TOL};
    bool help = false;
    eilc_status st = eilc_cli_parse(eilc_cli_command_find("check-model"), argc, argv, &a, NULL,
                                    &help);
    if (st != EILC_OK || help) {
        eilc_cli_list_free(&a.sets);
        return st;
    }
    const char *path = a.config;
    const double tol = a.tolerance;
    eilc_error err = EILC_ERROR_INIT;
    eilc_config cfg;
    st = eilc_config_load(&cfg, path, a.sets.v, a.sets.n, &err);
    eilc_cli_list_free(&a.sets);
    if (st != EILC_OK) {
        fprintf(stderr, "%s\neilc: %s in %s\n", eilc_error_text(&err), eilc_strerror(st), path);
        eilc_error_free(&err);
        return st;
    }
    eilc_check_entry res[EILC_CHECK_COUNT];
    int samples = 0;
    st = eilc_check_model(&cfg, res, &samples, &err);
    if (st != EILC_OK) {
        fprintf(stderr, "eilc: check-model: %s\neilc: %s in %s\n", eilc_error_text(&err),
                eilc_strerror(st), path);
    } else {
        const eilc_plugin_settings *ps = cfg.plant;
        const eilc_plugin *d = ps->lib->d;
        printf("eilc check-model %s: plugin '%s' (%s)\n", path, d->name, ps->library);
        printf("%d states sampled along a noise-free trial (u = 0) of N = %ld; the provided "
               "Jacobians against central differences (h_j = cbrt(eps) max(|v_j|, 1) and h_j/2, "
               "Richardson-extrapolated):\n",
               samples, cfg.N);
        printf("%-16s %-9s %14s %7s  %s\n", "matrix", "provided", "worst rel.err", "at t",
               "worst entry: provided vs central difference");
        const char *failed[EILC_CHECK_COUNT];
        int nfailed = 0;
        for (int k = 0; k < EILC_CHECK_COUNT; k++) {
            const eilc_check_entry *e = &res[k];
            if (!e->name)
                continue; /* a row for continuous plugins only */
            if (!e->provided) {
                printf("%-16s %-9s %14s %7s  %s\n", e->name, "no", "-", "-",
                       "(eilc uses central differences)");
                continue;
            }
            printf("%-16s %-9s %14.3e %7ld  (%d,%d): %.10g vs %.10g\n", e->name,
                   k == EILC_CHECK_GVAR ? "-" : "yes", e->worst, e->t, e->i, e->j, e->got,
                   e->want);
            if (k != EILC_CHECK_GVAR && !(e->worst <= tol))
                failed[nfailed++] = e->name;
        }
        printf("(G(t) vs G(x0): how far df/dw varies along the trial; the estimators take it at "
               "(x0, 0, 0) as constant, so Q is in effect scaled by as much; not a failure)\n");
        if (nfailed == 0) {
            printf("tolerance %g: OK\n", tol);
        } else {
            printf("tolerance %g: FAILED:", tol);
            for (int k = 0; k < nfailed; k++)
                printf(" %s%s", failed[k], k + 1 < nfailed ? "," : "");
            printf("\n");
            st = EILC_STATUS_MODEL_CHECK;
        }
    }
    eilc_config_free(&cfg);
    eilc_error_free(&err);
    return st;
}

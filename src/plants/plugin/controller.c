/* The feedback controller of a plugin plant (controller.h): a discrete PID on Cy y. */
#include "plants/plugin/controller.h"

#include <string.h>

#include "math/linalg.h"

const char *const eilc_injection_names[EILC_INJECTION_COUNT] = {"reference", "input"};

static bool nonzero(const double *a, int n)
{
    for (int i = 0; i < n; i++)
        if (a[i] != 0.0)
            return true;
    return false;
}

void eilc_controller_init(eilc_controller *c)
{
    const int n = c->ntau * c->nz;
    c->has_i = c->Ki && nonzero(c->Ki, n);
    c->has_d = c->Kd && nonzero(c->Kd, n);
}

int eilc_controller_nu(const eilc_controller *c)
{
    return c->injection == EILC_INJECT_INPUT ? c->ntau : c->nz;
}

int eilc_controller_states(const eilc_controller *c)
{
    return c->has_i || c->has_d ? 2 * c->nz : 0;
}

void eilc_controller_reset(eilc_controller_state *st)
{
    memset(st, 0, sizeof *st);
}

void eilc_controller_step(const eilc_controller *c, eilc_controller_state *st, const double *r,
                          const double *u, const double *y, double *tau)
{
    const int nz = c->nz, ntau = c->ntau;
    const bool ref = c->injection == EILC_INJECT_REFERENCE;
    double e[EILC_CONTROLLER_DIM_MAX], cy[EILC_CONTROLLER_DIM_MAX];
    /* e = r (+ u) - Cy y */
    eilc_small_mul(nz, c->ny, 1, c->Cy, y, cy);
    for (int i = 0; i < nz; i++)
        e[i] = (ref ? r[i] + u[i] : r[i]) - cy[i];
    /* tau = Kp e + Ki s + Kd (e - e(t-1)) / Ts (+ u) */
    eilc_small_mul(ntau, nz, 1, c->Kp, e, tau);
    if (c->has_i) {
        double ks[EILC_CONTROLLER_DIM_MAX];
        for (int i = 0; i < nz; i++)
            st->s[i] += c->Ts * e[i];
        eilc_small_mul(ntau, nz, 1, c->Ki, st->s, ks);
        for (int i = 0; i < ntau; i++)
            tau[i] += ks[i];
    }
    if (c->has_d) {
        double de[EILC_CONTROLLER_DIM_MAX], kd[EILC_CONTROLLER_DIM_MAX];
        for (int i = 0; i < nz; i++)
            de[i] = (e[i] - st->e_prev[i]) / c->Ts;
        eilc_small_mul(ntau, nz, 1, c->Kd, de, kd);
        for (int i = 0; i < ntau; i++)
            tau[i] += kd[i];
    }
    memcpy(st->e_prev, e, sizeof(double) * (size_t)nz);
    if (!ref)
        for (int i = 0; i < ntau; i++)
            tau[i] += u[i];
}

void eilc_controller_loop(const eilc_controller *c, int nx, const double *A, const double *B,
                          const double *H, const double *Gz, double *Abar, double *bbar,
                          double *cbar)
{
    enum { D = EILC_CONTROLLER_DIM_MAX };
    const int nz = c->nz, ntau = c->ntau, nc = eilc_controller_states(c), n = nx + nc;
    const int nu = eilc_controller_nu(c);
    const bool ref = c->injection == EILC_INJECT_REFERENCE;
    /* Ke = Kp + Ts Ki + Kd / Ts: how de moves tau */
    double Ke[D * D], CH[D * D], BKe[D * D], BKeCH[D * D];
    for (int i = 0; i < ntau * nz; i++)
        Ke[i] = c->Kp[i] + (c->has_i ? c->Ts * c->Ki[i] : 0.0) +
                (c->has_d ? c->Kd[i] / c->Ts : 0.0);
    eilc_small_mul(nz, c->ny, nx, c->Cy, H, CH);     /* de = -CH dx + Su du */
    eilc_small_mul(nx, ntau, nz, B, Ke, BKe);        /* B Ke */
    eilc_small_mul(nx, nz, nx, BKe, CH, BKeCH);
    memset(Abar, 0, sizeof(double) * (size_t)n * (size_t)n);
    memset(bbar, 0, sizeof(double) * (size_t)n * (size_t)nu);
    memset(cbar, 0, sizeof(double) * (size_t)nz * (size_t)n);
    for (int j = 0; j < nx; j++)
        for (int i = 0; i < nx; i++)
            EILC_AT(Abar, n, i, j) = EILC_AT(A, nx, i, j) - EILC_AT(BKeCH, nx, i, j);
    /* du: B Ke Su (reference) or B (input) */
    for (int j = 0; j < nu; j++)
        for (int i = 0; i < nx; i++)
            EILC_AT(bbar, n, i, j) = ref ? EILC_AT(BKe, nx, i, j) : EILC_AT(B, nx, i, j);
    if (nc > 0) {
        const int pe = nx, ps = nx + nz; /* e(t-1), s(t-1) */
        for (int k = 0; k < nz; k++)
            for (int i = 0; i < nx; i++) {
                double bd = 0.0, bi = 0.0; /* B Kd / Ts, B Ki column k */
                for (int l = 0; l < ntau; l++) {
                    bd += EILC_AT(B, nx, i, l) * (c->has_d ? EILC_AT(c->Kd, ntau, l, k) : 0.0);
                    bi += EILC_AT(B, nx, i, l) * (c->has_i ? EILC_AT(c->Ki, ntau, l, k) : 0.0);
                }
                EILC_AT(Abar, n, i, pe + k) = -bd / c->Ts;
                EILC_AT(Abar, n, i, ps + k) = bi;
            }
        for (int k = 0; k < nz; k++) {
            /* e(t-1)+ = de = -CH dx + Su du; s(t-1)+ = s + Ts de */
            for (int j = 0; j < nx; j++) {
                EILC_AT(Abar, n, pe + k, j) = -EILC_AT(CH, nz, k, j);
                EILC_AT(Abar, n, ps + k, j) = -c->Ts * EILC_AT(CH, nz, k, j);
            }
            EILC_AT(Abar, n, ps + k, ps + k) = 1.0;
            if (ref) {
                EILC_AT(bbar, n, pe + k, k) = 1.0;
                EILC_AT(bbar, n, ps + k, k) = c->Ts;
            }
        }
    }
    for (int j = 0; j < nx; j++)
        for (int i = 0; i < nz; i++)
            EILC_AT(cbar, nz, i, j) = EILC_AT(Gz, nz, i, j);
}

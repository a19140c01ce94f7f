/* eilc analyze (experiment.h): what the theory predicts for a case before anything is run —
 * the convergence bound of Theorems 1, 3, 4 and the fixed point of (9)/(27) — from one noise-free
 * trial and the lifted matrices along it. */
#include "config/config_plant.h"
#include "experiment/experiment.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

#include "math/linalg.h"
#include "experiment/worker.h"

size_t eilc_experiment_analyze_bytes(const eilc_config *cfg)
{
    const eilc_plant_config pc = eilc_config_plant(cfg);
    eilc_plant_sizes d;
    eilc_plant_ops_of(cfg->plant_type)
        ->sizes(&pc, eilc_plant_direct((eilc_estimator_type)cfg->estimator.type), &d);
    const size_t sn = (size_t)cfg->N * (size_t)d.nu, sm = (size_t)cfg->N * (size_t)d.nz;
    /* the worker (H, and Mt unless in place), the copy Gc, Mt apart when in place, vectors */
    return worker_bytes(cfg, true, true) + sizeof(double) * (sn * sn + sn * sm + 2 * sn + 2 * sm);
}

eilc_status worker_gram(worker *w, int c, const eilc_ltv *sys, double *rhs, eilc_error *err)
{
    const long N = w->N;
    const int nu = w->nu;
    const size_t sn = (size_t)N * (size_t)nu, sm = (size_t)N * (size_t)w->nz;
    /* Mt = (U T)', G = T'WT (upper triangle), rhs = (U T)' U e */
    double *Mt = w->ilc.triangular ? eilc_alloc(sn * sm) : w->ilc.Mt, *G = w->ilc.H;
    if (!Mt)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
    eilc_lifted_build_transposed(sys, w->U, Mt, sn, w->work);
    cblas_dsyrk(CblasColMajor, CblasUpper, CblasNoTrans, (int)sn, (int)sm, 1.0, Mt, (int)sn, 0.0, G,
                (int)sn);
    if (rhs) {
        worker_weigh_error(w); /* U e_est: T'W e from what the ILC sees */
        cblas_dgemv(CblasColMajor, CblasNoTrans, (int)sn, (int)sm, 1.0, Mt, (int)sn, w->we, 1, 0.0,
                    rhs, 1);
    }
    if (Mt != w->ilc.Mt)
        eilc_free(Mt);
    for (size_t j = 0; j < sn; j++) /* lower triangle, for dsyev */
        for (size_t i = j + 1; i < sn; i++)
            G[j * sn + i] = G[i * sn + j];
    /* + Wu on the diagonal blocks */
    const double *Wu = w->p->cases[c].Wu;
    for (size_t b = 0; b < sn; b += (size_t)nu)
        for (int j = 0; j < nu; j++)
            for (int i = 0; i < nu; i++)
                G[(b + (size_t)j) * sn + b + (size_t)i] += EILC_AT(Wu, nu, i, j);
    return EILC_OK;
}

eilc_status worker_lambda_min(worker *w, int c, double *Gc, double *ev, double *wmin,
                              double *lmin)
{
    const size_t sn = (size_t)w->N * (size_t)w->nu;
    const int nu = w->nu;
    memcpy(Gc, w->ilc.H, sizeof(double) * sn * sn);
    eilc_status st = eilc_sym_eigenvalues((int)sn, Gc, ev); /* of T'WT + Wu */
    if (st != EILC_OK)
        return st;
    /* T'WT is positive semidefinite, so lambda_min(T'WT + Wu) >= lambda_min(Wu): where dsyev
     * cannot resolve the smallest eigenvalue below its rounding (eps |G|, large when the weights
     * span many decades) that bound stands, and sigma_max stays the bound of Theorem 4 */
    const double *Wu = w->p->cases[c].Wu;
    const size_t snu = (size_t)nu;
    double *wsq = eilc_alloc(snu * snu + 4 * snu), *wev = wsq ? wsq + snu * snu : NULL;
    if (!wsq)
        return EILC_ERR_NOMEM;
    memcpy(wsq, Wu, sizeof(double) * snu * snu);
    *wmin = eilc_sym_eigenvalues_work(nu, wsq, wev, wev + snu, 3 * nu) == EILC_OK
                ? fmax(wev[0], 0.0)
                : 0.0;
    eilc_free(wsq);
    *lmin = fmax(ev[0], *wmin);
    return EILC_OK;
}

eilc_status eilc_experiment_analyze(const eilc_prepared *p, int c, eilc_analysis *out,
                                    eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    memset(out, 0, sizeof *out);
    const eilc_case *cs = &cfg->cases[c];
    const long N = cfg->N;
    const int nu = p->plant.sizes.nu, nz = p->plant.sizes.nz;
    const double *r = p->r;
    worker w; /* with the lifted matrices (H, Mt), whatever the case's solver */
    eilc_status st = worker_init(&w, p, true, true);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "out of memory for the lifted matrices of N = %ld", N);
    worker_select(&w, c);
    worker_silence(&w);
    const size_t sn = (size_t)N * (size_t)nu, sm = (size_t)N * (size_t)nz;
    double *e0 = eilc_alloc(sm), *ev = eilc_alloc(sn), *uinf = eilc_alloc(sn), *Tu = eilc_alloc(sm);
    if (!e0 || !ev || !uinf || !Tu) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
        goto done;
    }

    /* trial 0 (u = 0) without noise: the true error e_0 = r - z, and what the ILC sees */
    eilc_rng g, ge;
    worker_streams(cfg, 0, 0, &g, &ge);
    double sum0, sum_est;
    st = worker_trial(&w, &g, &ge, &sum0, &sum_est, err);
    if (st == EILC_OK && !(sum0 > 0.0))
        st = eilc_error_set(err, EILC_STATUS_NONFINITE,
                            "the true error is zero at every t >= 1, so rho is undefined");
    if (st == EILC_OK)
        st = worker_weights(&w, c, err);
    if (st != EILC_OK) {
        eilc_error_prefix(err, "case '%s', noise-free trial 0: ", cs->name);
        goto done;
    }
    for (size_t j = 0; j < (size_t)N * (size_t)nz; j++)
        e0[j] = r[j] - w.rec.z[j];
    out->rms_e0 = sqrt(sum0 / (double)(N - 1));

    /* the lifted system along the trial, G = T'WT + Wu and T'W e (from what the ILC sees) */
    eilc_ltv sys;
    worker_lifted(&w, &sys);
    double *G = w.ilc.H;
    st = worker_gram(&w, c, &sys, uinf, err);
    if (st != EILC_OK)
        goto done;
    double *Gc = eilc_alloc(sn * sn);
    if (!Gc) {
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
        goto done;
    }
    double wmin, lmin;
    st = worker_lambda_min(&w, c, Gc, ev, &wmin, &lmin);
    if (st != EILC_OK) {
        eilc_free(Gc);
        eilc_error_set(err, st, "case '%s': dsyev did not converge on H", cs->name);
        goto done;
    }
    out->lambda_min = lmin;
    out->sigma_max = cs->lambda > 0.0 ? cs->lambda / (lmin + cs->lambda) : 0.0;

    /* the fixed point of (9)/(27): (T'WT + Wu) u_inf = T'W e_0, e_inf = e_0 - T u_inf — when
     * T'WT + Wu is invertible (Wu positive definite, or T'WT of full rank) and well enough
     * conditioned for its solution to mean something (LAPACK dpocon) */
    int pivot;
    out->has_fixed_point = wmin > 0.0 || lmin > 1e-12 * (ev[sn - 1] > 0.0 ? ev[sn - 1] : 1.0);
    if (out->has_fixed_point) {
        memcpy(Gc, G, sizeof(double) * sn * sn);
        double anorm = eilc_dlansy_1norm('U', (int)sn, Gc, (int)sn, w.ilc.cwork), rcond = 0.0;
        bool factored = eilc_dpotrf('U', (int)sn, Gc, (int)sn, &pivot) == EILC_OK;
        if (factored && isfinite(anorm))
            eilc_dpocon('U', (int)sn, Gc, (int)sn, anorm, &rcond, w.ilc.cwork, w.ilc.iwork);
        out->condition = rcond > 0.0 ? 1.0 / rcond : INFINITY;
        if (factored && !(rcond >= EILC_RCOND_MIN)) {
            out->ill_conditioned = 1;
            out->has_fixed_point = 0;
        } else if (factored &&
                   eilc_dpotrs('U', (int)sn, 1, Gc, (int)sn, uinf, (int)sn) == EILC_OK) {
            eilc_ltv_simulate(&sys, uinf, Tu, w.work);
            double s = 0.0;
            for (size_t i = (size_t)nz; i < sm; i++) {
                double e = e0[i] - Tu[i];
                s += e * e;
            }
            out->rms_einf = sqrt(s / (double)(N - 1));
            out->rho_inf = 100.0 * sqrt(s) / sqrt(sum0);
        } else {
            out->has_fixed_point = 0;
        }
    }
    eilc_free(Gc);
done:
    eilc_free(e0);
    eilc_free(ev);
    eilc_free(uinf);
    eilc_free(Tu);
    worker_free(&w);
    return st;
}

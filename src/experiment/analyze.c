/* eilc analyze (experiment.h): what the theory predicts for a case before anything is run —
 * the convergence bound of Theorems 1, 3, 4 and the fixed point of (9)/(27) — from one noise-free
 * trial and the lifted matrices along it. */
#include "config/config_plant.h"
#include "experiment/experiment.h"

#include <cblas.h>
#include <math.h>
#include <stdlib.h>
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

/* The predicted asymptotic error e_inf = e_0 - T u_inf (tz: its T u_inf, N nz) and its RMS and
 * rho_inf over t = 1..N-1 (sum0: |e_0|^2 there). */
static void fixed_point_error(const eilc_ltv *sys, const double *uinf, const double *e0,
                              double sum0, double *tz, double *work, eilc_analysis *out)
{
    const size_t nz = (size_t)sys->nz, sm = (size_t)sys->N * nz;
    eilc_ltv_simulate(sys, uinf, tz, work);
    double s = 0.0;
    for (size_t i = nz; i < sm; i++) {
        double e = e0[i] - tz[i];
        s += e * e;
    }
    out->rms_einf = sqrt(s / (double)(sys->N - 1));
    out->rho_inf = 100.0 * sqrt(s) / sqrt(sum0);
}

/* u_next = case c's law applied to (u, e) along the trial just run, its bounds left out (the
 * law is then linear in u and e); T and W are the same for every call here (constant). */
static eilc_status law_apply(worker *w, int c, const eilc_ltv *sys, const double *u,
                             const double *e, eilc_error *err)
{
    eilc_law_settings law = w->p->cases[c].law;
    law.norm_optimal.bounds = (eilc_qp_bounds){0};
    const eilc_law_problem pr = {.sys = sys,
                                 .U = w->U,
                                 .e = e,
                                 .u = u,
                                 .Ts = w->p->cfg->Ts,
                                 .tag = c,
                                 .constant = true,
                                 .zhat = w->rec.zhat};
    return eilc_law_update(w->law_ws[law.type], &law, &pr, w->u_next, err);
}

/*
 * A law other than the bare norm-optimal update: the lifted iteration u_{k+1} = M u_k + b of
 * e_k = e_est - T u_k (the ILC's error of trial 0, moved by T), M x = law(x, -T x) column by
 * column, b = law(0, e_est). Without a Q filter an input that reaches no z(t), t >= 1 (a zero
 * column of T there: the last samples of a strictly proper or delayed plant) is left where it is
 * by pd and gradient, an eigenvalue 1 that moves no output: M is restricted to the n_r inputs
 * that reach z (with a Q filter, which moves every input, it is not). sigma_max =
 * sqrt(lambda_max(M'M)); when it is below 1 the fixed point (I - M) u_inf = b (LU, dgesv;
 * cond(I - M) <= (1 + sigma) / (1 - sigma), refused above 1 / EILC_RCOND_MIN) and e_inf = e_0 -
 * T u_inf. M, G: sn x sn scratch; ev: sn.
 */
static eilc_status analyze_law(worker *w, int c, const eilc_ltv *sys, const double *e0,
                               double sum0, double *M, double *G, double *ev, eilc_analysis *out,
                               eilc_error *err)
{
    const long N = w->N;
    const int nz = w->nz;
    const size_t sn = (size_t)N * (size_t)w->nu, sm = (size_t)N * (size_t)nz;
    const bool filtered = w->p->cases[c].law.q_filter.enabled;
    double *x = eilc_alloc(2 * sn + sm), *b = x ? x + sn : NULL, *tx = b ? b + sn : NULL;
    int *ipiv = malloc(sizeof(int) * sn);
    size_t *keep = malloc(sizeof(size_t) * sn);
    eilc_status st = x && ipiv && keep ? EILC_OK : EILC_ERR_NOMEM;
    if (st != EILC_OK) {
        free(ipiv);
        free(keep);
        eilc_free(x);
        return eilc_error_set(err, st, "out of memory (N = %ld)", N);
    }
    memset(x, 0, sizeof(double) * sn);
    /* b = law(0, e_est) */
    st = law_apply(w, c, sys, x, w->e_est, err);
    if (st == EILC_OK)
        memcpy(b, w->u_next, sizeof(double) * sn);
    size_t nr = 0; /* the inputs kept */
    for (size_t j = 0; st == EILC_OK && j < sn; j++) {
        x[j] = 1.0; /* column j of M: the law applied to (e_j, -T e_j) */
        eilc_ltv_simulate(sys, x, tx, w->work);
        bool reaches = filtered;
        for (size_t i = 0; i < sm; i++) {
            reaches = reaches || (i >= (size_t)nz && tx[i] != 0.0);
            tx[i] = -tx[i];
        }
        st = law_apply(w, c, sys, x, tx, err);
        if (st == EILC_OK)
            memcpy(M + j * sn, w->u_next, sizeof(double) * sn);
        x[j] = 0.0;
        if (reaches)
            keep[nr++] = j;
    }
    /* M and b restricted to the inputs kept, packed (ld nr) in place: kept indices ascend */
    for (size_t jj = 0; st == EILC_OK && jj < nr; jj++)
        for (size_t ii = 0; ii < nr; ii++)
            M[jj * nr + ii] = M[keep[jj] * sn + keep[ii]];
    for (size_t ii = 0; ii < nr; ii++)
        b[ii] = b[keep[ii]];
    if (st == EILC_OK && nr == 0)
        st = eilc_error_set(err, EILC_STATUS_NONFINITE, "no input reaches z at t >= 1");
    if (st == EILC_OK) { /* M'M, both triangles, and its eigenvalues */
        cblas_dsyrk(CblasColMajor, CblasUpper, CblasTrans, (int)nr, (int)nr, 1.0, M, (int)nr, 0.0,
                    G, (int)nr);
        for (size_t j = 0; j < nr; j++)
            for (size_t i = j + 1; i < nr; i++)
                G[j * nr + i] = G[i * nr + j];
        st = eilc_sym_eigenvalues((int)nr, G, ev);
        if (st != EILC_OK)
            eilc_error_set(err, st, "dsyev did not converge on M'M");
    }
    if (st == EILC_OK) {
        const double sigma = sqrt(fmax(ev[nr - 1], 0.0));
        out->sigma_max = sigma;
        out->lambda_min = NAN;
        out->reached = (long)nr;
        out->condition = sigma < 1.0 ? (1.0 + sigma) / (1.0 - sigma) : INFINITY;
        out->has_fixed_point = sigma < 1.0 && out->condition <= 1.0 / EILC_RCOND_MIN;
        out->ill_conditioned = sigma < 1.0 && !out->has_fixed_point;
    }
    if (st == EILC_OK && out->has_fixed_point) {
        for (size_t j = 0; j < nr; j++) { /* I - M */
            for (size_t i = 0; i < nr; i++)
                M[j * nr + i] = -M[j * nr + i];
            M[j * nr + j] += 1.0;
        }
        if (eilc_dgesv((int)nr, 1, M, (int)nr, ipiv, b, (int)nr) == EILC_OK) {
            memset(x, 0, sizeof(double) * sn); /* u_inf: the inputs left out stay 0 */
            for (size_t ii = 0; ii < nr; ii++)
                x[keep[ii]] = b[ii];
            fixed_point_error(sys, x, e0, sum0, tx, w->work, out);
        } else {
            out->has_fixed_point = 0;
        }
    }
    free(ipiv);
    free(keep);
    eilc_free(x);
    return st;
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
    eilc_status st = worker_init(&w, p, WORKER_GRAM | WORKER_LEARN);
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

    /* the lifted system along the trial */
    eilc_ltv sys;
    worker_lifted(&w, &sys);
    const eilc_law_settings *law = &p->cases[c].law;
    out->generic = law->type != EILC_LAW_NORM_OPTIMAL || law->q_filter.enabled;
    if (law->type == EILC_LAW_GRADIENT) { /* |T'WT|: gradient's step is beta < 2 / |T'WT| */
        st = worker_gram(&w, c, &sys, NULL, err);
        double *Gw = w.ilc.H;
        const double *Wu = p->cases[c].Wu;
        for (size_t b = 0; st == EILC_OK && b < sn; b += (size_t)nu) /* less Wu: T'WT */
            for (int j = 0; j < nu; j++)
                for (int i = 0; i < nu; i++)
                    Gw[(b + (size_t)j) * sn + b + (size_t)i] -= EILC_AT(Wu, nu, i, j);
        if (st == EILC_OK && (st = eilc_sym_eigenvalues((int)sn, Gw, ev)) != EILC_OK)
            eilc_error_set(err, st, "case '%s': dsyev did not converge on T'WT", cs->name);
        if (st != EILC_OK)
            goto done;
        out->twt_max = ev[sn - 1];
    }
    if (out->generic) {
        double *M = eilc_alloc(sn * sn);
        st = M ? analyze_law(&w, c, &sys, e0, sum0, M, w.ilc.H, ev, out, err)
               : eilc_error_set(err, EILC_ERR_NOMEM, "out of memory (N = %ld)", N);
        eilc_free(M);
        if (st != EILC_OK)
            eilc_error_prefix(err, "case '%s', the lifted iteration of law %s: ", cs->name,
                              eilc_law_name(law->type));
        goto bounds;
    }
    /* G = T'WT + Wu and T'W e (from what the ILC sees) */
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
            fixed_point_error(&sys, uinf, e0, sum0, Tu, w.work, out);
        } else {
            out->has_fixed_point = 0;
        }
    }
    eilc_free(Gc);
bounds:
    /* with bounds: the constrained update after the noise-free trial (u_1 from u_0 = 0) */
    out->constrained = cs->law == EILC_LAW_NORM_OPTIMAL && cs->has_constraints;
    if (st == EILC_OK && out->constrained) {
        memset(w.u, 0, sizeof(double) * sn);
        st = worker_update(&w, c, err);
        if (st != EILC_OK)
            eilc_error_prefix(err, "case '%s', the constrained update after the noise-free "
                                   "trial 0: ",
                              cs->name);
        out->qp = w.qp;
    }
done:
    eilc_free(e0);
    eilc_free(ev);
    eilc_free(uinf);
    eilc_free(Tu);
    worker_free(&w);
    return st;
}

eilc_status eilc_experiment_frequency_check(const eilc_config *cfg, eilc_error *err)
{
    const eilc_plant_config pc = eilc_config_plant(cfg);
    eilc_plant_sizes d;
    eilc_plant_ops_of(cfg->plant_type)
        ->sizes(&pc, eilc_plant_direct((eilc_estimator_type)cfg->estimator.type), &d);
    const bool linear = eilc_plant_class_of(cfg->plant_type)->offers & EILC_CAN_LINEAR;
    if (linear && d.nu == 1 && d.nz == 1)
        return EILC_OK;
    const char *at = eilc_config_origin(cfg, "plant.type");
    if (!linear)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s%sthe frequency view (--frequency) needs a linear time-invariant "
                              "plant, and plant.type %s is not one (its linearisation as plant.type "
                              "lti is: configs/joint_lti.yaml does that for the joint)",
                              at ? at : "", at ? ": " : "", eilc_plant_type_name(cfg->plant_type));
    return eilc_error_set(err, EILC_ERR_CONFIG,
                          "%s%sthe frequency view (--frequency) needs one input and one output, "
                          "but this plant has nu = %d and nz = %d",
                          at ? at : "", at ? ": " : "", d.nu, d.nz);
}

eilc_status eilc_experiment_frequency(const eilc_prepared *p, int M, eilc_frequency_case *cases,
                                      eilc_frequency_point *points,
                                      eilc_frequency_summary *summary, eilc_error *err)
{
    const eilc_config *cfg = p->cfg;
    eilc_status st = eilc_experiment_frequency_check(cfg, err);
    if (st != EILC_OK)
        return st;
    worker w; /* one noise-free trial: the model's lifted system and the covariance weights */
    st = worker_init(&w, p, 0u);
    if (st != EILC_OK)
        return eilc_error_set(err, st, "out of memory for a trial of N = %ld", cfg->N);
    worker_silence(&w);
    for (int c = 0; st == EILC_OK && c < cfg->ncases; c++) {
        const eilc_case *cs = &cfg->cases[c];
        worker_select(&w, c);
        eilc_rng g, ge;
        worker_streams(cfg, 0, 0, &g, &ge);
        double sum_true, sum_est;
        st = worker_trial(&w, &g, &ge, &sum_true, &sum_est, err);
        /* w: the error weight the update uses at the end of the trial, W(N-1) = U'U (We, or
         * the scaled Sigma_e^-1 at its stationary value for a long trial) */
        if (st == EILC_OK)
            st = worker_weights(&w, c, err);
        const double u = st == EILC_OK ? w.U[cfg->N - 1] : NAN, wt = u * u;
        if (st == EILC_OK && !(wt > 0.0 && isfinite(wt)))
            st = eilc_error_set(err, EILC_STATUS_NONFINITE,
                                "the error weight W(N-1) = %g is not a positive number", wt);
        if (st != EILC_OK) {
            eilc_error_prefix(err, "case '%s', the noise-free trial of the frequency view: ",
                              cs->name);
            break;
        }
        cases[c] = (eilc_frequency_case){.name = cs->name, .law = &p->cases[c].law, .w = wt};
    }
    eilc_ltv sys;
    if (st == EILC_OK) {
        worker_lifted(&w, &sys);
        st = eilc_frequency_view(&sys, cfg->Ts, cases, cfg->ncases, M, points, summary, err);
    }
    worker_free(&w);
    return st;
}

/**
 * @file worker.h
 * @brief Private to the experiment: the prepared experiment and one worker's workspace, shared
 *        by the run loop (experiment.c) and `eilc analyze` (analyze.c).
 *
 * A worker owns everything one (case, run) job needs — the plant's workspace, the trial
 * record, u_k and u_{k+1}, the weights and the solvers' workspaces — allocated once by
 * worker_init and reused for every job and iteration it runs (STYLE.md practice 4). The steps
 * of one ILC iteration are worker_trial (docs/definition.md §2), worker_weights ((20)/(22)) and
 * worker_update (§3, with the case's solver).
 */
#ifndef EILC_WORKER_H
#define EILC_WORKER_H

#include <stdbool.h>
#include <stddef.h>

#include "config/config.h"
#include "ilc/ilc.h"
#include "ilc/lifted.h"
#include "plants/plant.h"
#include "ilc/riccati.h"
#include "base/rng.h"

/** A case's weights as the update takes them, built once. */
typedef struct {
    double Wu[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX]; ///< nu x nu input weight
    double We[EILC_WEIGHT_DIM_MAX * EILC_WEIGHT_DIM_MAX]; ///< nz x nz error weight (identity)
    bool has_We;                                          ///< false: We = I
} worker_case;

/* What eilc_experiment_prepare made (experiment.h names it eilc_prepared). */
struct eilc_prepared {
    const eilc_config *cfg;
    eilc_plant plant;    ///< operations, setup and sizes of the plant
    double *r;           ///< the reference, N x nz (r(t)_i at t nz + i)
    worker_case *cases;  ///< per case
    bool lifted, riccati; ///< some case uses that solver
    /* the cases' own estimators (cases[].estimator): for such a case c a plant prepared from
     * case_cfg[c], cfg with that estimator (a shallow copy); case_plant[c].ops is NULL for a
     * case of the estimator section's plant */
    eilc_config *case_cfg; ///< ncases (NULL when no case has its own estimator)
    eilc_plant *case_plant; ///< ncases (NULL likewise)
};

/** The plant case c runs on: its own estimator's, or the estimator section's. */
static inline const eilc_plant *worker_case_plant(const struct eilc_prepared *p, int c)
{
    return p->case_plant && p->case_plant[c].ops ? &p->case_plant[c] : &p->plant;
}

/** The estimator case c runs with. */
static inline eilc_estimator_type worker_case_estimator(const eilc_config *cfg, int c)
{
    return cfg->cases[c].has_estimator ? cfg->cases[c].estimator_type : cfg->estimator_type;
}

/** cfg as case c's plant sees it (*out: a shallow copy of cfg with the case's estimator). */
void worker_case_config(const eilc_config *cfg, int c, eilc_config *out);

typedef struct {
    const struct eilc_prepared *p;
    long N;
    int nu, nz;
    void *plant;           ///< the plant's workspace (of the case selected: worker_select)
    eilc_trial_record rec; ///< the last trial (likewise)
    void *plant0;          ///< the estimator section's plant's workspace and record
    eilc_trial_record rec0;
    void **case_ws;             ///< per case with its own estimator (NULL otherwise)
    eilc_trial_record *case_rec; ///< likewise
    double *block;         ///< u, u_next (N nu), e_est, we (N nz), U (N nz^2), work
    double *u, *u_next, *e_est, *we, *U, *work;
    eilc_ilc_ws ilc;     ///< lifted cases
    eilc_riccati_ws ric; ///< Riccati cases
    int factored_case;   ///< a constant plant's lifted case whose H factor ilc holds, or -1
} worker;

/** Bytes of one worker for cfg with those solvers, the plant's workspace included. */
size_t worker_bytes(const eilc_config *cfg, bool lifted, bool riccati);

/** Run case c next: its plant's workspace and record become w->plant and w->rec. */
void worker_select(worker *w, int c);

/** Allocate for p (workspaces of the solvers asked for). EILC_ERR_NOMEM; worker_free is safe
 *  on a half-built worker. */
eilc_status worker_init(worker *w, const struct eilc_prepared *p, bool lifted, bool riccati);
void worker_free(worker *w);

/** The noise streams of trial k of run m: the plant's (seed, m, k) and the estimator's own. */
void worker_streams(const eilc_config *cfg, long m, long k, eilc_rng *g, eilc_rng *ge);

/** One trial with u_k (w->u): the record, the estimated error e_est = r - z_hat (14) the ILC
 *  sees, and the sums of the true error |r - z|^2 (15) and of |e_est|^2 over t = 1..N-1. A sum
 *  that overflows is EILC_STATUS_NONFINITE naming the sample. */
eilc_status worker_trial(worker *w, eilc_rng *g, eilc_rng *ge, double *sum_true,
                         double *sum_est, eilc_error *err);

/** After a trial or a replay in w->rec: e_est = r - z_hat (14) and the sums over t = 1..N-1 of
 *  |e_est|^2 and (truth: the record's z is known) of the true error |r - z|^2 (15), else 0. */
eilc_status worker_errors(worker *w, const double *r, bool truth, double *sum_true,
                          double *sum_est, eilc_error *err);

/** The update of one ILC iteration after the trial in w->rec and e_est: the weights, then
 *  u_{k+1} (w->u_next) with case c's solver — what `eilc run` and `eilc step` both do. */
eilc_status worker_learn(worker *w, int c, eilc_error *err);

/** The weight factors U(t) of (20)/(22) for case c after the trial just run. */
eilc_status worker_weights(worker *w, int c, eilc_error *err);

/** we = U e_est: the weighted estimated error. */
void worker_weigh_error(worker *w);

/** u_{k+1} (w->u_next) from u_k, e_est and the weights with case c's solver
 *  (docs/definition.md §3). */
eilc_status worker_update(worker *w, int c, eilc_error *err);

/** The lifted Hessian without lambda along the trial in w->rec, G = T'WT + Wu (case c's
 *  weights from worker_weights), both triangles, into w->ilc.H (a worker with the lifted
 *  workspace); rhs (N nu, may be NULL): T'W e_est. O(N^2 n) for T, O(N^3) for G (analyze.c). */
eilc_status worker_gram(worker *w, int c, const eilc_ltv *sys, double *rhs, eilc_error *err);

/** lambda_min(G) of worker_gram's G (dsyev on the copy Gc, N nu x N nu; ev its N nu eigenvalues,
 *  ascending), bounded below by wmin = lambda_min(Wu) where rounding hides it: the convergence
 *  bound of Theorem 4 is lambda / (lmin + lambda). EILC_STATUS_NOT_CONVERGED from dsyev. */
eilc_status worker_lambda_min(worker *w, int c, double *Gc, double *ev, double *wmin,
                              double *lmin);

#endif

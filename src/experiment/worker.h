/**
 * @file worker.h
 * @brief Private to the experiment: the prepared experiment and one worker's workspace, shared
 *        by the run loop (experiment.c), `eilc analyze` (analyze.c) and `eilc step` (offline).
 *
 * The prepared experiment holds one plant (its setup: parameters, noise factors, the model it
 * gives its estimators) and every estimator the cases run with — the estimator section's and
 * each case's own — prepared on that model, so that every case sees the same plant noise.
 * A worker owns everything one (case, run) job needs — one trial (the plant's workspace and the
 * loop's scratch), an instance and a trial record per estimator, u_k and u_{k+1}, the weights
 * and the learning laws' workspaces — allocated once by worker_init and reused for every job
 * and iteration it runs. The steps of one ILC iteration are worker_trial (docs/definition.md
 * §2), worker_weights ((20)/(22)) and worker_update (§3, by the case's learning law).
 */
#ifndef EILC_WORKER_H
#define EILC_WORKER_H

#include <stdbool.h>
#include <stddef.h>

#include "base/rng.h"
#include "config/config_plant.h"
#include "experiment/trial.h"
#include "ilc/ilc.h"
#include "ilc/law.h"
#include "ilc/lifted.h"
#include "plants/plant.h"

/** A case's weights, bounds and learning law as the update takes them, built once. */
typedef struct {
    double *block;  ///< owned: Wu, We, the bounds
    double *Wu;     ///< nu x nu input weight
    double *We;     ///< nz x nz error weight (identity weighting; with has_We)
    bool has_We;    ///< false: We = I
    /** the bounds as vectors (u_min, u_max, du_max: nu; z_min, z_max: nz; +-INFINITY where a
     *  side is open), pointed at by law.norm_optimal.bounds where given */
    double *u_min, *u_max, *du_max, *z_min, *z_max;
    eilc_law_settings law; ///< the case's law with its settings (Wu, bounds: the above)
} worker_case;

/* What eilc_experiment_prepare made (experiment.h names it eilc_prepared). */
struct eilc_prepared {
    const eilc_config *cfg;
    eilc_plant_config pc; ///< the plant's view of cfg
    eilc_plant plant;     ///< operations, setup and sizes of the plant
    double *r;            ///< the reference, N x nz (r(t)_i at t nz + i)
    worker_case *cases;   ///< per case
    /** per learning law: what its workspace is made for (cases[].law.type: the laws used) */
    eilc_law_dims law_dims[EILC_LAW_COUNT];
    bool law_used[EILC_LAW_COUNT];
    /* the estimators: [0] the estimator section's, then one per case with its own
     * (cases[].estimator); case_est[c] is case c's index */
    int nest;
    eilc_est_prepared *est;    ///< nest
    eilc_plant_dims *est_dims; ///< nest: the plant's dimensions with each
    int *case_est;             ///< ncases
};

/** The dimensions of case c's plant with its estimator. */
static inline const eilc_plant_dims *worker_case_dims(const struct eilc_prepared *p, int c)
{
    return &p->est_dims[c >= 0 ? p->case_est[c] : 0];
}

/** The estimator case c runs with. */
static inline eilc_estimator_type worker_case_estimator(const eilc_config *cfg, int c)
{
    return (eilc_estimator_type)eilc_config_estimator(cfg, c)->type;
}

typedef struct {
    const struct eilc_prepared *p;
    long N;
    int nu, nz;
    eilc_trial trial;          ///< the plant's workspace and the trial loop's scratch
    void **est_ws;             ///< an instance per estimator (p->nest)
    eilc_trial_record *recs;   ///< a record per estimator
    int sel;                   ///< the estimator of the case selected (worker_select)
    eilc_trial_record rec;     ///< recs[sel]: the last trial
    double *block;             ///< u, u_next (N nu), e_est, we (N nz), U (N nz^2), work
    double *u, *u_next, *e_est, *we, *U, *work;
    void *law_ws[EILC_LAW_COUNT]; ///< a workspace per law the cases use (with learn)
    eilc_qp_info qp;              ///< what the last update's constrained solve did
    eilc_ilc_ws ilc;              ///< the lifted matrices H, Mt of worker_gram (with gram)
} worker;

/** The learning laws' sizes and uses for cfg (the cases' laws, solvers and bounds), into
 *  dims[EILC_LAW_COUNT] and used[EILC_LAW_COUNT]. */
void worker_law_dims(const eilc_config *cfg, eilc_law_dims *dims, bool *used);

/** Bytes of one worker for cfg: the trial, every estimator's instance and record, the vectors,
 *  the lifted matrices of worker_gram (gram) and the learning laws' workspaces (learn). */
size_t worker_bytes(const eilc_config *cfg, bool gram, bool learn);

/** The cap of a worker's noise tape (worker_tape_doubles), in bytes. */
#define WORKER_TAPE_MAX_BYTES ((size_t)16 << 20)

/** The doubles of the noise tape (trial.h, eilc_trial.tape) a worker keeps for the cases of one
 *  run under cfg: the normals of its K + 1 trials, (K + 1) N (nv + nw); 0 with one case, or when
 *  they would take more than WORKER_TAPE_MAX_BYTES. */
size_t worker_tape_doubles(const eilc_config *cfg);

/** Run case c next: its estimator's instance and record become the worker's. */
void worker_select(worker *w, int c);

/** What a worker is allocated for (worker_init). */
enum {
    WORKER_GRAM = 1u << 0,        ///< the lifted matrices of worker_gram
    WORKER_LEARN = 1u << 1,       ///< the workspaces of the cases' learning laws (worker_update)
    WORKER_MEASUREMENTS = 1u << 2 ///< the trial record keeps y (eilc_trial_record.y)
};

/** Allocate for p what `what` (WORKER_*) names. EILC_ERR_NOMEM; worker_free is safe on a
 *  half-built worker. */
eilc_status worker_init(worker *w, const struct eilc_prepared *p, unsigned what);
void worker_free(worker *w);

/** Silence the plant's noise: the noise-free trial `eilc analyze` starts from. */
void worker_silence(worker *w);

/** The noise streams of trial k of run m: the plant's (seed, m, k) and the estimator's own. */
void worker_streams(const eilc_config *cfg, long m, long k, eilc_rng *g, eilc_rng *ge);

/** One trial with u_k (w->u): the record, the estimated error e_est = r - z_hat (14) the ILC
 *  sees, and the sums of the true error |r - z|^2 (15) and of |e_est|^2 over t = 1..N-1. A sum
 *  that overflows is EILC_STATUS_NONFINITE naming the sample. */
eilc_status worker_trial(worker *w, eilc_rng *g, eilc_rng *ge, double *sum_true,
                         double *sum_est, eilc_error *err);

/** The selected estimator over a log (trial.h, eilc_trial_replay) with reference r, the applied
 *  input w->u and the measurements y, into w->rec (nis: each sample's NIS, may be NULL). */
eilc_status worker_replay(worker *w, const double *r, const double *y, eilc_rng *ge,
                          double *nis, eilc_error *err);

/** After a trial or a replay in w->rec: e_est = r - z_hat (14) and the sums over t = 1..N-1 of
 *  |e_est|^2 and (truth: the record's z is known) of the true error |r - z|^2 (15), else 0. */
eilc_status worker_errors(worker *w, const double *r, bool truth, double *sum_true,
                          double *sum_est, eilc_error *err);

/** The lifted system of the last trial (w->rec) with the selected estimator: the plant's,
 *  valid until the next call. */
void worker_lifted(worker *w, eilc_ltv *sys);

/** The update of one ILC iteration after the trial in w->rec and e_est: the weights, then
 *  u_{k+1} (w->u_next) with case c's solver — what `eilc run` and `eilc step` both do. */
eilc_status worker_learn(worker *w, int c, eilc_error *err);

/** The weight factors U(t) of (20)/(22) for case c after the trial just run. */
eilc_status worker_weights(worker *w, int c, eilc_error *err);

/** we = U e_est: the weighted estimated error. */
void worker_weigh_error(worker *w);

/** u_{k+1} (w->u_next) from u_k, e_est and the weights by case c's learning law (§3: the
 *  norm-optimal update with the case's solver, constrained by its bounds; pd; gradient), its
 *  Q filter applied; w->qp says what a constrained solve did. */
eilc_status worker_update(worker *w, int c, eilc_error *err);

/** The lifted Hessian without lambda along the trial in w->rec, G = T'WT + Wu (case c's
 *  weights from worker_weights), both triangles, into w->ilc.H (a worker made with gram);
 *  rhs (N nu, may be NULL): T'W e_est. O(N^2 n) for T, O(N^3) for G (analyze.c). */
eilc_status worker_gram(worker *w, int c, const eilc_ltv *sys, double *rhs, eilc_error *err);

/** lambda_min(G) of worker_gram's G (dsyev on the copy Gc, N nu x N nu; ev its N nu eigenvalues,
 *  ascending), bounded below by wmin = lambda_min(Wu) where rounding hides it: the convergence
 *  bound of Theorem 4 is lambda / (lmin + lambda). EILC_STATUS_NOT_CONVERGED from dsyev. */
eilc_status worker_lambda_min(worker *w, int c, double *Gc, double *ev, double *wmin,
                              double *lmin);

#endif

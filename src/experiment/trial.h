/**
 * @file trial.h
 * @brief One trial, written once for every plant and estimator (docs/definition.md §2): the
 *        loop over the samples that draws the plant's noise, measures, runs the estimator's
 *        update, forms what the ILC sees, applies the controller and steps the plant, then the
 *        time update; at its end the particle filter's figures and the smoother's pass. The same
 *        loop runs on a log (replay), where the measurements are logged and the truth unknown.
 *
 * The plant comes through its operations (plant.h), the estimator through its own
 * (estimator.h): a trial binds one plant workspace with the scratch of its loop, and takes the
 * estimator instance it runs with at each call (a worker runs cases with different estimators
 * on one plant workspace).
 */
#ifndef EILC_TRIAL_H
#define EILC_TRIAL_H

#include <stdbool.h>
#include <stddef.h>

#include "base/rng.h"
#include "eilc/error.h"
#include "estimators/estimator.h"
#include "plants/plant.h"

/** An estimator instance as a trial runs it. */
typedef struct {
    const eilc_estimator_ops *ops;
    void *st;               ///< its instance
    unsigned flags;         ///< its registry flags (EILC_EST_*)
    eilc_smoother smoother; ///< its spec's smoother
} eilc_trial_estimator;

/** A plant's workspace with the loop's scratch: noise factors (copies, so that silence can
 *  zero them) and the per-sample vectors. Allocated once, reused for every trial. */
typedef struct {
    const eilc_plant_ops *plant;
    void *ws; ///< the plant's workspace
    eilc_plant_sizes s;
    bool direct;              ///< z is measured directly (no y, no update): eilc_plant_direct
    double *Lv, *Lw;          ///< this trial's noise factors (nv x nv, nw x nw)
    double *x, *xn;           ///< the simulated state and its successor (nx)
    double *y, *v, *w, *nrm;  ///< the measurement, the noises, the normals
    double *in;               ///< the known input (nin)
    double *block;
    /** On a log (eilc_trial_replay) only, set by its caller for one replay, else NULL: the
     *  plant input the machine applied, N x nin (the log's tau), which the estimator's update
     *  and time update then take instead of the controller's; in_model (N x nin, may be NULL)
     *  gets the controller's own, recomputed from the logged measurement as without a tau. */
    const double *in_log;
    double *in_model;
    /** On a log, set by its caller for one replay, else NULL: where the innovation of each
     *  sample's update goes, for an estimator that has one (eilc_estimator_ops.innovation):
     *  nu = y - y_hat(t|t-1) (N x ny), the diagonal of its covariance S (N x ny), and, when
     *  S_log is set, S's upper triangle row by row (N x ny (ny + 1) / 2: S_11, S_12, ..., S_22,
     *  ...). Left untouched without an innovation. */
    double *nu_log, *S_diag_log, *S_log;
    /** Set by its caller for one eilc_trial_run, else NULL: the trial's normals, N (nv + nw)
     *  doubles in the order they are drawn (per sample v's nv, then w's nw). With tape_play the
     *  trial takes them from the tape instead of its stream g (which it then leaves untouched);
     *  without, it draws them from g and writes them to the tape as well. The cases of one run
     *  share each iteration's noise (docs/definition.md §5), so a tape recorded by one case's
     *  trial k gives the next case's trial k the very same numbers without drawing them. */
    double *tape;
    bool tape_play;
} eilc_trial;

/** The doubles of a trial's tape (eilc_trial.tape) for N samples of a plant of sizes s. */
size_t eilc_trial_tape_size(const eilc_plant_sizes *s, long N);

/** Bytes of the trial's scratch and the plant's workspace for a plant of sizes s. */
size_t eilc_trial_bytes(const eilc_plant_sizes *s);

/** A trial of the prepared plant p: its workspace and the scratch (EILC_ERR_NOMEM).
 *  eilc_trial_free is safe on a half-built trial. */
eilc_status eilc_trial_init(eilc_trial *tr, const eilc_plant *p);
void eilc_trial_free(eilc_trial *tr);

/** Silence the plant's noise (the estimator keeps its Q and R): trials become the noise-free
 *  prediction `eilc analyze` starts from. */
void eilc_trial_silence(eilc_trial *tr);

/**
 * One trial with reference r (N nz) and ILC input u (N nu), the estimator e, the plant's noise
 * from g (the stream of (seed, run, iteration)), the estimator's own randomness from ge. Fills
 * rec (of the dimensions of the plant with e). A numerical fault (an unstable discretisation,
 * a non-finite state, a covariance not positive definite) is its status, with t and the cause
 * in err.
 */
eilc_status eilc_trial_run(eilc_trial *tr, const eilc_trial_estimator *e, const double *r,
                           const double *u, eilc_rng *g, eilc_rng *ge, eilc_trial_record *rec,
                           eilc_error *err);

/**
 * The trial's estimator over a log instead of a simulation: the applied ILC input u (N nu), the
 * measurements y (N nmeas, as rec->y holds them) and the reference r (N nz), in the order of
 * the trial loop, filling rec as the trial does (x and z: NaN). nis, when not NULL, gets the
 * normalised innovation squared of each sample (eilc_est_nis; NaN when the estimator has no
 * innovation). Faults as in eilc_trial_run.
 */
eilc_status eilc_trial_replay(eilc_trial *tr, const eilc_trial_estimator *e, const double *r,
                              const double *u, const double *y, eilc_rng *ge,
                              eilc_trial_record *rec, double *nis, eilc_error *err);

#endif

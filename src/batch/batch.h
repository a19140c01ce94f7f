/**
 * @file batch.h
 * @brief A batch: what `eilc run` does around the experiment — its output files, the checks
 *        before any work, the journal and --resume, the traces of run 0, the outputs written at
 *        the end (docs/batches.md, docs/usage.md "Output").
 *
 * The files of a batch are named after OUT.csv: OUT.effective.yaml (the configuration run, with
 * its config-hash), OUT.csv.partial (the journal, journal.h) and OUT.csv.lock (held while the
 * batch writes: atomic.h). OUT.csv is a plain CSV, its header and rows only; the effective file
 * ends with the size and SHA-256 of OUT.csv and says whether it is complete (which runs are
 * missing), so that the two are verifiably one pair. A batch is used in four steps: eilc_batch_open() checks
 * everything that can be checked before any work (output paths, the shard's range, memory),
 * takes the outputs' locks, allocates the results, keeps the complete runs of an earlier batch
 * (resume) and starts the journal; eilc_batch_run() computes the missing runs, each written to
 * the journal as it completes; eilc_batch_finish() writes OUT.csv and OUT.effective.yaml (which
 * says whether OUT.csv is complete), commits the traces if every run completed,
 * and removes the journal once its runs are in OUT.csv; eilc_batch_free() releases the locks.
 *
 * Errors are an eilc_status with a one-line message in the eilc_error (no program name; the
 * caller prints it). Nothing here prints: what the user should know on the way goes to the
 * settings' note callback.
 */
#ifndef EILC_BATCH_H
#define EILC_BATCH_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "base/atomic.h"
#include "config/config.h"
#include "eilc/error.h"
#include "experiment/experiment.h"
#include "experiment/results.h"
#include "base/sha256.h"
#include "base/sysmem.h"

/** The files of a batch, named after its results file. */
typedef struct {
    char *csv;       ///< OUT.csv (owned)
    char *effective; ///< OUT.effective.yaml: `.csv` replaced (or, without it, appended)
    char *journal;   ///< OUT.csv.partial: the journal of completed runs
} eilc_batch_paths;

/** The files named after csv. EILC_ERR_NOMEM "out of memory" (also for a NULL csv). */
eilc_status eilc_batch_paths_init(eilc_batch_paths *p, const char *csv, eilc_error *err);
void eilc_batch_paths_free(eilc_batch_paths *p);

/** An output path must name a file (not a folder, valid UTF-8: an effective file names it) that
 *  is a regular file if it exists (never a device, a FIFO, a socket or a dangling symbolic
 *  link: writing would replace it), in a folder that exists and is writable: else
 *  EILC_ERR_CONFIG "WHAT 'PATH': ...". */
eilc_status eilc_batch_check_output(const char *path, const char *what, eilc_error *err);

/** The files of one command: what it reads and what it writes, each with what it is for the
 *  messages ("the configuration", "reference.file", "output file", ...). */
typedef struct {
    const char *path;
    const char *what;
    bool locked; ///< an output whose lock the command takes: its lock file is an output too
} eilc_batch_file;

/**
 * No output may be an input or another output (by device and inode, or by the resolved path of
 * a file not there yet; symbolic links followed), and the lock file of a locked output
 * (eilc_output_lock_path, which taking the lock truncates and releasing it removes) is an
 * output like the others: else EILC_ERR_CONFIG "WHAT 'PATH' is WHAT 'PATH' ...: choose another
 * name". No input may be named as a temporary file of an output (eilc_atomic_is_temporary_of:
 * the writer removes those as a dead writer's): EILC_ERR_CONFIG. EILC_ERR_NOMEM.
 */
eilc_status eilc_batch_check_distinct(const eilc_batch_file *inputs, int ninputs,
                                      const eilc_batch_file *outputs, int noutputs,
                                      eilc_error *err);

/** Every output a possible one (eilc_batch_check_output; the UTF-8 rule only with utf8, for
 *  outputs an effective file names), none of them an input or another output
 *  (eilc_batch_check_distinct), in that order: the checks of a command's files before any
 *  work, for every command that writes files. */
eilc_status eilc_batch_check_files(const eilc_batch_file *inputs, int ninputs,
                                   const eilc_batch_file *outputs, int noutputs, bool utf8,
                                   eilc_error *err);

/** The most files a configuration reads (eilc_batch_config_inputs). */
#define EILC_BATCH_CONFIG_INPUTS EILC_CONFIG_INPUTS_MAX

/** The files a configuration makes a command read, into in[0..EILC_BATCH_CONFIG_INPUTS): the
 *  configuration file itself, reference.file, the plant type's own (a plugin's plant.library);
 *  returns how many. eilc_config_inputs as the batch's files, for every command's
 *  eilc_batch_check_files. */
int eilc_batch_config_inputs(const eilc_config *cfg, eilc_batch_file *in);

/**
 * Take the lock of each output (eilc_output_lock_take; another eilc writing one: refused, the
 * locks taken released), then remove the temporaries dead writers left beside each. locks[i]
 * belongs to outputs[i] (release each with eilc_output_lock_release). *unsupported: 0, or the
 * errno of a file system without locks (the outputs are then written without).
 */
eilc_status eilc_batch_lock_outputs(eilc_output_lock *locks, const eilc_batch_file *outputs,
                                    int n, int *unsupported, eilc_error *err);

/** The `# config-hash:` line of an effective file; 0 if the file or the line is missing. */
uint64_t eilc_batch_stated_hash(const char *effective_path);

/** The lines that end an effective file, after the configuration (and a shard's line), which
 *  describe its results CSV (docs/usage.md "Output"): its SHA-256 (64 lowercase hex digits),
 *  its size in bytes, and whether it holds every run of the batch or which are missing
 *  (`# complete: T runs` or `# incomplete: M of T runs missing: ...`, T the case-runs of the
 *  file: cases x its runs). */
#define EILC_EFFECTIVE_SHA256 "# csv-sha256: "
#define EILC_EFFECTIVE_BYTES "# csv-bytes: "
#define EILC_EFFECTIVE_COMPLETE "# complete: "
#define EILC_EFFECTIVE_INCOMPLETE "# incomplete: "
/** After the completeness line, one line per run left out after a numerical fault
 *  (--keep-going): eilc_batch_write_outputs_failed. */
#define EILC_EFFECTIVE_FAILED "# failed: "

/** What an effective file states about itself and its results CSV. */
typedef struct {
    uint64_t hash;                ///< its `# config-hash:` (0: none)
    bool has_digest;              ///< a well-formed csv-sha256 and csv-bytes line
    char sha256[EILC_SHA256_HEX]; ///< the CSV's digest it records
    long long bytes;              ///< the CSV's size it records
    int complete;                 ///< 1: `# complete:`, 0: `# incomplete:`, -1: neither
    char missing[512];            ///< the text after `# incomplete: ` (cut: " ..."), else ""
    long failed;                  ///< `# failed:` lines (runs left out after a fault)
} eilc_batch_stated;

/** Read what the effective file at path states (the first line of each kind); false (and
 *  *s zeroed, complete -1) when it cannot be read. */
bool eilc_batch_read_stated(const char *effective_path, eilc_batch_stated *s);

/** Is the file at csv the one the effective file (its statement s, read from `effective`)
 *  describes: the size and SHA-256 it records? EILC_OK; EILC_ERR_CONFIG "CSV is not the file
 *  EFFECTIVE describes (...): edited, cut short or replaced after its run" (or: the effective
 *  file records no digest); EILC_ERR_IO when csv cannot be read. */
eilc_status eilc_batch_check_pair(const char *csv, const char *effective,
                                  const eilc_batch_stated *s, eilc_error *err);

/** What a batch computes and how. */
typedef struct {
    long run_begin; ///< --runs A:B: A (else 0)
    long run_end;   ///< --runs A:B: B (0: cfg->runs); the batch holds runs run_begin .. run_end - 1
                    ///< of the cfg->runs of the experiment (--of TOTAL: cfg->runs = TOTAL)
    int jobs;       ///< parallel runs (the experiment's worker threads), >= 1
    bool resume;    ///< keep the complete runs of OUT.csv and of its journal (--resume)
    eilc_memory_budget budget; ///< what the memory check compares with (zeroed: no check)
    /** If set, told in one line (no newline) what the batch finds on the way: how many runs
     *  --resume keeps, a journal of an interrupted batch about to be replaced. */
    void (*note)(void *ctx, const char *text);
    void *note_ctx;
    /** --keep-going: a run that meets a numerical fault is left out (recorded: its case, run,
     *  iteration and message) and the others go on; else the first fault stops the batch. */
    bool keep_going;
    /** With keep_going, if set: told as each run is left out, its message (one or more lines,
     *  "case 'NAME', run m, iteration k, ..."), with note_ctx. */
    void (*failed)(void *ctx, const char *text);
} eilc_batch_settings;

/** Memory a batch needs, by who allocates it (bytes). The parts are summed although some are
 *  not held at the same time (reading back ends before the workers start): an upper bound.
 *  The address space it needs adds what is reserved but never filled: OpenBLAS's buffer for
 *  each thread that calls it and for each of its own threads, and each worker thread's stack
 *  and malloc arena. */
typedef struct {
    int jobs;          ///< workers that will run: the settings' jobs, at most one per (case, run)
    size_t per_worker; ///< one worker's workspace (eilc_experiment_worker_bytes)
    size_t workers;    ///< jobs x per_worker
    size_t shared;     ///< what the workers share: the prepared experiment
                       ///< (eilc_experiment_shared_bytes)
    size_t results;    ///< the results table (eilc_results_bytes)
    size_t resume;     ///< reading OUT.csv and the journal back (eilc_csv_read_bytes; 0 without
                       ///< resume)
    size_t journal;    ///< the open journal (eilc_journal_bytes)
    size_t files;      ///< the output streams and, with traces, the per-case trace files
    size_t total;      ///< the sum (saturated at SIZE_MAX): what the check compares
    size_t reserved;   ///< address space reserved besides: OpenBLAS buffers, thread stacks and
                       ///< arenas (sysmem.h)
    size_t address_space; ///< total + reserved (saturated)
} eilc_batch_memory;

/** The memory a batch of cfg with settings s needs (s->run_begin < cfg->runs). */
void eilc_batch_memory_need(const eilc_config *cfg, const eilc_batch_settings *s,
                            eilc_batch_memory *m);

/**
 * The checks before any work, in this order: the shard holds a run and ends at the batch's last
 * run at the latest (else EILC_ERR_USAGE); the
 * results file, its effective file, its journal and the trajectories file are possible
 * outputs (eilc_batch_check_output), none of them is another or an input (the configuration's
 * files, eilc_batch_config_inputs: eilc_batch_check_distinct); the memory needed fits the budget (when
 * known), and so does the address space. EILC_ERR_CONFIG with the message otherwise; a memory
 * refusal names the bytes needed, per worker and in all, the bytes available and the limit
 * that leaves them.
 */
eilc_status eilc_batch_check(const eilc_config *cfg, const eilc_batch_paths *p,
                             const eilc_batch_settings *s, eilc_error *err);

/** Run 0's traces of every case: each case into its own temporary file while the workers run
 *  (cases in any order, a case's iterations in order), joined in case order at the end. */
typedef struct {
    const eilc_config *cfg;
    FILE **files; ///< cfg->ncases temporary files, NULL when closed
} eilc_batch_traces;

/** One temporary file per case of cfg. EILC_ERR_IO / EILC_ERR_NOMEM. */
eilc_status eilc_batch_traces_open(eilc_batch_traces *t, const eilc_config *cfg, eilc_error *err);

/** The rows of case c's trial k (results.h's eilc_trace_write). EILC_ERR_IO on a write error.
 *  Different cases may be written from different threads at once, one case from one. */
eilc_status eilc_batch_traces_write(eilc_batch_traces *t, int c, long k, const eilc_trace *tr,
                                    eilc_error *err);

/** Append every case's rows to out, in case order. EILC_ERR_IO on a read or write error. */
eilc_status eilc_batch_traces_join(eilc_batch_traces *t, FILE *out, eilc_error *err);

/** Close and remove the temporary files (safe on a zeroed or closed struct). */
void eilc_batch_traces_close(eilc_batch_traces *t);

/** Bytes the traces of cfg take while the batch runs (the streams and the copy buffer). */
size_t eilc_batch_traces_bytes(const eilc_config *cfg);

/** The most failed runs (--keep-going) whose messages a batch keeps for its effective file;
 *  the others are named there without it (their message went to the failed callback). */
#define EILC_BATCH_FAILED_MESSAGES 100
/** The longest message kept of a failed run, in bytes (longer ones are cut). */
#define EILC_BATCH_FAILED_MESSAGE_MAX 1024

/** The runs a batch left out after a numerical fault (--keep-going): for each (case, run) of
 *  the results' range the iteration it failed at (-1: it did not fail), and the messages of the
 *  first EILC_BATCH_FAILED_MESSAGES. */
typedef struct {
    long *at;    ///< [eilc_results_run()]: the iteration, -1 (NULL: none failed, none kept)
    long count;  ///< runs failed
    struct {
        int c;
        long m;
        char *msg; ///< owned
    } kept[EILC_BATCH_FAILED_MESSAGES];
    int nkept;
} eilc_batch_failures;

/** Which outputs were written (renamed into place). */
typedef struct {
    bool csv, effective, trajectories;
} eilc_batch_written;

/**
 * Write cfg->csv_path (eilc_csv_write_results: the header and the completed runs' rows) and
 * effective_path (the effective configuration; for a shard, the line `# OUT.csv holds runs
 * A..B-1 of this configuration (--runs A:B)`, or `... of the T runs of this configuration
 * (--runs A:B --of T)` when the shard is not the last of the batch; then the CSV's digest, size
 * and completeness, EILC_EFFECTIVE_*), atomically as a pair: the CSV is written, read back for
 * its digest, the effective file written, both synced under temporary names before either is
 * renamed, the CSV last; then commit traj (if open) when complete, else discard it.
 * EILC_ERR_IO with the file named; *written (may be NULL) says what is in place.
 */
eilc_status eilc_batch_write_outputs(const eilc_config *cfg, const eilc_results *res,
                                     const char *effective_path, eilc_atomic_file *traj,
                                     bool complete, eilc_batch_written *written, eilc_error *err);

/** eilc_batch_write_outputs with the runs left out after a fault (may be NULL): the effective
 *  file names each after its completeness line, in case and run order, `# failed: case NAME run
 *  M iteration K: MESSAGE` (NAME as the CSV writes it, the message's lines joined by "; ", what
 *  a comment cannot carry shown as '?'; "(message not kept)" past EILC_BATCH_FAILED_MESSAGES). */
eilc_status eilc_batch_write_outputs_failed(const eilc_config *cfg, const eilc_results *res,
                                            const eilc_batch_failures *failed,
                                            const char *effective_path, eilc_atomic_file *traj,
                                            bool complete, eilc_batch_written *written,
                                            eilc_error *err);

/** A batch (opaque): made by eilc_batch_open. */
typedef struct eilc_batch eilc_batch;

/**
 * Open a batch of the prepared experiment (its configuration's output.csv and trajectories are
 * the files; prep must outlive the batch): the paths, eilc_batch_check(), the locks of OUT.csv
 * and of the trajectories file (another eilc writing them: EILC_ERR_CONFIG, see
 * eilc_output_lock_take; then the temporaries dead writers left are removed), the results table
 * for runs s->run_begin .. run_end - 1, then with s->resume the complete runs of the journal and
 * of OUT.csv if they belong to this configuration (else EILC_ERR_CONFIG "cannot resume: ...":
 * OUT.effective.yaml must state this configuration's config-hash, and OUT.csv must be the file
 * it describes, its size and SHA-256 — or, when it is not (a pair whose commit failed half way,
 * or a CSV changed since), every row of OUT.csv must be one the journal holds, bit for bit, so
 * that nothing is taken from it; EILC_ERR_NOMEM or EILC_ERR_IO "cannot resume: ..." when
 * reading them fails),
 * the trajectories file and the temporary trace files (when output.trajectories is set), and a
 * new journal holding the runs already complete. On failure *out is NULL and nothing was
 * written.
 */
eilc_status eilc_batch_open(eilc_batch **out, const eilc_prepared *prep,
                            const eilc_batch_settings *s, eilc_error *err);

/** How a batch runs (zero-initialised: no interruption, no progress). The BLAS threads are the
 *  configuration's (montecarlo.blas_threads). */
typedef struct {
    volatile sig_atomic_t *stop; ///< if set and non-zero, stop after the current trials
    /** After each completed run, with the results lock held: runs and trials done in this
     *  call, runs to do (eilc_experiment_opts.progress). */
    void (*progress)(void *ctx, long runs_done, long runs_todo, long trials_done);
    void *ctx; ///< passed to progress
} eilc_batch_run_opts;

/**
 * Compute the runs the batch does not hold yet (eilc_experiment_run with s->jobs workers), each
 * appended to the journal as it completes; run 0's traces go to the temporary files and, when
 * every run completed, are joined into the trajectories file. Returns the experiment's status
 * (EILC_STATUS_INTERRUPTED after opts->stop; a numerical status with its message — with
 * s->keep_going after every other run was done, the runs that failed recorded and told to
 * s->failed; EILC_ERR_IO for the journal or the traces); the runs completed before are kept.
 */
eilc_status eilc_batch_run(eilc_batch *b, const eilc_batch_run_opts *opts, eilc_error *err);

/**
 * Write the outputs (eilc_batch_write_outputs; the trajectories committed only when complete,
 * i.e. eilc_batch_run returned EILC_OK) and close the journal; remove it once its runs are safely
 * in OUT.csv. On a write error the journal stays (eilc_batch_summary.journal_kept).
 */
eilc_status eilc_batch_finish(eilc_batch *b, bool complete, eilc_error *err);

/** What a batch did. */
typedef struct {
    long total;        ///< (case, run) pairs of the batch
    long missing;      ///< not done (after an interruption or a fault)
    long failed;       ///< left out after a numerical fault (--keep-going); among the missing
    long computed;     ///< done by eilc_batch_run (not kept from an earlier batch)
    long trials;       ///< trials that took: computed x (K + 1)
    bool journal_kept; ///< the journal is still on disk (the outputs could not be written)
    eilc_batch_written written; ///< the outputs eilc_batch_finish put in place
} eilc_batch_summary;

eilc_batch_summary eilc_batch_summarize(const eilc_batch *b);

/** The results table (valid until eilc_batch_free). */
const eilc_results *eilc_batch_results(const eilc_batch *b);

/** The batch's files. */
const eilc_batch_paths *eilc_batch_files(const eilc_batch *b);

/** Release the batch: a journal still open is closed (and stays), unwritten traces are
 *  discarded, the locks released. Safe on NULL. */
void eilc_batch_free(eilc_batch *b);

#endif

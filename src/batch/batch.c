/* A batch around the experiment: its files, the checks before any work, resume, the journal, the
 * traces and the outputs (batch.h). */
#include "batch/batch.h"
#include "batch/keydiff.h"

#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/csv.h"
#include "base/input.h"
#include "batch/journal.h"
#include "base/utf8.h"
#include "schema/cfg_rows.h"

/* ---- the files ------------------------------------------------------------------------------ */

/* OUT.csv -> OUT<suffix>, e.g. OUT.effective.yaml */
static char *sibling_path(const char *csv, const char *suffix)
{
    size_t n = strlen(csv);
    size_t base = n >= 4 && strcmp(csv + n - 4, ".csv") == 0 ? n - 4 : n;
    char *p = malloc(base + strlen(suffix) + 1);
    if (p) {
        memcpy(p, csv, base);
        strcpy(p + base, suffix);
    }
    return p;
}

eilc_status eilc_batch_paths_init(eilc_batch_paths *p, const char *csv, eilc_error *err)
{
    memset(p, 0, sizeof *p);
    if (csv) {
        p->csv = strdup(csv);
        p->effective = sibling_path(csv, ".effective.yaml");
        p->journal = sibling_path(csv, ".csv.partial");
    }
    if (!p->csv || !p->effective || !p->journal) {
        eilc_batch_paths_free(p);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    }
    return EILC_OK;
}

void eilc_batch_paths_free(eilc_batch_paths *p)
{
    free(p->csv);
    free(p->effective);
    free(p->journal);
    memset(p, 0, sizeof *p);
}

/* What a file that is not a regular file is, for a message. */
static const char *kind_of(mode_t m)
{
    return S_ISCHR(m)    ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISFIFO(m) ? "a FIFO"
           : S_ISSOCK(m) ? "a socket"
                         : "not a regular file";
}

/* eilc_batch_check_output; utf8: the path must be valid UTF-8 (an effective file names it). */
static eilc_status check_output(const char *path, const char *what, bool utf8, eilc_error *err)
{
    size_t len = strlen(path);
    struct stat st, lst;
    const bool exists = stat(path, &st) == 0;
    if (len == 0 || path[len - 1] == '/' || (exists && S_ISDIR(st.st_mode)))
        return eilc_error_set(err, EILC_ERR_CONFIG, "%s '%s': expected a file name, not a folder",
                              what, path);
    if (utf8 && !eilc_utf8_valid(path))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s '%s': the path is not valid UTF-8 (the effective YAML file "
                              "could not name it)",
                              what, path);
    /* the atomic write renames a new file over the name: over a device, a FIFO or a socket it
     * would replace that (as root, /dev/null itself) */
    if (exists && !S_ISREG(st.st_mode))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s '%s' exists and is %s, not a regular file: writing the results "
                              "would replace it; give the name of a file",
                              what, path, kind_of(st.st_mode));
    if (!exists && lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode))
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s '%s' is a symbolic link to a file that does not exist: remove "
                              "the link or give another name",
                              what, path);
    /* the file goes next to its target: that folder must take it */
    char *dir = eilc_atomic_target(path);
    if (!dir)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    char *slash = strrchr(dir, '/');
    const char *d = ".";
    if (slash) {
        *slash = '\0';
        d = slash == dir ? "/" : dir;
    }
    const char *problem = NULL;
    if (stat(d, &st) != 0)
        problem = errno == ENOENT ? "does not exist (create it first)" : strerror(errno);
    else if (!S_ISDIR(st.st_mode))
        problem = "is not a folder";
    else if (access(d, W_OK | X_OK) != 0)
        problem = "is not writable";
    eilc_status code = EILC_OK;
    if (problem)
        code = eilc_error_set(err, EILC_ERR_CONFIG, "%s '%s': folder '%s' %s", what, path, d,
                              problem);
    free(dir);
    return code;
}

eilc_status eilc_batch_check_output(const char *path, const char *what, eilc_error *err)
{
    return check_output(path, what, true, err);
}

eilc_status eilc_batch_check_distinct(const eilc_batch_file *inputs, int ninputs,
                                      const eilc_batch_file *outputs, int noutputs,
                                      eilc_error *err)
{
    /* the files compared: the inputs, the outputs, then the lock files of the locked outputs */
    int nlocks = 0;
    for (int o = 0; o < noutputs; o++)
        nlocks += outputs[o].locked;
    const int n = ninputs + noutputs + nlocks;
    eilc_file_id *ids = calloc((size_t)(n > 0 ? n : 1), sizeof *ids);
    eilc_batch_file *files = calloc((size_t)(n > 0 ? n : 1), sizeof *files);
    char **lock_paths = calloc((size_t)(nlocks > 0 ? nlocks : 1), sizeof *lock_paths);
    const eilc_batch_file **owner = calloc((size_t)(nlocks > 0 ? nlocks : 1), sizeof *owner);
    eilc_status st = ids && files && lock_paths && owner
                         ? EILC_OK
                         : eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    for (int i = 0, l = 0; i < ninputs + noutputs && st == EILC_OK; i++) {
        files[i] = i < ninputs ? inputs[i] : outputs[i - ninputs];
        if (i < ninputs || !files[i].locked)
            continue;
        owner[l] = &outputs[i - ninputs];
        if (!(lock_paths[l] = eilc_output_lock_path(files[i].path)))
            st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
        else
            files[ninputs + noutputs + l] = (eilc_batch_file){lock_paths[l], "the lock file", false};
        l++;
    }
    for (int i = 0; i < n && st == EILC_OK; i++)
        if (eilc_file_id_of(&ids[i], files[i].path) != EILC_OK)
            st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    /* an input named as a temporary of an output: the writer removes those as a dead
     * writer's (eilc_atomic_remove_stale) */
    for (int o = 0; o < noutputs && st == EILC_OK; o++)
        for (int j = 0; j < ninputs && st == EILC_OK; j++)
            if (eilc_atomic_is_temporary_of(inputs[j].path, outputs[o].path))
                st = eilc_error_set(err, EILC_ERR_CONFIG,
                                    "%s '%s' is named as a temporary file of %s '%s', which eilc "
                                    "removes as one a killed writer left: rename it, or choose "
                                    "another name",
                                    inputs[j].what, inputs[j].path, outputs[o].what,
                                    outputs[o].path);
    /* each output against every input, then against the outputs before it */
    for (int o = ninputs; o < n && st == EILC_OK; o++)
        for (int j = 0; j < o && st == EILC_OK; j++) {
            if (!eilc_file_id_same(&ids[o], &ids[j]))
                continue;
            const eilc_batch_file *a = &files[o], *b = &files[j];
            char what_a[512], what_b[512];
            snprintf(what_a, sizeof what_a, "%s", a->what);
            snprintf(what_b, sizeof what_b, "%s", b->what);
            if (o >= ninputs + noutputs)
                snprintf(what_a, sizeof what_a, "the lock file of %s '%s',",
                         owner[o - ninputs - noutputs]->what, owner[o - ninputs - noutputs]->path);
            if (j >= ninputs + noutputs)
                snprintf(what_b, sizeof what_b, "the lock file of %s '%s',",
                         owner[j - ninputs - noutputs]->what, owner[j - ninputs - noutputs]->path);
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "%s '%s' is the same file as %s '%s'%s; choose another name",
                                what_a, a->path, what_b, b->path,
                                j < ninputs ? ", which this run reads: it would be replaced" : "");
        }
    for (int i = 0; ids && i < n; i++)
        eilc_file_id_free(&ids[i]);
    for (int l = 0; lock_paths && l < nlocks; l++)
        free(lock_paths[l]);
    free(ids);
    free(files);
    free(lock_paths);
    free(owner);
    return st;
}

eilc_status eilc_batch_check_files(const eilc_batch_file *inputs, int ninputs,
                                   const eilc_batch_file *outputs, int noutputs, bool utf8,
                                   eilc_error *err)
{
    for (int i = 0; i < noutputs; i++) {
        eilc_status st = check_output(outputs[i].path, outputs[i].what, utf8, err);
        if (st != EILC_OK)
            return st;
    }
    return eilc_batch_check_distinct(inputs, ninputs, outputs, noutputs, err);
}

int eilc_batch_config_inputs(const eilc_config *cfg, eilc_batch_file *in)
{
    eilc_input_file f[EILC_CONFIG_INPUTS_MAX];
    const int n = eilc_config_inputs(cfg, f, EILC_CONFIG_INPUTS_MAX);
    for (int i = 0; i < n; i++)
        in[i] = (eilc_batch_file){f[i].path, f[i].what, false};
    return n;
}

eilc_status eilc_batch_lock_outputs(eilc_output_lock *locks, const eilc_batch_file *outputs,
                                    int n, int *unsupported, eilc_error *err)
{
    *unsupported = 0;
    for (int i = 0; i < n; i++) {
        eilc_status st = eilc_output_lock_take(&locks[i], outputs[i].path, outputs[i].what, err);
        if (st != EILC_OK) {
            while (i-- > 0)
                eilc_output_lock_release(&locks[i]);
            return st;
        }
        if (locks[i].unsupported)
            *unsupported = locks[i].unsupported;
    }
    /* no live writer holds a lock with us: what is left under a temporary name is a dead one's */
    for (int i = 0; i < n; i++)
        eilc_atomic_remove_stale(outputs[i].path);
    return EILC_OK;
}

uint64_t eilc_batch_stated_hash(const char *effective_path)
{
    FILE *f;
    const char *kind;
    long long size;
    if (eilc_input_open(effective_path, EILC_INPUT_ANY_SIZE, &f, &kind, &size) != EILC_INPUT_OK)
        return 0;
    char line[256];
    uint64_t h = 0;
    for (int i = 0; i < 8 && fgets(line, sizeof line, f); i++)
        if (sscanf(line, "# config-hash: %" SCNx64, &h) == 1)
            break;
    fclose(f);
    return h;
}

/* A number after a line's prefix, the whole rest of the line. */
static bool parse_count(const char *s, long long *v)
{
    char *end;
    errno = 0;
    const long long n = strtoll(s, &end, 10);
    if (errno || end == s || *end || n < 0)
        return false;
    *v = n;
    return true;
}

/* 64 lowercase hex digits, the whole rest of the line */
static bool parse_sha256(const char *s, char hex[EILC_SHA256_HEX])
{
    size_t n = 0;
    while (n < 64 && ((s[n] >= '0' && s[n] <= '9') || (s[n] >= 'a' && s[n] <= 'f')))
        n++;
    if (n != 64 || s[64] != '\0')
        return false;
    memcpy(hex, s, 65);
    return true;
}

bool eilc_batch_read_stated(const char *effective_path, eilc_batch_stated *s)
{
    memset(s, 0, sizeof *s);
    s->complete = -1;
    FILE *f;
    const char *kind;
    long long size;
    if (eilc_input_open(effective_path, EILC_INPUT_ANY_SIZE, &f, &kind, &size) != EILC_INPUT_OK)
        return false;
    static const size_t nsha = sizeof EILC_EFFECTIVE_SHA256 - 1,
                        nbytes = sizeof EILC_EFFECTIVE_BYTES - 1,
                        ncomplete = sizeof EILC_EFFECTIVE_COMPLETE - 1,
                        nincomplete = sizeof EILC_EFFECTIVE_INCOMPLETE - 1;
    char line[256];
    eilc_input_line_info li;
    bool sha = false, bytes = false;
    while (eilc_input_line(f, line, sizeof line, &li)) {
        /* the statements are whole lines of eilc's own; a longer line is YAML */
        if (!li.ended || li.nul || line[0] != '#')
            continue;
        if (s->hash == 0 && li.len < (long long)sizeof line)
            sscanf(line, "# config-hash: %" SCNx64, &s->hash);
        if (!sha && li.len < (long long)sizeof line && !strncmp(line, EILC_EFFECTIVE_SHA256, nsha))
            sha = parse_sha256(line + nsha, s->sha256);
        else if (!bytes && li.len < (long long)sizeof line &&
                 !strncmp(line, EILC_EFFECTIVE_BYTES, nbytes))
            bytes = parse_count(line + nbytes, &s->bytes);
        else if (s->complete < 0 && !strncmp(line, EILC_EFFECTIVE_COMPLETE, ncomplete))
            s->complete = 1;
        else if (s->complete < 0 && !strncmp(line, EILC_EFFECTIVE_INCOMPLETE, nincomplete)) {
            s->complete = 0;
            snprintf(s->missing, sizeof s->missing, "%s%s", line + nincomplete,
                     li.len >= (long long)sizeof line ? " ..." : "");
        } else if (!strncmp(line, EILC_EFFECTIVE_FAILED, sizeof EILC_EFFECTIVE_FAILED - 1))
            s->failed++;
    }
    fclose(f);
    s->has_digest = sha && bytes;
    return true;
}

eilc_status eilc_batch_check_pair(const char *csv, const char *effective,
                                  const eilc_batch_stated *s, eilc_error *err)
{
    if (!s->has_digest)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s records no digest of %s (written by an older eilc, or edited), "
                              "so %s cannot be shown to be its run's file",
                              effective, csv, csv);
    char hex[EILC_SHA256_HEX];
    long long bytes;
    const int e = eilc_sha256_file(csv, hex, &bytes);
    if (e)
        return eilc_error_set(err, e == EINVAL ? EILC_ERR_CONFIG : EILC_ERR_IO,
                              "cannot read %s: %s", csv,
                              e == EINVAL ? "not a regular file" : strerror(e));
    if (bytes != s->bytes || strcmp(hex, s->sha256) != 0)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s is not the file %s describes (%lld bytes, sha256 %.16s...; it "
                              "records %lld bytes, sha256 %.16s...): edited, cut short or "
                              "replaced after its run",
                              csv, effective, bytes, hex, s->bytes, s->sha256);
    return EILC_OK;
}

/* ---- the checks before any work --------------------------------------------------------------- */

static size_t add_sat(size_t a, size_t b)
{
    return a > SIZE_MAX - b ? SIZE_MAX : a + b;
}

/* the workers' range of runs: run_begin .. run_end - 1 */
static long run_end_of(const eilc_config *cfg, const eilc_batch_settings *s)
{
    return s->run_end > 0 ? s->run_end : cfg->runs;
}

static size_t mul_sat(size_t a, size_t b)
{
    return b != 0 && a > SIZE_MAX / b ? SIZE_MAX : a * b;
}

void eilc_batch_memory_need(const eilc_config *cfg, const eilc_batch_settings *s,
                            eilc_batch_memory *m)
{
    memset(m, 0, sizeof *m);
    const long runs = run_end_of(cfg, s) - s->run_begin;
    const long pairs = (long)cfg->ncases * runs;
    m->jobs = s->jobs > pairs ? (int)pairs : s->jobs;
    if (m->jobs < 1)
        m->jobs = 1;
    m->per_worker = eilc_experiment_worker_bytes(cfg);
    m->workers = mul_sat(m->per_worker, (size_t)m->jobs);
    m->shared = eilc_experiment_shared_bytes(cfg);
    m->results = eilc_results_bytes(cfg, runs);
    m->resume = s->resume ? eilc_csv_read_bytes(cfg, runs) : 0;
    m->journal = eilc_journal_bytes(cfg, runs);
    m->files = 2 * (size_t)BUFSIZ; /* OUT.csv and OUT.effective.yaml, written at the end */
    if (cfg->trajectories_path)
        m->files += eilc_batch_traces_bytes(cfg);
    const size_t parts[] = {m->workers, m->shared, m->results, m->resume, m->journal, m->files};
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++)
        m->total = add_sat(m->total, parts[i]);
    /* reserved, never filled: every thread that calls OpenBLAS has its buffer (one worker runs in
     * the calling thread), each further BLAS thread its own and a stack, and each worker thread
     * a stack and a malloc arena */
    const size_t stack = eilc_sysmem_thread_stack();
    const size_t blas_threads = cfg->blas_threads > 1 ? (size_t)cfg->blas_threads - 1 : 0;
    m->reserved = mul_sat(EILC_OPENBLAS_BUFFER_BYTES, (size_t)m->jobs);
    m->reserved = add_sat(m->reserved, mul_sat(EILC_OPENBLAS_BUFFER_BYTES + stack, blas_threads));
    if (m->jobs > 1)
        m->reserved =
            add_sat(m->reserved, mul_sat(stack + EILC_MALLOC_ARENA_BYTES, (size_t)m->jobs));
    m->address_space = add_sat(m->total, m->reserved);
}

/* The estimator (the section's, or a case's own: *c its index, -1 for the section's) whose
 * instance takes the most memory, and those bytes. */
static size_t largest_estimator(const eilc_config *cfg, int *c)
{
    const eilc_filter_spec *f = &cfg->filter;
    size_t most = eilc_estimator_spec_bytes(&cfg->estimator, f->nx, f->nw, f->ny, f->nx, cfg->N);
    *c = -1;
    for (int i = 0; i < cfg->ncases; i++) {
        if (!cfg->cases[i].has_estimator)
            continue;
        const size_t b = eilc_estimator_spec_bytes(&cfg->cases[i].estimator, f->nx, f->nw, f->ny,
                                                   f->nx, cfg->N);
        if (b > most) {
            most = b;
            *c = i;
        }
    }
    return most;
}

/* Does an estimator whose memory grows with one of its keys (the particle filter's particles)
 * take most of the memory a run needs, in every worker and the check's workspace? Its spec in
 * *spec, its key's path as a message starts (the key when it has the default) in key/at. */
static bool estimator_dominates(const eilc_config *cfg, const eilc_batch_memory *m,
                                const eilc_estimator_info **info, char *key, size_t cap,
                                const char **at)
{
    int c;
    const double bytes = (double)largest_estimator(cfg, &c) * (double)(m->jobs + 1);
    const eilc_estimator_spec *spec = eilc_config_estimator(cfg, c);
    *info = eilc_estimator_get((eilc_estimator_type)spec->type);
    if (!*info || !(*info)->ops->memory_key || !(bytes > 0.5 * (double)m->total))
        return false;
    if (c < 0)
        snprintf(key, cap, "estimator.%s", (*info)->ops->memory_key);
    else
        snprintf(key, cap, "cases[%d].estimator.%s", c, (*info)->ops->memory_key);
    *at = eilc_config_origin(cfg, key);
    if (!*at)
        *at = key;
    return true;
}

eilc_status eilc_batch_check(const eilc_config *cfg, const eilc_batch_paths *p,
                             const eilc_batch_settings *s, eilc_error *err)
{
    if (s->run_begin >= run_end_of(cfg, s))
        return eilc_error_set(err, EILC_ERR_USAGE,
                              "--runs %ld:...: the shard starts at or after montecarlo.runs = %ld, "
                              "so it holds no run",
                              s->run_begin, run_end_of(cfg, s));
    if (s->run_end > cfg->runs)
        return eilc_error_set(err, EILC_ERR_USAGE,
                              "--runs %ld:%ld: the shard ends after the batch's last run "
                              "(montecarlo.runs = %ld)",
                              s->run_begin, s->run_end, cfg->runs);
    const char *traj = cfg->trajectories_path;
    const eilc_batch_file outputs[] = {{p->csv, "the results file", true},
                                       {p->effective, "the results' effective file", false},
                                       {p->journal, "the results' journal", false},
                                       {traj, "output.trajectories", true}};
    const char *const what[] = {"output file", "effective file", "journal", "trajectories file"};
    const int noutputs = traj ? 4 : 3;
    for (int i = 0; i < noutputs; i++) {
        eilc_status st = eilc_batch_check_output(outputs[i].path, what[i], err);
        if (st != EILC_OK)
            return st;
    }
    eilc_batch_file inputs[EILC_BATCH_CONFIG_INPUTS];
    const int ninputs = eilc_batch_config_inputs(cfg, inputs);
    eilc_status st = eilc_batch_check_distinct(inputs, ninputs, outputs, noutputs, err);
    if (st != EILC_OK)
        return st;

    eilc_batch_memory m;
    eilc_batch_memory_need(cfg, s, &m);
    const eilc_memory_budget *b = &s->budget;
    char ekey[64];
    const eilc_estimator_info *einfo;
    const char *eat;
    if (b->memory > 0 && m.total > b->memory &&
        estimator_dominates(cfg, &m, &einfo, ekey, sizeof ekey, &eat))
        return eilc_error_set(
            err, EILC_ERR_CONFIG,
            "%s: %s with %d parallel runs needs %zu bytes of working memory (%zu per run, most of "
            "it the %s), but only %zu bytes are available (%s); use fewer %s or fewer --jobs",
            eat, einfo->ops->memory_what, m.jobs, m.total, m.per_worker, einfo->ops->memory_key,
            b->memory, b->memory_from, einfo->ops->memory_key);
    if (b->memory > 0 && m.total > b->memory)
        return eilc_error_set(
            err, EILC_ERR_CONFIG,
            "sampling.N = %ld with %d parallel runs needs %zu bytes of working memory (%zu per "
            "run: the lifted matrices are N x N per run; %zu for the results table, the journal "
            "and the files), but only %zu bytes are available (%s); use a shorter trial, fewer "
            "--jobs, or 'solver: riccati' (O(N) memory)",
            cfg->N, m.jobs, m.total, m.per_worker, m.total - m.workers, b->memory,
            b->memory_from);
    if (b->address_space > 0 && m.address_space > b->address_space)
        return eilc_error_set(
            err, EILC_ERR_CONFIG,
            "sampling.N = %ld with %d parallel runs and %ld BLAS threads needs %zu bytes of "
            "address space (%zu of working memory, %zu per run; %zu reserved: OpenBLAS's buffer "
            "of %zu bytes for every thread that calls it, each thread's stack and malloc "
            "arena), but %s leaves %zu; raise the limit, or use fewer --jobs or a shorter trial",
            cfg->N, m.jobs, cfg->blas_threads, m.address_space, m.total, m.per_worker,
            m.reserved, EILC_OPENBLAS_BUFFER_BYTES, b->address_from, b->address_space);
    return EILC_OK;
}

/* ---- the traces of run 0 ---------------------------------------------------------------------- */

/* the buffer the join copies through */
#define TRACE_COPY_BYTES 65536

eilc_status eilc_batch_traces_open(eilc_batch_traces *t, const eilc_config *cfg, eilc_error *err)
{
    t->cfg = cfg;
    t->files = calloc((size_t)cfg->ncases, sizeof *t->files);
    if (!t->files)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    for (int c = 0; c < cfg->ncases; c++)
        if (!(t->files[c] = tmpfile())) {
            int e = errno;
            eilc_batch_traces_close(t);
            return eilc_error_set(err, EILC_ERR_IO,
                                  "cannot create a temporary file for the trajectories: %s",
                                  strerror(e));
        }
    return EILC_OK;
}

eilc_status eilc_batch_traces_write(eilc_batch_traces *t, int c, long k, const eilc_trace *tr,
                                    eilc_error *err)
{
    eilc_trace_write(t->files[c], t->cfg->cases[c].name, k, tr);
    if (ferror(t->files[c]))
        return eilc_error_set(err, EILC_ERR_IO, "cannot write the trajectories: %s",
                              strerror(errno ? errno : EIO));
    return EILC_OK;
}

eilc_status eilc_batch_traces_join(eilc_batch_traces *t, FILE *out, eilc_error *err)
{
    char buf[TRACE_COPY_BYTES];
    for (int c = 0; c < t->cfg->ncases; c++) {
        FILE *in = t->files[c];
        size_t n;
        rewind(in);
        while ((n = fread(buf, 1, sizeof buf, in)) > 0)
            if (fwrite(buf, 1, n, out) != n)
                return eilc_error_set(err, EILC_ERR_IO, "cannot write the trajectories");
        if (ferror(in))
            return eilc_error_set(err, EILC_ERR_IO, "cannot write the trajectories");
    }
    return EILC_OK;
}

void eilc_batch_traces_close(eilc_batch_traces *t)
{
    for (int c = 0; t->files && c < t->cfg->ncases; c++)
        if (t->files[c])
            fclose(t->files[c]);
    free(t->files);
    memset(t, 0, sizeof *t);
}

size_t eilc_batch_traces_bytes(const eilc_config *cfg)
{
    /* a temporary file per case and the trajectories file */
    return (size_t)(cfg->ncases + 1) * BUFSIZ + TRACE_COPY_BYTES;
}

/* ---- the outputs ------------------------------------------------------------------------------ */

/* Write the temporary file of an output (write: its contents, true on success); it is
 * committed with the others of its set (eilc_atomic_commit_set). */
static eilc_status write_temporary(eilc_atomic_file *af, const char *path,
                                   bool (*write)(FILE *f, const void *ctx), const void *ctx,
                                   eilc_error *err)
{
    eilc_status st = eilc_atomic_open(af, path, err);
    errno = 0;
    if (st == EILC_OK && !write(af->f, ctx)) {
        st = eilc_error_set(err, EILC_ERR_IO, "cannot write %s: %s", path,
                            strerror(errno ? errno : EIO));
        eilc_atomic_abort(af);
    }
    return st;
}

typedef struct {
    const eilc_config *cfg;
    const eilc_results *res;
    const eilc_batch_failures *failed; /* NULL: none */
    char sha256[EILC_SHA256_HEX];      /* of the CSV, as written */
    long long bytes;
} outputs_ctx;

static bool write_csv(FILE *f, const void *ctx)
{
    const outputs_ctx *o = ctx;
    return eilc_csv_write_results(f, o->cfg, o->res) == EILC_OK && fflush(f) == 0;
}

/* What write(mem, ...) writes, as the text of a comment line: a line break of the text as
 * "; ", what a YAML comment cannot carry (a line break such as U+2028 in a case name) as '?'. */
static void put_comment(FILE *f, void (*write)(FILE *mem, const void *a, const void *b),
                        const void *a, const void *b)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem) {
        fputs("(out of memory for the text)", f);
        return;
    }
    write(mem, a, b);
    cfg_writer w = {f, NULL, false};
    if (fclose(mem) == 0 && text) {
        for (char *line = text, *next; line; line = next) {
            next = strchr(line, '\n');
            if (next)
                *next++ = '\0';
            cfg_put_comment_text(&w, line);
            if (next && *next)
                fputs("; ", f);
        }
    }
    free(text);
}

static void missing_text(FILE *mem, const void *cfg, const void *res)
{
    eilc_results_write_missing(mem, cfg, res);
}

/* `case NAME run M iteration K: MESSAGE` of one failed run (a: the outputs, b: its index) */
static void failed_text(FILE *mem, const void *a, const void *b)
{
    const outputs_ctx *o = a;
    const size_t r = *(const size_t *)b;
    const eilc_results *res = o->res;
    const int c = (int)(r / (size_t)res->runs);
    const long m = res->run0 + (long)(r % (size_t)res->runs);
    fputs("case ", mem);
    eilc_csv_write_field(mem, o->cfg->cases[c].name);
    fprintf(mem, " run %ld iteration %ld: ", m, o->failed->at[r]);
    const char *msg = NULL;
    for (int i = 0; i < o->failed->nkept && !msg; i++)
        if (o->failed->kept[i].c == c && o->failed->kept[i].m == m)
            msg = o->failed->kept[i].msg;
    if (msg)
        fputs(msg, mem);
    else
        fprintf(mem, "(message not kept: more than %d runs failed; see standard error)",
                EILC_BATCH_FAILED_MESSAGES);
}

/* The effective configuration; a shard says which runs it holds, and of how many; then what
 * the CSV is: its digest, its size, complete or which runs are missing. */
static bool write_effective(FILE *f, const void *ctx)
{
    const outputs_ctx *o = ctx;
    const eilc_results *res = o->res;
    const long a = res->run0, b = res->run0 + res->runs, total = o->cfg->runs;
    if (eilc_config_write_effective(o->cfg, f) != EILC_OK)
        return false;
    if (b < total)
        fprintf(f,
                "# %s holds runs %ld..%ld of the %ld runs of this configuration (--runs %ld:%ld "
                "--of %ld)\n",
                o->cfg->csv_path, a, b - 1, total, a, b, total);
    else if (a > 0)
        fprintf(f, "# %s holds runs %ld..%ld of this configuration (--runs %ld:%ld)\n",
                o->cfg->csv_path, a, b - 1, a, b);
    fprintf(f, EILC_EFFECTIVE_SHA256 "%s\n" EILC_EFFECTIVE_BYTES "%lld\n", o->sha256, o->bytes);
    if (eilc_results_missing(res) == 0) {
        fprintf(f, EILC_EFFECTIVE_COMPLETE "%ld runs\n", (long)res->ncases * res->runs);
    } else {
        fputs(EILC_EFFECTIVE_INCOMPLETE, f);
        put_comment(f, missing_text, o->cfg, res);
        fputc('\n', f);
    }
    /* the runs left out after a fault (--keep-going), in case and run order */
    for (size_t r = 0; o->failed && o->failed->at && r < (size_t)res->ncases * (size_t)res->runs;
         r++)
        if (o->failed->at[r] >= 0 && !res->done[r]) {
            fputs(EILC_EFFECTIVE_FAILED, f);
            put_comment(f, failed_text, o, &r);
            fputc('\n', f);
        }
    return !ferror(f);
}

eilc_status eilc_batch_write_outputs(const eilc_config *cfg, const eilc_results *res,
                                     const char *effective_path, eilc_atomic_file *traj,
                                     bool complete, eilc_batch_written *written, eilc_error *err)
{
    return eilc_batch_write_outputs_failed(cfg, res, NULL, effective_path, traj, complete,
                                           written, err);
}

eilc_status eilc_batch_write_outputs_failed(const eilc_config *cfg, const eilc_results *res,
                                            const eilc_batch_failures *failed,
                                            const char *effective_path, eilc_atomic_file *traj,
                                            bool complete, eilc_batch_written *written,
                                            eilc_error *err)
{
    eilc_batch_written w = {false, false, false};
    eilc_atomic_file csv = {0}, eff = {0};
    outputs_ctx ctx = {.cfg = cfg, .res = res, .failed = failed};
    /* the pair: the CSV first, read back for the digest the effective file records; both on
     * the disk before either is renamed, the CSV last */
    eilc_status st = write_temporary(&csv, cfg->csv_path, write_csv, &ctx, err);
    if (st == EILC_OK) {
        const int e = eilc_sha256_file(csv.tmp, ctx.sha256, &ctx.bytes);
        if (e)
            st = eilc_error_set(err, EILC_ERR_IO, "cannot read back %s for its digest: %s",
                                csv.tmp, strerror(e));
    }
    if (st == EILC_OK)
        st = write_temporary(&eff, effective_path, write_effective, &ctx, err);
    if (st == EILC_OK) {
        eilc_atomic_file *const set[] = {&eff, &csv};
        int published = 0;
        st = eilc_atomic_commit_set(set, 2, &published, err);
        w.effective = published >= 1;
        w.csv = published >= 2;
    }
    if (traj && traj->f) {
        if (st == EILC_OK && complete && (st = eilc_atomic_commit(traj, err)) == EILC_OK)
            w.trajectories = true;
        else
            eilc_atomic_abort(traj);
    }
    eilc_atomic_abort(&csv);
    eilc_atomic_abort(&eff);
    if (written)
        *written = w;
    return st;
}

/* ---- a batch ---------------------------------------------------------------------------------- */

struct eilc_batch {
    const eilc_prepared *prep;
    const eilc_config *cfg;
    eilc_batch_settings set;
    eilc_batch_paths paths;
    eilc_results res;
    eilc_batch_failures failed; /* --keep-going: the runs left out after a fault */
    eilc_journal journal;
    eilc_batch_traces traces;
    eilc_atomic_file traj;          /* the trajectories file, while not committed */
    eilc_output_lock lock, traj_lock; /* of OUT.csv and of the trajectories, while open */
    long missing_before;            /* runs missing when the batch was opened */
    bool journal_kept;              /* after eilc_batch_finish */
    eilc_batch_written written;     /* after eilc_batch_finish */
    const eilc_batch_run_opts *run; /* during eilc_batch_run */
};

/* Tell the settings' note callback (printf-style). */
static void note(const eilc_batch *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void note(const eilc_batch *b, const char *fmt, ...)
{
    if (!b->set.note)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *text = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (!text)
        return;
    va_start(ap, fmt);
    vsnprintf(text, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->set.note(b->set.note_ctx, text);
    free(text);
}

/* A refusal to resume, with the reason in err: "cannot resume: REASON", a configuration error
 * (nothing computed) — but when memory or a read failed, which is a runtime failure (the fault
 * sweep found out-of-memory reported as a configuration error, exit 2). */
static eilc_status cannot_resume(eilc_error *err)
{
    const eilc_status code = err && (err->code == EILC_ERR_NOMEM || err->code == EILC_ERR_IO)
                                 ? err->code
                                 : EILC_ERR_CONFIG;
    eilc_error_prefix(err, "cannot resume: ");
    if (err)
        err->code = code;
    return code;
}

/* A path as a shell word: as it is when it is plain, else in single quotes. */
static void shell_word(char *buf, size_t cap, const char *s)
{
    if (strspn(s, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-/+,:=@") ==
        strlen(s)) {
        snprintf(buf, cap, "%s", s);
        return;
    }
    size_t o = 0;
    if (cap > 0)
        buf[o++] = '\'';
    for (; *s && o + 5 < cap; s++) {
        if (*s == '\'') {
            memcpy(buf + o, "'\\''", 4); /* close, a quoted quote, open */
            o += 4;
        } else {
            buf[o++] = *s;
        }
    }
    if (o + 2 <= cap) {
        buf[o++] = '\'';
        buf[o] = '\0';
    } else if (cap > 0) {
        buf[cap - 1] = '\0';
    }
}

/* The refusal to resume OUT.csv of another configuration: the keys whose values differ (the
 * effective file against this configuration's effective text, keydiff.h), and how to continue
 * OUT.csv with the configuration it was computed with (a copy of its effective file: a run may
 * not read the file it writes). */
static eilc_status another_configuration(const eilc_batch *b, uint64_t eh, uint64_t h,
                                         eilc_error *err)
{
    const eilc_batch_paths *p = &b->paths;
    char *was = NULL, *now = NULL;
    size_t nwas = 0, nnow = 0;
    FILE *f = NULL, *mem = open_memstream(&now, &nnow);
    const char *kind;
    long long size;
    bool ok = mem && eilc_config_write_effective(b->cfg, mem) == EILC_OK;
    if (mem && fclose(mem) != 0)
        ok = false;
    if (ok && eh != 0 && eilc_input_open(p->effective, 1LL << 26, &f, &kind, &size) == EILC_INPUT_OK) {
        was = malloc((size_t)size + 1);
        nwas = was ? fread(was, 1, (size_t)size, f) : 0;
        if (was)
            was[nwas] = '\0';
        fclose(f);
    }
    char keys[4096] = "";
    const int n = was && ok ? eilc_keydiff(was, now, p->effective, 12, keys, sizeof keys) : -1;
    free(was);
    free(now);
    /* how to continue it: the same run, from a copy of the effective file */
    char eff[1100], copy[1100], csv[1100], runs[96] = "";
    char *stem = malloc(strlen(p->csv) + sizeof ".resume.yaml");
    if (stem) {
        strcpy(stem, p->csv);
        char *dot = strrchr(stem, '.');
        if (dot && !strchr(dot, '/'))
            *dot = '\0';
        strcat(stem, ".resume.yaml");
    }
    shell_word(eff, sizeof eff, p->effective);
    shell_word(copy, sizeof copy, stem ? stem : "resume.yaml");
    shell_word(csv, sizeof csv, p->csv);
    free(stem);
    if (b->set.run_begin > 0 || b->set.run_end > 0) { /* a shard: the same one */
        int w = snprintf(runs, sizeof runs, " --runs %ld:%ld", b->set.run_begin,
                         b->set.run_end ? b->set.run_end : b->cfg->runs);
        if (b->set.run_end && w > 0 && (size_t)w < sizeof runs)
            snprintf(runs + w, sizeof runs - (size_t)w, " --of %ld", b->cfg->runs);
    }
    if (eh == 0)
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "cannot resume: %s has no readable effective file %s stating its "
                              "configuration; choose another -o, or run without --resume to "
                              "replace it",
                              p->csv, p->effective);
    const char *what = n > 0    ? "the keys that differ:"
                       : n == 0 ? "no key differs: a file it reads (reference.file, "
                                  "plant.library) has changed since"
                                : "(the keys that differ could not be listed: out of memory)";
    return eilc_error_set(err, EILC_ERR_CONFIG,
                          "cannot resume: %s belongs to another configuration (%s: hash %016" PRIx64
                          ", this one is %016" PRIx64 "); %s%s%s\n"
                          "to continue %s with the configuration it was computed with, run a copy "
                          "of its effective file: cp %s %s && eilc run %s -o %s --resume%s\n"
                          "or choose another -o, or run without --resume to replace it",
                          p->csv, p->effective, eh, h, what, n > 0 ? "\n" : "", n > 0 ? keys : "",
                          p->csv, eff, copy, copy, csv, runs);
}

/* OUT.csv when it is not the file its effective file describes (why: the message in perr):
 * its rows are used only when the journal holds each of them already, bit for bit — a pair
 * whose commit failed half way (the effective file renamed, the CSV not) leaves the old CSV,
 * whose runs the journal of the batch that read it holds — so that no number is taken from a
 * CSV that cannot be shown to be its run's. */
static eilc_status resume_unpaired(eilc_batch *b, bool journal, const eilc_error *perr,
                                   eilc_error *err)
{
    const eilc_batch_paths *p = &b->paths;
    eilc_csv_read_info info;
    eilc_error kerr = EILC_ERROR_INIT;
    eilc_status st = EILC_ERR_CONFIG;
    if (journal)
        st = eilc_csv_read_results(p->csv, b->cfg, &b->res, EILC_CSV_KNOWN_ONLY, &info, &kerr);
    if (st == EILC_OK)
        note(b, "--resume: %s; each of its rows is in the journal %s, which is used",
             eilc_error_text(perr), p->journal);
    else if (kerr.code == EILC_ERR_NOMEM || kerr.code == EILC_ERR_IO)
        st = eilc_error_set(err, kerr.code, "%s", eilc_error_text(&kerr));
    else
        st = eilc_error_set(err, EILC_ERR_CONFIG, "%s%s%s; run without --resume to compute it again",
                            eilc_error_text(perr), journal ? ", and " : "",
                            journal ? eilc_error_text(&kerr) : "");
    eilc_error_free(&kerr);
    return st;
}

/* --resume: the complete runs of the journal and of OUT.csv, if they belong to this
 * configuration: the journal states its hash; OUT.effective.yaml states this configuration's,
 * and OUT.csv must be the file it describes (its size and SHA-256). A CSV and an effective
 * file of different runs (two writers at once, before the locks; a CSV edited, cut or copied
 * from elsewhere) are not a pair: their numbers are not trusted. */
static eilc_status resume(eilc_batch *b, eilc_error *err)
{
    const eilc_config *cfg = b->cfg;
    const eilc_batch_paths *p = &b->paths;
    eilc_csv_read_info info;
    bool any = false, journal = false;
    if (access(p->journal, F_OK) == 0) {
        any = journal = true;
        if (eilc_journal_read(p->journal, cfg, &b->res, &info, err) != EILC_OK)
            return cannot_resume(err);
    }
    if (access(p->csv, F_OK) == 0) {
        any = true;
        const uint64_t h = eilc_config_hash(cfg);
        eilc_batch_stated es;
        eilc_batch_read_stated(p->effective, &es);
        if (es.hash != h)
            return another_configuration(b, es.hash, h, err);
        eilc_error perr = EILC_ERROR_INIT;
        eilc_status st = eilc_batch_check_pair(p->csv, p->effective, &es, &perr);
        if (st == EILC_ERR_CONFIG)
            st = resume_unpaired(b, journal, &perr, err);
        else if (st != EILC_OK)
            eilc_error_set(err, st, "%s", eilc_error_text(&perr));
        else
            st = eilc_csv_read_results(p->csv, cfg, &b->res, 0, &info, err);
        eilc_error_free(&perr);
        if (st != EILC_OK)
            return cannot_resume(err);
    }
    const long total = (long)b->res.ncases * b->res.runs;
    if (!any)
        note(b, "--resume: no %s yet; computing all %ld case-runs", p->csv, total);
    else
        note(b, "--resume: %ld of %ld case-runs already complete",
             total - eilc_results_missing(&b->res), total);
    return EILC_OK;
}

/* The trajectories file with its header, and the temporary file of each case. */
static eilc_status open_traces(eilc_batch *b, eilc_error *err)
{
    eilc_status st = eilc_atomic_open(&b->traj, b->cfg->trajectories_path, err);
    if (st != EILC_OK)
        return st;
    char columns[4096];
    eilc_experiment_trace_columns(b->cfg, columns, sizeof columns);
    eilc_trace_write_header(b->traj.f, columns);
    return eilc_batch_traces_open(&b->traces, b->cfg, err);
}

/* The locks of the outputs, for the whole batch; then what writers that died left under
 * temporary names is removed (no live writer can hold the lock with us). */
static eilc_status take_locks(eilc_batch *b, eilc_error *err)
{
    const char *traj = b->cfg->trajectories_path;
    eilc_status st = eilc_output_lock_take(&b->lock, b->paths.csv, "output file", err);
    if (st == EILC_OK && traj)
        st = eilc_output_lock_take(&b->traj_lock, traj, "output.trajectories", err);
    if (st != EILC_OK)
        return st;
    if (b->lock.unsupported)
        note(b, "note: %s: the file system has no locks (%s): a second eilc writing it at the "
                "same time would not be refused",
             b->paths.csv, strerror(b->lock.unsupported));
    const char *const files[] = {b->paths.csv, b->paths.effective, b->paths.journal, traj};
    int removed = 0;
    for (int i = 0; i < (traj ? 4 : 3); i++)
        removed += eilc_atomic_remove_stale(files[i]);
    if (removed > 0)
        note(b, "note: removed %d temporary file%s of %s left by an eilc that was killed", removed,
             removed == 1 ? "" : "s", b->paths.csv);
    return EILC_OK;
}

eilc_status eilc_batch_open(eilc_batch **out, const eilc_prepared *prep,
                            const eilc_batch_settings *s, eilc_error *err)
{
    *out = NULL;
    eilc_batch *b = calloc(1, sizeof *b);
    if (!b)
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    b->prep = prep;
    b->cfg = eilc_prepared_config(prep);
    b->set = *s;
    const eilc_config *cfg = b->cfg;
    eilc_status st = eilc_batch_paths_init(&b->paths, cfg->csv_path, err);
    if (st == EILC_OK)
        st = eilc_batch_check(cfg, &b->paths, s, err);
    if (st == EILC_OK)
        st = take_locks(b, err);
    if (st == EILC_OK &&
        eilc_results_alloc(&b->res, cfg, s->run_begin, run_end_of(cfg, s)) != EILC_OK)
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the results");
    if (st == EILC_OK && s->keep_going) {
        const size_t nrun = (size_t)b->res.ncases * (size_t)b->res.runs;
        if (!(b->failed.at = malloc(sizeof(long) * (nrun ? nrun : 1))))
            st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory for the results");
        for (size_t r = 0; b->failed.at && r < nrun; r++)
            b->failed.at[r] = -1;
    }
    if (st == EILC_OK && s->resume)
        st = resume(b, err);
    else if (st == EILC_OK && access(b->paths.journal, F_OK) == 0)
        note(b, "note: replacing %s left by an interrupted run (--resume would continue it)",
             b->paths.journal);
    if (st == EILC_OK && cfg->trajectories_path)
        st = open_traces(b, err);
    if (st == EILC_OK)
        st = eilc_journal_create(&b->journal, b->paths.journal, cfg, &b->res, err);
    if (st != EILC_OK) {
        eilc_batch_free(b);
        return st;
    }
    b->missing_before = eilc_results_missing(&b->res);
    *out = b;
    return EILC_OK;
}

/* The experiment's callbacks: each completed run to the journal, run 0's traces to their case's
 * temporary file, the progress to the caller. */
static eilc_status on_run(void *ctx, const eilc_results *res, int c, long m, eilc_error *err)
{
    eilc_batch *b = ctx;
    return eilc_journal_append(&b->journal, b->cfg, res, c, m, err);
}

static eilc_status on_trace(void *ctx, int c, long k, const eilc_trace *tr, eilc_error *err)
{
    eilc_batch *b = ctx;
    return eilc_batch_traces_write(&b->traces, c, k, tr, err);
}

/* --keep-going: a run left out after a fault, recorded and told */
static eilc_status on_fault(void *ctx, int c, long m, long k, eilc_status st, const char *msg,
                            eilc_error *err)
{
    (void)st;
    (void)err;
    eilc_batch *b = ctx;
    eilc_batch_failures *f = &b->failed;
    f->at[eilc_results_run(&b->res, c, m)] = k;
    f->count++;
    if (f->nkept < EILC_BATCH_FAILED_MESSAGES) {
        /* a message that cannot be kept (out of memory) is named without it */
        char *copy = strndup(msg, EILC_BATCH_FAILED_MESSAGE_MAX);
        if (copy) {
            f->kept[f->nkept].c = c;
            f->kept[f->nkept].m = m;
            f->kept[f->nkept++].msg = copy;
        }
    }
    if (b->set.failed)
        b->set.failed(b->set.note_ctx, msg);
    return EILC_OK;
}

static void on_progress(void *ctx, long runs_done, long runs_todo, long trials_done)
{
    const eilc_batch *b = ctx;
    b->run->progress(b->run->ctx, runs_done, runs_todo, trials_done);
}

eilc_status eilc_batch_run(eilc_batch *b, const eilc_batch_run_opts *opts, eilc_error *err)
{
    b->run = opts;
    eilc_experiment_opts eo = {.jobs = b->set.jobs,
                               .blas_threads = (int)b->cfg->blas_threads,
                               .on_trace = b->traj.f ? on_trace : NULL,
                               .stop = opts ? opts->stop : NULL,
                               .on_run = on_run,
                               .progress = opts && opts->progress ? on_progress : NULL,
                               .on_fault = b->set.keep_going ? on_fault : NULL,
                               .ctx = b};
    eilc_status st = eilc_experiment_run(b->prep, &eo, &b->res, err);
    if (st == EILC_OK && b->traj.f)
        st = eilc_batch_traces_join(&b->traces, b->traj.f, err);
    b->run = NULL;
    return st;
}

eilc_status eilc_batch_finish(eilc_batch *b, bool complete, eilc_error *err)
{
    /* what was computed is written, complete or not: runs already done are never thrown away;
     * the journal goes once its runs are safely in OUT.csv */
    eilc_status st = eilc_batch_write_outputs_failed(b->cfg, &b->res, &b->failed,
                                                     b->paths.effective, &b->traj, complete,
                                                     &b->written, err);
    eilc_journal_close(&b->journal);
    if (st == EILC_OK)
        unlink(b->paths.journal);
    b->journal_kept = access(b->paths.journal, F_OK) == 0;
    return st;
}

eilc_batch_summary eilc_batch_summarize(const eilc_batch *b)
{
    eilc_batch_summary s = {.total = (long)b->res.ncases * b->res.runs,
                            .missing = eilc_results_missing(&b->res),
                            .failed = b->failed.count,
                            .journal_kept = b->journal_kept,
                            .written = b->written};
    s.computed = b->missing_before - s.missing;
    s.trials = s.computed * b->res.iterations;
    return s;
}

const eilc_results *eilc_batch_results(const eilc_batch *b)
{
    return &b->res;
}

const eilc_batch_paths *eilc_batch_files(const eilc_batch *b)
{
    return &b->paths;
}

void eilc_batch_free(eilc_batch *b)
{
    if (!b)
        return;
    eilc_journal_close(&b->journal);
    eilc_batch_traces_close(&b->traces);
    eilc_atomic_abort(&b->traj);
    eilc_output_lock_release(&b->traj_lock);
    eilc_output_lock_release(&b->lock);
    eilc_results_free(&b->res);
    free(b->failed.at);
    for (int i = 0; i < b->failed.nkept; i++)
        free(b->failed.kept[i].msg);
    eilc_batch_paths_free(&b->paths);
    free(b);
}

/* The journal of a batch: written run by run, read back by --resume (journal.h). */
#include "batch/journal.h"

#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "base/atomic.h"
#include "base/input.h"

#define HEADER_FORMAT "# eilc journal: config-hash %016" PRIx64 ", runs %ld:%ld\n"
#define HEADER_SCAN   "# eilc journal: config-hash %" SCNx64 ", runs %ld:%ld"

static double monotonic_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

eilc_status eilc_journal_create(eilc_journal *j, const char *path, const eilc_config *cfg,
                                const eilc_results *res, eilc_error *err)
{
    memset(j, 0, sizeof *j);
    const size_t nrun = (size_t)res->ncases * (size_t)res->runs;
    j->path = strdup(path);
    j->held = calloc(nrun ? nrun : 1, 1);
    if (!j->path || !j->held) {
        eilc_journal_close(j);
        return eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    }
    eilc_atomic_file af;
    eilc_status st = eilc_atomic_open(&af, path, err);
    if (st != EILC_OK) {
        eilc_journal_close(j);
        return st;
    }
    fprintf(af.f, HEADER_FORMAT, eilc_config_hash(cfg), res->run0, res->run0 + res->runs);
    fputs(EILC_CSV_HEADER "\n", af.f);
    for (int c = 0; c < res->ncases; c++)
        for (long m = res->run0; m < res->run0 + res->runs; m++)
            if (res->done[eilc_results_run(res, c, m)]) {
                eilc_csv_write_run(af.f, cfg, res, c, m);
                j->held[eilc_results_run(res, c, m)] = 1;
            }
    st = eilc_atomic_commit(&af, err);
    if (st == EILC_OK && !(j->f = fopen(j->path, "a")))
        st = eilc_error_set(err, EILC_ERR_IO, "cannot open %s: %s", j->path, strerror(errno));
    if (st != EILC_OK)
        eilc_journal_close(j);
    return st;
}

eilc_status eilc_journal_append(eilc_journal *j, const eilc_config *cfg, const eilc_results *res,
                                int c, long m, eilc_error *err)
{
    /* a run is written once: a run 0 that was complete is computed again for its traces, and
     * a journal holding it twice could not be read back */
    const size_t r = eilc_results_run(res, c, m);
    if (j->held[r])
        return EILC_OK;
    eilc_csv_write_run(j->f, cfg, res, c, m);
    double t = monotonic_seconds();
    int sync = t - j->last_sync >= 1.0;
    if (fflush(j->f) != 0 || ferror(j->f) || (sync && fdatasync(fileno(j->f)) != 0))
        return eilc_error_set(err, EILC_ERR_IO, "cannot write %s: %s", j->path, strerror(errno));
    if (sync)
        j->last_sync = t;
    j->held[r] = 1;
    return EILC_OK;
}

void eilc_journal_close(eilc_journal *j)
{
    if (j->f)
        fclose(j->f);
    free(j->path);
    free(j->held);
    memset(j, 0, sizeof *j);
}

size_t eilc_journal_bytes(const eilc_config *cfg, long runs_held)
{
    return (size_t)cfg->ncases * (size_t)runs_held + BUFSIZ;
}

bool eilc_journal_read_header(const char *path, eilc_journal_header *h)
{
    memset(h, 0, sizeof *h);
    FILE *f;
    const char *kind;
    long long size;
    if (eilc_input_open(path, EILC_INPUT_ANY_SIZE, &f, &kind, &size) != EILC_INPUT_OK)
        return false;
    char line[256];
    int n = fgets(line, sizeof line, f) ? sscanf(line, HEADER_SCAN, &h->hash, &h->run0, &h->run_end)
                                        : 0;
    fclose(f);
    return n == 3;
}

eilc_status eilc_journal_read(const char *path, const eilc_config *cfg, eilc_results *res,
                              eilc_csv_read_info *info, eilc_error *err)
{
    eilc_journal_header h;
    eilc_journal_read_header(path, &h);
    const uint64_t want = eilc_config_hash(cfg);
    if (h.hash != want) {
        memset(info, 0, sizeof *info);
        return eilc_error_set(err, EILC_ERR_CONFIG,
                              "%s was written for another configuration (hash %016" PRIx64
                              ", this one is %016" PRIx64 ")",
                              path, h.hash, want);
    }
    return eilc_csv_read_results(path, cfg, res, 0, info, err);
}

/* eilc merge: shards of one experiment into the unsharded file (merge.h). */
#include "batch/merge.h"

#include <errno.h>
#include <inttypes.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch/batch.h"
#include "config/config.h"
#include "base/input.h"
#include "experiment/results.h"

/* A shard's effective configuration into cfg, with its hash: it must state the hash its
 * contents have. *unreadable when it does not load. */
static eilc_status load_shard(const char *shard, eilc_config *cfg, uint64_t *hash,
                              bool *unreadable, eilc_error *err)
{
    eilc_batch_paths p;
    eilc_status st = eilc_batch_paths_init(&p, shard, err);
    if (st != EILC_OK)
        return st;
    st = eilc_config_load(cfg, p.effective, NULL, 0, err);
    *unreadable = st != EILC_OK;
    if (st == EILC_OK) {
        const uint64_t stated = eilc_batch_stated_hash(p.effective);
        *hash = eilc_config_hash(cfg);
        if (stated != *hash) {
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "merge: %s states config-hash %016" PRIx64 " but its contents "
                                "hash to %016" PRIx64 " (edited by hand?)",
                                p.effective, stated, *hash);
            eilc_config_free(cfg);
        }
    }
    eilc_batch_paths_free(&p);
    return st;
}

/* Tell s->note each range of runs missing from res: once if every case misses the same runs,
 * else per case. */
static void note_missing(const eilc_merge_settings *s, const eilc_config *cfg,
                         const eilc_results *res)
{
    if (!s->note)
        return;
    bool same = true;
    for (int c = 1; c < res->ncases && same; c++)
        same = !memcmp(res->done, res->done + (size_t)c * (size_t)res->runs, (size_t)res->runs);
    size_t cap = 96; /* the words and two numbers, and the longest case name */
    for (int c = 0; c < res->ncases; c++)
        cap = strlen(cfg->cases[c].name) + 96 > cap ? strlen(cfg->cases[c].name) + 96 : cap;
    char *line = malloc(cap);
    if (!line)
        return;
    for (int c = 0; c < (same ? 1 : res->ncases); c++)
        for (long m = res->run0, first, last; eilc_results_next_gap(res, c, &m, &first, &last);) {
            if (same)
                snprintf(line, cap, "merge: runs %ld..%ld are in no shard", first, last);
            else
                snprintf(line, cap, "merge: case '%s' runs %ld..%ld are in no shard",
                         cfg->cases[c].name, first, last);
            s->note(s->note_ctx, line);
        }
    free(line);
}

/* A shard is what its run left: no journal beside it (the run still computes, or was killed),
 * a CSV that is the file its effective file describes (its size and SHA-256: else they are not
 * one pair), and an effective file that says the CSV is complete. */
static eilc_status check_shard(const eilc_merge_settings *s, const char *shard, eilc_error *err)
{
    eilc_batch_paths p;
    eilc_status st = eilc_batch_paths_init(&p, shard, err);
    if (st != EILC_OK)
        return st;
    eilc_batch_stated es;
    eilc_batch_read_stated(p.effective, &es);
    FILE *f;
    const char *kind;
    long long size;
    eilc_input_status in = eilc_input_open(shard, EILC_INPUT_ANY_SIZE, &f, &kind, &size);
    if (in == EILC_INPUT_OK)
        fclose(f);
    if (in == EILC_INPUT_NOT_REGULAR)
        st = eilc_error_set(err, EILC_ERR_CONFIG,
                            "merge: %s is %s, not a regular file (a shard's results CSV)", shard,
                            kind);
    else if (in != EILC_INPUT_OK)
        st = eilc_error_set(err, EILC_ERR_IO, "merge: %s: %s", shard, strerror(errno));
    else if (access(p.journal, F_OK) == 0)
        st = eilc_error_set(err, EILC_ERR_CONFIG,
                            "merge: %s has a journal %s: its run is still computing, or was "
                            "killed (finish it with 'eilc run ... --resume' first)",
                            shard, p.journal);
    else if ((st = eilc_batch_check_pair(shard, p.effective, &es, err)) != EILC_OK)
        eilc_error_prefix(err, "merge: ");
    else if (es.complete != 1 && s->note) {
        /* which runs it misses, as its effective file says (and how many of them failed) */
        size_t cap = strlen(shard) + sizeof es.missing + 160;
        char *line = malloc(cap);
        if (line && es.complete == 0) {
            snprintf(line, cap, "merge: %s: %s", shard, es.missing);
            s->note(s->note_ctx, line);
        }
        if (line && es.failed > 0) {
            snprintf(line, cap,
                     "merge: %s: %ld of them met a numerical fault (--keep-going): named in %s",
                     shard, es.failed, p.effective);
            s->note(s->note_ctx, line);
        }
        free(line);
    }
    if (st == EILC_OK && es.complete != 1)
        st = eilc_error_set(err, EILC_ERR_CONFIG,
                            "merge: %s is incomplete (an interrupted or failed shard): finish it "
                            "with 'eilc run ... --resume' first",
                            shard);
    eilc_batch_paths_free(&p);
    return st;
}

/* Read every shard's rows into res (runs of res's range, none twice); a shard whose effective
 * file says it is incomplete, or with a partial run, is refused. */
static eilc_status read_shards(const eilc_merge_settings *s, const eilc_config *cfg,
                               eilc_results *res, eilc_error *err)
{
    for (int i = 0; i < s->nshards; i++) {
        eilc_csv_read_info info;
        eilc_status cst = check_shard(s, s->shards[i], err);
        if (cst != EILC_OK)
            return cst;
        eilc_status st =
            eilc_csv_read_results(s->shards[i], cfg, res,
                                  EILC_CSV_STRICT_RANGE | EILC_CSV_NO_DUPLICATES, &info, err);
        if (st != EILC_OK) {
            eilc_error_prefix(err, "merge: ");
            return st;
        }
        if (info.partial_runs > 0)
            return eilc_error_set(err, EILC_ERR_CONFIG,
                                  "merge: %s is incomplete (an interrupted or failed shard): "
                                  "finish it with 'eilc run ... --resume' first",
                                  s->shards[i]);
    }
    return EILC_OK;
}

/* Before any work: OUT.csv and OUT.effective.yaml are possible outputs and none of them is a
 * shard's file or the other; then OUT.csv's lock, and the temporaries dead writers left. */
static eilc_status check_output(const eilc_merge_settings *s, const eilc_batch_paths *out,
                                eilc_output_lock *lock, eilc_error *err)
{
    const eilc_batch_file outputs[] = {{out->csv, "output file", true},
                                       {out->effective, "its effective file", false}};
    eilc_status st = EILC_OK;
    eilc_batch_file *inputs = calloc(2 * (size_t)s->nshards, sizeof *inputs);
    eilc_batch_paths *shards = calloc((size_t)s->nshards, sizeof *shards);
    if (st == EILC_OK && (!inputs || !shards))
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    for (int i = 0; i < s->nshards && st == EILC_OK; i++) {
        st = eilc_batch_paths_init(&shards[i], s->shards[i], err);
        inputs[2 * i] = (eilc_batch_file){shards[i].csv, "shard", false};
        inputs[2 * i + 1] = (eilc_batch_file){shards[i].effective, "the shard's effective file", false};
    }
    if (st == EILC_OK)
        st = eilc_batch_check_files(inputs, 2 * s->nshards, outputs, 2, true, err);
    for (int i = 0; shards && i < s->nshards; i++)
        eilc_batch_paths_free(&shards[i]);
    free(shards);
    free(inputs);
    if (st == EILC_OK)
        st = eilc_output_lock_take(lock, out->csv, "output file", err);
    if (st != EILC_OK) {
        eilc_error_prefix(err, "merge: ");
        return st;
    }
    eilc_atomic_remove_stale(out->csv);
    eilc_atomic_remove_stale(out->effective);
    return EILC_OK;
}

eilc_status eilc_merge(const eilc_merge_settings *s, eilc_merge_info *info, eilc_error *err)
{
    memset(info, 0, sizeof *info);
    info->unreadable = -1;
    eilc_config first, other;
    eilc_results res = {0};
    eilc_batch_paths out = {0};
    eilc_output_lock lock = {0};
    bool loaded = false, unreadable = false;
    eilc_status st = eilc_batch_paths_init(&out, s->out, err);
    if (st == EILC_OK)
        st = check_output(s, &out, &lock, err);

    /* every shard's effective configuration: the same experiment (hash), stated and computed */
    long runs = 0;
    uint64_t h0 = 0;
    for (int i = 0; st == EILC_OK && i < s->nshards; i++) {
        eilc_config *cfg = i == 0 ? &first : &other;
        uint64_t h = 0;
        st = load_shard(s->shards[i], cfg, &h, &unreadable, err);
        if (unreadable)
            info->unreadable = i;
        if (st != EILC_OK)
            break;
        loaded = true;
        if (i > 0 && h != h0)
            st = eilc_error_set(err, EILC_ERR_CONFIG,
                                "merge: %s is a different configuration from %s (config-hash "
                                "%016" PRIx64 " vs %016" PRIx64 "): shards must come from the "
                                "same experiment",
                                s->shards[i], s->shards[0], h, h0);
        h0 = h;
        if (cfg->runs > runs)
            runs = cfg->runs;
        if (i > 0)
            eilc_config_free(cfg);
    }
    if (st == EILC_OK && eilc_results_alloc(&res, &first, 0, runs) != EILC_OK)
        st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    if (st == EILC_OK)
        st = read_shards(s, &first, &res, err);
    if (st == EILC_OK && eilc_results_missing(&res) > 0) {
        note_missing(s, &first, &res);
        st = eilc_error_set(err, EILC_ERR_CONFIG,
                            "merge: %ld of %ld runs are missing; nothing written",
                            eilc_results_missing(&res), (long)res.ncases * res.runs);
    }
    if (st == EILC_OK) {
        /* the unsharded configuration: all the runs, written to OUT.csv */
        first.runs = runs;
        free(first.csv_path);
        if (!(first.csv_path = strdup(s->out)))
            st = eilc_error_set(err, EILC_ERR_NOMEM, "out of memory");
    }
    if (st == EILC_OK)
        st = eilc_batch_write_outputs(&first, &res, out.effective, NULL, true, NULL, err);
    if (st == EILC_OK) {
        info->ncases = res.ncases;
        info->runs = runs;
    }
    if (loaded)
        eilc_config_free(&first);
    eilc_results_free(&res);
    eilc_output_lock_release(&lock);
    eilc_batch_paths_free(&out);
    return st;
}

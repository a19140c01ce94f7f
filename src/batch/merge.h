/**
 * @file merge.h
 * @brief `eilc merge`: the shards of one experiment (`eilc run --runs A:B`, each with its
 *        SHARD.effective.yaml) joined into the file an unsharded run writes, byte for byte.
 *
 * OUT.csv and OUT.effective.yaml must be possible outputs, none of them a shard's file
 * (batch.h), and OUT.csv's lock free (atomic.h): it is held until the merge ends. Every shard's
 * effective configuration must load, state the hash its contents have (not edited by hand) and
 * be the same experiment as the first shard's; every shard must have no journal beside it (its
 * run is still computing, or was killed), be the file its effective file describes (the size
 * and SHA-256 it records: they are one pair) and be complete by its effective file; every run 0..R-1 (R the largest montecarlo.runs of the shards: the batch's
 * total, which a shard made with --of TOTAL states) must be in exactly one shard, complete; the
 * shards may be given in any order. Then OUT.csv and OUT.effective.yaml are written as a pair
 * (batch.h), or nothing at all.
 */
#ifndef EILC_MERGE_H
#define EILC_MERGE_H

#include "eilc/error.h"

/** What to merge. */
typedef struct {
    const char *out;           ///< OUT.csv
    const char *const *shards; ///< the shards' results files, any order
    int nshards;               ///< >= 1
    /** If set, told each range of runs that no shard holds, one line ("merge: runs A..B are in
     *  no shard", or per case when the cases miss different runs), before the refusal. */
    void (*note)(void *ctx, const char *text);
    void *note_ctx;
} eilc_merge_settings;

/** What a merge did or where it stopped. */
typedef struct {
    int ncases;     ///< cases of the merged file
    long runs;      ///< its runs, 0 .. runs - 1
    int unreadable; ///< the shard whose effective configuration did not load (err holds the
                    ///< loader's message, located in that file), else -1
} eilc_merge_info;

/**
 * Merge s->shards into s->out. Refusals are EILC_ERR_CONFIG with one line "merge: ..." in err
 * (an impossible or busy output, an output that is a shard's file, a stated hash that is not the
 * contents', a different configuration, a shard with a journal, a CSV and an effective file that
 * are not one pair (the CSV edited, cut or replaced), a malformed row, a run in two shards, an incomplete shard, runs in no shard:
 * then nothing is written); the loader's status when a shard's configuration does not load;
 * EILC_ERR_IO / EILC_ERR_NOMEM.
 */
eilc_status eilc_merge(const eilc_merge_settings *s, eilc_merge_info *info, eilc_error *err);

#endif

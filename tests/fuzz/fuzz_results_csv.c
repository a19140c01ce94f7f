/*
 * libFuzzer target for the results CSV reader that --resume and merge use
 * (eilc_csv_read_results, results.c; the CSV splitter, csv.c), on a fixed configuration whose
 * cases are those of the repository's results CSVs (fz_results_config). Whatever the input:
 *   - the reader returns OK, or an error whose message names the file, and frees what it took;
 *   - stricter flags (EILC_CSV_STRICT_RANGE | EILC_CSV_NO_DUPLICATES, merge's) never accept
 *     what the plain read (resume's) refuses, and where both accept they read the same;
 *   - on success, the runs marked done are info.runs, and the table written by
 *     eilc_csv_write_results reads back to the same runs and numbers (rho at k = 0 aside: the
 *     writer writes 100) with merge's flags, and not a second time into the same table (merge
 *     refuses a run given twice).
 */
#include "fuzz_common.h"

#include <string.h>

static eilc_config cfg;
static eilc_error err;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (cfg.ncases == 0)
        fz_results_config(&cfg);
    const char *path = fz_put_file(0, "out.csv", data, size);
    const int merge_flags = EILC_CSV_STRICT_RANGE | EILC_CSV_NO_DUPLICATES;

    eilc_results res, strict;
    eilc_csv_read_info info, sinfo;
    eilc_status st = fz_read_results(path, &cfg, 0, &res, &info, &err);
    const char *origins[] = {path};
    if (st != EILC_OK)
        fz_check_failure(st, &err, origins, 1);
    eilc_status sst = fz_read_results(path, &cfg, merge_flags, &strict, &sinfo, &err);
    if (sst != EILC_OK)
        fz_check_failure(sst, &err, origins, 1);
    if (sst == EILC_OK && st != EILC_OK)
        fz_die("merge's flags accept what resume's refuse", (const char *)data, NULL);
    if (sst == EILC_OK)
        fz_check_same_results(&res, &strict, false, "the plain and the strict read");
    eilc_results_free(&strict);
    if (st != EILC_OK) {
        eilc_results_free(&res);
        return 0;
    }

    long done = 0;
    for (long r = 0; r < (long)cfg.ncases * res.runs; r++)
        done += res.done[r];
    if (done != info.runs || info.rows < 0 || info.partial_runs < 0)
        fz_die("the reader's counts do not match its table", (const char *)data, NULL);

    /* the table written and read back with merge's flags */
    const char *again = fz_write_results(1, "again.csv", &cfg, &res);
    eilc_results back;
    eilc_csv_read_info binfo;
    st = fz_read_results(again, &cfg, merge_flags, &back, &binfo, &err);
    if (st != EILC_OK)
        fz_die("the written results do not read back", eilc_error_text(&err), NULL);
    if (binfo.runs != info.runs || binfo.partial_runs != 0)
        fz_die("the written results read back with other counts", (const char *)data, NULL);
    fz_check_same_results(&res, &back, true, "the results written and read back");
    /* the same runs again: merge's duplicate check */
    eilc_error_clear(&err);
    st = eilc_csv_read_results(again, &cfg, &back, EILC_CSV_NO_DUPLICATES, &binfo, &err);
    if ((st == EILC_OK) != (info.runs == 0) ||
        (st != EILC_OK && !strstr(eilc_error_text(&err), "is also in an earlier file")))
        fz_die("a run given twice is not refused as such", eilc_error_text(&err), NULL);
    eilc_results_free(&back);
    eilc_results_free(&res);
    return 0;
}

/*
 * libFuzzer target for the journal reader of --resume (eilc_journal_read_header,
 * eilc_journal_read; journal.c), on the fixed configuration of fz_results_config. An input
 * that does not begin with a journal header gets the right one in front (this configuration's
 * hash, runs 0:3), so that the fuzzer explores the rows; one that does is read as it is.
 * Whatever the input:
 *   - a journal whose header does not state this configuration's hash is refused as written
 *     for another configuration; one that does reads as eilc_csv_read_results reads it;
 *   - errors name the file;
 *   - on success, a journal made of the table (eilc_journal_create) states the hash and the
 *     runs and reads back to the same runs and numbers (rho at k = 0 aside).
 */
#include "fuzz_common.h"

#include "batch/journal.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static eilc_config cfg;
static uint64_t hash;
static eilc_error err;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (cfg.ncases == 0) {
        fz_results_config(&cfg);
        hash = eilc_config_hash(&cfg);
    }
    static const char tag[] = "# eilc journal:";
    char header[128] = "";
    if (size < sizeof tag - 1 || memcmp(data, tag, sizeof tag - 1) != 0)
        snprintf(header, sizeof header, "# eilc journal: config-hash %016" PRIx64 ", runs 0:3\n",
                 hash);
    size_t hlen = strlen(header);
    char *text = malloc(hlen + size + 1);
    if (!text)
        return 0;
    memcpy(text, header, hlen);
    if (size > 0)
        memcpy(text + hlen, data, size);
    const char *path = fz_put_file(0, "out.csv.partial", text, hlen + size);
    free(text);

    eilc_journal_header h;
    bool ours = eilc_journal_read_header(path, &h) && h.hash == hash;
    eilc_results res, plain;
    eilc_csv_read_info info, pinfo;
    if (eilc_results_alloc(&res, &cfg, 0, 3) != EILC_OK)
        return 0;
    eilc_error_clear(&err);
    eilc_status st = eilc_journal_read(path, &cfg, &res, &info, &err);
    const char *origins[] = {path};
    if (st != EILC_OK)
        fz_check_failure(st, &err, origins, 1);
    if (!ours) {
        if (st != EILC_ERR_CONFIG || !strstr(eilc_error_text(&err), "another configuration"))
            fz_die("a journal of another configuration is not refused as such",
                   eilc_error_text(&err), NULL);
        eilc_results_free(&res);
        return 0;
    }
    eilc_status pst = fz_read_results(path, &cfg, 0, &plain, &pinfo, &err);
    if (pst != st)
        fz_die("the journal does not read as the results reader reads it", eilc_strerror(st),
               eilc_strerror(pst));
    if (st == EILC_OK)
        fz_check_same_results(&res, &plain, false, "the journal and the results reader");
    eilc_results_free(&plain);
    if (st != EILC_OK) {
        eilc_results_free(&res);
        return 0;
    }

    /* a journal of the table: its header, and its runs read back */
    const char *again = fz_put_file(1, "again.csv.partial", "", 0);
    eilc_journal j;
    eilc_error_clear(&err);
    if (eilc_journal_create(&j, again, &cfg, &res, &err) != EILC_OK)
        fz_die("cannot create the journal", eilc_error_text(&err), NULL);
    eilc_journal_close(&j);
    if (!eilc_journal_read_header(again, &h) || h.hash != hash || h.run0 != 0 || h.run_end != 3)
        fz_die("the journal's header does not read back", NULL, NULL);
    eilc_results back;
    if (eilc_results_alloc(&back, &cfg, 0, 3) != EILC_OK)
        return 0;
    eilc_error_clear(&err);
    if (eilc_journal_read(again, &cfg, &back, &pinfo, &err) != EILC_OK)
        fz_die("the journal written does not read back", eilc_error_text(&err), NULL);
    if (pinfo.runs != info.runs || pinfo.partial_runs != 0)
        fz_die("the journal written reads back with other counts", NULL, NULL);
    fz_check_same_results(&res, &back, true, "the journal written and read back");
    eilc_results_free(&back);
    eilc_results_free(&res);
    return 0;
}

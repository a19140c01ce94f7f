/*
 * libFuzzer target for the trial logs of `eilc step`, `simulate --input` and `evaluate`
 * (triallog.c: the bounded line reader, the CSV splitter of csv.c, named columns in any order,
 * the numbers, the row count and the sample-time rule), read as `eilc step` reads the joint's
 * log: columns t, u, qm, acc required, r optional. N is the number of lines of the input but the
 * first (the header), clamped to 2..2048, so that a well-formed input has the right N; Ts is
 * 1e-3 when the first byte is even, else 0 (t only increasing, as evaluate reads truth files).
 * Whatever the input:
 *   - the reader returns OK, or EILC_ERR_CONFIG / EILC_ERR_IO with a message whose every line
 *     names the file;
 *   - on success there are exactly N rows of finite numbers, t strictly increasing (and within
 *     the tolerance of Ts), an absent r reads as 0, and the rows written back as a log (%.17g)
 *     read again to the same numbers bit for bit;
 *   - read row by row without a row count (eilc_log_scan with N = 0, as evaluate reads its
 *     first truth file), the input fails with the same message when the read whole failed for
 *     another reason than its row count, and gives the same rows when the read whole succeeded.
 */
#include "fuzz_common.h"

#include "offline/triallog.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static eilc_error err;

static int columns(eilc_log_column *cols)
{
    int n = 0;
    eilc_log_columns_add(cols, &n, "t", 1, false, true);
    eilc_log_columns_add(cols, &n, "u", 1, false, true);
    eilc_log_columns_add_list(cols, &n, "qm,acc", true);
    eilc_log_columns_add(cols, &n, "r", 1, false, false);
    return n;
}

/* eilc_log_scan's rows, compared with those of the read whole (NULL: not known). */
typedef struct {
    const double *want;
    int nc;
    long rows;
    const char *input;
} scan_check;

static eilc_status compare_row(void *ctx, long i, const double *v, eilc_error *e)
{
    (void)e;
    scan_check *c = ctx;
    if (c->want && (i >= c->rows || memcmp(v, c->want + i * c->nc, sizeof(double) * (size_t)c->nc)))
        fz_die("a row read row by row differs from the read whole", c->input, NULL);
    return EILC_OK;
}

/* Was this failure of the read whole about its row count (the scan with N = 0 may pass)? */
static bool about_the_count(const char *msg)
{
    return strstr(msg, "rows of samples") != NULL || strstr(msg, "one row of samples") != NULL;
}

static void check_scan(const char *path, double Ts, eilc_status st_read, const char *msg_read,
                       const double *v, long rows, const char *input)
{
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    const int nc = columns(cols);
    scan_check c = {st_read == EILC_OK ? v : NULL, nc, rows, input};
    const eilc_log_reader r = {.N = 0, .Ts = Ts, .row = compare_row, .ctx = &c};
    eilc_error e = EILC_ERROR_INIT;
    long got = 0;
    eilc_status st = eilc_log_scan(path, cols, nc, &r, &got, &e);
    if (st_read == EILC_OK && (st != EILC_OK || got != rows))
        fz_die("read whole, but not row by row", input, eilc_error_text(&e));
    if (st_read != EILC_OK && !about_the_count(msg_read) &&
        (st != st_read || strcmp(eilc_error_text(&e), msg_read) != 0))
        fz_die("row by row another failure than the read whole", msg_read, eilc_error_text(&e));
    if (st == EILC_OK && got < 2)
        fz_die("fewer than 2 rows read row by row", input, NULL);
    eilc_error_free(&e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    long lines = 0;
    for (size_t i = 0; i < size; i++)
        lines += data[i] == '\n';
    if (size > 0 && data[size - 1] != '\n')
        lines++;
    lines--; /* the header */
    const long N = lines < 2 ? 2 : lines > 2048 ? 2048 : lines;
    const double Ts = size > 0 && (data[0] & 1) ? 0.0 : 1e-3;

    const char *path = fz_put_file(0, "trial.csv", data, size);
    eilc_log_column cols[EILC_LOG_COLUMNS_MAX];
    const int nc = columns(cols);
    double *v = NULL;
    long rows = 0;
    eilc_error_clear(&err);
    eilc_status st = eilc_log_read(path, cols, nc, N, Ts, NULL, &v, &rows, &err);
    check_scan(path, Ts, st, eilc_error_text(&err), v, rows, (const char *)data);
    if (st != EILC_OK) {
        if (st != EILC_ERR_CONFIG && st != EILC_ERR_IO && st != EILC_ERR_NOMEM)
            fz_die("an unexpected status", (const char *)data, eilc_error_text(&err));
        if (v)
            fz_die("data left after a failure", (const char *)data, NULL);
        const char *origins[] = {path};
        fz_check_failure(st, &err, origins, 1);
        return 0;
    }
    if (rows != N)
        fz_die("a log of another row count read", (const char *)data, NULL);
    for (long i = 0; i < N * nc; i++)
        if (!isfinite(v[i]))
            fz_die("a value that is not finite", (const char *)data, NULL);
    for (long i = 1; i < N; i++) {
        const double dt = v[i * nc] - v[(i - 1) * nc];
        if (!(dt > 0.0))
            fz_die("t not increasing", (const char *)data, NULL);
        if (Ts > 0.0 && fabs(dt - Ts) > EILC_LOG_TS_TOLERANCE * Ts * (1.0 + 1e-9))
            fz_die("a sample time outside the tolerance", (const char *)data, NULL);
    }
    if (cols[nc - 1].index < 0)
        for (long i = 0; i < N; i++)
            if (v[i * nc + nc - 1] != 0.0)
                fz_die("an absent r that is not 0", (const char *)data, NULL);

    /* written back as eilc writes logs, read again to the same bits */
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        fz_die("open_memstream failed", NULL, NULL);
    eilc_log_write_header(f, cols, nc);
    for (long i = 0; i < N; i++)
        for (int j = 0; j < nc; j++)
            fprintf(f, "%.17g%c", v[i * nc + j], j == nc - 1 ? '\n' : ',');
    fclose(f);
    path = fz_put_file(0, "trial.csv", text, len);
    double *w = NULL;
    eilc_log_column again[EILC_LOG_COLUMNS_MAX];
    columns(again);
    eilc_error_clear(&err);
    if (eilc_log_read(path, again, nc, N, Ts, NULL, &w, &rows, &err) != EILC_OK)
        fz_die("the log written back does not read", text, eilc_error_text(&err));
    if (rows != N || memcmp(v, w, sizeof(double) * (size_t)(N * nc)) != 0)
        fz_die("the log written back reads as other numbers", text, (const char *)data);
    free(v);
    free(w);
    free(text);
    return 0;
}

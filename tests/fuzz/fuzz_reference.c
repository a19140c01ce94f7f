/*
 * libFuzzer target for reference.file (cfg_reference.c: the bounded line reader, the RFC 4180
 * splitter of csv.c, the numbers), read through the loader as `eilc run` reads it: the input is
 * the CSV file, named by a small configuration. Its trial length N is the number of lines of
 * the input but a first one that begins with a letter or a quote (a line of names), clamped to
 * 2..4096, so that a well-formed input has the right N; nz is the number of fields of the first
 * line, 1..3 (nz = 1: the flexible joint; 2, 3: a linear plant with nz outputs).
 * Whatever the input:
 *   - the loader returns OK, or an error whose every line names the configuration file;
 *   - on success the effective configuration round trips (fz_check_effective_round_trip),
 *     there are N x nz finite samples, and the samples written back as a CSV (%.17g) load
 *     again to the same samples bit for bit.
 */
#include "fuzz_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static eilc_error err;

/* The configuration of N samples and nz components reading the CSV at csv; its path. */
static const char *write_config(long N, int nz, const char *csv)
{
    char text[1024];
    if (nz == 1)
        snprintf(text, sizeof text, "sampling: {N: %ld}\nreference: {file: '%s'}\n", N, csv);
    else
        snprintf(text, sizeof text,
                 "plant: {type: lti, A: [[0.5]], Bu: [[1]], Cy: [[1]], Cz: [%s]}\n"
                 "estimator: {R: 1}\nsampling: {N: %ld}\nreference: {file: '%s'}\n",
                 nz == 2 ? "[1], [-1]" : "[1], [-1], [2]", N, csv);
    return fz_put_file(2, "ref.yaml", text, strlen(text));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    long lines = 0;
    for (size_t i = 0; i < size; i++)
        lines += data[i] == '\n';
    if (size > 0 && data[size - 1] != '\n')
        lines++;
    if (size > 0 && (data[0] == '"' || ((data[0] | 0x20) >= 'a' && (data[0] | 0x20) <= 'z')))
        lines--;
    const long N = lines < 2 ? 2 : lines > 4096 ? 4096 : lines;
    int nz = 1;
    for (size_t i = 0; i < size && data[i] != '\n'; i++)
        nz += data[i] == ',';
    if (nz > 3)
        nz = 3;

    const char *csv = fz_put_file(1, "ref.csv", data, size);
    const char *path = write_config(N, nz, csv);
    eilc_config c;
    if (!fz_load_checked(&c, path, 2, "ref.yaml", NULL, 0))
        return 0;
    if (!c.reference_file.data || c.N != N)
        fz_die("a loaded reference without its samples", (const char *)data, NULL);
    const size_t n = (size_t)N * (size_t)nz;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(c.reference_file.data[i]))
            fz_die("a sample that is not finite", (const char *)data, NULL);

    /* the samples as a CSV of %.17g numbers read back to the same bits */
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        fz_die("open_memstream failed", NULL, NULL);
    for (size_t i = 0; i < n; i++)
        fprintf(f, "%.17g%c", c.reference_file.data[i], (int)(i % (size_t)nz) == nz - 1 ? '\n' : ',');
    fclose(f);
    double *first = malloc(n * sizeof *first);
    if (!first)
        fz_die("out of memory", NULL, NULL);
    memcpy(first, c.reference_file.data, n * sizeof *first);
    eilc_config_free(&c);
    fz_put_file(1, "ref.csv", text, len);
    path = write_config(N, nz, csv);
    eilc_error_clear(&err);
    if (eilc_config_load(&c, path, NULL, 0, &err) != EILC_OK)
        fz_die("the samples written back do not load", text, eilc_error_text(&err));
    if (memcmp(first, c.reference_file.data, n * sizeof *first) != 0)
        fz_die("the samples written back read as other numbers", text, (const char *)data);
    eilc_config_free(&c);
    free(first);
    free(text);
    return 0;
}

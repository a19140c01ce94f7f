/* What eilc's libFuzzer targets share (fuzz_common.h). */
#include "fuzz_common.h"

#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { NSLOTS = 4 };
static char paths[NSLOTS][256];
static char dir[200];

void fz_die(const char *what, const char *text, const char *more)
{
    fprintf(stderr, "fuzz: %s\n--- \n%s\n---\n%s\n", what, text ? text : "", more ? more : "");
    abort();
}

static void remove_files(void)
{
    for (int i = 0; i < NSLOTS; i++)
        if (paths[i][0])
            unlink(paths[i]);
    if (dir[0])
        rmdir(dir);
}

const char *fz_put_file(int slot, const char *name, const void *data, size_t size)
{
    if (slot < 0 || slot >= NSLOTS)
        fz_die("no such temporary file slot", NULL, NULL);
    if (!dir[0]) {
        const char *base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(dir, sizeof dir, "%s/eilc-fuzz-XXXXXX", base);
        if (!mkdtemp(dir))
            fz_die("cannot create the temporary folder", dir, NULL);
        atexit(remove_files);
    }
    char path[256];
    snprintf(path, sizeof path, "%s/%d-%s", dir, slot, name);
    if (strcmp(paths[slot], path) != 0 && paths[slot][0])
        unlink(paths[slot]);
    snprintf(paths[slot], sizeof paths[slot], "%s", path);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0 || (size > 0 && write(fd, data, size) != (ssize_t)size) || close(fd) != 0)
        fz_die("cannot write the temporary file", path, NULL);
    return paths[slot];
}

void fz_check_failure(eilc_status st, const eilc_error *err, const char *const *origins, int n)
{
    if (st != EILC_ERR_CONFIG && st != EILC_ERR_IO && st != EILC_ERR_NOMEM)
        fz_die("unexpected status", eilc_strerror(st), eilc_error_text(err));
    if (err->len == 0)
        fz_die("an error without a message", eilc_strerror(st), NULL);
    if (st != EILC_ERR_CONFIG)
        return;
    for (const char *line = eilc_error_text(err); line;) {
        bool named = false;
        for (int i = 0; i < n && !named; i++)
            named = strncmp(line, origins[i], strlen(origins[i])) == 0;
        if (!named)
            fz_die("a message line does not name its origin", line, eilc_error_text(err));
        line = strchr(line, '\n');
        line = line ? line + 1 : NULL;
    }
}

void fz_check_freed(const eilc_config *c, const eilc_error *err)
{
    static const eilc_config zero;
    if (memcmp(c, &zero, sizeof zero) != 0)
        fz_die("the configuration was not freed after a failed load", eilc_error_text(err), NULL);
}

char *fz_effective_text(const eilc_config *c)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        fz_die("open_memstream failed", NULL, NULL);
    if (eilc_config_write_effective(c, f) != EILC_OK)
        fz_die("eilc_config_write_effective failed", NULL, NULL);
    fclose(f);
    if (strlen(text) != len)
        fz_die("the effective configuration contains a NUL byte", text, NULL);
    return text;
}

void fz_check_effective_round_trip(const eilc_config *c, int slot, const char *name)
{
    static eilc_error err;
    char *text = fz_effective_text(c);
    const char *path = fz_put_file(slot, name, text, strlen(text));
    eilc_config again;
    eilc_error_clear(&err);
    if (eilc_config_load(&again, path, NULL, 0, &err) != EILC_OK)
        fz_die("the effective configuration does not load", text, eilc_error_text(&err));
    char *text2 = fz_effective_text(&again);
    eilc_config_free(&again);
    if (strcmp(text, text2) != 0)
        fz_die("the effective configuration does not reproduce itself", text, text2);
    free(text2);
    free(text);
}

bool fz_load_checked(eilc_config *c, const char *path, int slot, const char *name,
                     const char *const *ov, int nov)
{
    static eilc_error err;
    eilc_error_clear(&err);
    eilc_status st = eilc_config_load(c, path, ov, nov, &err);
    if (st != EILC_OK) {
        const char *origins[] = {path, "--set "};
        fz_check_failure(st, &err, origins, 2);
        fz_check_freed(c, &err);
        return false;
    }
    fz_check_effective_round_trip(c, slot, name);
    return true;
}

void fz_load_text(eilc_config *c, int slot, const char *name, const char *yaml)
{
    eilc_error err = EILC_ERROR_INIT;
    if (eilc_config_load(c, fz_put_file(slot, name, yaml, strlen(yaml)), NULL, 0, &err) !=
        EILC_OK)
        fz_die("the target's own configuration does not load", yaml, eilc_error_text(&err));
    eilc_error_free(&err);
}

static bool same_number(double a, double b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

void fz_check_same_results(const eilc_results *a, const eilc_results *b, bool skip_rho0,
                           const char *what)
{
    if (a->ncases != b->ncases || a->run0 != b->run0 || a->runs != b->runs ||
        a->iterations != b->iterations)
        fz_die("results of different shapes", what, NULL);
    for (int c = 0; c < a->ncases; c++)
        for (long m = a->run0; m < a->run0 + a->runs; m++) {
            size_t r = eilc_results_run(a, c, m);
            if (a->done[r] != b->done[r])
                fz_die("a run is done in one table and not in the other", what, NULL);
            if (!a->done[r])
                continue;
            for (long k = 0; k < a->iterations; k++) {
                size_t i = eilc_results_index(a, c, m, k);
                if ((!(skip_rho0 && k == 0) && !same_number(a->rho[i], b->rho[i])) ||
                    !same_number(a->rmse[i], b->rmse[i]) ||
                    !same_number(a->rmse_est[i], b->rmse_est[i]))
                    fz_die("a number did not read back", what, NULL);
            }
        }
}

void fz_results_config(eilc_config *c)
{
    fz_load_text(c, 3, "results.yaml",
                 "sampling: {N: 50}\n"
                 "reference: {fir_length: 10}\n"
                 "ilc: {iterations: 5}\n"
                 "montecarlo: {runs: 3}\n"
                 "cases:\n"
                 "  - {name: Test 1}\n  - {name: Test 2}\n  - {name: Test 3}\n"
                 "  - {name: Test 4}\n  - {name: Test 5}\n  - {name: We 30}\n"
                 "  - {name: We1}\n  - {name: We2}\n  - {name: a}\n  - {name: covariance}\n"
                 "  - {name: covariance scaled}\n  - {name: identity}\n"
                 "  - {name: identity We}\n  - {name: identity We 64}\n  - {name: kf}\n"
                 "  - {name: kf identity}\n  - {name: matrix Wu}\n  - {name: scaled}\n"
                 "  - {name: unscaled}\n  - {name: default}\n"
                 "  - {name: \"#1\"}\n  - {name: \"a,b\"}\n  - {name: \" q\\\"\"}\n"
                 "  - {name: \"# incomplete\"}\n");
}

eilc_status fz_read_results(const char *path, const eilc_config *c, int flags, eilc_results *res,
                            eilc_csv_read_info *info, eilc_error *err)
{
    if (eilc_results_alloc(res, c, 0, 3) != EILC_OK)
        fz_die("out of memory", NULL, NULL);
    eilc_error_clear(err);
    return eilc_csv_read_results(path, c, res, flags, info, err);
}

const char *fz_write_results(int slot, const char *name, const eilc_config *c,
                             const eilc_results *res)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f || eilc_csv_write_results(f, c, res) != EILC_OK)
        fz_die("cannot write the results", NULL, NULL);
    fclose(f);
    const char *path = fz_put_file(slot, name, text, len);
    free(text);
    return path;
}

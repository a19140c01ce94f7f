/*
 * libFuzzer target for the configuration loader (config.c, yamltree.c): tools/fuzz.sh builds it
 * with AddressSanitizer and UBSan and runs it on a corpus seeded with the repository's YAML files.
 *
 * Each input is written to a temporary file and loaded with eilc_config_load() — with, when the
 * input's first line contains '=', that line as one `--set` override. Whatever the input:
 *   - the loader returns OK, or a configuration / I/O / out-of-memory error with a message in
 *     which every line starts with the file name or with "--set " (the origin of the problem),
 *     and leaves the configuration freed (zeroed);
 *   - on success, the effective configuration (eilc_config_write_effective) written to memory
 *     and loaded again from the same file name loads without error and is written back to the
 *     identical text (the round trip `eilc run OUT.effective.yaml` relies on).
 * A violation aborts (a crash for libFuzzer); leaks are reported by LeakSanitizer.
 */
#include "eilc/config.h"
#include "eilc/error.h"

#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char path[256];
static int fd = -1;
static eilc_error err; /* reused across inputs; cleared before each */

static void remove_file(void)
{
    if (path[0])
        unlink(path);
}

static void die(const char *what, const char *text, const char *more)
{
    fprintf(stderr, "fuzz_config: %s\n--- \n%s\n---\n%s\n", what, text ? text : "",
            more ? more : "");
    abort();
}

/* Make the temporary file (on a RAM disk when there is one) hold exactly data[0..size). */
static void put_file(const void *data, size_t size)
{
    if (fd < 0) {
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(path, sizeof path, "%s/eilc-fuzz-XXXXXX", dir);
        fd = mkstemp(path);
        if (fd < 0)
            die("cannot create the temporary file", path, NULL);
        atexit(remove_file);
    }
    if (ftruncate(fd, 0) != 0 || (size > 0 && pwrite(fd, data, size, 0) != (ssize_t)size))
        die("cannot write the temporary file", path, NULL);
}

/* The effective configuration as a malloc'd string. */
static char *effective_text(const eilc_config *c)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        die("open_memstream failed", NULL, NULL);
    if (eilc_config_write_effective(c, f) != EILC_OK)
        die("eilc_config_write_effective failed", NULL, NULL);
    fclose(f);
    if (strlen(text) != len)
        die("the effective configuration contains a NUL byte", text, NULL);
    return text;
}

/* A failed load: a known code, a message whose every line names its origin, c zeroed. */
static void check_failure(eilc_status st, const eilc_config *c)
{
    if (st != EILC_ERR_CONFIG && st != EILC_ERR_IO && st != EILC_ERR_NOMEM)
        die("unexpected status", eilc_strerror(st), eilc_error_text(&err));
    if (err.len == 0)
        die("an error without a message", eilc_strerror(st), NULL);
    if (st == EILC_ERR_CONFIG) {
        size_t plen = strlen(path);
        for (const char *line = eilc_error_text(&err); line;) {
            if (strncmp(line, path, plen) != 0 && strncmp(line, "--set ", 6) != 0)
                die("a message line names neither the file nor an override", line, eilc_error_text(&err));
            line = strchr(line, '\n');
            line = line ? line + 1 : NULL;
        }
    }
    static const eilc_config zero;
    if (memcmp(c, &zero, sizeof zero) != 0)
        die("the configuration was not freed after a failed load", eilc_error_text(&err), NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    put_file(data, size);

    /* the first line as an override when it looks like one */
    const uint8_t *nl = memchr(data, '\n', size);
    size_t first = nl ? (size_t)(nl - data) : size;
    char *override = NULL;
    const char *overrides[1];
    int noverrides = 0;
    if (memchr(data, '=', first)) {
        override = malloc(first + 1);
        if (!override)
            return 0;
        memcpy(override, data, first);
        override[first] = '\0';
        overrides[0] = override;
        noverrides = 1;
    }

    eilc_config c;
    eilc_error_clear(&err);
    eilc_status st = eilc_config_load(&c, path, overrides, noverrides, &err);
    if (st != EILC_OK) {
        check_failure(st, &c);
        free(override);
        return 0;
    }
    char *text = effective_text(&c);
    eilc_config_free(&c);

    /* the round trip: the effective text, loaded from the same file name, writes itself */
    put_file(text, strlen(text));
    eilc_error_clear(&err);
    st = eilc_config_load(&c, path, NULL, 0, &err);
    if (st != EILC_OK)
        die("the effective configuration does not load", text, eilc_error_text(&err));
    char *again = effective_text(&c);
    eilc_config_free(&c);
    if (strcmp(text, again) != 0)
        die("the effective configuration does not reproduce itself", text, again);

    free(again);
    free(text);
    free(override);
    return 0;
}

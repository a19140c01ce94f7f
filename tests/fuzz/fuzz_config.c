/*
 * libFuzzer target for the configuration loader (config_load.c, yamltree.c, the section
 * readers): tools/fuzz.sh builds it with AddressSanitizer and UBSan and runs it on a corpus
 * seeded with the repository's YAML files.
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
#include "fuzz_common.h"

#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fz_put_file(0, "config.yaml", data, size);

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
    if (fz_load_checked(&c, path, 0, "config.yaml", overrides, noverrides))
        eilc_config_free(&c);
    free(override);
    return 0;
}

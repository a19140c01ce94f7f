/*
 * libFuzzer target for `--set PATH=VALUE` (cfg_override.c: the key path, VALUE's own YAML tree
 * and its splice into the document) on two fixed configurations, the paper's joint and a
 * linear plant with cases: each line of the input (at most 8) is one override, applied in
 * order. Whatever the input, for either configuration:
 *   - the loader returns OK, or an error whose every line names the file or an override
 *     ("--set "), and leaves the configuration freed;
 *   - on success the effective configuration loads and writes itself again.
 */
#include "fuzz_common.h"

#include <stdlib.h>
#include <string.h>

static const char joint_yaml[] =
    "plant: {Jm: 5.0e-3, x0: [0, 0, 0, 0]}\n"
    "sampling: {N: 100}\n"
    "reference: {amplitude: 0.25, fir_length: 10, fir_passes: 4}\n"
    "ilc: {iterations: 3, solver: riccati}\n"
    "cases:\n"
    "  - {name: Test 1, Wu: 0.1, lambda: 1}\n"
    "  - {name: Test 2, Wu: 0.01}\n"
    "output: {csv: out.csv}\n";

static const char lti_yaml[] =
    "plant:\n"
    "  type: lti\n"
    "  A: [[0.9, 0.2], [-0.2, 0.7]]\n"
    "  Bu: [[0.0], [0.1]]\n"
    "  Cy: [[1.0, 0.5]]\n"
    "  Cz: [[0.25, 1.0]]\n"
    "  process_noise_cov: [1e-4, 1e-4]\n"
    "estimator: {type: kf, R: 1e-3}\n"
    "sampling: {N: 60}\n"
    "reference: {amplitude: [0.5], fir_length: 5}\n"
    "cases: [{name: a, Wu: [[0.1]]}, {name: b, weighting: identity, We: 2}]\n";

static void load_with(const char *yaml, const char *name, const char *const *ov, int nov)
{
    eilc_config c;
    if (fz_load_checked(&c, fz_put_file(0, name, yaml, strlen(yaml)), 0, name, ov, nov))
        eilc_config_free(&c);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    if (size > 0)
        memcpy(text, data, size);
    text[size] = '\0';
    const char *ov[8];
    int nov = 0;
    for (char *line = text; line && nov < 8;) {
        char *nl = strchr(line, '\n');
        if (nl)
            *nl = '\0';
        ov[nov++] = line;
        line = nl ? nl + 1 : NULL;
    }
    load_with(joint_yaml, "joint.yaml", ov, nov);
    load_with(lti_yaml, "lti.yaml", ov, nov);
    free(text);
    return 0;
}

/*
 * What eilc's libFuzzer targets share (tools/fuzz.sh builds each tests/fuzz/fuzz_*.c with this
 * file and the library, with AddressSanitizer and UBSan): temporary files for the input, the
 * checks every parser's failure must pass, the effective configuration's round trip, and the
 * comparison of results tables. A violated check aborts, which libFuzzer reports as a crash.
 */
#ifndef EILC_FUZZ_COMMON_H
#define EILC_FUZZ_COMMON_H

#include "config/config.h"
#include "eilc/error.h"
#include "experiment/results.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/** The libFuzzer entry point every target defines. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/** Print what failed (and two texts) and abort. */
void fz_die(const char *what, const char *text, const char *more) __attribute__((noreturn));

/** A temporary file (one per slot 0..3, on a RAM disk when there is one, removed at exit) that
 *  holds exactly data[0..size); its path. name ends the path (e.g. "ref.csv"). */
const char *fz_put_file(int slot, const char *name, const void *data, size_t size);

/** A failed load or read: a known code, a message, and every line of it starting with one of
 *  the origins (file names, "--set "); n origins. */
void fz_check_failure(eilc_status st, const eilc_error *err, const char *const *origins, int n);

/** A failed eilc_config_load leaves c zeroed. */
void fz_check_freed(const eilc_config *c, const eilc_error *err);

/** The effective configuration of c as a malloc'd string. */
char *fz_effective_text(const eilc_config *c);

/** The round trip `eilc run OUT.effective.yaml` relies on: c's effective text, loaded from the
 *  file at slot (same name), loads and writes itself again. */
void fz_check_effective_round_trip(const eilc_config *c, int slot, const char *name);

/** Load the file at slot (its path is path) with the overrides into c, as the targets check
 *  it: a failure passes fz_check_failure (its origins: the file and "--set ") and
 *  fz_check_freed, and false is returned; a success passes fz_check_effective_round_trip (which
 *  rewrites the file), and true is returned with c loaded (the caller frees it). */
bool fz_load_checked(eilc_config *c, const char *path, int slot, const char *name,
                     const char *const *ov, int nov);

/** Load a configuration from YAML text (via the file at slot); aborts if it does not load. */
void fz_load_text(eilc_config *c, int slot, const char *name, const char *yaml);

/** The configuration the results and journal targets read into: the case names of the
 *  repository's results CSVs (tests/golden/expected, tests/reference) and names a reader could
 *  misread ("#1", "a,b", " q\"", "# incomplete"), K = 5 (6 rows per run, as the golden runs),
 *  runs 0..2. */
void fz_results_config(eilc_config *c);

/** Read path with eilc_csv_read_results (flags) into a new table of c's runs 0..2. */
eilc_status fz_read_results(const char *path, const eilc_config *c, int flags, eilc_results *res,
                            eilc_csv_read_info *info, eilc_error *err);

/** res written by eilc_csv_write_results into the file at slot (name); its path. */
const char *fz_write_results(int slot, const char *name, const eilc_config *c,
                             const eilc_results *res);

/** a and b hold the same runs and numbers: done flags equal, every value of a done run equal
 *  bit for bit (NaN equal to NaN of any sign or payload), rho at k = 0 left out when
 *  skip_rho0 (the writer writes 100 there, docs/definition.md §4, whatever was read). */
void fz_check_same_results(const eilc_results *a, const eilc_results *b, bool skip_rho0,
                           const char *what);

#endif

/**
 * @file keydiff.h
 * @brief The keys whose values differ between two effective configurations: what a refusal to
 *        resume names (batch.c), so that the user sees which --set or edit made the
 *        configuration another one.
 *
 * The texts are YAML as eilc_config_write_effective writes it: block mappings indented by two
 * blanks, lists of mappings (`cases`) and of rows (matrices) as `- ` items, every value on its
 * key's line. A leaf's path is written as --set takes it: `ilc.lambda`, `cases[1].Wu`,
 * `cases[0].estimator.type`, `plant.A[1]` (the row of a matrix). The keys that do not enter the
 * configuration hash (config_write.c: montecarlo.runs and output.*) are left out.
 */
#ifndef EILC_KEYDIFF_H
#define EILC_KEYDIFF_H

#include <stddef.h>

/**
 * Compare the effective text `was` (read from a file) with `now`: into buf (NUL-terminated,
 * truncated to cap, with ", ..." when it is cut), one line per key that differs, each
 * `  PATH: VALUE_WAS in WHERE, VALUE_NOW now` (`(not set)` for a key one of them lacks), in the
 * order of `now` and then of the keys only `was` has; at most max_lines lines, then a line
 * `  ... and M more`. Returns the number of keys that differ, or -1 when memory runs out (buf
 * then empty).
 */
int eilc_keydiff(const char *was, const char *now, const char *where, int max_lines, char *buf,
                 size_t cap);

#endif

/* Helpers shared by the cmocka tests: temporary files, running the real binary, comparisons. */
#ifndef EILC_TESTUTIL_H
#define EILC_TESTUTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

/** Write text to a new file in a fresh temporary directory; returns its path (static buffer
 *  per call slot: copy it if you need more than 8 at once). */
const char *tu_write_temp(const char *name, const char *text);

/** A fresh temporary directory (created, path returned in a static buffer slot), inside the
 *  program's own root under $TMPDIR (or /tmp), which is removed with everything in it when the
 *  program exits. */
const char *tu_temp_dir(void);

/** Run a shell command; capture stdout+stderr (merged) into out (NUL-terminated, truncated to
 *  cap). Returns the exit status (or -1 if it could not run / was killed). */
int tu_run(char *out, size_t cap, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/** The effective file beside the results CSV csv (OUT.csv -> OUT.effective.yaml), read whole
 *  (malloc'd; NULL if missing). */
char *tu_read_effective(const char *csv);

/** Make effective (an effective file) describe the results CSV csv as eilc's writer would after
 *  a run that left csv so: its `# csv-sha256:` and `# csv-bytes:` lines set to what sha256sum
 *  and stat say of csv (tools independent of eilc), and, when completeness is not NULL, its
 *  `# complete: ...` or `# incomplete: ...` line replaced by that line (without the newline).
 *  For tests that build an interrupted batch's files by hand. Returns the shell's status. */
int tu_restate_csv(const char *csv, const char *effective, const char *completeness);

/** Split one CSV line into at most max fields in place (RFC 4180 quotes; stops at CR/LF).
 *  Written apart from src/csv.c, so that the tests read eilc's files independently. */
int tu_split_csv(char *line, char **fields, int max);

/** The parts of a rule file's first line `# expect: a | b | c` (trimmed, into buf), at most
 *  max; fails the test if the line is missing or empty. Returns the count. */
int tu_read_expect(const char *path, char *buf, size_t cap, const char **parts, int max);

/** Read a whole file into a malloc'd NUL-terminated buffer (NULL if missing). */
char *tu_read_file(const char *path);

/** |a - b| <= tol * max(1, |a|, |b|) ... relative with an absolute floor of tol. */
int tu_close(double a, double b, double tol);

/** max_i |a_i - b_i| / max(max_i |b_i|, tiny). */
double tu_rel_diff(const double *a, const double *b, size_t n);

/** Deterministic uniform in [-1, 1) for test data (xorshift on a caller-held state). */
double tu_uniform(uint64_t *state);

#define assert_close(a, b, tol)                                                                    \
    do {                                                                                           \
        double tu_a_ = (a), tu_b_ = (b), tu_t_ = (tol);                                            \
        if (!tu_close(tu_a_, tu_b_, tu_t_))                                                        \
            fail_msg("%s = %.17g, %s = %.17g, differ by more than %.3g (relative)", #a, tu_a_, #b, \
                     tu_b_, tu_t_);                                                                \
    } while (0)

#endif

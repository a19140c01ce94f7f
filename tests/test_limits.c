/*
 * Bounded inputs (issue 15): every file eilc reads is read within a limit a real
 * configuration never meets, and a file past it is refused as a configuration error naming the
 * file and the limit, before the memory or the time it would take is spent.
 *   - YAML aliases: the expanded tree is bounded in bytes (YT_MAX_BYTES), nodes and depth; the
 *     issue's 1 MiB file of aliases to a large scalar is refused within that memory, and a
 *     document of as many anchors as aliases is read in linear time;
 *   - the configuration file: a regular file of at most 16 MiB; a FIFO (which would block the
 *     loader), /dev/zero (which has no end) and a directory are refused for what they are;
 *   - reference.file: a regular file, lines of at most 4096 bytes, at most (N + 1) such lines;
 *     /dev/zero (a line that grew until memory ran out, then "0 rows") and a file without a
 *     line end are refused with the real reason;
 *   - the results readers (merge, --resume): regular files only, lines of at most
 *     EILC_CSV_LINE_MAX bytes (a comment may be longer), no NUL byte in a row, only numbers
 *     eilc writes.
 * Through the binary as well: exit 2, nothing written, no hang.
 */
#include "testutil.h"
#include "testcfg.h"

#include "config/config.h"
#include "eilc/error.h"
#include "base/yamltree.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define BIN EILC_BINARY

/* ------------------------------------------------------------------------------------------ */
/* Helpers                                                                                     */

static void assert_contains(const char *text, const char *part)
{
    if (!strstr(text, part))
        fail_msg("expected the message to contain\n  [%s]\nbut it is\n  [%s]", part, text);
}

/* A growing text buffer for generated files. */
typedef struct {
    char *s;
    size_t n, cap;
} text_buf;

static void put(text_buf *t, const char *s, size_t n)
{
    if (t->n + n + 1 > t->cap) {
        t->cap = 2 * (t->n + n + 1);
        t->s = realloc(t->s, t->cap);
        assert_non_null(t->s);
    }
    memcpy(t->s + t->n, s, n);
    t->n += n;
    t->s[t->n] = '\0';
}

static void puts_buf(text_buf *t, const char *s)
{
    put(t, s, strlen(s));
}

static void repeat(text_buf *t, const char *s, size_t times)
{
    for (size_t i = 0; i < times; i++)
        puts_buf(t, s);
}

/* Peak resident memory of this process so far [bytes]. */
static size_t peak_rss(void)
{
    struct rusage u;
    assert_int_equal(getrusage(RUSAGE_SELF, &u), 0);
    return (size_t)u.ru_maxrss * 1024;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Load path; must fail with EILC_ERR_CONFIG (exit status 2) and a message holding part. The
 * message is returned in err (free it). */
static void load_refused(const char *path, const char *const *ov, int nov, const char *part,
                         eilc_error *err)
{
    eilc_config c;
    eilc_error_clear(err);
    eilc_status st = eilc_config_load(&c, path, ov, nov, err);
    if (st != EILC_ERR_CONFIG)
        fail_msg("%s: expected EILC_ERR_CONFIG, got %d; message:\n%s", path, st,
                 eilc_error_text(err));
    assert_int_equal(eilc_exit_status(st), 2);
    assert_null(c.cases);
    assert_contains(eilc_error_text(err), part);
}

/* Load path; must succeed. */
static void load_loads(const char *path)
{
    eilc_config c;
    eilc_error err = EILC_ERROR_INIT;
    eilc_status st = eilc_config_load(&c, path, NULL, 0, &err);
    if (st != EILC_OK)
        fail_msg("%s: expected to load, got %d:\n%s", path, st, eilc_error_text(&err));
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* ------------------------------------------------------------------------------------------ */
/* YAML aliases                                                                                */

/* The input: a 1 MiB file with 4000 aliases to an anchored scalar of 256 KiB (1 GB
 * expanded) is refused at the alias that crosses 64 MiB, and the load takes about that much
 * memory (before the bound it took the whole 1 GB, and then reported a type error; an input
 * a little larger met the OOM killer). */
static void test_alias_bytes_bounded(void **state)
{
    (void)state;
    text_buf t = {0};
    puts_buf(&t, "plant: {Jm: &big \"");
    repeat(&t, "0123456789abcdef", 256 * 1024 / 16);
    puts_buf(&t, "\"}\noutput: {csv: [*big");
    repeat(&t, ", *big", 3999);
    puts_buf(&t, "]}\n");
    assert_true(t.n > 256 * 1024 && t.n < 1 << 20);
    const char *path = tu_write_temp("bomb.yaml", t.s);
    size_t before = peak_rss();
    eilc_error err = EILC_ERROR_INIT;
    char where[4200];
    /* the anchor and 254 copies take 255 x 262 257 bytes (63.8 MiB): the 255th alias crosses */
    snprintf(where, sizeof where,
             "%s:2:%d: the document, its aliases expanded, takes more than 64 MiB", path,
             16 + 254 * 6);
    load_refused(path, NULL, 0, where, &err);
    size_t grown = peak_rss() - before;
    if (grown > (size_t)160 << 20)
        fail_msg("the refused load grew the peak memory by %zu MiB", grown >> 20);
    unlink(path);
    eilc_error_free(&err);
    free(t.s);
}

/* A "billion laughs": a string of len bytes, then eight levels of lists of 8 aliases of the
 * level below (8^8 copies of the string). */
static void laughs(text_buf *t, size_t len)
{
    puts_buf(t, "plant:\n  Jm: &l0 \"");
    repeat(t, "x", len);
    puts_buf(t, "\"\n");
    for (int l = 1; l <= 8; l++) {
        char line[64];
        snprintf(line, sizeof line, "  k%d: &l%d [*l%d", l, l, l - 1);
        puts_buf(t, line);
        snprintf(line, sizeof line, ", *l%d", l - 1);
        repeat(t, line, 7);
        puts_buf(t, "]\n");
    }
}

/* Variants: many small copies (a "billion laughs" of 1 KB strings), a scalar of 32 MiB itself
 * aliased twice, and the other limits: nodes, nesting through an alias. */
static void test_alias_variants(void **state)
{
    (void)state;
    eilc_error err = EILC_ERROR_INIT;
    /* eight levels of 8 aliases of a 1000-byte string: 16 million copies, reached in bytes */
    text_buf t = {0};
    laughs(&t, 1000);
    load_refused(tu_write_temp("laughs.yaml", t.s), NULL, 0, "takes more than 64 MiB", &err);
    t.n = 0;
    /* the same with empty strings: the node limit comes first */
    laughs(&t, 0);
    load_refused(tu_write_temp("nodes.yaml", t.s), NULL, 0, "more than 250000 nodes", &err);
    t.n = 0;

    /* a scalar of 12 MiB (a file under the 16 MiB limit) aliased: the anchor and four copies
     * take 60 MiB, the fifth copy crosses the limit */
    puts_buf(&t, "plant: {Jm: &s \"");
    repeat(&t, "0123456789abcdef", (12u << 20) / 16);
    puts_buf(&t, "\"}\noutput: {csv: [*s, *s, *s, *s, *s, *s]}\n");
    const char *twelve = tu_write_temp("twelve.yaml", t.s);
    load_refused(twelve, NULL, 0, ":2:32: the document, its aliases expanded, takes more than 64 MiB",
                 &err);
    unlink(twelve);
    t.n = 0;

    /* 199 levels of nesting, aliased one level deeper than the limit */
    puts_buf(&t, "plant: {Jm: &deep ");
    repeat(&t, "[", 198);
    repeat(&t, "]", 198);
    puts_buf(&t, "}\noutput: {csv: [[*deep]]}\n");
    load_refused(tu_write_temp("deep.yaml", t.s), NULL, 0,
                 ":2:17: nesting deeper than 200 levels (through an alias)", &err);
    eilc_error_free(&err);
    free(t.s);
}

/* Aliases within the limits are copies, and an anchor defined again names its newer node (the
 * anchors are a hash table now): `*x` after `&x 0.1` and `&x 0.2` is 0.2. */
static void test_alias_redefined(void **state)
{
    (void)state;
    eilc_config c;
    eilc_error err = EILC_ERROR_INIT;
    const char *path = tu_write_temp("redefined.yaml", "plant: {Jm: &x 0.25, Ja: *x, k1: &x 3, "
                                                       "k3: *x, d: &y 0.5}\n"
                                                       "controller: {kp: *y}\n"
                                                       "sampling: {Ts: &x 0.002}\n"
                                                       "estimator: {Q: *x}\n");
    assert_int_equal(eilc_config_load(&c, path, NULL, 0, &err), EILC_OK);
    assert_true(tu_joint(&c)->plant.Jm == 0.25 && tu_joint(&c)->plant.Ja == 0.25);
    assert_true(tu_joint(&c)->plant.k1 == 3 && tu_joint(&c)->plant.k3 == 3);
    assert_true(tu_joint(&c)->kp == 0.5);
    assert_true(c.filter.Q[0] == 0.002);
    eilc_config_free(&c);
    eilc_error_free(&err);
}

/* As many anchors as aliases: 100 000 of each, every alias naming the first anchor, is read in
 * linear time (a linear search of the anchors for each alias took 50 s; now well under 1 s,
 * and under 10 s with the sanitizers). */
static void test_many_anchors_linear(void **state)
{
    (void)state;
    text_buf t = {0};
    puts_buf(&t, "plant: {Jm: [");
    for (int i = 0; i < 100000; i++) {
        char item[32];
        snprintf(item, sizeof item, "%s&a%d 0", i ? ", " : "", i);
        puts_buf(&t, item);
    }
    puts_buf(&t, "], Ja: [*a0");
    repeat(&t, ", *a0", 99999);
    puts_buf(&t, "]}\n");
    const char *path = tu_write_temp("anchors.yaml", t.s);
    eilc_error err = EILC_ERROR_INIT;
    double t0 = now();
    load_refused(path, NULL, 0, "plant.Jm: [list of 100000]: expected a number", &err);
    double secs = now() - t0;
    if (secs > 10)
        fail_msg("100000 anchors and aliases took %.1f s", secs);
    unlink(path);
    eilc_error_free(&err);
    free(t.s);
}


/* A mapping of 10^5 keys: each duplicate names the line of its first definition, and the check
 * is not pairwise (it was: 120000 keys took a minute). */
static void test_many_keys(void **state)
{
    (void)state;
    text_buf t = {0};
    puts_buf(&t, "plant:\n");
    for (int i = 0; i < 100000; i++)
        puts_buf(&t, i % 2 ? "  Ja: 1\n" : "  Jm: 1\n");
    const char *path = tu_write_temp("many_keys.yaml", t.s);
    eilc_error err = EILC_ERROR_INIT;
    double t0 = now();
    load_refused(path, NULL, 0, ":4:3: plant.Jm: duplicate key (first defined at line 2, column 3)",
                 &err);
    double secs = now() - t0;
    assert_contains(eilc_error_text(&err),
                    ":5:3: plant.Ja: duplicate key (first defined at line 3, column 3)");
    /* every key after the first two is a duplicate: those shown and those counted are 99998 */
    const char *text = eilc_error_text(&err), *more = strstr(text, "... and ");
    long shown = 0, hidden = 0;
    for (const char *p = text; (p = strstr(p, ": duplicate key (first defined at line ")); p++)
        shown++;
    assert_non_null(more);
    assert_int_equal(sscanf(more, "... and %ld more problems not shown", &hidden), 1);
    assert_int_equal(shown + hidden, 99998);
    if (secs > 10)
        fail_msg("100000 keys took %.1f s", secs);
    unlink(path);
    eilc_error_free(&err);
    free(t.s);
}

/* ------------------------------------------------------------------------------------------ */
/* The configuration file                                                                      */

/* A FIFO with no writer (the load used to wait for one forever: alarm() fails the test if it
 * still does), /dev/zero, a directory: refused by their kind, before anything is read. */
static void test_config_not_regular(void **state)
{
    (void)state;
    eilc_error err = EILC_ERROR_INIT;
    char fifo[4200];
    snprintf(fifo, sizeof fifo, "%s/config.yaml", tu_temp_dir());
    assert_int_equal(mkfifo(fifo, 0600), 0);
    alarm(20);
    load_refused(fifo, NULL, 0, ": cannot read the configuration file: it is a FIFO (a pipe), not "
                 "a regular file", &err);
    alarm(0);
    assert_int_equal(strncmp(eilc_error_text(&err), fifo, strlen(fifo)), 0);
    load_refused("/dev/zero", NULL, 0, "/dev/zero: cannot read the configuration file: it is a "
                 "character device, not a regular file", &err);
    const char *dir = tu_temp_dir();
    load_refused(dir, NULL, 0, "cannot read the configuration file: it is a directory, not a "
                 "regular file", &err);
    eilc_error_free(&err);
}

/* 16 MiB is the limit: a file of exactly that loads, one byte more is refused by its size
 * (stat, before reading), and so is a sparse file of 8 GiB at once. */
static void test_config_size_limit(void **state)
{
    (void)state;
    char path[4200];
    snprintf(path, sizeof path, "%s/big.yaml", tu_temp_dir());
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("{}\n", f);
    for (long i = 3; i < 16L << 20; i++)
        fputc(i % 64 == 63 ? '\n' : ' ', f);
    assert_int_equal(fclose(f), 0);
    load_loads(path);
    eilc_error err = EILC_ERROR_INIT;
    f = fopen(path, "a");
    fputc(' ', f);
    assert_int_equal(fclose(f), 0);
    load_refused(path, NULL, 0, "big.yaml: is 16777217 bytes, larger than 16 MiB; not a "
                 "configuration file", &err);
    assert_int_equal(truncate(path, 8LL << 30), 0);
    double t0 = now();
    load_refused(path, NULL, 0, "is 8589934592 bytes, larger than 16 MiB", &err);
    assert_true(now() - t0 < 1);
    unlink(path);
    eilc_error_free(&err);
}

/* ------------------------------------------------------------------------------------------ */
/* reference.file                                                                              */

/* A configuration of N samples whose reference.file is `file` (relative names resolve against
 * dir). */
static const char *reference_config_n(const char *dir, const char *file, long N)
{
    static char path[4200];
    snprintf(path, sizeof path, "%s/ref.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "sampling: {N: %ld}\nreference: {file: %s}\n", N, file);
    assert_int_equal(fclose(f), 0);
    return path;
}

static const char *reference_config(const char *dir, const char *file)
{
    return reference_config_n(dir, file, 3);
}

/* dir/name (a static buffer). */
static const char *in_dir(const char *dir, const char *name)
{
    static char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return path;
}

static void write_file(const char *dir, const char *name, const char *text, size_t n)
{
    FILE *f = fopen(in_dir(dir, name), "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* The input, /dev/zero, and the other files that are not regular files. */
static void test_reference_not_regular(void **state)
{
    (void)state;
    char dir[2048];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    eilc_error err = EILC_ERROR_INIT;
    load_refused(reference_config(dir, "/dev/zero"), NULL, 0,
                 ":2:19: reference.file: /dev/zero: /dev/zero: is a character device, not a "
                 "regular file",
                 &err);
    assert_int_equal(mkfifo(in_dir(dir, "r.csv"), 0600), 0);
    alarm(20);
    load_refused(reference_config(dir, "r.csv"), NULL, 0, "r.csv: is a FIFO (a pipe), not a "
                 "regular file", &err);
    alarm(0);
    load_refused(reference_config(dir, "."), NULL, 0, "is a directory, not a regular file", &err);
    eilc_error_free(&err);
}

/* Lines: 4096 bytes (without the line end, LF or CRLF) are read, 4097 are refused at that
 * line, and so is a file of NUL bytes without a line end (a copy of /dev/zero), without
 * reading it all. */
static void test_reference_line_limit(void **state)
{
    (void)state;
    char dir[2048];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    text_buf t = {0};
    /* a quoted name of 4096 bytes with its quotes, then 3 rows; CRLF */
    puts_buf(&t, "\"");
    repeat(&t, "n", 4094);
    puts_buf(&t, "\"\r\n1\r\n2\r\n3\r\n");
    write_file(dir, "r.csv", t.s, t.n);
    eilc_config c;
    eilc_error err = EILC_ERROR_INIT;
    assert_int_equal(eilc_config_load(&c, reference_config(dir, "r.csv"), NULL, 0, &err),
                     EILC_OK);
    assert_true(c.reference_file.data[0] == 1 && c.reference_file.data[2] == 3);
    eilc_config_free(&c);
    /* a row of 4097 bytes: "1" and 4096 blanks */
    t.n = 0;
    puts_buf(&t, "1\n1");
    repeat(&t, " ", 4096);
    puts_buf(&t, "\n3\n");
    write_file(dir, "r.csv", t.s, t.n);
    load_refused(reference_config(dir, "r.csv"), NULL, 0,
                 "r.csv:2: longer than 4096 bytes (a line end missing?); a row holds nz = 1 number",
                 &err);
    /* 1 MiB of NUL bytes, for N = 1000 (a file of up to 4 MB) */
    char *zeros = calloc(1, 1 << 20);
    assert_non_null(zeros);
    write_file(dir, "r.csv", zeros, 1 << 20);
    free(zeros);
    load_refused(reference_config_n(dir, "r.csv", 1000), NULL, 0, "r.csv:1: longer than 4096 bytes",
                 &err);
    unlink(in_dir(dir, "r.csv"));
    eilc_error_free(&err);
    free(t.s);
}

/* The file: at most N + 1 lines of 4096 bytes and their line ends, 3 x 4098 bytes for N = 3
 * (the limit is told by its size before it is read: a sparse file of 8 GiB is refused at
 * once); empty lines at the end count. */
static void test_reference_file_limit(void **state)
{
    (void)state;
    char dir[2048];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    eilc_error err = EILC_ERROR_INIT;
    text_buf t = {0};
    puts_buf(&t, "1\n2\n3\n");
    repeat(&t, "\n", 4 * 4098 - 6);
    write_file(dir, "r.csv", t.s, t.n); /* 16 392 bytes: the limit */
    load_loads(reference_config(dir, "r.csv"));
    puts_buf(&t, "\n");
    write_file(dir, "r.csv", t.s, t.n);
    load_refused(reference_config(dir, "r.csv"), NULL, 0,
                 "r.csv: is 16393 bytes; a reference of sampling.N = 3 rows has at most 16392 (a "
                 "line of names and N lines of at most 4096 bytes)",
                 &err);
    assert_int_equal(truncate(in_dir(dir, "r.csv"), 8LL << 30), 0);
    double t0 = now();
    load_refused(reference_config(dir, "r.csv"), NULL, 0, "r.csv: is 8589934592 bytes", &err);
    assert_true(now() - t0 < 1);
    unlink(in_dir(dir, "r.csv"));
    eilc_error_free(&err);
    free(t.s);
}

/* Through the binary: a FIFO as the configuration and /dev/zero as the reference end in exit 2
 * with the reason on stderr and no output file (and no hang: `timeout` would say 124). */
static void test_binary_refuses(void **state)
{
    (void)state;
    char dir[2048], out[8192];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    char fifo[4300];
    snprintf(fifo, sizeof fifo, "%s/c.yaml", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    int st = tu_run(out, sizeof out, "timeout 20 '%s' run '%s' -o '%s/a.csv'", BIN, fifo, dir);
    assert_int_equal(st, 2);
    assert_contains(out, "c.yaml: cannot read the configuration file: it is a FIFO (a pipe), not a "
                         "regular file");
    st = tu_run(out, sizeof out, "timeout 20 '%s' run '%s' -o '%s/b.csv'", BIN,
                reference_config(dir, "/dev/zero"), dir);
    assert_int_equal(st, 2);
    assert_contains(out, "reference.file: /dev/zero: /dev/zero: is a character device");
    assert_int_equal(tu_run(out, sizeof out, "ls '%s'/a.* '%s'/b.* 2>/dev/null", dir, dir), 2);
    assert_string_equal(out, "");
}

/* ------------------------------------------------------------------------------------------ */
/* The results readers (merge's shards, --resume's OUT.csv and journal)                        */

/* A shard that is a FIFO (merge used to wait for a writer forever), a line longer than any row
 * (getline grew it until memory ran out) and a NUL byte in a row (the row was read up to it):
 * refused, exit 2, naming the file and the line, as are numbers eilc never writes (rho_0 other
 * than 100, an infinite or a negative number); a long comment line is read (only its start
 * matters) and the merge of the whole shard is the shard. */
static void test_results_readers(void **state)
{
    (void)state;
    char dir[2048], out[8192], path[4400];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    int st = tu_run(out, sizeof out,
                    "cd '%s' && '%s' run '%s/configs/mass_spring_damper.yaml' --quiet "
                    "--runs 0:1 --of 1 --set ilc.iterations=2 -o a.csv",
                    dir, BIN, EILC_SOURCE_DIR);
    if (st != 0)
        fail_msg("the shard: exit %d: %s", st, out);
    char *csv = tu_read_file((snprintf(path, sizeof path, "%s/a.csv", dir), path));
    assert_non_null(csv);
    const char *body = strchr(csv, '\n') + 1; /* after the header */
    const size_t head = (size_t)(body - csv);

    /* a FIFO: refused for what it is, no hang (timeout ends a hang with 124) */
    st = tu_run(out, sizeof out,
                "cd '%s' && mkfifo f.csv && cp a.effective.yaml f.effective.yaml && "
                "timeout 20 '%s' merge -o m.csv f.csv", dir, BIN);
    assert_int_equal(st, 2);
    assert_contains(out, "merge: f.csv is a FIFO (a pipe), not a regular file");

    /* a row longer than EILC_CSV_LINE_MAX, then a row with a NUL byte in it */
    /* then rows of numbers eilc never writes: rho_0 other than 100, an infinite rmse, a
     * negative rho (a first row replaced by NAME,0,0,...) */
    const char *bad[5] = {"long", "nul", "rho0", "inf", "neg"};
    const char *row[5] = {NULL, NULL, ",0,0,99.5,0.1,0.1", ",0,0,100,inf,0.1", ",0,0,-100,0,0"};
    const char *want[5] = {"long.csv:2: a line of 1048", "nul.csv:2: a NUL byte: not a results CSV",
                           "rho0.csv:2: rho 99.5, rmse 0.1, rmse_est 0.1: not numbers eilc writes",
                           "inf.csv:2: rho 100, rmse inf,", "neg.csv:2: rho -100,"};
    const char *eol = strchr(body, '\n'), *comma = strchr(body, ',');
    for (int b = 0; b < 5; b++) {
        snprintf(path, sizeof path, "%s/%s.csv", dir, bad[b]);
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        fwrite(csv, 1, head, f);
        if (row[b]) {
            fwrite(body, 1, (size_t)(comma - body), f);
            fputs(row[b], f);
        } else {
            fwrite(body, 1, (size_t)(eol - body), f);
        }
        if (b == 0)
            for (int i = 0; i < (1 << 20); i++)
                fputc('0', f);
        else if (b == 1)
            fwrite(",\0", 1, 2, f);
        fputs(eol, f);
        assert_int_equal(fclose(f), 0);
        /* the effective file describes the file as it is, so that the reader reads it */
        char eff[4400];
        snprintf(eff, sizeof eff, "%s/%s.effective.yaml", dir, bad[b]);
        assert_int_equal(tu_run(out, sizeof out, "cp '%s/a.effective.yaml' '%s'", dir, eff), 0);
        assert_int_equal(tu_restate_csv(path, eff, NULL), 0);
        st = tu_run(out, sizeof out, "cd '%s' && timeout 20 '%s' merge -o m.csv %s.csv", dir, BIN,
                    bad[b]);
        assert_int_equal(st, 2);
        assert_contains(out, want[b]);
    }
    if (tu_run(out, sizeof out, "ls '%s'/m.* 2>/dev/null", dir) != 2)
        fail_msg("a refused merge wrote: %s", out);

    /* a comment line of 1 MiB (results files of earlier versions ended with comments) is
     * skipped, not refused */
    snprintf(path, sizeof path, "%s/c.csv", dir);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(csv, f);
    fputc('#', f);
    for (int i = 0; i < (1 << 20); i++)
        fputc(' ', f);
    fputc('\n', f);
    assert_int_equal(fclose(f), 0);
    char eff[4400];
    snprintf(eff, sizeof eff, "%s/c.effective.yaml", dir);
    assert_int_equal(tu_run(out, sizeof out, "cp '%s/a.effective.yaml' '%s'", dir, eff), 0);
    assert_int_equal(tu_restate_csv(path, eff, NULL), 0);
    st = tu_run(out, sizeof out, "cd '%s' && '%s' merge --quiet -o m.csv c.csv && cmp m.csv a.csv",
                dir, BIN);
    if (st != 0)
        fail_msg("merge of a shard with a long comment: exit %d: %s", st, out);
    free(csv);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alias_bytes_bounded),
        cmocka_unit_test(test_alias_variants),
        cmocka_unit_test(test_alias_redefined),
        cmocka_unit_test(test_many_anchors_linear),
        cmocka_unit_test(test_many_keys),
        cmocka_unit_test(test_config_not_regular),
        cmocka_unit_test(test_config_size_limit),
        cmocka_unit_test(test_reference_not_regular),
        cmocka_unit_test(test_reference_line_limit),
        cmocka_unit_test(test_reference_file_limit),
        cmocka_unit_test(test_binary_refuses),
        cmocka_unit_test(test_results_readers),
    };
    return cmocka_run_group_tests_name("limits", tests, NULL, NULL);
}

/* nftw (XSI) */
#define _XOPEN_SOURCE 700

#include "testutil.h"

#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char slots[8][4096];
static int next_slot;

static char *slot(void)
{
    char *s = slots[next_slot];
    next_slot = (next_slot + 1) % 8;
    return s;
}

/* The temporary folders of this test program: one root per process ($TMPDIR/eilc-test-XXXXXX),
 * made on the first call, each folder of tu_temp_dir inside it, and the whole tree removed when
 * the program exits (by the process that made it: a forked child that exits leaves it). */
static char temp_root[2048];
static pid_t temp_root_pid;

/* a folder a test left read-only (test_reliability's unwritable output folder) can be emptied */
static int open_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)ftw;
    if (flag == FTW_D)
        chmod(path, (st->st_mode & 07777) | S_IRWXU);
    return 0;
}

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    if (remove(path) != 0)
        fprintf(stderr, "testutil: cannot remove %s: %s\n", path, strerror(errno));
    return 0; /* go on with the rest */
}

static void remove_temp_root(void)
{
    if (temp_root[0] && getpid() == temp_root_pid) {
        nftw(temp_root, open_entry, 16, FTW_PHYS);
        nftw(temp_root, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
        temp_root[0] = '\0';
    }
}

const char *tu_temp_dir(void)
{
    if (!temp_root[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(temp_root, sizeof temp_root, "%s/eilc-test-XXXXXX", base && *base ? base : "/tmp");
        if (!mkdtemp(temp_root))
            fail_msg("mkdtemp %s failed: %s", temp_root, strerror(errno));
        temp_root_pid = getpid();
        atexit(remove_temp_root);
    }
    char *s = slot();
    snprintf(s, 4096, "%s/d-XXXXXX", temp_root);
    if (!mkdtemp(s))
        fail_msg("mkdtemp %s failed: %s", s, strerror(errno));
    return s;
}

const char *tu_write_temp(const char *name, const char *text)
{
    char dir[2048];
    snprintf(dir, sizeof dir, "%s", tu_temp_dir());
    char *s = slot();
    snprintf(s, 4096, "%s/%.1000s", dir, name);
    FILE *f = fopen(s, "w");
    if (!f)
        fail_msg("cannot create %s", s);
    fputs(text, f);
    fclose(f);
    return s;
}

int tu_run(char *out, size_t cap, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    char full[8300];
    snprintf(full, sizeof full, "(%s) 2>&1", cmd);
    FILE *p = popen(full, "r");
    if (!p)
        return -1;
    size_t n = 0;
    if (out && cap > 0) {
        size_t got;
        while (n + 1 < cap && (got = fread(out + n, 1, cap - 1 - n, p)) > 0)
            n += got;
        out[n] = '\0';
    }
    char sink[4096];
    while (fread(sink, 1, sizeof sink, p) > 0) {
    }
    int st = pclose(p);
    if (st == -1 || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st);
}

char *tu_read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)len + 1);
    if (!buf) {
        fclose(f);
        return NULL;
    }
    size_t got = fread(buf, 1, (size_t)len, f);
    buf[got] = '\0';
    fclose(f);
    return buf;
}

int tu_close(double a, double b, double tol)
{
    if (!isfinite(a) || !isfinite(b))
        return 0;
    double scale = fmax(1.0, fmax(fabs(a), fabs(b)));
    return fabs(a - b) <= tol * scale;
}

double tu_rel_diff(const double *a, const double *b, size_t n)
{
    double dmax = 0, bmax = 0;
    for (size_t i = 0; i < n; i++) {
        double d = fabs(a[i] - b[i]);
        if (!(d <= dmax))
            dmax = isnan(d) ? INFINITY : d;
        if (fabs(b[i]) > bmax)
            bmax = fabs(b[i]);
    }
    return dmax / (bmax > 1e-300 ? bmax : 1e-300);
}

double tu_uniform(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    *state = x;
    return (double)(x >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

int tu_split_csv(char *line, char **fields, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        char *out = p;
        fields[n++] = p;
        if (*p == '"') {
            char *q = p + 1;
            out = p;
            for (;;) {
                if (*q == '"' && q[1] == '"') {
                    *out++ = '"';
                    q += 2;
                } else if (*q == '"') {
                    q++;
                    break;
                } else if (*q == '\0') {
                    break;
                } else {
                    *out++ = *q++;
                }
            }
            p = q;
        } else {
            while (*p && *p != ',' && *p != '\n' && *p != '\r')
                p++;
            out = p;
        }
        int more = *p == ',';
        *out = '\0';
        if (!more)
            break;
        p++;
    }
    return n;
}

int tu_read_expect(const char *path, char *buf, size_t cap, const char **parts, int max)
{
    char *text = tu_read_file(path);
    if (!text)
        fail_msg("cannot read %s", path);
    const char *tag = "# expect:";
    if (strncmp(text, tag, strlen(tag)) != 0)
        fail_msg("%s does not start with '%s'", path, tag);
    snprintf(buf, cap, "%.*s", (int)strcspn(text + strlen(tag), "\n"), text + strlen(tag));
    free(text);
    int n = 0;
    char *save = NULL;
    for (char *part = strtok_r(buf, "|", &save); part && n < max;
         part = strtok_r(NULL, "|", &save)) {
        while (*part == ' ')
            part++;
        size_t len = strlen(part);
        while (len > 0 && part[len - 1] == ' ')
            part[--len] = '\0';
        if (len > 0)
            parts[n++] = part;
    }
    if (n == 0)
        fail_msg("%s: the '# expect:' line lists nothing", path);
    return n;
}

int tu_restate_csv(const char *csv, const char *effective, const char *completeness)
{
    char out[4096], line[1024] = "";
    if (completeness)
        snprintf(line, sizeof line, " -e 's/^# \\(in\\)\\{0,1\\}complete: .*$/%s/'", completeness);
    return tu_run(out, sizeof out,
                  "h=$(sha256sum < '%s' | cut -d' ' -f1) && b=$(stat -c %%s '%s') && "
                  "sed -i -e \"s/^# csv-sha256: .*$/# csv-sha256: $h/\" "
                  "-e \"s/^# csv-bytes: .*$/# csv-bytes: $b/\"%s '%s'",
                  csv, csv, line, effective);
}

char *tu_read_effective(const char *csv)
{
    char eff[4300];
    const size_t n = strlen(csv);
    snprintf(eff, sizeof eff, "%.*s.effective.yaml",
             (int)(n >= 4 && !strcmp(csv + n - 4, ".csv") ? n - 4 : n), csv);
    return tu_read_file(eff);
}

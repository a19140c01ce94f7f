/* The CSV format: quoting and splitting fields, RFC 4180 (csv.h). */
#include "base/csv.h"

#include <stdbool.h>
#include <string.h>

/* A field a reader could take for something else unless it is quoted: one that holds the
 * separator, a quote or a line end (RFC 4180); one that begins with '#', which would make a
 * first field a comment line to eilc's readers (results.c, journal.c); one that begins or ends
 * with a blank, which readers that trim fields would lose. */
static bool needs_quotes(const char *s)
{
    size_t len = strlen(s);
    if (len == 0)
        return false;
    if (s[0] == '#' || s[0] == ' ' || s[0] == '\t' || s[len - 1] == ' ' || s[len - 1] == '\t')
        return true;
    return strpbrk(s, ",\"\r\n") != NULL;
}

void eilc_csv_write_field(FILE *f, const char *s)
{
    if (!needs_quotes(s)) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (const char *p = s; *p; p++) {
        if (*p == '"')
            fputc('"', f);
        fputc(*p, f);
    }
    fputc('"', f);
}

int eilc_csv_split(char *line, char **fields, int max)
{
    int n = 0;
    char *p = line;
    for (;;) {
        if (n == max)
            return -1;
        if (*p == '"') {
            char *out = p, *q = p + 1;
            fields[n++] = p;
            for (;;) {
                if (*q == '"' && q[1] == '"') {
                    *out++ = '"';
                    q += 2;
                } else if (*q == '"') {
                    q++;
                    break;
                } else if (*q == '\0') {
                    return -1; /* unterminated quote */
                } else {
                    *out++ = *q++;
                }
            }
            *out = '\0';
            p = q;
            if (*p != ',' && *p != '\0')
                return -1;
        } else {
            fields[n++] = p;
            while (*p && *p != ',')
                p++;
        }
        if (*p != ',')
            return n;
        *p++ = '\0';
    }
}


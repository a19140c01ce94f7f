/* The CSV format: quoting and splitting fields, RFC 4180 (csv.h). */
#include "eilc/csv.h"

#include <string.h>

void eilc_csv_write_field(FILE *f, const char *s)
{
    size_t len = strlen(s);
    int quote = len > 0 && (s[0] == ' ' || s[0] == '\t' || s[len - 1] == ' ' || s[len - 1] == '\t');
    if (strpbrk(s, ",\"\r\n"))
        quote = 1;
    if (!quote) {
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


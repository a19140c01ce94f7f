/* Values written into JSON (jsonwrite.h). */
#include "base/jsonwrite.h"

#include <math.h>
#include <stdint.h>

#include "base/utf8.h"

void eilc_json_write_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        const size_t n = eilc_utf8_decode(p, &c);
        if (n == 0) { /* not UTF-8: the byte as the character of its value */
            fprintf(f, "\\u%04X", *p);
            p++;
            continue;
        }
        switch (c) {
        case '"':
            fputs("\\\"", f);
            break;
        case '\\':
            fputs("\\\\", f);
            break;
        case '\b':
            fputs("\\b", f);
            break;
        case '\f':
            fputs("\\f", f);
            break;
        case '\n':
            fputs("\\n", f);
            break;
        case '\r':
            fputs("\\r", f);
            break;
        case '\t':
            fputs("\\t", f);
            break;
        default:
            if (c < 0x20 || c == 0x7F || c == 0x2028 || c == 0x2029)
                fprintf(f, "\\u%04X", (unsigned)c);
            else
                fwrite(p, 1, n, f);
        }
        p += n;
    }
    fputc('"', f);
}

bool eilc_json_write_number(FILE *f, double v)
{
    if (!isfinite(v))
        return false;
    /* %.17g of a finite double is JSON's number grammar: -?digits[.digits][e[+-]digits] */
    fprintf(f, "%.17g", v);
    return true;
}

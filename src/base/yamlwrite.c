/* Strings written into YAML that read back as the same string (yamlwrite.h). */
#include "base/yamlwrite.h"

#include <stdint.h>
#include <string.h>
#include <strings.h>

#include "base/utf8.h"

/* The words a YAML 1.1 reader (PyYAML's resolver, the spec's bool and null types) or a YAML 1.2
 * core-schema reader resolves to something else than a string, in any case; inf and nan for
 * readers that take them without the dot. */
static const char *const reserved[] = {"null", "true",  "false", "yes",      "no",  "on", "off",
                                       "y",    "n",     "inf",   "infinity", "nan"};

static bool letter(char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}

bool eilc_yaml_plain_safe(const char *s)
{
    if (!letter(s[0]))
        return false;
    size_t n = 0;
    for (; s[n]; n++) {
        const char c = s[n];
        if (!letter(c) && !(c >= '0' && c <= '9') && c != ' ' && c != '_' && c != '-' && c != '.')
            return false;
    }
    if (s[n - 1] == ' ')
        return false;
    for (size_t i = 0; i < sizeof reserved / sizeof reserved[0]; i++)
        if (strcasecmp(s, reserved[i]) == 0)
            return false;
    return true;
}

/* A character a double-quoted scalar carries as it is: printable (YAML's c-printable, what
 * libyaml's reader accepts) and not a line break (NEL, LS, PS: YAML 1.1 folds them) or a BOM. */
static bool carried(uint32_t c)
{
    if (c < 0x80)
        return c >= 0x20 && c != 0x7F;
    if (c < 0xA0 || c == 0x2028 || c == 0x2029 || c == 0xFEFF)
        return false;
    return c <= 0xD7FF || (c >= 0xE000 && c <= 0xFFFD) || c >= 0x10000;
}

void eilc_yaml_write_string(FILE *f, const char *s)
{
    if (eilc_yaml_plain_safe(s)) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        uint32_t c;
        const size_t n = eilc_utf8_decode(p, &c);
        if (n == 0) {
            fprintf(f, "\\x%02X", *p);
            p++;
            continue;
        }
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", (char)c);
        else if (c == '\n')
            fputs("\\n", f);
        else if (c == '\t')
            fputs("\\t", f);
        else if (carried(c))
            fwrite(p, 1, n, f);
        else if (c <= 0xFF)
            fprintf(f, "\\x%02X", (unsigned)c);
        else if (c <= 0xFFFF)
            fprintf(f, "\\u%04X", (unsigned)c);
        else
            fprintf(f, "\\U%08X", (unsigned)c);
        p += n;
    }
    fputc('"', f);
}

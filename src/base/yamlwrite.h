/**
 * @file yamlwrite.h
 * @brief Strings written into YAML that read back as the same string: plain when no reader can
 *        take them for anything else, double-quoted with escapes otherwise.
 *
 * A plain scalar is read by its form: `null`, `~`, `yes`, `on`, `true` and numbers resolve to
 * null, booleans (YAML 1.1, PyYAML) and numbers; `*x` is an alias, `[x` a flow sequence, `a: b`
 * a mapping, `a #b` ends in a comment. Only a string that starts with a letter, holds letters,
 * digits, spaces, '_', '-' and '.' only, does not end with a space and is not one of the words
 * a YAML 1.1 or 1.2 reader resolves (null, true, yes, on, ... and inf, nan in any case) is
 * written plain; every other string double-quoted, with the characters YAML cannot carry there
 * (controls, line breaks such as NEL and U+2028, a BOM, '"' and '\') as escapes.
 */
#ifndef EILC_YAMLWRITE_H
#define EILC_YAMLWRITE_H

#include <stdbool.h>
#include <stdio.h>

/** Does s read back as the string s when written as a plain scalar (the rule above)? */
bool eilc_yaml_plain_safe(const char *s);

/** Write s as a YAML scalar that reads back as s: plain when eilc_yaml_plain_safe, else
 *  double-quoted. A byte that is not UTF-8 cannot be written in YAML: it is written as \xNN
 *  (which reads back as U+00NN), so that the file stays valid. */
void eilc_yaml_write_string(FILE *f, const char *s);

#endif

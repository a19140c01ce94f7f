/**
 * @file jsonwrite.h
 * @brief Values written into JSON (RFC 8259) that a reader takes back as they are: strings
 *        double-quoted with every character JSON does not carry as it is escaped, numbers
 *        finite only (JSON has no NaN or infinity).
 */
#ifndef EILC_JSONWRITE_H
#define EILC_JSONWRITE_H

#include <stdbool.h>
#include <stdio.h>

/** Write s as a JSON string: `"`, the characters of s, `"`; '"' and '\' escaped, the control
 *  characters U+0000..U+001F as \b \f \n \r \t or \u00XX, DEL and U+2028, U+2029 as \u escapes
 *  (JavaScript's line separators), every other character of valid UTF-8 as it is. A byte that
 *  is not UTF-8 cannot be written in JSON: it is written as \u00XX (the character U+00XX), so
 *  that the file stays valid UTF-8. */
void eilc_json_write_string(FILE *f, const char *s);

/** Write a finite v with %.17g (it reads back to the same double), in JSON's number form:
 *  false, and nothing written, when v is not finite. */
bool eilc_json_write_number(FILE *f, double v);

#endif

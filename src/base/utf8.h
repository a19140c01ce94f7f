/**
 * @file utf8.h
 * @brief UTF-8, the one decoder eilc has: YAML carries only UTF-8, so paths and names that go
 *        into a configuration or an effective file must be valid UTF-8 (shortest form, no
 *        surrogates, at most U+10FFFF).
 */
#ifndef EILC_UTF8_H
#define EILC_UTF8_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/** The code point of the UTF-8 sequence at s (in *cp) and its length in bytes; 0 if the bytes
 *  there are not a valid shortest-form sequence of a Unicode scalar value (stops at a NUL). */
size_t eilc_utf8_decode(const unsigned char *s, uint32_t *cp);

/** Is the NUL-terminated s valid UTF-8 throughout? */
bool eilc_utf8_valid(const char *s);

#endif

/**
 * @file csv.h
 * @brief The CSV format eilc reads and writes (RFC 4180): quoting a field, splitting a line.
 *        No knowledge of what the columns mean (results.h, the reference reader do).
 */
#ifndef EILC_CSV_H
#define EILC_CSV_H

#include <stdio.h>

/** Write one field, quoted per RFC 4180 (a quote doubled) when a reader could misread it
 *  otherwise: when it contains a comma, quote, CR or LF, begins with '#' (a comment line to
 *  eilc's readers when it is a line's first field) or begins or ends with a blank. */
void eilc_csv_write_field(FILE *f, const char *s);

/** Split a CSV line (without its line end) into fields in place, RFC 4180 quotes removed:
 *  fields[i] points into line. Returns the number of fields, or -1 when there are more than
 *  max or a quote is not closed. */
int eilc_csv_split(char *line, char **fields, int max);

#endif

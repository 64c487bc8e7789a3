/* Shortest round-trip decimal text of a double (the CSV writer, numfmt.c). */
#ifndef AN_NUMFMT_H
#define AN_NUMFMT_H

/* x as the fewest significant digits (at most 17) that strtod reads back to
 * exactly x, printed as printf's "%.Ng" prints them for that N (NaN and Inf
 * as "%.17g" does); NUL-terminated into buf (32 bytes), returns its length. */
int an_fmt_double(double x, char *buf);

#endif

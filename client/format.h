/* format.h -- foamctl's output for people: JSON values, byte sizes, an operation in one line,
 * and a session as aligned "key  value" lines. */
#ifndef FOAMCTL_FORMAT_H
#define FOAMCTL_FORMAT_H

#include <stdbool.h>
#include <stddef.h>

#include <jansson.h>

/* Format a JSON scalar for people: integers as is, reals with 6 significant digits, null as
 * "-", booleans as yes/no, objects and arrays as compact JSON (one longer than 80 bytes cut
 * to a line that says how long it is). Output is cut to n bytes. */
void fmt_value(char *buf, size_t n, const json_t *v);
/* v's value if it is a number, else def. */
double fmt_num(const json_t *v, double def);
/* A byte count in B, KiB, MiB, ... ("-" if v is not a number). */
void fmt_bytes(char *buf, size_t n, const json_t *v);
/* Describe an operation object in one line ("none" when null). */
void fmt_operation(char *buf, size_t n, const json_t *op);
/* v +- se for people: se rounded to two significant digits and v to the same decimal place
 * ("0.08362 +- 0.00031", "2700 +- 41", "27100 +- 410"); v alone (%.6g) when se is not a number
 * (one replica), "-" when v is not. compact: "+-" without the spaces. Cut to n bytes. */
void fmt_uncertain(char *buf, size_t n, double v, double se, bool compact);
/* Print the main fields of a session object on stdout; CMD_OK or CMD_ESERVER (no memory or
 * write failure). */
int fmt_print_session(const json_t *s);

#endif

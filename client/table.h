/* table.h -- foamctl's output tables: aligned columns for people, CSV for programs. */
#ifndef FOAMCTL_TABLE_H
#define FOAMCTL_TABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

typedef struct tbl {
    size_t ncols;
    char **cells; /* row-major, nrows * ncols */
    size_t nrows, cap;
    size_t col;  /* next cell of the row being filled */
    bool *right; /* per column: right-aligned */
    bool oom;    /* an allocation failed; tbl_print reports it */
} tbl;

/* Start an empty table of ncols columns (all left-aligned). Returns 0 or -1 (no memory). */
int tbl_init(tbl *t, size_t ncols);
/* Free every cell; t must be initialised again before reuse. */
void tbl_free(tbl *t);
/* Right-align column col (numbers); an out-of-range col is ignored. */
void tbl_right(tbl *t, size_t col);
/* Append a printf-formatted cell to the current row; after ncols cells a new row starts.
 * The first row is the header. Allocation failures are remembered (t->oom). */
void tbl_cell(tbl *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Write the table to f: aligned with two spaces between columns, or as CSV (RFC 4180
 * quoting) when csv. An unfinished last row is padded with empty cells. Returns 0, or -1
 * if an allocation failed earlier or writing failed. */
int tbl_print(const tbl *t, FILE *f, bool csv);

#endif

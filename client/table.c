/* table.c -- foamctl's output tables (aligned text or CSV). */
#include "table.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

int tbl_init(tbl *t, size_t ncols)
{
    memset(t, 0, sizeof *t);
    t->ncols = ncols;
    t->right = calloc(ncols ? ncols : 1, sizeof *t->right);
    return t->right ? 0 : -1;
}

void tbl_free(tbl *t)
{
    for (size_t i = 0; i < t->nrows * t->ncols; i++)
        free(t->cells[i]);
    free(t->cells);
    free(t->right);
    memset(t, 0, sizeof *t);
}

void tbl_right(tbl *t, size_t col)
{
    if (col < t->ncols) t->right[col] = true;
}

void tbl_cell(tbl *t, const char *fmt, ...)
{
    if (t->oom || !t->ncols) return;
    if (t->col == 0) {
        if (t->nrows == t->cap) {
            size_t cap = t->cap ? 2 * t->cap : 16;
            char **c = realloc(t->cells, cap * t->ncols * sizeof *c);
            if (!c) {
                t->oom = true;
                return;
            }
            t->cells = c;
            t->cap = cap;
        }
        for (size_t i = 0; i < t->ncols; i++)
            t->cells[t->nrows * t->ncols + i] = NULL;
        t->nrows++;
    }
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (!s) {
        t->oom = true;
        return;
    }
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    t->cells[(t->nrows - 1) * t->ncols + t->col] = s;
    t->col = (t->col + 1) % t->ncols;
}

static const char *tbl_get(const tbl *t, size_t r, size_t c)
{
    const char *s = t->cells[r * t->ncols + c];
    return s ? s : "";
}

static void tbl_csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"') fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

int tbl_print(const tbl *t, FILE *f, bool csv)
{
    if (t->oom) return -1;
    size_t *w = calloc(t->ncols ? t->ncols : 1, sizeof *w);
    if (!w) return -1;
    for (size_t r = 0; r < t->nrows; r++)
        for (size_t c = 0; c < t->ncols; c++) {
            size_t n = strlen(tbl_get(t, r, c));
            if (n > w[c]) w[c] = n;
        }
    for (size_t r = 0; r < t->nrows; r++) {
        for (size_t c = 0; c < t->ncols; c++) {
            const char *s = tbl_get(t, r, c);
            if (csv) {
                if (c) fputc(',', f);
                tbl_csv_field(f, s);
                continue;
            }
            int pad = (int)(w[c] - strlen(s));
            if (c) fputs("  ", f);
            if (t->right[c])
                fprintf(f, "%*s%s", pad, "", s);
            else if (c + 1 < t->ncols)
                fprintf(f, "%s%*s", s, pad, "");
            else
                fputs(s, f); /* no trailing blanks */
        }
        fputc('\n', f);
    }
    free(w);
    return ferror(f) ? -1 : 0;
}

/* buf.c -- foamctl's growable byte buffer; see buf.h. Capacity doubles from 4 KiB, so n bytes
 * cost O(n) copies in all. */
#include "buf.h"

#include <stdlib.h>
#include <string.h>

int buf_append(buf *b, const void *s, size_t n)
{
    if (n > (size_t)-1 / 2 - b->len - 1) return -1;
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n + 1)
            cap *= 2;
        char *d = realloc(b->data, cap);
        if (!d) return -1;
        b->data = d;
        b->cap = cap;
    }
    if (n) memcpy(b->data + b->len, s, n);
    b->len += n;
    b->data[b->len] = '\0';
    return 0;
}

char *buf_take(buf *b, size_t *len)
{
    char *d = b->data ? b->data : calloc(1, 1);
    if (len) *len = d ? b->len : 0;
    memset(b, 0, sizeof *b);
    return d;
}

void buf_free(buf *b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}

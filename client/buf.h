/* buf.h -- foamctl's growable byte buffer (answer bodies, copies of them). The client links
 * no core code, so it keeps this small one of its own; everything in client/ uses it. */
#ifndef FOAMCTL_BUF_H
#define FOAMCTL_BUF_H

#include <stddef.h>

/* Zero-initialise ({0}) to start empty. data is NUL-terminated once anything was appended
 * (it may hold NULs of its own: len is the length). */
typedef struct buf {
    char *data;
    size_t len, cap;
} buf;

/* Append n bytes of s. Returns 0, or -1 when memory runs out (b is then unchanged). */
int buf_append(buf *b, const void *s, size_t n);
/* Hand the bytes over: returns data (an empty string if nothing was appended, NULL if that
 * allocation fails) and empties b. free() the result. */
char *buf_take(buf *b, size_t *len);
/* Free the bytes and empty b. */
void buf_free(buf *b);

#endif

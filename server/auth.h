/* auth.h -- bearer tokens: the token file and the token -> user lookup. */
#ifndef FOAMD_AUTH_H
#define FOAMD_AUTH_H

#include <stddef.h>

typedef struct tokens tokens;

/* Load "token user" lines from path (blank lines and '#' comments skipped). Refuses a file
 * readable or writable by others. Returns NULL with a message in err on failure. */
tokens *auth_load(const char *path, char *err, size_t errlen);
void auth_free(tokens *t); /* NULL is a no-op */
/* The user of an "Authorization" header value ("Bearer TOKEN"), or NULL. Constant-time
 * in the token comparison. */
const char *auth_user(const tokens *t, const char *header);

#endif

/* auth.h -- bearer tokens: the token file (digests of the tokens), its reload, and the
 * token -> user lookup. */
#ifndef FOAMD_AUTH_H
#define FOAMD_AUTH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#define AUTH_USER_MAX 64 /* bytes of a user name, its NUL included */
#define AUTH_DIGEST_PREFIX "sha256:"

typedef struct tokens tokens;

/* Load "sha256:DIGEST user" lines (or plain "token user" lines, with a warning on stderr)
 * from path; blank lines and '#' comments skipped. Refuses a file readable or writable by
 * others, and one with no token. Returns NULL with a message in err on failure. */
tokens *auth_load(const char *path, char *err, size_t errlen);
/* Re-read the file auth_load read; lookups in flight see the old table or the new one whole.
 * On failure the old table stays in force. Returns the number of tokens, or -1 with a
 * message in err. A warning about plain tokens goes to log. */
int auth_reload(tokens *t, FILE *log, char *err, size_t errlen);
void auth_free(tokens *t); /* NULL is a no-op */
/* The user of an "Authorization" header value ("Bearer TOKEN") copied into user: true, or
 * false if the token is not in the table. Constant-time in the digest comparison. */
bool auth_user(tokens *t, const char *header, char user[AUTH_USER_MAX]);

/* One line of a token file: 1 with its token field (a digest with its prefix, or a plain
 * token) and user copied out and *plain set, 0 for a blank or comment line, -1 if malformed
 * (or a field does not fit). */
int auth_parse_line(const char *line, char *tok, size_t toklen, char *user, size_t userlen,
                    bool *plain);

#endif

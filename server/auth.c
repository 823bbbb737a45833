/* auth.c -- the token file: loading with permission checks, re-reading it (SIGHUP) while
 * requests look tokens up, and bearer lookups.
 *
 * The file holds one "sha256:DIGEST user" line per token: the SHA-256 of the token as 64 hex
 * digits, so a copy of the file (a backup, a leaked disk) lets nobody in. A line of a plain
 * "token user" is still accepted, with a warning saying how to convert the file (foamd token
 * convert, token_cmd.c); in memory every entry is a digest. A lookup hashes the presented
 * token and compares it with every digest, without an early exit.
 *
 * A reload builds the new table aside and swaps it in under the write lock; lookups hold the
 * read lock and copy the user name out, so no request keeps a pointer into a table. */
#include "auth.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "sha256.h"

typedef struct token_entry {
    char digest[65]; /* SHA-256 of the token, lowercase hex */
    char user[AUTH_USER_MAX];
} token_entry;

struct tokens {
    pthread_rwlock_t lock; /* over v and n */
    token_entry *v;
    size_t n;
    char path[4096];
};

static bool is_hex64(const char *s)
{
    for (int i = 0; i < 64; i++)
        if (!((s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f'))) return false;
    return s[64] == '\0';
}

int auth_parse_line(const char *line, char *tok, size_t toklen, char *user, size_t userlen,
                    bool *plain)
{
    const char *p = line;
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p == '#' || *p == '\n' || *p == '\r' || *p == '\0') return 0;
    char t[512], u[512], extra[8];
    if (strlen(p) >= sizeof t || sscanf(p, "%511s %511s %7s", t, u, extra) != 2 ||
        strlen(t) >= toklen || strlen(u) >= userlen)
        return -1;
    bool digest = strncmp(t, AUTH_DIGEST_PREFIX, strlen(AUTH_DIGEST_PREFIX)) == 0;
    if (digest && !is_hex64(t + strlen(AUTH_DIGEST_PREFIX))) return -1;
    strcpy(tok, t);
    strcpy(user, u);
    *plain = !digest;
    return 1;
}

/* Read path into a new table (*v, *n); the number of plain tokens in *plain. */
static int read_table(const char *path, token_entry **out, size_t *nout, size_t *plain, char *err,
                      size_t errlen)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(err, errlen, "cannot read token file '%s': %s", path, strerror(errno));
        return -1;
    }
    if (st.st_mode & (S_IRGRP | S_IWGRP | S_IROTH | S_IWOTH)) {
        snprintf(err, errlen,
                 "token file '%s' must be readable and writable by its owner only (chmod 600)",
                 path);
        return -1;
    }
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "cannot open token file '%s': %s", path, strerror(errno));
        return -1;
    }
    token_entry *v = NULL;
    size_t n = 0;
    int lineno = 0, rc = 0;
    char line[600];
    *plain = 0;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        lineno++;
        char tok[512];
        bool is_plain;
        token_entry e;
        int k = auth_parse_line(line, tok, sizeof tok, e.user, sizeof e.user, &is_plain);
        if (k == 0) continue;
        if (k < 0) {
            snprintf(err, errlen, "%s:%d: expected 'sha256:DIGEST user' (or 'token user')", path,
                     lineno);
            rc = -1;
            break;
        }
        if (is_plain) {
            sha256_hex(tok, strlen(tok), e.digest);
            ++*plain;
        } else {
            strcpy(e.digest, tok + strlen(AUTH_DIGEST_PREFIX));
        }
        token_entry *nv = realloc(v, (n + 1) * sizeof *nv);
        if (!nv) {
            snprintf(err, errlen, "out of memory");
            rc = -1;
            break;
        }
        v = nv;
        v[n++] = e;
    }
    fclose(f);
    if (rc == 0 && n == 0) {
        snprintf(err, errlen, "token file '%s' holds no tokens", path);
        rc = -1;
    }
    if (rc) {
        free(v);
        return -1;
    }
    *out = v;
    *nout = n;
    return 0;
}

static void warn_plain(const char *path, size_t plain, FILE *log)
{
    if (plain && log)
        fprintf(log,
                "foamd: warning: token file '%s' holds %zu token(s) in clear; 'foamd --tokens %s "
                "token convert' replaces each by its SHA-256 digest (the tokens stay valid)\n",
                path, plain, path);
}

tokens *auth_load(const char *path, char *err, size_t errlen)
{
    if (strlen(path) >= sizeof((tokens *)0)->path) {
        snprintf(err, errlen, "token file path too long");
        return NULL;
    }
    tokens *t = calloc(1, sizeof *t);
    if (!t) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    size_t plain;
    if (read_table(path, &t->v, &t->n, &plain, err, errlen)) {
        free(t);
        return NULL;
    }
    if (pthread_rwlock_init(&t->lock, NULL)) {
        snprintf(err, errlen, "cannot create a lock");
        free(t->v);
        free(t);
        return NULL;
    }
    strcpy(t->path, path);
    warn_plain(path, plain, stderr);
    return t;
}

int auth_reload(tokens *t, FILE *log, char *err, size_t errlen)
{
    token_entry *v;
    size_t n, plain;
    if (read_table(t->path, &v, &n, &plain, err, errlen)) return -1;
    pthread_rwlock_wrlock(&t->lock);
    token_entry *old = t->v;
    t->v = v;
    t->n = n;
    pthread_rwlock_unlock(&t->lock);
    free(old);
    warn_plain(t->path, plain, log);
    return (int)n;
}

void auth_free(tokens *t)
{
    if (!t) return;
    pthread_rwlock_destroy(&t->lock);
    free(t->v);
    free(t);
}

/* 1 if the 64-digit digests a and b are equal, examining every byte. */
static int same_digest(const char *a, const char *b)
{
    unsigned d = 0;
    for (int i = 0; i < 64; i++)
        d |= (unsigned)(a[i] ^ b[i]);
    return d == 0;
}

bool auth_user(tokens *t, const char *header, char user[AUTH_USER_MAX])
{
    /* RFC 9110: the scheme is case-insensitive; white space around the token is not part
     * of it */
    if (!header) return false;
    while (*header == ' ' || *header == '\t')
        header++;
    if (strncasecmp(header, "Bearer", 6) != 0 || (header[6] != ' ' && header[6] != '\t'))
        return false;
    const char *tok = header + 7;
    while (*tok == ' ' || *tok == '\t')
        tok++;
    size_t len = strlen(tok);
    while (len && (tok[len - 1] == ' ' || tok[len - 1] == '\t'))
        len--;
    if (len == 0) return false;
    char digest[65];
    sha256_hex(tok, len, digest);
    bool found = false;
    pthread_rwlock_rdlock(&t->lock);
    for (size_t i = 0; i < t->n; i++)
        if (same_digest(t->v[i].digest, digest) && !found) { /* no early exit */
            strcpy(user, t->v[i].user);
            found = true;
        }
    pthread_rwlock_unlock(&t->lock);
    return found;
}

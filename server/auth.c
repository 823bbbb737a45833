/* auth.c -- the token file: loading with permission checks, and bearer lookups. */
#include "auth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

typedef struct token_entry {
    char token[128];
    char user[64];
} token_entry;

struct tokens {
    token_entry *v;
    size_t n;
};

tokens *auth_load(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(err, errlen, "cannot read token file '%s'", path);
        return NULL;
    }
    if (st.st_mode & (S_IRGRP | S_IWGRP | S_IROTH | S_IWOTH)) {
        snprintf(err, errlen,
                 "token file '%s' must be readable and writable by its owner only (chmod 600)",
                 path);
        return NULL;
    }
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "cannot open token file '%s'", path);
        return NULL;
    }
    tokens *t = calloc(1, sizeof *t);
    char line[512];
    int lineno = 0;
    while (t && fgets(line, sizeof line, f)) {
        lineno++;
        char tok[256], user[256], extra[8];
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#' || *p == '\n' || *p == '\0') continue;
        int k = sscanf(p, "%255s %255s %7s", tok, user, extra);
        if (k != 2 || strlen(tok) >= sizeof t->v->token || strlen(user) >= sizeof t->v->user) {
            snprintf(err, errlen, "%s:%d: expected 'token user'", path, lineno);
            auth_free(t);
            t = NULL;
            break;
        }
        token_entry *v = realloc(t->v, (t->n + 1) * sizeof *v);
        if (!v) {
            snprintf(err, errlen, "out of memory");
            auth_free(t);
            t = NULL;
            break;
        }
        t->v = v;
        memcpy(v[t->n].token, tok, strlen(tok) + 1); /* lengths checked above */
        memcpy(v[t->n].user, user, strlen(user) + 1);
        t->n++;
    }
    fclose(f);
    if (t && t->n == 0) {
        snprintf(err, errlen, "token file '%s' holds no tokens", path);
        auth_free(t);
        t = NULL;
    }
    return t;
}

void auth_free(tokens *t)
{
    if (!t) return;
    free(t->v);
    free(t);
}

static int same(const char *a, const char *b, size_t blen)
{
    size_t alen = strlen(a);
    unsigned d = alen != blen;
    for (size_t i = 0; i < blen; i++)
        d |= (unsigned)(a[i % (alen ? alen : 1)] ^ b[i]);
    return d == 0 && alen == blen;
}

const char *auth_user(const tokens *t, const char *header)
{
    /* RFC 9110: the scheme is case-insensitive; white space around the token is not part
     * of it */
    if (!header) return NULL;
    while (*header == ' ' || *header == '\t')
        header++;
    if (strncasecmp(header, "Bearer", 6) != 0 || (header[6] != ' ' && header[6] != '\t'))
        return NULL;
    const char *tok = header + 7;
    while (*tok == ' ' || *tok == '\t')
        tok++;
    size_t len = strlen(tok);
    while (len && (tok[len - 1] == ' ' || tok[len - 1] == '\t'))
        len--;
    if (len == 0 || len >= sizeof t->v->token) return NULL;
    const char *user = NULL;
    for (size_t i = 0; i < t->n; i++)
        if (same(t->v[i].token, tok, len)) user = t->v[i].user; /* no early exit: constant time */
    return user;
}

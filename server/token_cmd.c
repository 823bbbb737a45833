/* token_cmd.c -- `foamd token add USER | list | revoke USER | convert`: the administrator's
 * commands on the token file (--tokens, or tokens = FILE in --config).
 *
 * add prints a new random 256-bit token (64 hex digits) once and stores only its SHA-256
 * digest; revoke removes every token of a user; convert replaces each plain token by its
 * digest (the tokens stay valid). The file is rewritten whole beside itself (mode 0600,
 * synced) and renamed over the old one, so a daemon re-reading it on SIGHUP sees the old
 * file or the new one, never half of one; comment lines are kept. */
#include "token_cmd.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include "auth.h"
#include "sha256.h"

/* The file's lines (each with its newline), or an empty list for a missing file. */
typedef struct lines {
    char **v;
    size_t n;
} lines;

static void lines_free(lines *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
}

static int lines_add(lines *l, const char *text)
{
    char **v = realloc(l->v, (l->n + 1) * sizeof *v);
    if (!v) return -1;
    l->v = v;
    if (!(v[l->n] = strdup(text))) return -1;
    l->n++;
    return 0;
}

static int read_lines(const char *path, lines *l)
{
    memset(l, 0, sizeof *l);
    FILE *f = fopen(path, "r");
    if (!f) {
        if (errno == ENOENT) return 0;
        fprintf(stderr, "foamd token: cannot read '%s': %s\n", path, strerror(errno));
        return -1;
    }
    char *line = NULL;
    size_t cap = 0;
    int rc = 0;
    ssize_t n;
    while (rc == 0 && (n = getline(&line, &cap, f)) >= 0) {
        if (n > 0 && line[n - 1] != '\n') { /* a last line without its newline */
            char *l2 = realloc(line, (size_t)n + 2);
            if (!l2) {
                rc = -1;
                break;
            }
            line = l2;
            cap = (size_t)n + 2;
            strcpy(line + n, "\n");
        }
        rc = lines_add(l, line);
    }
    free(line);
    fclose(f);
    if (rc) fprintf(stderr, "foamd token: out of memory\n");
    return rc;
}

/* Write l to path through a synced temporary file renamed over it. */
static int write_lines(const char *path, const lines *l)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.new", path);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        fprintf(stderr, "foamd token: cannot write '%s': %s\n", tmp, strerror(errno));
        if (fd >= 0) close(fd);
        return -1;
    }
    int bad = fchmod(fd, 0600);
    for (size_t i = 0; i < l->n; i++)
        bad |= fputs(l->v[i], f) < 0;
    bad |= fflush(f) != 0 || fsync(fd) != 0;
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) {
        fprintf(stderr, "foamd token: cannot write '%s': %s\n", path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    return 0;
}

/* Line i's user into user (its token field into tok, its kind into plain): true if the line
 * holds a token. */
static bool line_token(const char *line, char *tok, size_t toklen, char user[AUTH_USER_MAX],
                       bool *plain)
{
    return auth_parse_line(line, tok, toklen, user, AUTH_USER_MAX, plain) == 1;
}

/* Lines that are neither tokens nor comments stop every command: the file is not rewritten
 * with a line the daemon would refuse. */
static int check_lines(const char *path, const lines *l)
{
    for (size_t i = 0; i < l->n; i++) {
        char tok[512], user[AUTH_USER_MAX];
        bool plain;
        if (auth_parse_line(l->v[i], tok, sizeof tok, user, sizeof user, &plain) < 0) {
            fprintf(stderr, "foamd token: %s:%zu: expected 'sha256:DIGEST user'\n", path, i + 1);
            return -1;
        }
    }
    return 0;
}

static bool valid_user(const char *u)
{
    size_t n = strlen(u);
    if (n == 0 || n >= AUTH_USER_MAX) return false;
    for (size_t i = 0; i < n; i++) {
        char c = u[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '-' || c == '@'))
            return false;
    }
    return true;
}

static int cmd_add(const char *path, lines *l, const char *user)
{
    if (!valid_user(user)) {
        fprintf(stderr,
                "foamd token add: '%s' is not a user name (1 to %d of A-Z a-z 0-9 . _ - @)\n", user,
                AUTH_USER_MAX - 1);
        return 2;
    }
    unsigned char raw[32];
    if (getrandom(raw, sizeof raw, 0) != (ssize_t)sizeof raw) {
        fprintf(stderr, "foamd token add: no random bytes: %s\n", strerror(errno));
        return 1;
    }
    char token[65], digest[65], line[200];
    for (size_t i = 0; i < sizeof raw; i++)
        snprintf(token + 2 * i, 3, "%02x", raw[i]);
    sha256_hex(token, 64, digest);
    snprintf(line, sizeof line, "%s%s %s\n", AUTH_DIGEST_PREFIX, digest, user);
    if (lines_add(l, line) || write_lines(path, l)) return 1;
    printf("%s\n", token);
    fprintf(stderr,
            "foamd token add: a new token for %s (shown once; the file keeps its digest); "
            "a running foamd reads it on SIGHUP\n",
            user);
    return 0;
}

static int cmd_list(const lines *l)
{
    for (size_t i = 0; i < l->n; i++) {
        char tok[512], user[AUTH_USER_MAX];
        bool plain;
        if (!line_token(l->v[i], tok, sizeof tok, user, &plain)) continue;
        if (plain)
            printf("%-24s plain token (run foamd token convert)\n", user);
        else
            printf("%-24s %.19s...\n", user, tok);
    }
    return 0;
}

static int cmd_revoke(const char *path, lines *l, const char *user)
{
    size_t kept = 0, gone = 0;
    for (size_t i = 0; i < l->n; i++) {
        char tok[512], u[AUTH_USER_MAX];
        bool plain;
        if (line_token(l->v[i], tok, sizeof tok, u, &plain) && strcmp(u, user) == 0) {
            free(l->v[i]);
            gone++;
        } else {
            l->v[kept++] = l->v[i];
        }
    }
    l->n = kept;
    if (!gone) {
        fprintf(stderr, "foamd token revoke: %s has no token in '%s'\n", user, path);
        return 1;
    }
    if (write_lines(path, l)) return 1;
    fprintf(stderr,
            "foamd token revoke: %zu token(s) of %s removed; a running foamd drops them "
            "on SIGHUP\n",
            gone, user);
    return 0;
}

static int cmd_convert(const char *path, lines *l)
{
    size_t done = 0;
    for (size_t i = 0; i < l->n; i++) {
        char tok[512], user[AUTH_USER_MAX], digest[65], line[200];
        bool plain;
        if (!line_token(l->v[i], tok, sizeof tok, user, &plain) || !plain) continue;
        sha256_hex(tok, strlen(tok), digest);
        snprintf(line, sizeof line, "%s%s %s\n", AUTH_DIGEST_PREFIX, digest, user);
        char *d = strdup(line);
        if (!d) return 1;
        free(l->v[i]);
        l->v[i] = d;
        done++;
    }
    if (done && write_lines(path, l)) return 1;
    fprintf(stderr, "foamd token convert: %zu plain token(s) replaced by their digests\n", done);
    return 0;
}

int token_command(const char *path, int argc, char **argv)
{
    const char *verb = argc > 1 ? argv[1] : "";
    int want = strcmp(verb, "add") == 0 || strcmp(verb, "revoke") == 0     ? 3
               : strcmp(verb, "list") == 0 || strcmp(verb, "convert") == 0 ? 2
                                                                           : 0;
    if (!want || argc != want) {
        fprintf(stderr, "usage: foamd [--config FILE | --tokens FILE] token add USER | list | "
                        "revoke USER | convert\n");
        return 2;
    }
    if (!path[0]) {
        fprintf(stderr, "foamd token: no token file (--tokens FILE, or tokens = FILE in the "
                        "--config file)\n");
        return 2;
    }
    lines l;
    if (read_lines(path, &l)) return 1;
    int rc = check_lines(path, &l)         ? 1
             : strcmp(verb, "add") == 0    ? cmd_add(path, &l, argv[2])
             : strcmp(verb, "list") == 0   ? cmd_list(&l)
             : strcmp(verb, "revoke") == 0 ? cmd_revoke(path, &l, argv[2])
                                           : cmd_convert(path, &l);
    lines_free(&l);
    return rc;
}

/* ctlconf.c -- foamctl's configuration file: the server, token and CA file a user keeps in
 * $XDG_CONFIG_HOME/foamctl/config (~/.config/foamctl/config), so they need not be given on
 * every command line.
 *
 * Lines are "name = value" (server, token, cacert), '#' comments and blank lines skipped.
 * Each value counts only where neither its flag nor its environment variable is given. A
 * file holding a token must not be readable by others (as ssh insists of its keys). */
#include "ctlconf.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

/* The default path into path: $XDG_CONFIG_HOME/foamctl/config or $HOME/.config/... */
static int default_path(char *path, size_t len)
{
    const char *xdg = getenv("XDG_CONFIG_HOME"), *home = getenv("HOME");
    if (xdg && *xdg) return snprintf(path, len, "%s/foamctl/config", xdg) < (int)len ? 0 : -1;
    if (home && *home)
        return snprintf(path, len, "%s/.config/foamctl/config", home) < (int)len ? 0 : -1;
    return -1;
}

static int set(char *dst, size_t cap, const char *val, const char *path, int no, char *err,
               size_t errlen)
{
    if (strlen(val) >= cap) {
        snprintf(err, errlen, "%s:%d: value too long", path, no);
        return -1;
    }
    strcpy(dst, val);
    return 0;
}

/* One stripped, non-empty line. */
static int conf_line(ctl_conf *c, char *line, const char *path, int no, char *err, size_t errlen)
{
    char *eq = strchr(line, '=');
    if (!eq) {
        snprintf(err, errlen, "%s:%d: expected 'name = value'", path, no);
        return -1;
    }
    *eq = '\0';
    char *name = trim(line), *val = trim(eq + 1);
    if (strcmp(name, "server") == 0)
        return set(c->server, sizeof c->server, val, path, no, err, errlen);
    if (strcmp(name, "token") == 0)
        return set(c->token, sizeof c->token, val, path, no, err, errlen);
    if (strcmp(name, "cacert") == 0)
        return set(c->cacert, sizeof c->cacert, val, path, no, err, errlen);
    snprintf(err, errlen, "%s:%d: unknown setting '%s' (server, token, cacert)", path, no, name);
    return -1;
}

int ctl_conf_read(ctl_conf *c, char *err, size_t errlen)
{
    memset(c, 0, sizeof *c);
    char path[4096];
    if (default_path(path, sizeof path)) return 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        if (errno == ENOENT || errno == ENOTDIR) return 0;
        snprintf(err, errlen, "cannot read %s: %s", path, strerror(errno));
        return -1;
    }
    char line[8192];
    int no = 0, rc = 0;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        no++;
        char *p = trim(line);
        if (*p && *p != '#') rc = conf_line(c, p, path, no, err, errlen);
    }
    struct stat st;
    if (rc == 0 && c->token[0] && fstat(fileno(f), &st) == 0 &&
        (st.st_mode & (S_IROTH | S_IWOTH))) {
        snprintf(err, errlen, "%s holds a token and others may read it: chmod 600 %s", path, path);
        rc = -1;
    }
    fclose(f);
    return rc;
}

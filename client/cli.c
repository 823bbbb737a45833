/* cli.c -- the command-line helpers every command shares; see cli.h. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"

int cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "foamctl %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry 'foamctl %s --help'.\n", cmd);
    return CMD_EUSAGE;
}

void cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("foamctl: ", stderr);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* ---- argument helpers ---- */

int cli_opt(const char *cmd, int argc, char **argv, int *i, const char *name, const char **val)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0) return 0;
    if (a[n] == '=') {
        *val = a + n + 1;
        return 1;
    }
    if (a[n] != '\0') return 0;
    if (*i + 1 >= argc) {
        cli_usage(cmd, "option %s needs a value", name);
        return -1;
    }
    *val = argv[++*i];
    return 1;
}

int cli_parse_u64(const char *s, uint64_t *out)
{
    if (!*s || *s == '-' || *s == '+') return -1;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (!*end && errno == 0) {
        *out = v;
        return 0;
    }
    errno = 0;
    double d = strtod(s, &end);
    if (*end || errno || !(d >= 0) || d != floor(d) || d > 9007199254740992.0) return -1;
    *out = (uint64_t)d;
    return 0;
}

int cli_parse_real(const char *s, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (!*s || *end || errno || !isfinite(d)) return -1;
    *out = d;
    return 0;
}

int cli_need_id(const char *cmd, const char *id)
{
    if (!id) return cli_usage(cmd, "missing session ID");
    if (!*id) return cli_usage(cmd, "the session ID is empty");
    return CMD_OK;
}

int cli_unknown(const char *cmd, const char *arg)
{
    if (arg[0] == '-' && arg[1] != '\0') return cli_usage(cmd, "unknown option '%s'", arg);
    return cli_usage(cmd, "unexpected argument '%s'", arg);
}

int cli_one_id(int argc, char **argv, const char **id)
{
    *id = NULL;
    for (int i = 1; i < argc; i++) {
        if ((argv[i][0] == '-' && argv[i][1]) || *id) return cli_unknown(argv[0], argv[i]);
        *id = argv[i];
    }
    return cli_need_id(argv[0], *id);
}

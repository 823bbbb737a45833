/* foamctl.c -- the foamd command-line client: global options, environment, configuration
 * file (ctlconf.c), dispatch. A setting comes from its flag, else its environment variable,
 * else the configuration file, else the default. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "ctlconf.h"
#include "net.h"
#include "progress.h"

#define CTL_DEFAULT_URL "http://127.0.0.1:8080"

static void ctl_help(FILE *f)
{
    fprintf(f, "Usage: foamctl [--server URL] [--token T] [--cacert FILE] [--json] COMMAND [ARGS]\n"
               "Drive a foamd server: 2D foams coarsening by edge rupture.\n\n"
               "Commands:\n");
    for (const cmd_def *d = cmd_table(); d->name; d++)
        fprintf(f, "  %-10s %s\n", d->name, d->summary);
    fprintf(f, "  %-10s %s\n", "help", "this text, or 'help COMMAND' for one command");
    fprintf(f, "\nGlobal options (anywhere on the line):\n"
               "  --server URL   server to talk to (env FOAMD_URL, default " CTL_DEFAULT_URL ")\n"
               "  --token T      bearer token (env FOAMD_TOKEN)\n"
               "  --cacert FILE  CA certificate(s) that verify an https server (env FOAMD_CACERT;\n"
               "                 default: the system's)\n"
               "  --json         print the server's JSON unchanged\n"
               "  --version      print foamctl's version\n\n"
               "Exit status: 0 success, 1 the server answered an error, 2 usage error,\n"
               "3 server unreachable, 130 interrupted (the server's step is cancelled).\n\n"
               "Configuration file: ~/.config/foamctl/config ($XDG_CONFIG_HOME/foamctl/config),\n"
               "'name = value' lines for server, token and cacert; flags and the environment\n"
               "override it. A file holding a token must not be readable by others.\n");
}

/* Take a global option with a value at argv[*i] ("--name V" or "--name=V"): 1 if taken,
 * -1 if the value is missing, 0 if argv[*i] isn't name. */
static int ctl_value(int argc, char **argv, int *i, const char *name, const char **val)
{
    size_t n = strlen(name);
    if (strncmp(argv[*i], name, n) != 0) return 0;
    if (argv[*i][n] == '=') {
        *val = argv[*i] + n + 1;
        return 1;
    }
    if (argv[*i][n] != '\0') return 0;
    if (*i + 1 >= argc) return -1;
    *val = argv[++*i];
    return 1;
}

int main(int argc, char **argv)
{
    const char *server = getenv("FOAMD_URL"), *token = getenv("FOAMD_TOKEN"),
               *cacert = getenv("FOAMD_CACERT");
    bool json = false, want_help = false;
    /* Pull the global options out; the rest (command and its arguments) stays in order. */
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) return CMD_ESERVER;
    int nrest = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int r;
        if ((r = ctl_value(argc, argv, &i, "--server", &server)) ||
            (r = ctl_value(argc, argv, &i, "--token", &token)) ||
            (r = ctl_value(argc, argv, &i, "--cacert", &cacert))) {
            if (r < 0) {
                fprintf(stderr, "foamctl: option %s needs a value\nTry 'foamctl help'.\n", a);
                free(rest);
                return CMD_EUSAGE;
            }
        } else if (strcmp(a, "--json") == 0) {
            json = true;
        } else if (strcmp(a, "--version") == 0 && nrest == 0) {
            printf("foamctl %s\n", FOAM_VERSION);
            free(rest);
            return CMD_OK;
        } else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            want_help = true;
        } else {
            rest[nrest++] = argv[i];
        }
    }
    int rc = CMD_OK;
    const cmd_def *cmd = NULL;
    if (nrest == 0) {
        if (want_help) {
            ctl_help(stdout);
        } else {
            ctl_help(stderr);
            rc = CMD_EUSAGE;
        }
        goto out;
    }
    if (strcmp(rest[0], "help") == 0) {
        if (nrest == 1) {
            ctl_help(stdout);
        } else if ((cmd = cmd_find(rest[1]))) {
            cmd_print_help(cmd, stdout);
        } else {
            fprintf(stderr, "foamctl: unknown command '%s'\nTry 'foamctl help'.\n", rest[1]);
            rc = CMD_EUSAGE;
        }
        goto out;
    }
    cmd = cmd_find(rest[0]);
    if (!cmd) {
        fprintf(stderr, "foamctl: unknown %s '%s'\nTry 'foamctl help'.\n",
                rest[0][0] == '-' ? "option" : "command", rest[0]);
        rc = CMD_EUSAGE;
        goto out;
    }
    if (want_help) {
        cmd_print_help(cmd, stdout);
        goto out;
    }
    static ctl_conf conf;
    char err[512];
    if (ctl_conf_read(&conf, err, sizeof err)) {
        fprintf(stderr, "foamctl: %s\n", err);
        rc = CMD_EUSAGE;
        goto out;
    }
    if (!server || !*server) server = conf.server[0] ? conf.server : CTL_DEFAULT_URL;
    if (!token || !*token) token = conf.token;
    if (!cacert || !*cacert) cacert = conf.cacert[0] ? conf.cacert : NULL;
    if (net_global_init()) {
        fprintf(stderr, "foamctl: cannot initialise the HTTP library\n");
        rc = CMD_ESERVER;
        goto out;
    }
    net_client http;
    int hr = net_client_init(&http, server, token);
    http.cacert = cacert;
    if (hr != NET_OK) {
        fprintf(stderr, "foamctl: %s\n", hr == NET_ENOMEM ? "out of memory" : http.error);
        rc = hr == NET_ENOMEM ? CMD_ESERVER : CMD_EUSAGE;
    } else {
        prog_catch_sigint();
        cmd_ctx ctx = {&http, json};
        rc = cmd->run(&ctx, nrest, rest);
        net_client_free(&http);
    }
    net_global_cleanup();
out:
    free(rest);
    fflush(stdout);
    return rc;
}

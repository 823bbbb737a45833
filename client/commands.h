/* commands.h -- foamctl's commands: exit statuses, the context each runs with, and their table. */
#ifndef FOAMCTL_COMMANDS_H
#define FOAMCTL_COMMANDS_H

#include <stdbool.h>
#include <stdio.h>

#include "net.h"

/* Exit statuses: what each kind of failure exits with (foamctl help lists them). */
enum {
    CMD_OK = 0,       /* success */
    CMD_ESERVER = 1,  /* the server answered an error (its problem printed on stderr) */
    CMD_EUSAGE = 2,   /* bad command line */
    CMD_EUNREACH = 3, /* the server could not be reached */
    CMD_EINTR = 130,  /* interrupted by Ctrl-C (the server operation was cancelled) */
};

typedef struct cmd_ctx {
    net_client *http;
    bool json; /* --json: print the server's JSON unchanged */
} cmd_ctx;

typedef struct cmd_def {
    const char *name;
    const char *synopsis; /* arguments after the name, for usage lines */
    const char *summary;  /* one line for 'foamctl help' */
    const char *help;     /* the options, for 'foamctl COMMAND --help' */
    /* argv[0] is the command name; returns a CMD_* status, messages already printed. */
    int (*run)(cmd_ctx *c, int argc, char **argv);
} cmd_def;

/* The NULL-name-terminated table of commands. This function can't fail. */
const cmd_def *cmd_table(void);
/* The command called name, or NULL. */
const cmd_def *cmd_find(const char *name);
/* Print cmd's usage and help text on f. */
void cmd_print_help(const cmd_def *cmd, FILE *f);

#endif

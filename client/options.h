/* options.h -- the create request of 'create' and 'run': fixed options (model, preset, cells,
 * seed, --set) and each model's own --NAME options, typed from the server's GET /v1/models. */
#ifndef FOAMCTL_OPTIONS_H
#define FOAMCTL_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>

#include <jansson.h>

#include "commands.h"

/* One --NAME option of the model, as written (resolved against the schema later). */
typedef struct opt_model {
    const char *name; /* without "--" (and without "no-" when negated) */
    size_t namelen;
    const char *value; /* NULL: given as a bare flag */
    bool negated;      /* --no-NAME */
} opt_model;

typedef struct opt_spec {
    const char *model, *preset;
    json_t *body;     /* the request being built (cells, seed, --set options) */
    opt_model *mopts; /* --NAME options, resolved against the model's schema on create */
    size_t nmopts;
    int nargs; /* leftover arguments, for the caller */
    const char **args;
    bool given; /* any create option was given */
} opt_spec;

/* Parse a create request from argv[1..]: [MODEL [PRESET]] then --model, --preset, --cells,
 * --seed, --set NAME=VALUE and the model's own --NAME options. Options in extra (a
 * NULL-terminated list of "--name" or "--name=" for options taking a value) are left in
 * s->args for the caller. Returns CMD_OK or an error status (printed); free s with
 * opt_spec_free either way. */
int opt_parse_spec(int argc, char **argv, const char *const *extra, opt_spec *s);
/* Free what opt_parse_spec allocated. */
void opt_spec_free(opt_spec *s);

/* POST the session described by s (resolving its model options first); on CMD_OK *out is
 * the created session (caller decrefs), printed raw too if raw. */
int opt_create_session(cmd_ctx *c, const char *cmd, opt_spec *s, bool raw, json_t **out);

#endif

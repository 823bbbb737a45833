/* wait.h -- waiting for a step: a progress bar while it runs, polling when the server runs it
 * in the background (202), and Ctrl-C turned into a cancel of the server's operation. */
#ifndef FOAMCTL_WAIT_H
#define FOAMCTL_WAIT_H

#include <jansson.h>

#include "commands.h"

/* Run a step (body: ruptures/until_time/time) on the session at path and wait for its end,
 * polling when the server answers 202. On CMD_OK *out is the final JSON (200: the step
 * answer with performed/stop; 202: the last polled session) and *raw its text, if raw is
 * not NULL (free()). After Ctrl-C the step is cancelled and CMD_EINTR returned. */
int wait_step(cmd_ctx *c, const char *path, const json_t *body, json_t **out, char **raw);
/* The outcome of a finished step: "done", "time", ..., from a step answer or a session. */
const char *wait_stop_reason(const json_t *js);

#endif

/* api.h -- foamctl's calls to the foamd API: a request with its JSON body and answer, the
 * server's problem details and transport failures turned into messages and exit statuses. */
#ifndef FOAMCTL_API_H
#define FOAMCTL_API_H

#include <stdbool.h>

#include <jansson.h>

#include "commands.h"
#include "net.h"

/* Perform a request. body (may be NULL) is serialised, not consumed. tick NULL means "stop
 * on Ctrl-C". On CMD_OK *resp is a 2xx answer (caller frees it) and, if js is not NULL,
 * *js its JSON (NULL for an empty body; the caller decrefs). Errors are printed and the
 * CMD_* status returned. */
int api_call(cmd_ctx *c, const char *method, const char *path, const json_t *body, net_tick_fn tick,
             void *arg, net_response *resp, json_t **js);
/* Follow the event stream at path: chunk gets its body as it arrives until the server ends
 * it or chunk returns nonzero (CMD_OK); Ctrl-C gives CMD_EINTR. Errors are printed. */
int api_stream(cmd_ctx *c, const char *path, net_chunk_fn chunk, void *arg);
/* GET a JSON document; *js on success (caller decrefs). With raw, the body is also printed
 * unchanged (for --json). */
int api_get(cmd_ctx *c, const char *path, bool raw, json_t **js);

/* "/v1/sessions/<escaped id><suffix>", or NULL (no memory). free() it. */
char *api_session_path(const char *id, const char *suffix);
/* path followed by suffix ("/step", "/cancel"), or NULL (no memory). free() it. */
char *api_subpath(const char *path, const char *suffix);

/* Print an answer's body on stdout unchanged, ending with a newline. */
void api_print_raw(const net_response *r);

#endif

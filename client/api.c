/* api.c -- foamctl's calls to the foamd API; see api.h. Every answer outside 2xx is printed
 * from its problem+json (title, detail) so each command handles success only. */
#include "api.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "progress.h"

/* Print the problem detail of an error answer on stderr. */
static void api_problem(const net_response *r)
{
    json_t *p = net_is_json(r) ? json_loadb(r->body, r->len, 0, NULL) : NULL;
    const char *title = p ? json_string_value(json_object_get(p, "title")) : NULL;
    const char *detail = p ? json_string_value(json_object_get(p, "detail")) : NULL;
    if (title && detail)
        cli_error("%s: %s (HTTP %ld)", title, detail, r->status);
    else if (title || detail)
        cli_error("%s (HTTP %ld)", title ? title : detail, r->status);
    else
        cli_error("the server answered HTTP %ld", r->status);
    if (r->status == 401)
        fputs("foamctl: this server needs a token: pass --token T or set FOAMD_TOKEN\n", stderr);
    json_decref(p);
}

/* The default tick of a request: stop on Ctrl-C. */
static int api_tick_sigint(void *arg)
{
    (void)arg;
    return prog_interrupted();
}

/* Map a transport failure to an exit status, printing why. */
static int api_transport(cmd_ctx *c, int rc)
{
    switch (rc) {
    case NET_EUNREACH:
        cli_error("%s", c->http->error);
        fputs("foamctl: is foamd running? Choose the server with --server URL or FOAMD_URL.\n",
              stderr);
        return CMD_EUNREACH;
    case NET_EURL:
        cli_error("%s", c->http->error);
        return CMD_EUSAGE;
    case NET_EABORTED:
        return CMD_EINTR;
    default:
        cli_error("%s", c->http->error);
        return CMD_ESERVER;
    }
}

int api_call(cmd_ctx *c, const char *method, const char *path, const json_t *body, net_tick_fn tick,
             void *arg, net_response *resp, json_t **js)
{
    if (js) *js = NULL;
    char *text = NULL;
    if (body) {
        text = json_dumps(body, JSON_COMPACT);
        if (!text) {
            cli_error("out of memory");
            return CMD_ESERVER;
        }
    }
    int rc = net_request(c->http, method, path, text, 0, tick ? tick : api_tick_sigint, arg, resp);
    free(text);
    if (rc != NET_OK) return api_transport(c, rc);
    if (resp->status < 200 || resp->status > 299) {
        api_problem(resp);
        net_response_free(resp);
        return CMD_ESERVER;
    }
    if (js && resp->len > 0) {
        json_error_t err;
        *js = net_is_json(resp) ? json_loadb(resp->body, resp->len, 0, &err) : NULL;
        if (!*js) {
            cli_error("unexpected answer from the server (HTTP %ld, not JSON)", resp->status);
            net_response_free(resp);
            return CMD_ESERVER;
        }
    }
    return CMD_OK;
}

char *api_session_path(const char *id, const char *suffix)
{
    char *esc = net_escape(id);
    if (!esc) return NULL;
    size_t n = strlen("/v1/sessions/") + strlen(esc) + strlen(suffix) + 1;
    char *p = malloc(n);
    if (p) snprintf(p, n, "/v1/sessions/%s%s", esc, suffix);
    free(esc);
    return p;
}

int api_get(cmd_ctx *c, const char *path, bool raw, json_t **js)
{
    net_response r;
    int rc = api_call(c, "GET", path, NULL, NULL, NULL, &r, js);
    if (rc) return rc;
    if (raw) {
        fwrite(r.body, 1, r.len, stdout);
        if (r.len == 0 || r.body[r.len - 1] != '\n') putchar('\n');
    }
    net_response_free(&r);
    if (!*js) {
        cli_error("unexpected empty answer from the server");
        return CMD_ESERVER;
    }
    return CMD_OK;
}

void api_print_raw(const net_response *r)
{
    fwrite(r->body, 1, r->len, stdout);
    if (r->len == 0 || r->body[r->len - 1] != '\n') putchar('\n');
}

char *api_subpath(const char *path, const char *suffix)
{
    size_t n = strlen(path) + strlen(suffix) + 1;
    char *p = malloc(n);
    if (p) snprintf(p, n, "%s%s", path, suffix);
    return p;
}

int api_stream(cmd_ctx *c, const char *path, net_chunk_fn chunk, void *arg)
{
    net_response r;
    int rc = net_stream(c->http, path, chunk, arg, api_tick_sigint, NULL, &r);
    if (rc != NET_OK) return api_transport(c, rc);
    int st = CMD_OK;
    if (r.status < 200 || r.status > 299) {
        api_problem(&r);
        st = CMD_ESERVER;
    }
    net_response_free(&r);
    return st;
}

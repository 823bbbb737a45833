/* cmd_session.c -- the commands that change a session: create, step, cancel and delete. */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "api.h"
#include "cli.h"
#include "cmd_entries.h"
#include "format.h"
#include "options.h"
#include "wait.h"

int cmd_create(cmd_ctx *c, int argc, char **argv)
{
    static const char *const extra[] = {"--quiet", NULL};
    opt_spec s;
    int rc = opt_parse_spec(argc, argv, extra, &s);
    bool quiet = s.nargs > 0;
    json_t *js = NULL;
    if (!rc) rc = opt_create_session(c, argv[0], &s, c->json, &js);
    if (!rc && !c->json) {
        if (quiet) {
            printf("%s\n", json_string_value(json_object_get(js, "id")));
        } else {
            printf("created session %s\n", json_string_value(json_object_get(js, "id")));
            rc = fmt_print_session(js);
        }
    }
    json_decref(js);
    opt_spec_free(&s);
    return rc;
}

/* Print a finished step: the raw JSON, or the outcome and the new state. */
static int cmd_print_step(cmd_ctx *c, const char *id, const json_t *js, const char *raw,
                          double ruptures_before)
{
    const char *stop = wait_stop_reason(js);
    if (c->json) {
        if (raw) printf("%s%s", raw, raw[0] && raw[strlen(raw) - 1] == '\n' ? "" : "\n");
    } else {
        double performed = fmt_num(json_object_get(js, "performed"), -1);
        if (performed < 0)
            performed = fmt_num(json_object_get(js, "ruptures"), 0) - ruptures_before;
        char t[64], cells[64], gel[64];
        fmt_value(t, sizeof t, json_object_get(js, "time"));
        fmt_value(cells, sizeof cells, json_object_get(js, "cells"));
        fmt_value(gel, sizeof gel, json_object_get(js, "gel_fraction"));
        printf("session %s: %.0f ruptures (%s); t=%s, cells=%s, gel fraction=%s\n", id, performed,
               stop, t, cells, gel);
    }
    if (strcmp(stop, "cancelled") == 0) {
        cli_error("the step was cancelled");
        return CMD_ESERVER;
    }
    if (strcmp(stop, "failed") == 0) {
        const char *why =
            json_string_value(json_object_get(json_object_get(js, "operation"), "error"));
        cli_error("the step failed: %s", why ? why : "(no reason given)");
        return CMD_ESERVER;
    }
    if (strcmp(stop, "numeric") == 0)
        cli_error("warning: the model cannot continue (see 'foamctl show %s')", id);
    return CMD_OK;
}

/* The arguments of step: ID, then K or --until-time T or --time DT, and --no-wait. */
typedef struct step_args {
    const char *id, *k, *until, *dt;
    bool nowait;
} step_args;

static int step_parse_args(int argc, char **argv, step_args *a)
{
    const char *cmd = argv[0];
    memset(a, 0, sizeof *a);
    for (int i = 1; i < argc; i++) {
        int r;
        const char *v;
        if ((r = cli_opt(cmd, argc, argv, &i, "--until-time", &v))) {
            if (r < 0) return CMD_EUSAGE;
            a->until = v;
        } else if ((r = cli_opt(cmd, argc, argv, &i, "--time", &v))) {
            if (r < 0) return CMD_EUSAGE;
            a->dt = v;
        } else if (strcmp(argv[i], "--no-wait") == 0) {
            a->nowait = true;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cli_unknown(cmd, argv[i]);
        } else if (!a->id) {
            a->id = argv[i];
        } else if (!a->k) {
            a->k = argv[i];
        } else {
            return cli_unknown(cmd, argv[i]);
        }
    }
    int rc = cli_need_id(cmd, a->id);
    if (rc) return rc;
    if ((a->k != NULL) + (a->until != NULL) + (a->dt != NULL) != 1)
        return cli_usage(cmd, "give exactly one of K (ruptures), --until-time T or --time DT");
    return CMD_OK;
}

/* The step request for a: {"ruptures": K}, {"until_time": T} or {"time": DT}. */
static int step_body(const char *cmd, const step_args *a, json_t **body)
{
    *body = NULL;
    json_t *v;
    const char *key;
    if (a->k) {
        uint64_t n;
        if (cli_parse_u64(a->k, &n) || n > INT64_MAX)
            return cli_usage(cmd, "K must be a nonnegative integer, not '%s'", a->k);
        key = "ruptures";
        v = json_integer((json_int_t)n);
    } else {
        const char *s = a->until ? a->until : a->dt;
        double t;
        if (cli_parse_real(s, &t) || t < 0)
            return cli_usage(cmd, "%s expects a nonnegative number, not '%s'",
                             a->until ? "--until-time" : "--time", s);
        key = a->until ? "until_time" : "time";
        v = json_real(t);
    }
    *body = json_object();
    if (!*body || json_object_set_new(*body, key, v)) {
        json_decref(*body);
        *body = NULL;
        cli_error("out of memory");
        return CMD_ESERVER;
    }
    return CMD_OK;
}

/* --no-wait: start the step in the background and print the operation it became. */
static int step_start(cmd_ctx *c, const char *id, const char *path, json_t *body)
{
    json_object_set_new(body, "wait", json_false());
    char *spath = api_subpath(path, "/step");
    net_response r;
    json_t *js = NULL;
    int rc = spath ? api_call(c, "POST", spath, body, NULL, NULL, &r, &js) : CMD_ESERVER;
    free(spath);
    if (rc) return rc;
    if (c->json) {
        api_print_raw(&r);
    } else {
        char op[256];
        fmt_operation(op, sizeof op, json_object_get(js, "operation"));
        printf("session %s: operation %s\n", id, op);
    }
    net_response_free(&r);
    json_decref(js);
    return CMD_OK;
}

/* Step and wait for the end, then print what the step did. */
static int step_and_wait(cmd_ctx *c, const char *id, const char *path, const json_t *body)
{
    /* ruptures before, to report what a polled (202) step performed */
    json_t *before = NULL;
    int rc = api_get(c, path, false, &before);
    double r0 = fmt_num(json_object_get(before, "ruptures"), 0);
    json_decref(before);
    json_t *js = NULL;
    char *raw = NULL;
    if (!rc) rc = wait_step(c, path, body, &js, &raw);
    if (!rc) rc = cmd_print_step(c, id, js, raw, r0);
    json_decref(js);
    free(raw);
    return rc;
}

int cmd_step(cmd_ctx *c, int argc, char **argv)
{
    step_args a;
    json_t *body = NULL;
    int rc = step_parse_args(argc, argv, &a);
    if (!rc) rc = step_body(argv[0], &a, &body);
    if (rc) return rc;
    char *path = api_session_path(a.id, "");
    if (!path)
        rc = CMD_ESERVER;
    else if (a.nowait)
        rc = step_start(c, a.id, path, body);
    else
        rc = step_and_wait(c, a.id, path, body);
    json_decref(body);
    free(path);
    return rc;
}

int cmd_cancel(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    int rc = cli_one_id(argc, argv, &id);
    if (rc) return rc;
    char *path = api_session_path(id, "/cancel");
    net_response r;
    json_t *js = NULL;
    rc = path ? api_call(c, "POST", path, NULL, NULL, NULL, &r, &js) : CMD_ESERVER;
    free(path);
    if (rc) return rc;
    if (c->json) {
        api_print_raw(&r);
    } else if (json_is_false(json_object_get(js, "cancelled"))) {
        printf("session %s: no step was running\n", id);
    } else {
        char t[64], rup[64];
        fmt_value(t, sizeof t, json_object_get(js, "time"));
        fmt_value(rup, sizeof rup, json_object_get(js, "ruptures"));
        printf("session %s: step cancelled at t=%s (%s ruptures)\n", id, t, rup);
    }
    net_response_free(&r);
    json_decref(js);
    return CMD_OK;
}

int cmd_delete(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    int rc = cli_one_id(argc, argv, &id);
    if (rc) return rc;
    char *path = api_session_path(id, "");
    net_response r;
    rc = path ? api_call(c, "DELETE", path, NULL, NULL, NULL, &r, NULL) : CMD_ESERVER;
    free(path);
    if (rc) return rc;
    if (c->json && r.len)
        api_print_raw(&r);
    else if (!c->json)
        printf("deleted session %s\n", id);
    net_response_free(&r);
    return CMD_OK;
}

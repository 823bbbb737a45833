/* wait.c -- waiting for a step with progress and Ctrl-C; see wait.h. The step request itself
 * is ticked every 100 ms by the transport: each tick checks Ctrl-C and, past the delay, polls
 * the session to redraw the bar. */
#include "wait.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api.h"
#include "cli.h"
#include "format.h"
#include "progress.h"

typedef struct wait_watch {
    cmd_ctx *c;
    const char *path; /* the session's path */
    double started, next_poll;
    bool progress;
    double delay; /* seconds before the bar shows */
} wait_watch;

/* Seconds a step runs before its progress bar shows: FOAMCTL_PROGRESS_DELAY, default 0.5. */
static double wait_progress_delay(void)
{
    const char *v = getenv("FOAMCTL_PROGRESS_DELAY");
    char *end;
    double d = v ? strtod(v, &end) : 0.5;
    return v && (*end || !(d >= 0) || d > 3600) ? 0.5 : d;
}

/* Draw the bar from a session object polled while an operation runs. */
static void wait_draw(const json_t *s)
{
    const json_t *op = json_object_get(s, "operation");
    const char *state = json_string_value(json_object_get(op, "state"));
    if (!state || strcmp(state, "running") != 0) return;
    double done = fmt_num(json_object_get(op, "ruptures_done"), 0);
    double target = fmt_num(json_object_get(op, "target_ruptures"), -1);
    double elapsed = fmt_num(json_object_get(op, "elapsed_seconds"), 0);
    double eta = fmt_num(json_object_get(op, "eta_seconds"), -1);
    double f = -1;
    if (target > 0)
        f = done / target;
    else if (eta >= 0 && elapsed + eta > 0)
        f = elapsed / (elapsed + eta);
    char text[160], etas[32] = "";
    if (eta >= 0) snprintf(etas, sizeof etas, "  eta %.0f s", ceil(eta));
    snprintf(text, sizeof text, "t=%.4g  %.0f ruptures  %.1f s%s",
             fmt_num(json_object_get(s, "time"), 0), done, elapsed, etas);
    prog_draw(f, text);
}

/* Poll the session for the progress bar (at most 4 times a second, after half a second). */
static void wait_poll(wait_watch *w)
{
    if (!w->progress) return;
    double now = prog_now();
    if (now < w->next_poll || now - w->started < w->delay) return;
    w->next_poll = now + 0.25;
    net_response r;
    if (net_request(w->c->http, "GET", w->path, NULL, 5, NULL, NULL, &r) != NET_OK) return;
    json_t *s = r.status == 200 ? json_loadb(r.body, r.len, 0, NULL) : NULL;
    if (s) wait_draw(s);
    json_decref(s);
    net_response_free(&r);
}

static int wait_tick(void *arg)
{
    wait_watch *w = arg;
    if (prog_interrupted()) return 1;
    wait_poll(w);
    return 0;
}

/* True if the session object s has an operation still running. */
static bool wait_running(const json_t *s)
{
    const json_t *op = json_object_get(s, "operation");
    const char *state = json_string_value(json_object_get(op, "state"));
    return state && strcmp(state, "running") == 0;
}

/* Sleep about 0.1 s, waking early on Ctrl-C. */
static void wait_pause(void)
{
    for (int k = 0; k < 4 && !prog_interrupted(); k++) {
        struct timespec ts = {0, 25000000};
        nanosleep(&ts, NULL);
    }
}

/* Cancel the session's operation and read the session back: *t its time (-1 if unknown),
 * *running whether the operation still runs. 0, or -1 if the server can't be reached. */
static int wait_cancel_once(cmd_ctx *c, const char *path, const char *cpath, double *t,
                            bool *running)
{
    net_response r;
    if (net_request(c->http, "POST", cpath, "{}", 10, NULL, NULL, &r) != NET_OK) return -1;
    net_response_free(&r);
    if (net_request(c->http, "GET", path, NULL, 10, NULL, NULL, &r) != NET_OK) return -1;
    json_t *s = r.status == 200 ? json_loadb(r.body, r.len, 0, NULL) : NULL;
    net_response_free(&r);
    *running = wait_running(s);
    *t = fmt_num(json_object_get(s, "time"), -1);
    json_decref(s);
    return 0;
}

/* After Ctrl-C: cancel the session's operation (retrying while one still runs), report, and
 * return CMD_EINTR. */
static int wait_interrupted(cmd_ctx *c, const char *path)
{
    prog_clear();
    char *cpath = api_subpath(path, "/cancel");
    double t = -1;
    bool running = true;
    for (int tries = 0; cpath && running && tries < 20; tries++) {
        if (wait_cancel_once(c, path, cpath, &t, &running)) break;
        if (running) {
            struct timespec ts = {0, 100000000};
            nanosleep(&ts, NULL);
        }
    }
    free(cpath);
    if (t >= 0)
        cli_error("interrupted: the step was cancelled at t=%g", t);
    else
        cli_error("interrupted");
    return CMD_EINTR;
}

/* Finish a call to path that returned rc with answer *r and its JSON js: Ctrl-C becomes a
 * cancel, an empty answer is an error, and any error clears the bar. */
static int wait_checked(cmd_ctx *c, const char *path, int rc, net_response *r, const json_t *js)
{
    if (rc == CMD_EINTR) return wait_interrupted(c, path);
    if (rc == CMD_OK && !js) {
        net_response_free(r);
        cli_error("unexpected empty answer from the server");
        rc = CMD_ESERVER;
    }
    if (rc) prog_clear();
    return rc;
}

/* Poll the session at path until its operation ends; *r and *js hold the latest answer,
 * replaced in place. Returns CMD_OK, or a status (printed) with *r and *js freed. */
static int wait_until_done(cmd_ctx *c, const char *path, const wait_watch *w, net_response *r,
                           json_t **js)
{
    while (wait_running(*js)) {
        wait_pause();
        net_response_free(r);
        json_decref(*js);
        *js = NULL;
        if (prog_interrupted()) return wait_interrupted(c, path);
        int rc = api_call(c, "GET", path, NULL, NULL, NULL, r, js);
        rc = wait_checked(c, path, rc, r, *js);
        if (rc) return rc;
        if (w->progress && prog_now() - w->started >= w->delay) wait_draw(*js);
    }
    return CMD_OK;
}

int wait_step(cmd_ctx *c, const char *path, const json_t *body, json_t **out, char **raw)
{
    *out = NULL;
    if (raw) *raw = NULL;
    char *spath = api_subpath(path, "/step");
    if (!spath) return CMD_ESERVER;
    wait_watch w = {c, path, prog_now(), 0, prog_enabled(), wait_progress_delay()};
    net_response r;
    json_t *js = NULL;
    int rc = api_call(c, "POST", spath, body, wait_tick, &w, &r, &js);
    free(spath);
    rc = wait_checked(c, path, rc, &r, js);
    if (!rc && r.status == 202) rc = wait_until_done(c, path, &w, &r, &js);
    if (rc) return rc;
    prog_clear();
    if (raw) {
        *raw = malloc(r.len + 1);
        if (*raw) memcpy(*raw, r.body, r.len + 1);
    }
    net_response_free(&r);
    *out = js;
    return CMD_OK;
}

const char *wait_stop_reason(const json_t *js)
{
    const char *stop = json_string_value(json_object_get(js, "stop"));
    if (stop) return stop;
    const json_t *op = json_object_get(js, "operation");
    stop = json_string_value(json_object_get(op, "stop"));
    if (stop) return stop;
    const char *state = json_string_value(json_object_get(op, "state"));
    if (state && strcmp(state, "done") == 0 && json_is_true(json_object_get(js, "absorbed")))
        return "absorbed";
    return state ? state : "done";
}

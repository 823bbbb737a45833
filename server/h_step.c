/* h_step.c -- handlers that advance sessions: step (waiting, or as an operation) and cancel.
 *
 * A step runs in a thread of its own (session.c). By default the request waits for it with
 * its connection suspended; "wait": false or Prefer: respond-async answers 202 at once with
 * Location (the session to poll) and Retry-After. A cancel waits the same way for the step to
 * stop, which the model does within MODEL_CANCEL_POLL_MS. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "http.h"
#include "jsonmodel.h"
#include "jsonsession.h"

#define STEP_RETRY_AFTER 1 /* seconds a client polling an operation is asked to wait */

/* Parse {"ruptures":k} | {"until_time":T} | {"time":dt}, "wait". Returns 0 or queues 422. */
static int parse_step(http_req *r, json_t *body, double now, model_step_req *q, bool *wait,
                      enum MHD_Result *sent)
{
    const char *key;
    json_t *v;
    int given = 0;
    *wait = true;
    q->ruptures = UINT64_MAX;
    q->until_time = -1;
    json_object_foreach(body, key, v)
    {
        if (strcmp(key, "ruptures") == 0) {
            int rc = jm_get_uint(v, (uint64_t)INT64_MAX, &q->ruptures);
            if (rc) {
                *sent = http_problem(r, 422, rc == -2 ? "invalid-field" : "out-of-range",
                                     "'ruptures' must be an integer in [0, 2^63-1]");
                return -1;
            }
            given++;
        } else if (strcmp(key, "until_time") == 0 || strcmp(key, "time") == 0) {
            if (!json_is_number(v)) {
                *sent = http_problem(r, 422, "invalid-field", "'%s' must be a number", key);
                return -1;
            }
            double t = json_number_value(v);
            if (!isfinite(t) || t < 0 || t > JM_TIME_MAX) {
                *sent = http_problem(r, 422, "out-of-range", "'%s' must be in [0, %g]", key,
                                     JM_TIME_MAX);
                return -1;
            }
            q->until_time = key[0] == 'u' ? t : now + t;
            given++;
        } else if (strcmp(key, "wait") == 0) {
            if (!json_is_boolean(v)) {
                *sent = http_problem(r, 422, "invalid-field", "'wait' must be a boolean");
                return -1;
            }
            *wait = json_is_true(v);
        } else {
            *sent =
                http_problem(r, 422, "invalid-field",
                             "unknown field '%s' (expected ruptures, until_time, time, wait)", key);
            return -1;
        }
    }
    if (given != 1) {
        *sent = http_problem(r, 422, "invalid-field",
                             "give exactly one of 'ruptures', 'until_time', 'time'");
        return -1;
    }
    return 0;
}

/* What a waiting request answers once its step has ended, built from the state the step
 * ended at (the step's thread fills it; the request's worker answers it). */
typedef struct step_end {
    json_t *session; /* NULL: no copy could be made */
    sess_op op;
} step_end;

/* The step's thread: keep the end state for the answer, then resume the request. */
static void keep_end(void *arg, const sess_view *end)
{
    http_req *r = arg;
    step_end *e = r->wjob;
    if (end) {
        e->session = jm_session_view(end);
        e->op = end->op;
    }
    http_wake(r);
}

/* Answer a waiting step with the state it ended at. */
static enum MHD_Result step_answer(http_req *r)
{
    step_end *e = r->wjob;
    r->wjob = NULL;
    enum MHD_Result rc;
    if (!e->session) {
        /* the step has run (a 503 would say it has not): no answer, the connection closes,
         * and the client reads the session's state */
        rc = MHD_NO;
    } else if (e->op.state == OP_FAILED) {
        json_decref(e->session);
        rc = http_problem(r, 503, e->op.problem[0] ? e->op.problem : "step-failed",
                          "the step stopped after %llu ruptures: %s (the session holds that state)",
                          (unsigned long long)e->op.done, e->op.error);
    } else {
        json_object_set_new(e->session, "performed", json_integer((json_int_t)e->op.done));
        json_object_set_new(e->session, "stop", json_string(jm_stop_name(&e->op)));
        rc = http_json(r, 200, e->session);
    }
    free(e);
    return rc;
}

/* Answer a cancel with the state the step stopped at. */
static enum MHD_Result cancel_answer(http_req *r)
{
    step_end *e = r->wjob;
    r->wjob = NULL;
    json_t *o = e->session;
    free(e);
    if (!o) return MHD_NO; /* the cancel has happened: no answer rather than a 503 */
    json_object_set_new(o, "cancelled", json_true());
    return http_json(r, 200, o);
}

/* Prepare r to wait for a step's end (answered by resume once keep_end has run). */
static int wait_for_end(http_req *r)
{
    step_end *e = calloc(1, sizeof *e);
    if (!e) return -1;
    r->wjob = e;
    pthread_mutex_init(&r->wlock, NULL);
    r->wlock_init = true;
    return 0;
}

/* True if the request carries Prefer: respond-async (RFC 7240; tokens case-insensitive). */
static bool prefers_async(http_req *r)
{
    const char *h = MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, "Prefer");
    const char *tok = "respond-async";
    size_t n = strlen(tok);
    for (const char *p = h; p && *p;) {
        while (*p == ' ' || *p == '\t' || *p == ',')
            p++;
        const char *end = p + strcspn(p, ",;");
        const char *e = end;
        while (e > p && (e[-1] == ' ' || e[-1] == '\t'))
            e--;
        if ((size_t)(e - p) == n && strncasecmp(p, tok, n) == 0) return true;
        p = end + strcspn(end, ","); /* skip the preference's parameters */
    }
    return false;
}

/* Start the step; s's handle passes to r->wsession on success. */
static enum MHD_Result step(http_req *r, session *s, json_t *body)
{
    srv *sv = r->server;
    sess_view v;
    if (sess_view_get(s, &v)) return http_problem(r, 503, "out-of-memory", "out of memory");
    double now = v.sum.time;
    sess_view_free(&v);
    model_step_req q;
    bool wait;
    enum MHD_Result sent;
    if (parse_step(r, body, now, &q, &wait, &sent)) return sent;
    /* the step contract: a step waits whatever its size (its connection suspended, no worker
     * held); the client asks for an operation with "wait": false or Prefer: respond-async */
    bool background = !wait || prefers_async(r);
    if (!background && wait_for_end(r))
        return http_problem(r, 503, "out-of-memory", "could not start the step");
    sess_status st = sess_step(sv->table, s, &q, background ? NULL : keep_end, r);
    if (st != SESS_OK) {
        free(r->wjob);
        r->wjob = NULL;
    }
    switch (st) {
    case SESS_OK:
        break;
    case SESS_ENOTFOUND:
        return http_problem(r, 404, "unknown-session", "no session '%s'", sess_id(s));
    case SESS_EBUSY:
        return http_problem(r, 409, "session-busy",
                            "session '%s' is running a step; poll it or cancel it", sess_id(s));
    case SESS_EOPS:
        return http_problem(r, 503, "limit-exceeded",
                            "max-operations = %llu steps and builds are running (or the server "
                            "is stopping)",
                            (unsigned long long)sv->cfg.max_operations);
    default:
        return http_problem(r, 503, "out-of-memory", "could not start the step");
    }
    if (background) {
        snprintf(r->location, sizeof r->location, "/v1/sessions/%s", sess_id(s));
        r->retry_after = STEP_RETRY_AFTER;
        return http_json(r, 202, jm_session(s));
    }
    return http_wait(r, step_answer);
}

enum MHD_Result h_session_step(http_req *r)
{
    enum MHD_Result sent;
    json_t *body = http_body_object(r, false, &sent);
    if (!body) return sent;
    session *s = h_lookup(r, &sent);
    if (!s) {
        json_decref(body);
        return sent;
    }
    enum MHD_Result rc = step(r, s, body);
    json_decref(body);
    sess_release(r->server->table, s);
    return rc;
}

enum MHD_Result h_session_cancel(http_req *r)
{
    enum MHD_Result sent;
    if (!http_body_no_fields(r, &sent)) return sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    if (!sess_cancel(s)) {
        json_t *o = jm_session(s);
        if (o) json_object_set_new(o, "cancelled", json_false());
        sess_release(r->server->table, s);
        return http_json(r, 200, o);
    }
    /* the step stops within a cancel poll: wait for it with the connection suspended */
    if (!wait_for_end(r) && sess_when_idle(s, keep_end, r)) {
        sess_release(r->server->table, s);
        return http_wait(r, cancel_answer);
    }
    free(r->wjob); /* it ended meanwhile (or no memory to wait): answer with what is now */
    r->wjob = NULL;
    json_t *o = jm_session(s);
    if (o) json_object_set_new(o, "cancelled", json_true());
    sess_release(r->server->table, s);
    return http_json(r, 200, o);
}

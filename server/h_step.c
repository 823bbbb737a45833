/* h_step.c -- handlers that advance sessions: step (sync or as an operation) and cancel. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "http.h"
#include "jsonmodel.h"

#define STEP_TIME_MAX 1e9 /* no model's time scale reaches this: larger is a client error */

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
            if (!isfinite(t) || t < 0 || t > STEP_TIME_MAX) {
                *sent = http_problem(r, 422, "out-of-range", "'%s' must be in [0, %g]", key,
                                     STEP_TIME_MAX);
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

/* Answer a finished synchronous step (called once the operation has ended). */
static enum MHD_Result step_answer(http_req *r)
{
    session *s = r->wsession;
    r->wsession = NULL;
    sess_view v;
    enum MHD_Result rc;
    if (sess_view_get(s, &v)) {
        rc = http_problem(r, 503, "out-of-memory", "could not report the step");
    } else if (v.op.state == OP_FAILED) {
        rc = http_problem(r, 503, "step-failed",
                          "the step stopped after %llu ruptures: %s (the session holds that state)",
                          (unsigned long long)v.op.done, v.op.error);
    } else {
        json_t *o = jm_session_view(&v);
        json_object_set_new(o, "performed", json_integer((json_int_t)v.op.done));
        json_object_set_new(o, "stop", json_string(jm_stop_name(&v.op)));
        rc = http_json(r, 200, o);
    }
    sess_view_free(&v);
    sess_release(r->server->table, s);
    return rc;
}

/* Start the step; s's handle passes to r->wsession on success. */
static enum MHD_Result step(http_req *r, session *s, json_t *body)
{
    srv *sv = r->server;
    sess_view v;
    if (sess_view_get(s, &v)) return http_problem(r, 503, "out-of-memory", "out of memory");
    double now = v.sum.time;
    double N = (double)v.sum.initial_cells;
    sess_view_free(&v);
    model_step_req q;
    bool wait;
    enum MHD_Result sent;
    if (parse_step(r, body, now, &q, &wait, &sent)) return sent;
    /* large steps become operations: by ruptures, or by the ruptures a time target implies */
    double work = q.ruptures != UINT64_MAX ? (double)q.ruptures : (q.until_time - now) * N;
    bool background = !wait || work > (double)sv->cfg.async_ruptures;
    if (!background) {
        pthread_mutex_init(&r->wlock, NULL);
        r->wlock_init = true;
    }
    switch (sess_step(sv->table, s, &q, background ? NULL : http_wake, r)) {
    case SESS_OK:
        break;
    case SESS_EBUSY:
        return http_problem(r, 409, "session-busy",
                            "session '%s' is running a step; poll it or cancel it", sess_id(s));
    case SESS_EOPS:
        return http_problem(r, 503, "limit-exceeded",
                            "max-operations = %llu steps are running (or the server is stopping)",
                            (unsigned long long)sv->cfg.max_operations);
    default:
        return http_problem(r, 503, "out-of-memory", "could not start the step");
    }
    if (background) return http_json(r, 202, jm_session(s));
    sess_retain(s); /* the answer needs the session until the step ends */
    r->wsession = s;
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

/* Answer a cancel with the consistent state the step stopped at. */
static enum MHD_Result cancel_answer(http_req *r)
{
    session *s = r->wsession;
    r->wsession = NULL;
    json_t *o = jm_session(s);
    if (o) json_object_set_new(o, "cancelled", json_true());
    sess_release(r->server->table, s);
    return http_json(r, 200, o);
}

enum MHD_Result h_session_cancel(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    if (!sess_cancel(s)) {
        json_t *o = jm_session(s);
        if (o) json_object_set_new(o, "cancelled", json_false());
        sess_release(r->server->table, s);
        return http_json(r, 200, o);
    }
    /* the step stops within a cancel poll; wait for it with the connection suspended */
    pthread_mutex_init(&r->wlock, NULL);
    r->wlock_init = true;
    r->wsession = s; /* the lookup's handle passes to the answer */
    if (!sess_when_idle(s, http_wake, r)) http_wake(r); /* already idle (or no memory) */
    return http_wait(r, cancel_answer);
}

/* h_series.c -- handlers for a session's time series: start recording (POST .../record, or
 * "record" in a create request through h_series_build/h_series_attach) and read it
 * (GET .../series, JSON or CSV). The recording itself happens inside the session's steps
 * (series.h), at exact rupture counts whatever the steps' sizes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http.h"
#include "jsonmodel.h"
#include "render.h"
#include "jsonensemble.h"
#include "series.h"
#include "store.h"

static enum MHD_Result series_refused(http_req *r, session *s, sess_status st, size_t bytes,
                                      const model_error *me)
{
    switch (st) {
    case SESS_EBUSY:
        return http_problem(r, 409, "session-busy",
                            "session '%s' is running a step; recording starts between steps",
                            sess_id(s));
    case SESS_EMEMORY:
        return http_problem(r, 503, "limit-exceeded",
                            "recording needs about %zu bytes; with what is held that exceeds "
                            "memory-budget = %llu",
                            bytes, (unsigned long long)r->server->cfg.memory_budget);
    default:
        return http_problem(r, 503, "out-of-memory", "%s", me->msg[0] ? me->msg : "out of memory");
    }
}

/* The store's record of a series attached to a running session (sess_commit_fn). */
typedef struct record_commit {
    store *st;
    const json_t *record;
    store_status ss;
} record_commit;

static int commit_record(void *ctx, const char *id, char *err, size_t errlen)
{
    record_commit *c = ctx;
    c->ss = store_record(c->st, id, c->record, err, errlen);
    return c->ss != STORE_OK;
}

int h_series_build(http_req *r, const model_class *cls, json_t *record, struct sess_series **out,
                   size_t *bytes, enum MHD_Result *sent)
{
    ensj_error e;
    if (series_from_record(record, cls, r->server->cfg.max_ensemble_times, out, bytes, &e)) {
        *sent = http_problem(r, (unsigned)e.status, e.type, "%s", e.msg);
        return -1;
    }
    return 0;
}

int h_series_attach(http_req *r, session *s, struct sess_series *ser, size_t bytes,
                    const json_t *record, enum MHD_Result *sent)
{
    model_error me = {0};
    record_commit c = {.st = r->server->store, .record = record};
    bool stored = c.st && record;
    sess_status st =
        sess_set_series(r->server->table, s, ser, bytes, stored ? commit_record : NULL, &c, &me);
    if (st == SESS_ECOMMIT)
        *sent = http_problem(r, 503, c.ss == STORE_EFULL ? "storage-full" : "storage-failed",
                             "the recording could not be stored, the session records as before: %s",
                             me.msg);
    else if (st != SESS_OK)
        *sent = series_refused(r, s, st, bytes, &me);
    return st == SESS_OK ? 0 : -1;
}

enum MHD_Result h_session_record(http_req *r)
{
    enum MHD_Result sent;
    json_t *body = http_body_json(r, false, &sent); /* a list of times, or an object */
    if (!body) return sent;
    session *s = h_lookup(r, &sent); /* its model says which statistics exist */
    if (!s) {
        json_decref(body);
        return sent;
    }
    struct sess_series *ser;
    size_t bytes;
    int rc = h_series_build(r, sess_class(s), body, &ser, &bytes, &sent);
    if (rc) {
        json_decref(body);
        sess_release(r->server->table, s);
        return sent;
    }
    rc = h_series_attach(r, s, ser, bytes, body, &sent); /* answered once stored */
    json_decref(body);
    if (rc == 0) { /* answer with the series so far */
        size_t len = 0;
        bool none;
        char *text = sess_series_text(s, false, &len, &none);
        sent = text ? http_raw(r, 200, "application/json", text, len)
                    : http_problem(r, 503, "out-of-memory", "out of memory");
    }
    sess_release(r->server->table, s);
    return sent;
}

/* A series answer being built (render.h): the session (a handle) and the points it shows. */
typedef struct series_job {
    srv *sv;
    session *s;
    uint64_t serial;
    size_t count;
    bool csv;
} series_job;

static void series_job_free(void *arg)
{
    series_job *j = arg;
    sess_release(j->sv->table, j->s);
    free(j);
}

static int render_series(void *arg, char **text, size_t *len, render_error *err)
{
    series_job *j = arg;
    bool gone = false;
    series_copy *c = sess_series_copy(j->s, j->serial, j->count, &gone);
    if (gone) { /* replaced (POST .../record) since it was asked for */
        err->status = 409;
        err->type = "session-busy";
        snprintf(err->msg, sizeof err->msg,
                 "session '%s' started another recording while this answer was being built; ask "
                 "again",
                 sess_id(j->s));
        return -1;
    }
    size_t plen = 0;
    char *prov = c && !j->csv ? jm_dumps(sess_provenance(j->s), &plen) : NULL;
    if (c && (j->csv || prov))
        *text = series_copy_render(c, sess_class(j->s), prov, plen, j->csv, len);
    free(prov);
    series_copy_free(c);
    return *text ? 0 : -1;
}

enum MHD_Result h_session_series(http_req *r)
{
    int csv = h_wants_csv(r);
    if (csv < 0)
        return http_problem(r, 400, "invalid-parameter", "'format' must be 'json' or 'csv'");
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    series_job *j = calloc(1, sizeof *j);
    if (!j) {
        sess_release(r->server->table, s);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    *j = (series_job){.sv = r->server, .s = s, .csv = csv};
    size_t bound;
    if (!sess_series_info(s, csv, &j->serial, &j->count, &bound)) {
        char id[24];
        snprintf(id, sizeof id, "%s", sess_id(s));
        series_job_free(j);
        return http_problem(r, 404, "no-series",
                            "session '%s' records no series (POST /v1/sessions/%s/record)", id, id);
    }
    render_req q = {.version = j->count,
                    .bound = bound,
                    .ctype = csv ? "text/csv; charset=utf-8" : "application/json",
                    .fn = render_series,
                    .ctx = j,
                    .ctx_free = series_job_free};
    snprintf(q.key, sizeof q.key, "series/%s/%llu/%s", sess_id(s), (unsigned long long)j->serial,
             csv ? "csv" : "json");
    return render_answer(r, &q);
}

/* h_sessions.c -- handlers for the session collection and items: create, list, get, delete. */
#define _GNU_SOURCE /* POLLRDHUP, gettid */
#include <poll.h>
#include <sys/resource.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>

#include "http.h"
#include "jsonmodel.h"
#include "jsonsession.h"
#include "provenance.h"
#include "series.h"
#include "rng.h"
#include "store.h"

static uint64_t pick_seed(void)
{
    uint64_t x = 0;
    if (getrandom(&x, sizeof x, 0) != (ssize_t)sizeof x)
        x = (uint64_t)(uintptr_t)&x ^ 0x9e3779b97f4a7c15ULL;
    return x % (RNG_SEED_MAX + 1);
}

/* A create request whose model is being built in a thread of its own. */
typedef struct create_job {
    http_req *r;
    const model_class *cls;
    jm_params_buf pb;
    json_t *body;
    uint64_t seed, limit;
    bool implied; /* no cells requested: the preset implies them */
    size_t bytes;
    model *m;
    model_error me;
    int rc;
    double build_s;             /* seconds model_create took */
    struct sess_series *series; /* "record", attached once the session exists */
    size_t series_bytes;
} create_job;

/* Build j's model (then wake its request): stopped at shutdown between Lloyd iterations. */
static void *build(create_job *j)
{
    sess_table *t = j->r->server->table;
    j->pb.p.cancel = sess_table_stop_flag(t);
    double t0 = sess_now();
    j->rc = model_create(j->cls, &j->pb.p, &j->m, &j->me);
    j->build_s = sess_now() - t0;
    /* no longer an operation before its answer (a client's next create is not refused);
     * shutdown still waits for the answer (http_drain: the request is waiting) */
    sess_table_build_end(t);
    http_wake(j->r); /* from here on j and its request may be gone */
    return NULL;
}

/* A build's own thread, at the steps' nice (it is an operation: queries go first). */
static void *create_thread(void *arg)
{
    create_job *j = arg;
    setpriority(PRIO_PROCESS, (id_t)gettid(), (int)j->r->server->cfg.step_nice);
    return build(j);
}

/* True if the client of r has closed its connection (checked before a create is kept). */
static bool client_gone(http_req *r)
{
    if (r->abandoned) return true;
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(r->conn, MHD_CONNECTION_INFO_CONNECTION_FD);
    if (!ci) return false;
    struct pollfd p = {.fd = ci->connect_fd, .events = POLLIN | POLLRDHUP};
    return poll(&p, 1, 0) == 1 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR));
}

/* Answer a create once its model is built (or failed): limits, insertion, 201. */
static enum MHD_Result create_answer(http_req *r)
{
    create_job *j = r->wjob;
    r->wjob = NULL;
    srv *sv = r->server;
    const model_class *cls = j->cls;
    enum MHD_Result res;
    model_summary sum;
    if (j->rc) {
        sess_table_unreserve(sv->table, r->user, j->bytes);
        if (j->rc == MODEL_ECANCELLED)
            res = http_problem(r, 503, "limit-exceeded",
                               "the server is stopping: the build was stopped (%s)", j->me.msg);
        else if (j->rc == MODEL_ENOMEM)
            res = http_problem(r, 503, "out-of-memory", "%s", j->me.msg);
        else
            res = http_problem(r, 422, j->rc == MODEL_ELIMIT ? "limit-exceeded" : "invalid-field",
                               "%s", j->me.msg);
    } else if (client_gone(r)) {
        /* nobody can learn the new session's id: do not keep it */
        model_free(j->m);
        sess_table_unreserve(sv->table, r->user, j->bytes);
        res = MHD_NO;
    } else if (j->implied && (model_get_summary(j->m, &sum), sum.initial_cells > j->limit)) {
        /* presets that imply their own size (custom); a requested size was checked before
         * building, and the cells built (a lattice rounds) are reported as initial_cells */
        model_free(j->m);
        sess_table_unreserve(sv->table, r->user, j->bytes);
        res = http_problem(
            r, 422, "limit-exceeded", "cells = %llu exceeds the limit max-cells-%s = %llu",
            (unsigned long long)sum.initial_cells, cls->name, (unsigned long long)j->limit);
    } else {
        json_t *opts = json_deep_copy(j->body), *prov = prov_make(cls, j->body, j->seed);
        for (size_t i = 0; opts && jm_create_common[i]; i++)
            json_object_del(opts, jm_create_common[i]);
        session *s = NULL;
        if (opts && prov) {
            s = sess_table_insert(sv->table, r->user, cls, j->m, j->pb.p.preset, j->seed, opts,
                                  prov, j->bytes);
        } else {
            json_decref(opts);
            json_decref(prov);
            model_free(j->m);
            sess_table_unreserve(sv->table, r->user, j->bytes);
        }
        struct sess_series *ser = s ? j->series : NULL;
        if (s) j->series = NULL; /* attach takes it over (else it is freed below) */
        char serr[300];
        store_status ss = STORE_OK;
        if (s && ser && h_series_attach(r, s, ser, j->series_bytes, NULL, &res)) {
            sess_table_remove(sv->table, sess_id(s), NULL); /* refused: nothing is created */
            sess_release(sv->table, s);
        } else if (s && sv->store &&
                   (ss = store_create(sv->store, sess_id(s), r->user, j->body, j->seed, j->build_s,
                                      serr, sizeof serr))) { /* answered only once stored */
            sess_table_remove(sv->table, sess_id(s), NULL);
            sess_release(sv->table, s);
            res = http_problem(r, 503, ss == STORE_EFULL ? "storage-full" : "storage-failed",
                               "the session could not be stored, nothing was created: %s", serr);
        } else if (s) {
            sess_table_publish(sv->table, s); /* stored (with --data-dir): others may see it */
            res = http_json(r, 201, jm_session(s));
            sess_release(sv->table, s);
        } else {
            res = http_problem(r, 503, "out-of-memory", "out of memory");
        }
    }
    series_free(j->series);
    jm_params_free(&j->pb);
    json_decref(j->body);
    free(j);
    return res;
}

/* The --max-cells-NAME limit, for jm_create_parse. */
static uint64_t class_cells(const model_class *cls, const void *cfg)
{
    return cfg_max_cells(cfg, cls);
}

static enum MHD_Result create_from(http_req *r, json_t *body)
{
    srv *sv = r->server;
    jm_create c;
    jm_problem pr;
    if (jm_create_parse(body, class_cells, &sv->cfg, &c, &pr)) {
        jm_create_free(&c);
        return http_problem(r, pr.status, pr.slug, "%s", pr.detail);
    }
    const model_class *cls = c.cls;
    jm_params_buf pb = c.pb; /* owned from here on, freed as before */
    uint64_t limit = cfg_max_cells(&sv->cfg, cls), cells = pb.p.cells;
    uint64_t seed = c.seeded ? pb.p.seed : pick_seed();
    pb.p.seed = seed;
    size_t bytes = model_mem_estimate(cls, &pb.p);
    if (bytes == 0) bytes = 1024;
    switch (sess_table_reserve(sv->table, r->user, bytes)) {
    case SESS_OK:
        break;
    case SESS_ETOTAL:
        jm_params_free(&pb);
        return http_problem(r, 503, "limit-exceeded",
                            "the server holds max-sessions = %llu sessions",
                            (unsigned long long)sv->cfg.max_sessions);
    case SESS_EUSER:
        jm_params_free(&pb);
        return http_problem(r, 429, "limit-exceeded",
                            "you hold max-sessions-per-user = %llu sessions",
                            (unsigned long long)sv->cfg.max_sessions_user);
    case SESS_EMEMORY:
        jm_params_free(&pb);
        return http_problem(r, 503, "limit-exceeded",
                            "this session needs about %zu bytes; with what is held that exceeds "
                            "memory-budget = %llu",
                            bytes, (unsigned long long)sv->cfg.memory_budget);
    default:
        jm_params_free(&pb);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    struct sess_series *ser = NULL;
    size_t ser_bytes = 0;
    json_t *jr = json_object_get(body, "record");
    enum MHD_Result sent;
    if (jr && h_series_build(r, cls, jr, &ser, &ser_bytes, &sent)) {
        jm_params_free(&pb);
        sess_table_unreserve(sv->table, r->user, bytes);
        return sent;
    }
    if (sess_table_build_begin(sv->table) != SESS_OK) {
        series_free(ser);
        jm_params_free(&pb);
        sess_table_unreserve(sv->table, r->user, bytes);
        return http_problem(r, 503, "limit-exceeded",
                            "max-operations = %llu steps and builds are running (or the server "
                            "is stopping)",
                            (unsigned long long)sv->cfg.max_operations);
    }
    create_job *j = calloc(1, sizeof *j);
    if (!j) {
        sess_table_build_end(sv->table);
        series_free(ser);
        jm_params_free(&pb);
        sess_table_unreserve(sv->table, r->user, bytes);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    j->series = ser;
    j->series_bytes = ser_bytes;
    j->r = r;
    j->cls = cls;
    j->pb = pb; /* its strings borrow from body, which the job holds */
    j->body = json_incref(body);
    j->seed = seed;
    j->limit = limit;
    j->implied = cells == 0;
    j->bytes = bytes;
    r->wjob = j;
    pthread_mutex_init(&r->wlock, NULL);
    r->wlock_init = true;
    /* building a large foam takes seconds: do it off the HTTP workers */
    pthread_t th;
    pthread_attr_t at;
    pthread_attr_init(&at);
    pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED);
    int rc = pthread_create(&th, &at, create_thread, j);
    pthread_attr_destroy(&at);
    if (rc) build(j); /* no thread to be had: build it here */
    return http_wait(r, create_answer);
}

enum MHD_Result h_sessions_create(http_req *r)
{
    enum MHD_Result sent;
    json_t *body = http_body_object(r, false, &sent);
    if (!body) return sent;
    enum MHD_Result rc = create_from(r, body);
    json_decref(body);
    return rc;
}

enum MHD_Result h_sessions_list(http_req *r)
{
    session **v;
    size_t n = sess_table_list(r->server->table, r->server->tokens ? r->user : NULL, &v);
    json_t *a = json_array();
    for (size_t i = 0; i < n; i++) {
        json_array_append_new(a, jm_session(v[i]));
        sess_release(r->server->table, v[i]);
    }
    free(v);
    return http_json(r, 200, json_pack("{s:o}", "sessions", a));
}

/* The session named in the path for this user, or NULL after queueing a 404. */
session *h_lookup(http_req *r, enum MHD_Result *sent)
{
    session *s = sess_table_get(r->server->table, r->args[0], r->server->tokens ? r->user : NULL);
    if (!s) *sent = http_problem(r, 404, "unknown-session", "no session '%s'", r->args[0]);
    return s;
}

enum MHD_Result h_session_get(http_req *r)
{
    /* an imported foam (megabytes) is sent only when asked for: ?include=foam */
    const char *inc = MHD_lookup_connection_value(r->conn, MHD_GET_ARGUMENT_KIND, "include");
    if (inc && strcmp(inc, "foam") != 0)
        return http_problem(r, 400, "invalid-parameter", "'include' must be 'foam'");
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    json_t *o = inc ? jm_session_full(s) : jm_session(s);
    sess_release(r->server->table, s);
    return http_json(r, 200, o);
}

enum MHD_Result h_session_delete(http_req *r)
{
    if (r->server->store) { /* answered only once the delete is stored */
        enum MHD_Result sent;
        session *s = h_lookup(r, &sent);
        if (!s) return sent;
        sess_release(r->server->table, s);
        char serr[300];
        store_status ss = store_delete(r->server->store, r->args[0], serr, sizeof serr);
        if (ss)
            return http_problem(r, 503, ss == STORE_EFULL ? "storage-full" : "storage-failed",
                                "the delete could not be stored, the session is kept: %s", serr);
    }
    if (sess_table_remove(r->server->table, r->args[0], r->server->tokens ? r->user : NULL) !=
        SESS_OK)
        return http_problem(r, 404, "unknown-session", "no session '%s'", r->args[0]);
    return http_empty(r, 204);
}

/* h_ensembles.c -- handlers for the ensemble collection and items: create (202, queued),
 * list, state, result (JSON or CSV), cancel, delete. An ensemble is visible to its user
 * only (another user's id is 404). The spec is jsonensemble.h's, shared with foam-ensemble.
 *
 * Where it runs ("where": "local" or "cluster", with "ranks") is taken off the body before
 * the spec is read: it is not part of the spec, so the provenance and the result's bytes are
 * the same wherever it ran. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>

#include "ensemble_run.h"
#include "http.h"
#include "rng.h"

static uint64_t random_seed(void)
{
    uint64_t x = 0;
    if (getrandom(&x, sizeof x, 0) != (ssize_t)sizeof x)
        x = (uint64_t)(uintptr_t)&x ^ 0x9e3779b97f4a7c15ULL;
    return x % (RNG_SEED_MAX + 1);
}

static enum MHD_Result refused(http_req *r, sess_status st, size_t bytes)
{
    const srv_config *c = &r->server->cfg;
    switch (st) {
    case SESS_ETOTAL:
        return http_problem(r, 503, "limit-exceeded",
                            "the server holds max-sessions = %llu sessions and ensembles",
                            (unsigned long long)c->max_sessions);
    case SESS_EUSER:
        return http_problem(r, 429, "limit-exceeded",
                            "you hold max-sessions-per-user = %llu sessions and ensembles",
                            (unsigned long long)c->max_sessions_user);
    case SESS_EMEMORY:
        return http_problem(r, 503, "limit-exceeded",
                            "this ensemble needs about %zu bytes; with what is held that exceeds "
                            "memory-budget = %llu",
                            bytes, (unsigned long long)c->memory_budget);
    default:
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
}

/* "where" and "ranks" of body, removed from it: *ranks = 0 (local), the ranks asked for, or
 * -1 when where is not named (cluster-threshold decides). 0, or -1 after queueing a 422. */
static int placement(http_req *r, json_t *body, long long *ranks, enum MHD_Result *sent)
{
    const srv_config *c = &r->server->cfg;
    json_t *w = json_object_get(body, "where"), *k = json_object_get(body, "ranks");
    const char *where = json_string_value(w);
    if (w && (!where || (strcmp(where, "local") && strcmp(where, "cluster")))) {
        *sent = http_problem(r, 422, "invalid-field", "'where' must be \"local\" or \"cluster\"");
        return -1;
    }
    bool cluster = where && strcmp(where, "cluster") == 0;
    if (k && !cluster) {
        *sent = http_problem(r, 422, "invalid-field", "'ranks' goes with \"where\": \"cluster\"");
        return -1;
    }
    if (cluster && !c->cluster_launcher[0]) {
        *sent = http_problem(r, 422, "no-cluster",
                             "this server has no cluster-launcher: ensembles run on its own "
                             "threads (leave out 'where')");
        return -1;
    }
    if (k && (!json_is_integer(k) || json_integer_value(k) < 1 ||
              (uint64_t)json_integer_value(k) > c->max_cluster_ranks)) {
        *sent = http_problem(r, 422, "out-of-range",
                             "'ranks' must be an integer from 1 to max-cluster-ranks = %llu",
                             (unsigned long long)c->max_cluster_ranks);
        return -1;
    }
    *ranks = k ? json_integer_value(k) : cluster ? (long long)c->cluster_ranks : w ? 0 : -1;
    json_object_del(body, "where");
    json_object_del(body, "ranks");
    return 0;
}

static enum MHD_Result cluster_refused(http_req *r, ens_cluster_room room)
{
    const srv_config *c = &r->server->cfg;
    if (room == ENS_CLUSTER_USER)
        return http_problem(r, 429, "limit-exceeded",
                            "you run max-cluster-ensembles-per-user = %llu cluster ensembles",
                            (unsigned long long)c->max_cluster_ensembles_user);
    return http_problem(r, 503, "limit-exceeded",
                        "the server runs max-cluster-ensembles = %llu cluster ensembles",
                        (unsigned long long)c->max_cluster_ensembles);
}

enum MHD_Result h_ensembles_create(http_req *r)
{
    srv *sv = r->server;
    enum MHD_Result sent;
    json_t *body = http_body_object(r, false, &sent);
    if (!body) return sent;
    long long ranks;
    if (placement(r, body, &ranks, &sent)) {
        json_decref(body);
        return sent;
    }
    ensj_limits lim = {sv->cfg.max_ensemble_replicas, sv->cfg.max_ensemble_times,
                       sv->cfg.max_ensemble_points};
    ensj_spec spec;
    ensj_error e;
    int rc = ensj_parse(body, &lim, &spec, &e);
    json_decref(body); /* the spec holds its own reference */
    if (rc) return http_problem(r, (unsigned)e.status, e.type, "%s", e.msg);
    if (ranks < 0) /* where not named: the size decides */
        ranks = sv->cfg.cluster_launcher[0] && sv->cfg.cluster_threshold &&
                        (double)spec.spec.replicas * (double)spec.spec.params.cells >
                            (double)sv->cfg.cluster_threshold
                    ? (long long)sv->cfg.cluster_ranks
                    : 0;
    /* the daemon's cell limits bound its own memory; foam-ensemble has the model's ceiling */
    uint64_t limit =
        ranks ? spec.spec.cls->max_cells_ceiling : cfg_max_cells(&sv->cfg, spec.spec.cls);
    if (spec.spec.params.cells > limit) {
        enum MHD_Result res = http_problem(r, 422, "limit-exceeded",
                                           "cells = %llu exceeds the limit max-cells-%s = %llu",
                                           (unsigned long long)spec.spec.params.cells,
                                           spec.spec.cls->name, (unsigned long long)limit);
        ensj_spec_free(&spec);
        return res;
    }
    if (!spec.has_seed) spec.spec.params.seed = random_seed();
    spec.spec.max_cells = limit; /* presets that imply their size fail when they start */
    size_t bytes, running;
    ens_table_bytes(sv->ensembles, &spec, ranks > 0, &bytes, &running);
    sess_status st;
    ens_cluster_room room;
    ens_entry *en = ens_table_add(sv->ensembles, r->user, &spec, (unsigned)ranks, &st, &room);
    if (!en) return room != ENS_CLUSTER_OK ? cluster_refused(r, room) : refused(r, st, bytes);
    json_t *o = ens_entry_state(sv->ensembles, en);
    ens_entry_release(sv->ensembles, en);
    if (!o) return MHD_NO; /* it is queued: no answer rather than a 503 that says it is not */
    return http_json(r, 202, o);
}

enum MHD_Result h_ensembles_list(http_req *r)
{
    ens_entry **v;
    size_t n = ens_table_list(r->server->ensembles, r->user, &v);
    json_t *a = json_array();
    for (size_t i = 0; i < n; i++) {
        json_t *o = ens_entry_state(r->server->ensembles, v[i]);
        if (o) json_array_append_new(a, o);
        ens_entry_release(r->server->ensembles, v[i]);
    }
    free(v);
    return http_json(r, 200, json_pack("{s:o}", "ensembles", a));
}

/* The ensemble named in the path for this user, or NULL after queueing a 404. */
static ens_entry *lookup(http_req *r, enum MHD_Result *sent)
{
    ens_entry *e = ens_table_get(r->server->ensembles, r->args[0], r->user);
    if (!e) *sent = http_problem(r, 404, "unknown-ensemble", "no ensemble '%s'", r->args[0]);
    return e;
}

enum MHD_Result h_ensemble_get(http_req *r)
{
    enum MHD_Result sent;
    ens_entry *e = lookup(r, &sent);
    if (!e) return sent;
    json_t *o = ens_entry_state(r->server->ensembles, e);
    ens_entry_release(r->server->ensembles, e);
    if (!o) return http_problem(r, 503, "out-of-memory", "out of memory");
    return http_json(r, 200, o);
}

int h_wants_csv(http_req *r)
{
    const char *f = MHD_lookup_connection_value(r->conn, MHD_GET_ARGUMENT_KIND, "format");
    if (f) return strcmp(f, "csv") == 0 ? 1 : strcmp(f, "json") == 0 ? 0 : -1;
    const char *accept = MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, "Accept");
    return accept && strstr(accept, "text/csv") ? 1 : 0;
}

/* A result being sent: the entry's handle, released once MHD frees the response. */
typedef struct result_hold {
    ens_table *t;
    ens_entry *e;
} result_hold;

static void result_sent(void *arg)
{
    result_hold *h = arg;
    ens_entry_release(h->t, h->e);
    free(h);
}

enum MHD_Result h_ensemble_result(http_req *r)
{
    int csv = h_wants_csv(r);
    if (csv < 0)
        return http_problem(r, 400, "invalid-parameter", "'format' must be 'json' or 'csv'");
    enum MHD_Result sent;
    ens_entry *e = lookup(r, &sent);
    if (!e) return sent;
    ens_table *t = r->server->ensembles;
    const char *text = NULL, *state;
    size_t len = 0;
    if (ens_entry_result(t, e, csv, &text, &len, &state) == ENS_RESULT_NOT_DONE) {
        ens_entry_release(t, e);
        return http_problem(r, 409, "not-done",
                            "ensemble '%s' is %s: a result exists only once it is done", r->args[0],
                            state);
    }
    /* every reader is sent the entry's one text: a stalled reader holds a handle, no copy */
    result_hold *h = malloc(sizeof *h);
    struct MHD_Response *resp = h ? MHD_create_response_from_buffer_with_free_callback_cls(
                                        len, (void *)text, result_sent, h)
                                  : NULL;
    if (!resp) {
        free(h);
        ens_entry_release(t, e);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    *h = (result_hold){t, e};
    MHD_add_response_header(resp, "Content-Type",
                            csv ? "text/csv; charset=utf-8" : "application/json");
    return http_queue(r, 200, resp);
}

enum MHD_Result h_ensemble_cancel(http_req *r)
{
    enum MHD_Result sent;
    if (!http_body_no_fields(r, &sent)) return sent;
    ens_entry *e = lookup(r, &sent);
    if (!e) return sent;
    ens_entry_cancel(r->server->ensembles, e);
    json_t *o = ens_entry_state(r->server->ensembles, e);
    ens_entry_release(r->server->ensembles, e);
    if (!o) return http_problem(r, 503, "out-of-memory", "out of memory");
    return http_json(r, 202, o);
}

enum MHD_Result h_ensemble_delete(http_req *r)
{
    if (ens_table_remove(r->server->ensembles, r->args[0], r->user) != SESS_OK)
        return http_problem(r, 404, "unknown-ensemble", "no ensemble '%s'", r->args[0]);
    return http_empty(r, 204);
}

/* http.h -- the daemon's HTTP layer: request context, routing table, JSON and problem
 * responses on top of libmicrohttpd. */
#ifndef FOAMD_HTTP_H
#define FOAMD_HTTP_H

#include <jansson.h>
#include <microhttpd.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>

#include "config.h"
#include "metrics.h"
#include "session.h"

typedef struct srv srv;

/* One request in flight. */
typedef struct http_req {
    srv *server;
    struct MHD_Connection *conn;
    const char *method;
    const char *url;
    model_buf body; /* NUL-terminated once anything (or nothing) was read */
    bool too_large;
    bool body_nomem; /* the body could not be kept (out of memory): answered 503 */
    double t0;
    const char *user; /* authenticated user ("" without --tokens): userbuf or "" */
    char userbuf[64]; /* the user a token names (AUTH_USER_MAX) */
    char addr[64];    /* the client's address, for the log (reqlog.c) */
    const char *route;
    char allow[64]; /* methods of the path, for the Allow header of a 405 */
    unsigned status;
    char location[96];    /* "" or the Location header of the answer */
    unsigned retry_after; /* 0 or the Retry-After header of the answer, seconds */
    const char *args[2];  /* path parameters: session id */
    char argbuf[2][64];
    /* a handler waiting for a step: the connection is suspended until done, then MHD calls
     * back and resume(r) answers (the worker thread is free meanwhile) */
    pthread_mutex_t wlock;
    bool wlock_init, wdone, wsuspended, wcounted;
    enum MHD_Result (*resume)(struct http_req *r);
    void *wjob;     /* a handler's pending work (a create being built, a step's end) */
    bool abandoned; /* the client left after the wake, before resume answered: resume runs
                     * from the completion callback to release the work, its answer dropped */
} http_req;

/* The server: configuration, session table, tokens, metrics. Owned by main. */
struct srv {
    srv_config cfg;
    sess_table *table;
    metrics *metrics;
    struct tokens *tokens;
    struct tls_creds *tls; /* --tls-cert/--tls-key (tls.h), loaded by the caller; else NULL */
    struct ens_table *ensembles;
    struct store *store;     /* with --data-dir, else NULL */
    struct headwatch *heads; /* --header-deadline (headwatch.c), from http_start */
    struct ev_hub *events;   /* open event streams (events.h) */
    struct MHD_Daemon *mhd;
    int listen_fd;       /* after http_quiesce: the listen socket, closed by http_stop; else -1 */
    atomic_uint waiting; /* requests suspended by http_wait and not yet completed */
    atomic_uint renders; /* heavy answers being built and pictures being sent (max_renders) */
    struct render_hub *renders_hub; /* heavy answers shared by their readers (render.h) */
};

/* Start serving (MHD thread pool). Returns 0, or -1 with a message in err. */
int http_start(srv *s, char *err, size_t errlen);
/* Stop accepting new connections (answers in flight still complete). */
void http_quiesce(srv *s);
/* Wait until every request suspended by http_wait has been answered and sent (after the
 * steps they wait for have ended), at most ms milliseconds. */
void http_drain(srv *s, uint64_t ms);
/* Stop the daemon: waits for requests in flight. */
void http_stop(srv *s);

/* Response helpers; each queues the response and returns MHD_YES/MHD_NO. json is stolen. */
enum MHD_Result http_json(http_req *r, unsigned status, json_t *json);
enum MHD_Result http_problem(http_req *r, unsigned status, const char *slug, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
enum MHD_Result http_raw(http_req *r, unsigned status, const char *ctype, char *data, size_t len);
enum MHD_Result http_empty(http_req *r, unsigned status);
/* Like http_raw, but done(ctx) is called (from MHD) once the response is freed: when it has
 * been sent or the connection is gone. data is freed before done is called. */
enum MHD_Result http_raw_then(http_req *r, unsigned status, const char *ctype, char *data,
                              size_t len, void (*done)(void *ctx), void *ctx);
/* Queue a response the caller built (headers of its own); resp is destroyed. */
enum MHD_Result http_queue(http_req *r, unsigned status, struct MHD_Response *resp);

/* Suspend r until http_wake(r) is called from another thread; then resume(r) answers.
 * Returns MHD_YES (or resume's answer at once if already woken). */
enum MHD_Result http_wait(http_req *r, enum MHD_Result (*resume)(http_req *r));
/* Wake a request suspended (or about to be) by http_wait. Callable from any thread. */
void http_wake(void *r);

/* Parse the body as a JSON object; on failure queues a 400 problem and returns NULL
 * (*sent set to the MHD result). An empty body gives an empty object if allow_empty. */
json_t *http_body_object(http_req *r, bool allow_empty, enum MHD_Result *sent);
/* The same for a body that may be any JSON value (e.g. a list of recording times). */
json_t *http_body_json(http_req *r, bool allow_empty, enum MHD_Result *sent);
/* For a request that takes no fields (a cancel): true when the body is absent or {}; else
 * false after queueing the problem (400 malformed-json, 422 invalid-field naming a field). */
bool http_body_no_fields(http_req *r, enum MHD_Result *sent);

/* The session named in the path (visible to this user), holding a handle the caller
 * releases; or NULL after queueing a 404 (*sent set). */
session *h_lookup(http_req *r, enum MHD_Result *sent);
/* 1 when a tabular answer should be CSV (?format=csv, or Accept: text/csv), 0 for JSON
 * (?format=json or neither), -1 for another ?format. */
int h_wants_csv(http_req *r);
/* A session's "record" value into a new series of a cls session (h_series.c): 0, or -1 with
 * a problem queued (*sent). Then attach it to the session: 0, or -1 with a problem queued and
 * the series freed. A record given to attach (POST .../record; NULL for a create, whose
 * request is stored whole) is committed to the store, if any, before it takes effect. */
struct sess_series;
int h_series_build(http_req *r, const model_class *cls, json_t *record, struct sess_series **out,
                   size_t *bytes, enum MHD_Result *sent);
int h_series_attach(http_req *r, session *s, struct sess_series *ser, size_t bytes,
                    const json_t *record, enum MHD_Result *sent);

/* Pictures (h_query.c): a render slot of max-renders, taken before drawing (false: a 503
 * is queued in *sent); h_send_picture sends b (taken over) counted against the memory
 * budget and hands the slot to the answer, which returns it once sent (or on failure). */
bool h_render_begin(http_req *r, enum MHD_Result *sent);
void h_render_end(srv *sv);
enum MHD_Result h_send_picture(http_req *r, const char *ctype, model_buf *b);
/* The answer of a drawing job that ran off the workers (plots, snapshot grids): gives back the
 * job's reserved bytes, then sends out (CSV or SVG) with h_send_picture or, when status is
 * not 0, the problem status/slug/msg and ends the render. */
enum MHD_Result h_send_drawing(http_req *r, size_t reserved, int status, const char *slug,
                               const char *msg, bool csv, model_buf *out);
/* Run fn(job) in a thread of its own (the HTTP worker is free meanwhile; fn calls
 * http_wake(r) when done and then sess_table_job_end); answer(r) answers (h_plot.c). */
enum MHD_Result h_render_async(http_req *r, void *(*fn)(void *), void *job,
                               enum MHD_Result (*answer)(http_req *r));
/* 0 if every query parameter of r is in the NULL-terminated known, else -1 with the first
 * unknown one's name in name[cap] (h_plot.c). */
int h_args_known(http_req *r, const char *const *known, char *name, size_t cap);

/* Handlers (one file per resource). */
enum MHD_Result h_health(http_req *r);
enum MHD_Result h_models(http_req *r);
enum MHD_Result h_metrics(http_req *r);
enum MHD_Result h_sessions_create(http_req *r);
enum MHD_Result h_sessions_list(http_req *r);
enum MHD_Result h_session_get(http_req *r);
enum MHD_Result h_session_delete(http_req *r);
enum MHD_Result h_session_step(http_req *r);
enum MHD_Result h_session_cancel(http_req *r);
enum MHD_Result h_session_histogram(http_req *r);
enum MHD_Result h_session_gel(http_req *r);
enum MHD_Result h_session_snapshot(http_req *r);
enum MHD_Result h_session_statistics(http_req *r);
enum MHD_Result h_session_snapshots_svg(http_req *r);
enum MHD_Result h_session_snapshots_csv(http_req *r);
enum MHD_Result h_session_plot_svg(http_req *r);
enum MHD_Result h_session_plot_csv(http_req *r);
enum MHD_Result h_ensemble_plot_svg(http_req *r);
enum MHD_Result h_ensemble_plot_csv(http_req *r);
enum MHD_Result h_session_record(http_req *r);
enum MHD_Result h_session_series(http_req *r);
enum MHD_Result h_session_events(http_req *r);
enum MHD_Result h_ensembles_create(http_req *r);
enum MHD_Result h_ensembles_list(http_req *r);
enum MHD_Result h_ensemble_get(http_req *r);
enum MHD_Result h_ensemble_result(http_req *r);
enum MHD_Result h_ensemble_cancel(http_req *r);
enum MHD_Result h_ensemble_delete(http_req *r);
enum MHD_Result h_ensemble_events(http_req *r);
enum MHD_Result h_ui_page(http_req *r);
enum MHD_Result h_ui_asset(http_req *r);

#endif

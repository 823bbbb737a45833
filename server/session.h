/* session.h -- sessions and the session table: ownership, locking, limits, operations. */
#ifndef FOAMD_SESSION_H
#define FOAMD_SESSION_H

#include <jansson.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "config.h"
#include "model.h"

typedef enum { OP_NONE = 0, OP_RUNNING, OP_DONE, OP_CANCELLED, OP_FAILED } op_state;

/* The running (or last) step of a session. Guarded by the session lock. */
typedef struct sess_op {
    op_state state;
    uint64_t done;         /* ruptures performed so far by this operation */
    uint64_t target;       /* requested ruptures (UINT64_MAX: none, time target only) */
    double until_time;     /* < 0: none */
    double t_start, t_end; /* monotonic seconds */
    double time_start;     /* model time when it started */
    model_stop stop;
    char error[256];
    char problem[24]; /* when failed: the problem type (step-failed, storage-full, ...) */
} sess_op;

/* A session: one model instance with its identity, owner, snapshot and running step. Its
 * fields and their locking rules live in session.c; callers hold handles (sess_retain /
 * sess_release) and read it through the calls below. */
typedef struct session session;

/* A consistent copy of what a session reports, taken under its lock in one go. options and
 * diag are new references owned by the view (sess_view_free). */
typedef struct sess_view {
    char id[24];
    const model_class *cls;
    char preset[32];
    uint64_t seed;
    model_summary sum;  /* the last snapshot (between chunks while a step runs) */
    size_t mem;         /* model_get_mem_usage at the snapshot */
    bool busy;          /* a step owns the model */
    json_t *provenance; /* provenance.c's object, set at creation */
    sess_op op;
    json_t *options; /* the model options as given at creation (large inputs as references,
                      * unless sess_view_get_full) */
    json_t *diag;    /* the model's diagnostics at the snapshot (an object) */
} sess_view;

typedef struct sess_table sess_table;

/* Monotonic clock in seconds (operation timings, request durations). Can't fail. */
double sess_now(void);

/* A new empty table using the limits of cfg (which must outlive it). NULL on failure. */
sess_table *sess_table_new(const srv_config *cfg);
/* Refuse new steps and ask every running operation to stop (within a cancel poll). */
void sess_table_cancel_all(sess_table *t);
/* Cancel every operation, wait for them, free every session and the table. */
void sess_table_free(sess_table *t);

typedef enum {
    SESS_OK = 0,
    SESS_ENOTFOUND,
    SESS_ETOTAL,  /* max_sessions reached */
    SESS_EUSER,   /* max_sessions_user reached */
    SESS_EMEMORY, /* memory budget exceeded */
    SESS_EBUSY,   /* an operation is running */
    SESS_EOPS,    /* too many operations running */
    SESS_ENOMEM,
    SESS_ECOMMIT, /* the store could not record it (sess_set_series' commit) */
} sess_status;

/* Reserve room for a session of estimated size bytes owned by user: checks the session
 * limits and the memory budget before anything is allocated. The per-user limit applies to
 * named users (--tokens); without tokens every client is the one user "", held only to
 * max_sessions. On SESS_OK the caller must
 * either sess_table_insert or sess_table_unreserve. */
sess_status sess_table_reserve(sess_table *t, const char *user, size_t bytes);
void sess_table_unreserve(sess_table *t, const char *user, size_t bytes);
/* Reserve (or return) bytes of the memory budget held by no session (a picture being sent).
 * SESS_OK or SESS_EMEMORY. */
sess_status sess_table_reserve_bytes(sess_table *t, size_t bytes);
void sess_table_unreserve_bytes(sess_table *t, size_t bytes);
/* Return bytes of a reservation that stays held (its session slot is kept): an ensemble
 * whose run has ended keeps only its result. */
void sess_table_shrink(sess_table *t, size_t bytes);
/* Wrap a created model into a session (takes ownership of m, options and provenance) and
 * insert it. Returns the session with one handle held by the caller (release with
 * sess_release), or NULL on allocation failure (m, options and provenance are then freed, the
 * reservation returned). */
session *sess_table_insert(sess_table *t, const char *user, const model_class *cls, model *m,
                           const char *preset, uint64_t seed, json_t *options, json_t *provenance,
                           size_t bytes);
/* A session inserted by sess_table_insert is pending: sess_table_get, sess_table_list and a
 * user's sess_table_remove do not see it (so no one else can step or delete it before its
 * create is stored: a step then would be acknowledged and never stored) until its creator
 * publishes it, just before answering. Restored sessions are never pending. */
void sess_table_publish(sess_table *t, session *s);
/* sess_table_insert for a session restored from the store: it keeps its id. */
session *sess_table_restore(sess_table *t, const char *id, const char *user, const model_class *cls,
                            model *m, const char *preset, uint64_t seed, json_t *options,
                            json_t *provenance, size_t bytes);
/* Look up id for user; returns a handle (release with sess_release) or NULL. */
session *sess_table_get(sess_table *t, const char *id, const char *user);
/* Remove id from the table (a running operation is cancelled; the session is freed when
 * its last handle goes). SESS_OK or SESS_ENOTFOUND. */
sess_status sess_table_remove(sess_table *t, const char *id, const char *user);
/* Handles of every session of user (all users if user is NULL), in creation order; the
 * caller releases each and frees the array. Returns the count (0 and *out = NULL if none
 * or on allocation failure). */
size_t sess_table_list(sess_table *t, const char *user, session ***out);
/* Take another handle on s (the caller holds one already). Can't fail. */
void sess_retain(session *s);
/* Drop a handle; the last one frees the session and returns its memory reservation. */
void sess_release(sess_table *t, session *s);
/* The id and model class, fixed at creation: readable through any handle without a lock. */
const char *sess_id(const session *s);
const model_class *sess_class(const session *s);
/* Fill v with a consistent copy of s's state (one lock, one snapshot). Returns 0, or -1 on
 * allocation failure with v holding no references. */
int sess_view_get(session *s, sess_view *v);
/* The same, but options holds the large inputs (an imported foam) themselves rather than
 * references to them (prov_brief): only when a client asks for them. */
int sess_view_get_full(session *s, sess_view *v);
void sess_view_free(sess_view *v);

/* A text rendered from a snapshot (the histogram answer): malloc'd, NUL-terminated, *len
 * bytes, or NULL on allocation failure. Called with no lock held. */
typedef char *(*sess_render_fn)(const model_summary *sum, const model_hist *h, size_t *len);
/* fn's text for the current snapshot, rendered once per snapshot and kept in the session
 * (dashboards poll); returns a malloc'd copy, or NULL on allocation failure. */
char *sess_render_cached(session *s, sess_render_fn fn, size_t *len);
/* Run fn on the model itself while no step owns it, holding s's lock (other readers of s
 * wait for it). SESS_OK with fn's result in *rc, or SESS_EBUSY (fn not called). */
typedef int (*sess_model_fn)(const model *m, void *ctx);
sess_status sess_with_model(session *s, sess_model_fn fn, void *ctx, int *rc);
/* Record s's time series with ser (taken over in every case), replacing any it had; bytes
 * (series_mem_estimate) count against the memory budget. The points already reached are
 * taken at once. With commit (the store's, NULL: none), commit(ctx, id, ...) runs before
 * the series is put in place, without the locks but with no step starting meanwhile (a
 * step asked for then is SESS_EBUSY), so what it records follows exactly the steps so far;
 * nonzero from it is SESS_ECOMMIT with its message in err. SESS_EBUSY while a step runs
 * (or another series is being committed), SESS_EMEMORY over the budget, SESS_ENOMEM (err
 * says why); ser is freed on failure and s is unchanged. */
struct sess_series;
typedef int (*sess_commit_fn)(void *ctx, const char *id, char *err, size_t errlen);
sess_status sess_set_series(sess_table *t, session *s, struct sess_series *ser, size_t bytes,
                            sess_commit_fn commit, void *ctx, model_error *err);
/* The recorded series as JSON or CSV text (series_render); NULL with *none set when s
 * records nothing, NULL alone on allocation failure. */
char *sess_series_text(session *s, bool csv, size_t *len, bool *none);
/* For a rendering of s's series that no lock is held for: what it is keyed by (the series'
 * serial, its points so far) and series_text_bound of them; false if s records nothing.
 * Then a copy of those points (series_copy_take) if s still records that series: NULL with
 * *gone set if it records another or none, NULL alone on ENOMEM. */
struct series_copy;
bool sess_series_info(session *s, bool csv, uint64_t *serial, size_t *count, size_t *bound);
struct series_copy *sess_series_copy(session *s, uint64_t serial, size_t count, bool *gone);
/* A number that changes whenever s's model may have (every snapshot): what a rendering of
 * the model is keyed by. */
uint64_t sess_version(session *s);
/* The provenance object, fixed at creation: readable (never changed) through any handle. */
const json_t *sess_provenance(const session *s);
/* s's ring of live events (events.h), made on first use, with a reference the caller
 * releases (ev_ring_release); NULL once s is removed or on allocation failure. */
struct ev_ring;
struct ev_ring *sess_events(sess_table *t, session *s);
/* The memory budget as event rings count their kept events against it (events.h). */
struct ev_budget;
void sess_table_event_budget(sess_table *t, struct ev_budget *out);
/* Totals for metrics: sessions per class name and bytes in use. */
size_t sess_table_count(sess_table *t, const char *model_name);
size_t sess_table_memory(sess_table *t);
/* Operations running now. */
uint64_t sess_table_running(sess_table *t);

/* Called by the operation's thread once the step has ended and the session is idle, with
 * the state it ended at (NULL if no copy could be made); end is valid for the call only. */
typedef void (*sess_done_fn)(void *ctx, const sess_view *end);

/* Start a step on s in a thread of its own (HTTP workers never run steps). done (may be
 * NULL) is called from that thread when it ends. SESS_ENOTFOUND if s was removed meanwhile,
 * SESS_EBUSY if an operation runs (checked first: a conflict whatever the load),
 * SESS_EOPS over max_operations or while stopping, SESS_ENOMEM if no thread could start. */
sess_status sess_step(sess_table *t, session *s, const model_step_req *req, sess_done_fn done,
                      void *ctx);
/* A create being built counts as an operation: SESS_EOPS over max_operations (steps and
 * builds together) or while stopping; else SESS_OK and build_end once it is built. Its
 * model_params.cancel is sess_table_stop_flag, set by sess_table_cancel_all. */
sess_status sess_table_build_begin(sess_table *t);
void sess_table_build_end(sess_table *t);
const atomic_bool *sess_table_stop_flag(sess_table *t);
/* Count other work done off the HTTP workers (an answer being rendered), so that shutdown
 * waits for it. */
void sess_table_job_begin(sess_table *t);
void sess_table_job_end(sess_table *t);
/* Wait until no operation or job runs (after sess_table_cancel_all, at shutdown). */
void sess_table_wait_idle(sess_table *t);
/* Ask a running operation to stop; the model sees it within MODEL_CANCEL_POLL_MS of work.
 * Returns false if none runs. */
bool sess_cancel(session *s);
/* Have done(ctx, end) called once s's running step ends, from the step's thread.
 * Returns false, and never calls done, if s is idle already or no room was left for the
 * waiter (the caller then answers at once). */
bool sess_when_idle(session *s, sess_done_fn done, void *ctx);

/* Called after every finished chunk of ruptures (for metrics): a hook set by the server. */
typedef void (*sess_step_hook)(void *ctx, const char *model, uint64_t ruptures, double seconds,
                               bool final);
void sess_table_set_hook(sess_table *t, sess_step_hook hook, void *ctx);

/* Called by a step's thread once the step of session id has ended (performed ruptures in
 * seconds), before the session turns idle and before anyone is answered: the store commits
 * the step here. It owns *m for the call and may replace it (freeing the old one); *series
 * is the session's series (NULL: none), which it may point at a new one (the session then
 * frees the old one, never used again). Nonzero fails the operation with the message in
 * err: SESS_PERSIST_FULL when the store is full, SESS_PERSIST_FAILED otherwise. */
enum { SESS_PERSIST_FAILED = 1, SESS_PERSIST_FULL = 2 };
typedef int (*sess_persist_fn)(void *ctx, const char *id, model **m, struct sess_series **series,
                               const model_step_req *req, uint64_t performed, double seconds,
                               char *err, size_t errlen);
void sess_table_set_persist(sess_table *t, sess_persist_fn fn, void *ctx);

#endif

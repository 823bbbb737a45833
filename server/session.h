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
} sess_op;

typedef struct session {
    char id[24];
    char owner[64];
    const model_class *cls;
    model *m; /* owned by the running operation while busy, else by the lock holder */
    char preset[32];
    uint64_t seed;
    json_t *options;    /* the model options as given at creation */
    json_t *provenance; /* provenance.c's object, set at creation */
    size_t reserved;    /* bytes reserved from the memory budget */
    double created;     /* wall clock, seconds since the epoch */

    pthread_mutex_t lock;
    pthread_cond_t idle; /* signalled when an operation ends */
    bool busy;           /* an operation owns the model */
    atomic_bool cancel;  /* ask the operation to stop at the next chunk */
    sess_op op;
    /* last consistent state, refreshed between chunks for readers while busy */
    model_summary snap;
    model_hist snap_hist;
    json_t *snap_diag;
    size_t snap_mem;   /* model_get_mem_usage at the snapshot */
    uint64_t snap_ver; /* bumped by every snapshot refresh */
    char *hist_text;   /* rendered histogram answer of version hist_ver (a cache) */
    size_t hist_len;
    uint64_t hist_ver;
    int refs; /* table reference + handles held by requests/operations */
} session;

typedef struct sess_table sess_table;

/* Monotonic clock in seconds (operation timings, request durations). Can't fail. */
double sess_now(void);

/* A new empty table using the limits of cfg (which must outlive it). NULL on failure. */
sess_table *sess_table_new(const srv_config *cfg);
/* Refuse new steps and ask every running operation to stop at its next chunk. */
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
} sess_status;

/* Reserve room for a session of estimated size bytes owned by user: checks the session
 * limits and the memory budget before anything is allocated. On SESS_OK the caller must
 * either sess_table_insert or sess_table_unreserve. */
sess_status sess_table_reserve(sess_table *t, const char *user, size_t bytes);
void sess_table_unreserve(sess_table *t, const char *user, size_t bytes);
/* Wrap a created model into a session (takes ownership of m, options and provenance) and
 * insert it. Returns the session with one handle held by the caller (release with
 * sess_release), or NULL on allocation failure (m, options and provenance are then freed, the
 * reservation returned). */
session *sess_table_insert(sess_table *t, const char *user, const model_class *cls, model *m,
                           const char *preset, uint64_t seed, json_t *options, json_t *provenance,
                           size_t bytes);
/* Look up id for user; returns a handle (release with sess_release) or NULL. */
session *sess_table_get(sess_table *t, const char *id, const char *user);
/* Remove id from the table (a running operation is cancelled; the session is freed when
 * its last handle goes). SESS_OK or SESS_ENOTFOUND. */
sess_status sess_table_remove(sess_table *t, const char *id, const char *user);
/* Handles of every session of user (all users if user is NULL), in creation order; the
 * caller releases each and frees the array. Returns the count (0 and *out = NULL if none
 * or on allocation failure). */
size_t sess_table_list(sess_table *t, const char *user, session ***out);
void sess_release(sess_table *t, session *s);
/* Totals for metrics: sessions per class name and bytes in use. */
size_t sess_table_count(sess_table *t, const char *model_name);
size_t sess_table_memory(sess_table *t);
/* Operations running now. */
uint64_t sess_table_running(sess_table *t);

/* Called by the operation's thread once the step has ended and the session is idle. */
typedef void (*sess_done_fn)(void *ctx);

/* Start a step on s in a thread of its own (HTTP workers never run steps). done (may be
 * NULL) is called from that thread when it ends. SESS_EBUSY if an operation runs,
 * SESS_EOPS over max_operations or while stopping, SESS_ENOMEM if no thread could start. */
sess_status sess_step(sess_table *t, session *s, const model_step_req *req, sess_done_fn done,
                      void *ctx);
/* Count work done off the HTTP workers that is not a step (a create being built), so that
 * shutdown waits for it. */
void sess_table_job_begin(sess_table *t);
void sess_table_job_end(sess_table *t);
/* Wait until no operation or job runs (after sess_table_cancel_all, at shutdown). */
void sess_table_wait_idle(sess_table *t);
/* Ask a running operation to stop at the next chunk; returns false if none runs. */
bool sess_cancel(session *s);

/* Called after every finished chunk of ruptures (for metrics): a hook set by the server. */
typedef void (*sess_step_hook)(void *ctx, const char *model, uint64_t ruptures, double seconds,
                               bool final);
void sess_table_set_hook(sess_table *t, sess_step_hook hook, void *ctx);

#endif

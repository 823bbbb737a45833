/* store.h -- the durable store behind --data-dir: every acknowledged create, step and delete,
 * and model checkpoints, in SQLite; the sessions restored from it at start. */
#ifndef FOAMD_STORE_H
#define FOAMD_STORE_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "config.h"
#include "session.h"

#define STORE_FORMAT 3                /* the store layout this build reads and writes */
#define STORE_FILE "foamd.db"         /* in the data directory */
#define STORE_LOCK "foamd.lock"       /* held (flock) by the one daemon using the directory */
#define STORE_RESERVE "foamd.reserve" /* disk space held back for deletes on a full disk */

typedef struct store store;

/* Why a store call failed: the store is full (data-max-bytes or the disk), or another error. */
typedef enum { STORE_OK = 0, STORE_EFULL, STORE_EFAIL } store_status;

/* Open (creating if absent, owner-only) the store in dir and check it: the file is whole and
 * not empty, writable, SQLite's quick_check passes, the format is known. Starts the writer
 * thread. NULL with a message naming what and where in err. */
store *store_open(const char *dir, const srv_config *cfg, char *err, size_t errlen);
/* Stop the writer (after what is queued is committed) and close. NULL is a no-op. */
void store_close(store *st);

/* Rebuild every stored session into t (latest checkpoint, then the steps after it replayed;
 * each replay must perform the ruptures recorded), printing a progress line for large ones
 * to log. 0, or -1 with what and where in err (the daemon then refuses to start). */
int store_restore(store *st, sess_table *t, FILE *log, char *err, size_t errlen);

/* Commit a new session: its create request body, the seed it got, and owner. build_seconds
 * (what building its start took) counts in its replay until its first checkpoint. */
store_status store_create(store *st, const char *id, const char *owner, const json_t *body,
                          uint64_t seed, double build_seconds, char *err, size_t errlen);
/* Commit a series attached to session id after its last stored step (POST .../record, the
 * request's body): the session is restored recording it from there. The caller keeps steps
 * of id from starting until this returns (sess_set_series' commit). */
store_status store_record(store *st, const char *id, const json_t *record, char *err,
                          size_t errlen);
/* Commit the removal of a session with its steps, checkpoints and record. */
store_status store_delete(store *st, const char *id, char *err, size_t errlen);
/* The sess_persist_fn of the session table (ctx is the store): commits a step, with a
 * checkpoint when the replay since the last one would exceed checkpoint-seconds. A step
 * that cannot be committed is undone: the model, and its series, rebuilt from the store. */
int store_persist_step(void *ctx, const char *id, model **m, struct sess_series **series,
                       const model_step_req *req, uint64_t performed, double seconds, char *err,
                       size_t errlen);
/* True once the store has stopped acknowledging writes (its files were removed or replaced
 * under the daemon), with why; checked at every commit and every second while idle. */
bool store_failed(store *st, char *why, size_t len);
/* Checkpoint every session of t stepped since its last checkpoint (orderly shutdown). */
void store_checkpoint_all(store *st, sess_table *t);

/* foamd --check-data DIR: open, check and replay every session without serving; a report on
 * out. 0 if the store is sound, 1 if not. */
int store_check(const char *dir, const srv_config *cfg, FILE *out);

#endif

/* ensemble_run.h -- the daemon's ensembles: a table of them, owned by users, run in slices
 * of replicas on a bounded pool of replica threads (--ensemble-threads), round-robin over the
 * users with work, with pollable progress.
 *
 * An ensemble counts against the session limits and the memory budget: its bytes are
 * reserved in the session table (sess_table_reserve) before it is accepted, so sessions and
 * ensembles share max-sessions, max-sessions-per-user and memory-budget. The part used only
 * while it runs (models, raw rows) is returned when it ends; the result stays reserved until
 * it is deleted. */
#ifndef FOAMD_ENSEMBLE_RUN_H
#define FOAMD_ENSEMBLE_RUN_H

#include "jsonensemble.h"
#include "session.h"

typedef struct ens_table ens_table;
typedef struct ens_entry ens_entry;

/* A new table whose runner thread uses cfg->ensemble_threads replica threads and reserves
 * in sessions. NULL on failure. */
ens_table *ens_table_new(const srv_config *cfg, sess_table *sessions);
/* Cancel every ensemble, wait for the runner, free all and return their reservations. */
void ens_table_free(ens_table *t);

/* Bytes an ensemble of spec holds in all (*total) and only while it runs (*running); a
 * cluster one holds no models here, only its result. */
void ens_table_bytes(const ens_table *t, const ensj_spec *spec, bool cluster, size_t *total,
                     size_t *running);

/* Why a cluster ensemble was not launched: max-cluster-ensembles, or ...-per-user. */
typedef enum { ENS_CLUSTER_OK = 0, ENS_CLUSTER_TOTAL, ENS_CLUSTER_USER } ens_cluster_room;

/* Reserve and queue spec (taken over in every case: freed on failure) for user; with
 * ranks > 0 launch it on the cluster at once instead (cluster.h; its seed must be set).
 * Returns a handle (ens_entry_release) or NULL with *room saying why (a cluster limit), or
 * else *st (the session table's statuses). */
ens_entry *ens_table_add(ens_table *t, const char *user, ensj_spec *spec, unsigned ranks,
                         sess_status *st, ens_cluster_room *room);
/* The ensemble id of user (another user's is not found), as a handle; NULL if none. */
ens_entry *ens_table_get(ens_table *t, const char *id, const char *user);
/* Handles of user's ensembles in creation order; caller releases each and frees *out. */
size_t ens_table_list(ens_table *t, const char *user, ens_entry ***out);
/* Cancel and remove id (freed when its last handle goes). SESS_OK or SESS_ENOTFOUND. */
sess_status ens_table_remove(ens_table *t, const char *id, const char *user);
void ens_entry_release(ens_table *t, ens_entry *e);

/* Ask e to stop (queued: at once; running: within the models' cancel poll). False if it
 * had ended already. */
bool ens_entry_cancel(ens_table *t, ens_entry *e);

/* The state object of e (id, state, progress, ETA, spec echo, provenance). NULL on ENOMEM. */
json_t *ens_entry_state(ens_table *t, ens_entry *e);

/* e's ring of live events (events.h) with a reference the caller releases, or NULL (no
 * memory for it at creation). "progress" carries ens_entry_state after each replica. */
struct ev_ring;
struct ev_ring *ens_entry_events(ens_entry *e);

typedef enum { ENS_RESULT_OK = 0, ENS_RESULT_NOT_DONE } ens_result_status;
/* The result text of a finished ensemble (JSON or CSV, *len bytes), or why not. The text is
 * e's own, rendered once when it ended and counted in its reservation: it stays valid while
 * the caller holds its handle on e (readers share it; nothing is copied). On
 * ENS_RESULT_NOT_DONE *state names the state ("queued", "running", "cancelled", "failed"). */
ens_result_status ens_entry_result(ens_table *t, ens_entry *e, bool csv, const char **text,
                                   size_t *len, const char **state);

#endif

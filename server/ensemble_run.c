/* ensemble_run.c -- the ensemble table of ensemble_run.h and its runner thread.
 *
 * Locking: one table mutex guards the list, the queue, every entry's refs, state, texts,
 * error and reservation. Progress counters are atomics written by the replica threads and
 * read without the lock. The runner thread takes the queue's head, runs it with no lock held
 * (ens_run blocks on its replica threads), then stores the rendered result under the lock.
 * An entry is freed when its last handle goes: the table's (until removed), the runner's
 * (while it runs) and each request's.
 *
 * One slice of one ensemble runs at a time on --ensemble-threads replica threads, so the
 * replica threads of the daemon are bounded by that setting whatever is queued. Slices are
 * given round-robin over the users with work (each user's ensembles first come first run), a
 * slice being the replicas that take about SLICE_SECONDS: a small ensemble of one user starts
 * within about that while another's huge one runs. Each replica's rows depend on the spec and
 * its index alone, so the result is the same whatever the slices.
 *
 * A cluster ensemble (ranks > 0) does not queue here: it starts at once on a thread of its
 * own that runs it through the launcher (cluster.h) and ends like the runner's; their number
 * is bounded by max-cluster-ensembles (and per user), checked under the lock when it is
 * added. The table waits for those threads when it is freed. */
#include "ensemble_run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>

#include "cluster.h"
#include "events.h"
#include "provenance.h"

typedef enum { ENS_QUEUED, ENS_RUNNING, ENS_DONE, ENS_CANCELLED, ENS_FAILED } ens_state;

static const char *const state_names[] = {"queued", "running", "done", "cancelled", "failed"};

struct ens_entry {
    char id[24];
    char user[64];
    ensj_spec spec;
    ens_state state;
    unsigned ranks; /* 0: the daemon's threads; else a cluster job of that many ranks */
    int refs;
    bool in_table;
    size_t reserved, running_bytes; /* reserved now; the part returned when the run ends */
    double t_created, t_start, t_end;
    atomic_bool cancel;
    atomic_uint_fast64_t points_done, replicas_done;
    char *json, *csv; /* the result, rendered once when it is done */
    size_t json_len, csv_len;
    char error[256];
    json_t *prov;          /* ensj_provenance, made at creation; answers carry copies */
    ens_entry *next;       /* creation order */
    ens_entry *queue_next; /* while queued or between slices */
    /* the runner's, between slices: the replicas' rows (made at the first slice), the next
     * replica to run and the replicas a slice of about SLICE_SECONDS runs */
    double *rows;
    uint64_t next_replica, slice;
    /* live progress (events.h): the state after each replica, then "end"; made at creation,
     * closed when the run ends or the entry is removed. progress_lock keeps the replica
     * threads' events in order. */
    ev_ring *events;
    ens_table *table;
    pthread_mutex_t progress_lock;
};

/* When a user was last given a slice (the queue is round-robin over users). */
typedef struct user_turn {
    char user[64];
    uint64_t served;
} user_turn;

struct ens_table {
    const srv_config *cfg;
    sess_table *sessions;
    pthread_mutex_t lock;
    pthread_cond_t wake;
    ens_entry *head, *tail;   /* every entry in the table */
    ens_entry *qhead, *qtail; /* queued or between slices, in creation order */
    ens_entry *current;       /* the one running a slice */
    bool stopping;
    pthread_t runner;
    user_turn *turns; /* users given a slice, and when (turn counts) */
    size_t nturns;
    uint64_t turn;
    size_t cluster_threads; /* cluster jobs' threads alive; cluster_done is signalled at 0 */
    pthread_cond_t cluster_done;
    char workdir[4200]; /* the cluster jobs' spec files ("" without a launcher) */
    bool workdir_private;
};

/* ---- entries ---- */

static void entry_free(ens_table *t, ens_entry *e)
{
    ev_ring_close(e->events, "deleted");
    ev_ring_release(e->events);
    pthread_mutex_destroy(&e->progress_lock);
    sess_table_unreserve(t->sessions, e->user, e->reserved);
    ensj_spec_free(&e->spec);
    json_decref(e->prov);
    free(e->json);
    free(e->csv);
    free(e);
}

/* Drop a reference; caller holds t->lock. True if e must be freed (after unlocking). */
static bool unref_locked(ens_entry *e)
{
    return --e->refs == 0;
}

void ens_entry_release(ens_table *t, ens_entry *e)
{
    pthread_mutex_lock(&t->lock);
    bool last = unref_locked(e);
    pthread_mutex_unlock(&t->lock);
    if (last) entry_free(t, e);
}

static void new_id(char *id, size_t cap)
{
    uint64_t x = 0;
    if (getrandom(&x, sizeof x, 0) != (ssize_t)sizeof x)
        x = (uint64_t)(uintptr_t)id ^ (uint64_t)(sess_now() * 1e9);
    snprintf(id, cap, "e%016llx", (unsigned long long)x);
}

/* ---- the runner ---- */

/* e's state (ens_entry_state), with its provenance or without. */
static json_t *state_json(ens_table *t, ens_entry *e, bool provenance);

static void on_replica(void *ctx, uint64_t r, const double *rows)
{
    (void)r;
    (void)rows;
    ens_entry *e = ctx;
    pthread_mutex_lock(&e->progress_lock);
    atomic_fetch_add(&e->replicas_done, 1);
    /* without the provenance (the spec, a whole imported foam perhaps): a ring keeps
     * --event-ring of these; GET the ensemble for it */
    ev_ring_push(e->events, "progress", state_json(e->table, e, false));
    pthread_mutex_unlock(&e->progress_lock);
}

#define SLICE_SECONDS 1.0 /* about how long a slice of an ensemble runs */

/* Reduce and render a finished run (no lock held): the texts, or ENS_FAILED with error. */
static ens_state render_entry(ens_entry *e, char **json, size_t *jlen, char **csv, size_t *clen,
                              model_error *err)
{
    ens_spec *s = &e->spec.spec;
    ens_result res;
    if (ens_reduce(s, e->rows, e->spec.paths, &res, err) == MODEL_OK) {
        *json = ensj_render(&e->spec, &res, false, jlen);
        *csv = ensj_render(&e->spec, &res, true, clen);
        ens_result_free(&res);
    }
    if (*json && *csv) return ENS_DONE;
    free(*json);
    free(*csv);
    *json = *csv = NULL;
    snprintf(err->msg, sizeof err->msg, "out of memory rendering the result");
    return ENS_FAILED;
}

/* Run replicas [r0, r1) of e into its rows (no lock held): MODEL_OK with *cancelled, or the
 * error. */
static int run_slice(ens_table *t, ens_entry *e, uint64_t r0, uint64_t r1, bool *cancelled,
                     model_error *err)
{
    ens_spec *s = &e->spec.spec;
    if (!e->rows) { /* the first slice */
        s->threads = (unsigned)t->cfg->ensemble_threads;
        s->cancel = &e->cancel;
        s->points_done = &e->points_done;
        s->on_replica = on_replica;
        s->ctx = e;
        e->rows = malloc((size_t)s->replicas * ens_row_len(s) * sizeof *e->rows);
    }
    if (!e->rows) {
        snprintf(err->msg, sizeof err->msg, "out of memory for the replicas' points");
        return MODEL_ENOMEM;
    }
    return ens_run(s, r0, r1, e->rows + r0 * ens_row_len(s), cancelled, err);
}

/* The turn count user was last given a slice at (0: never); caller holds t->lock. */
static uint64_t *turn_of_locked(ens_table *t, const char *user)
{
    for (size_t i = 0; i < t->nturns; i++)
        if (strcmp(t->turns[i].user, user) == 0) return &t->turns[i].served;
    user_turn *v = realloc(t->turns, (t->nturns + 1) * sizeof *v);
    if (!v) return NULL; /* that user is then served as one never served */
    t->turns = v;
    snprintf(v[t->nturns].user, sizeof v[t->nturns].user, "%s", user);
    v[t->nturns].served = 0;
    return &v[t->nturns++].served;
}

/* The entry to give the next slice to; caller holds t->lock and the queue is not empty. A
 * cancelled one first (it only ends); else the first entry of the user served longest
 * ago. */
static ens_entry *pick_locked(ens_table *t)
{
    ens_entry *best = NULL;
    uint64_t best_turn = UINT64_MAX;
    for (ens_entry *e = t->qhead; e; e = e->queue_next) {
        if (atomic_load(&e->cancel)) return e;
        uint64_t *u = turn_of_locked(t, e->user);
        uint64_t turn = u ? *u : 0;
        if (turn < best_turn) {
            best = e;
            best_turn = turn;
        }
    }
    uint64_t *u = turn_of_locked(t, best->user);
    if (u) *u = ++t->turn;
    return best;
}

/* Take e off the queue; caller holds t->lock. */
static void unqueue_locked(ens_table *t, ens_entry *e)
{
    ens_entry **p = &t->qhead, *prev = NULL;
    while (*p && *p != e) {
        prev = *p;
        p = &(*p)->queue_next;
    }
    if (!*p) return;
    *p = e->queue_next;
    if (t->qtail == e) t->qtail = prev;
    e->queue_next = NULL;
}

/* The replicas of e's next slice, from the speed of its last one (w seconds for n). */
static uint64_t next_slice(const ens_table *t, uint64_t n, double w)
{
    uint64_t th = t->cfg->ensemble_threads;
    double want = w > 0 ? SLICE_SECONDS * (double)n / w : (double)(4 * n);
    if (want > (double)(4 * n)) want = (double)(4 * n); /* grow gradually */
    uint64_t k = want < (double)th ? th : (uint64_t)want;
    return (k + th - 1) / th * th;
}

/* End e's run with state st (the texts when done): store it, send "end", close its ring,
 * drop the runner's handle. Called with t->lock held; returns with it held. */
static void finish_locked(ens_table *t, ens_entry *e, ens_state st, char *json, size_t jlen,
                          char *csv, size_t clen, const char *error)
{
    unqueue_locked(t, e);
    e->state = st;
    e->t_end = sess_now();
    e->json = json;
    e->json_len = jlen;
    e->csv = csv;
    e->csv_len = clen;
    snprintf(e->error, sizeof e->error, "%s", error);
    sess_table_shrink(t->sessions, e->running_bytes);
    e->reserved -= e->running_bytes;
    double *rows = e->rows;
    e->rows = NULL;
    pthread_mutex_unlock(&t->lock);
    free(rows);
    /* while the runner's handle still holds e: the end, then the stream ends */
    ev_ring_push(e->events, "end", ens_entry_state(t, e));
    ev_ring_close(e->events, "ended");
    pthread_mutex_lock(&t->lock);
    if (unref_locked(e)) {
        pthread_mutex_unlock(&t->lock);
        entry_free(t, e);
        pthread_mutex_lock(&t->lock);
    }
}

/* Give one slice to the entry pick_locked names. Called with t->lock held (released while
 * the slice runs); returns with it held. */
static void serve_locked(ens_table *t)
{
    ens_entry *e = pick_locked(t);
    if (e->state == ENS_QUEUED) { /* its first slice: the runner's handle until it ends */
        e->state = ENS_RUNNING;
        e->t_start = sess_now();
        e->refs++;
        e->slice = t->cfg->ensemble_threads;
    }
    const ens_spec *s = &e->spec.spec;
    uint64_t r0 = e->next_replica, r1 = s->replicas - r0 < e->slice ? s->replicas : r0 + e->slice;
    bool cancelled = atomic_load(&e->cancel);
    t->current = e;
    pthread_mutex_unlock(&t->lock);

    model_error err = {0};
    int rc = MODEL_OK;
    double t0 = sess_now();
    if (!cancelled) rc = run_slice(t, e, r0, r1, &cancelled, &err);
    double w = sess_now() - t0;
    ens_state st = rc ? ENS_FAILED : cancelled ? ENS_CANCELLED : ENS_RUNNING;
    char *json = NULL, *csv = NULL;
    size_t jlen = 0, clen = 0;
    if (st == ENS_RUNNING && r1 == s->replicas)
        st = render_entry(e, &json, &jlen, &csv, &clen, &err);

    pthread_mutex_lock(&t->lock);
    t->current = NULL;
    e->next_replica = r1;
    e->slice = next_slice(t, r1 - r0, w);
    if (st != ENS_RUNNING)
        finish_locked(t, e, st, json, jlen, csv, clen, st == ENS_FAILED ? err.msg : "");
}

/* ---- cluster ensembles ---- */

/* A cluster job's progress: a replica of some rank has all its rows. */
static void on_cluster_replica(void *ctx, uint64_t rows)
{
    ens_entry *e = ctx;
    atomic_fetch_add(&e->points_done, rows);
    on_replica(ctx, 0, NULL);
}

/* Run e through the cluster launcher (no lock held) into res. */
static ens_state run_cluster(ens_table *t, ens_entry *e, ens_result *res, char *error,
                             size_t errlen)
{
    if (!t->workdir[0]) {
        snprintf(error, errlen, "no directory for the cluster specs (see foamd's log)");
        return ENS_FAILED;
    }
    cl_job job = {.cfg = t->cfg,
                  .workdir = t->workdir,
                  .id = e->id,
                  .ranks = e->ranks,
                  .cancel = &e->cancel,
                  .on_replica = on_cluster_replica,
                  .ctx = e};
    switch (cl_run(&job, &e->spec, res, error, errlen)) {
    case CL_DONE:
        return ENS_DONE;
    case CL_CANCELLED:
        return ENS_CANCELLED;
    default:
        return ENS_FAILED;
    }
}

/* A cluster ensemble's own thread, with a handle of its own: it is running from the start,
 * and its reduced result is rendered with e's own spec, so the bytes are a local run's. */
static void *cluster_thread(void *arg)
{
    ens_entry *e = arg;
    ens_table *t = e->table;
    ens_result res = {0};
    char error[256] = "", *json = NULL, *csv = NULL;
    size_t jlen = 0, clen = 0;
    ens_state st = run_cluster(t, e, &res, error, sizeof error);
    if (st == ENS_DONE) {
        json = ensj_render(&e->spec, &res, false, &jlen);
        csv = ensj_render(&e->spec, &res, true, &clen);
        if (!json || !csv) {
            free(json);
            free(csv);
            json = csv = NULL;
            st = ENS_FAILED;
            snprintf(error, sizeof error, "out of memory rendering the result");
        }
    }
    ens_result_free(&res);
    pthread_mutex_lock(&t->lock);
    finish_locked(t, e, st, json, jlen, csv, clen, error);
    if (--t->cluster_threads == 0) pthread_cond_broadcast(&t->cluster_done);
    pthread_mutex_unlock(&t->lock);
    return NULL;
}

/* Start e's own thread; caller holds t->lock. Without a thread e fails at once. */
static void start_cluster_locked(ens_table *t, ens_entry *e)
{
    pthread_attr_t at;
    pthread_t th;
    e->state = ENS_RUNNING;
    e->t_start = sess_now();
    e->refs++;
    t->cluster_threads++;
    int rc = pthread_attr_init(&at);
    if (!rc) {
        pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED);
        rc = pthread_create(&th, &at, cluster_thread, e);
        pthread_attr_destroy(&at);
    }
    if (rc == 0) return;
    e->refs--;
    t->cluster_threads--;
    e->state = ENS_FAILED;
    e->t_end = e->t_start;
    snprintf(e->error, sizeof e->error, "no thread to follow the cluster job");
    sess_table_shrink(t->sessions, e->running_bytes);
    e->reserved -= e->running_bytes;
    ev_ring_close(e->events, "ended");
}

/* Whether user may launch one more cluster ensemble; caller holds t->lock. */
static ens_cluster_room cluster_room_locked(const ens_table *t, const char *user)
{
    uint64_t all = 0, mine = 0;
    for (const ens_entry *e = t->head; e; e = e->next)
        if (e->ranks && e->state <= ENS_RUNNING) {
            all++;
            mine += strcmp(e->user, user) == 0;
        }
    if (all >= t->cfg->max_cluster_ensembles) return ENS_CLUSTER_TOTAL;
    if (mine >= t->cfg->max_cluster_ensembles_user) return ENS_CLUSTER_USER;
    return ENS_CLUSTER_OK;
}

static void *runner(void *arg)
{
    ens_table *t = arg;
    pthread_mutex_lock(&t->lock);
    for (;;) {
        while (!t->stopping && !t->qhead)
            pthread_cond_wait(&t->wake, &t->lock);
        if (t->stopping) break;
        serve_locked(t);
    }
    /* stopping: the runs between slices end here (their rows freed, the runner's handles
     * dropped); ens_table_free frees what is left */
    for (ens_entry *e = t->qhead, *next; e; e = next) {
        next = e->queue_next;
        if (e->state != ENS_RUNNING) continue;
        unqueue_locked(t, e);
        free(e->rows);
        e->rows = NULL;
        if (unref_locked(e)) {
            pthread_mutex_unlock(&t->lock);
            entry_free(t, e);
            pthread_mutex_lock(&t->lock);
        }
    }
    pthread_mutex_unlock(&t->lock);
    return NULL;
}

/* ---- the table ---- */

ens_table *ens_table_new(const srv_config *cfg, sess_table *sessions)
{
    ens_table *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->cfg = cfg;
    t->sessions = sessions;
    pthread_mutex_init(&t->lock, NULL);
    pthread_cond_init(&t->wake, NULL);
    pthread_cond_init(&t->cluster_done, NULL);
    if (cfg->cluster_launcher[0]) {
        char err[256];
        if (cl_workdir_open(cfg, t->workdir, sizeof t->workdir, &t->workdir_private, err,
                            sizeof err)) {
            t->workdir[0] = '\0'; /* cluster ensembles then fail, saying this */
            fprintf(stderr, "foamd: cluster ensembles will fail: %s\n", err);
        }
    }
    if (pthread_create(&t->runner, NULL, runner, t)) {
        cl_workdir_close(t->workdir, t->workdir_private);
        pthread_cond_destroy(&t->cluster_done);
        pthread_cond_destroy(&t->wake);
        pthread_mutex_destroy(&t->lock);
        free(t);
        return NULL;
    }
    return t;
}

void ens_table_free(ens_table *t)
{
    if (!t) return;
    pthread_mutex_lock(&t->lock);
    t->stopping = true;
    if (t->current) atomic_store(&t->current->cancel, true);
    for (ens_entry *e = t->head; e; e = e->next)
        if (e->ranks) atomic_store(&e->cancel, true); /* their launchers end (cluster.h) */
    pthread_cond_signal(&t->wake);
    while (t->cluster_threads)
        pthread_cond_wait(&t->cluster_done, &t->lock);
    pthread_mutex_unlock(&t->lock);
    pthread_join(t->runner, NULL);
    for (ens_entry *e = t->head, *next; e; e = next) {
        next = e->next;
        entry_free(t, e); /* requests are over by now: the table's handle is the last */
    }
    free(t->turns);
    cl_workdir_close(t->workdir, t->workdir_private);
    pthread_cond_destroy(&t->cluster_done);
    pthread_cond_destroy(&t->wake);
    pthread_mutex_destroy(&t->lock);
    free(t);
}

void ens_table_bytes(const ens_table *t, const ensj_spec *spec, bool cluster, size_t *total,
                     size_t *running)
{
    ens_spec s = spec->spec;
    if (cluster) { /* no models here: the reduced result as text, as numbers, then rendered */
        double numbers = (double)s.ntimes * (double)ens_spec_nq(&s) *
                         (2.0 + (spec->paths ? (double)s.replicas : 0));
        double run = 2.0 * 26.0 * numbers + 8.0 * numbers + 65536;
        double sum = run + 26.0 * 2.0 * numbers + 4096;
        *total = sum >= (double)SIZE_MAX ? SIZE_MAX : (size_t)sum;
        *running = *total == SIZE_MAX ? SIZE_MAX / 2 : (size_t)run;
        return;
    }
    s.threads = (unsigned)t->cfg->ensemble_threads;
    size_t all = ens_mem_estimate(&s);
    /* the result texts: about 26 bytes a number, mean and SE (and every replica for paths)
     * in JSON, mean and SE in CSV */
    double numbers =
        (double)s.ntimes * (double)ens_spec_nq(&s) * (4.0 + (spec->paths ? (double)s.replicas : 0));
    double text = 26.0 * numbers + 4096;
    double reduced = 2.0 * (double)s.ntimes * (double)ens_spec_nq(&s) * sizeof(double);
    *running = all > reduced ? all - (size_t)reduced : all;
    double sum = (double)all + text;
    *total = all == 0 || sum >= (double)SIZE_MAX ? SIZE_MAX : (size_t)sum;
}

ens_entry *ens_table_add(ens_table *t, const char *user, ensj_spec *spec, unsigned ranks,
                         sess_status *st, ens_cluster_room *room)
{
    size_t total, running;
    *room = ENS_CLUSTER_OK;
    ens_table_bytes(t, spec, ranks > 0, &total, &running);
    *st = sess_table_reserve(t->sessions, user, total);
    if (*st != SESS_OK) {
        ensj_spec_free(spec);
        return NULL;
    }
    ens_entry *e = calloc(1, sizeof *e);
    json_t *prov = e ? ensj_provenance(spec) : NULL;
    json_t *brief = prov ? prov_brief_spec(spec->spec.cls, prov) : NULL;
    if (brief) { /* an imported foam in answers about it: by its hash (the result has it) */
        json_decref(prov);
        prov = brief;
    }
    if (!prov || strlen(user) >= sizeof e->user) {
        json_decref(prov);
        free(e);
        sess_table_unreserve(t->sessions, user, total);
        ensj_spec_free(spec);
        *st = SESS_ENOMEM;
        return NULL;
    }
    new_id(e->id, sizeof e->id);
    snprintf(e->user, sizeof e->user, "%s", user);
    e->spec = *spec;
    e->prov = prov;
    memset(spec, 0, sizeof *spec);
    e->reserved = total;
    e->running_bytes = running;
    e->t_created = sess_now();
    atomic_init(&e->cancel, false);
    atomic_init(&e->points_done, 0);
    atomic_init(&e->replicas_done, 0);
    ev_budget b;
    sess_table_event_budget(t->sessions, &b);
    e->events = ev_ring_new((size_t)t->cfg->event_ring, &b); /* NULL: no events, no stream */
    e->table = t;
    pthread_mutex_init(&e->progress_lock, NULL);
    e->refs = 2; /* the table's and the caller's */
    e->in_table = true;
    e->ranks = ranks;
    pthread_mutex_lock(&t->lock);
    if (ranks && (*room = cluster_room_locked(t, user)) != ENS_CLUSTER_OK) {
        pthread_mutex_unlock(&t->lock);
        entry_free(t, e);
        return NULL;
    }
    if (t->tail)
        t->tail->next = e;
    else
        t->head = e;
    t->tail = e;
    if (ranks) {
        start_cluster_locked(t, e);
        pthread_mutex_unlock(&t->lock);
        return e;
    }
    if (t->qtail)
        t->qtail->queue_next = e;
    else
        t->qhead = e;
    t->qtail = e;
    pthread_cond_signal(&t->wake);
    pthread_mutex_unlock(&t->lock);
    return e;
}

static bool visible(const ens_entry *e, const char *id, const char *user)
{
    return strcmp(e->id, id) == 0 && strcmp(e->user, user) == 0;
}

ens_entry *ens_table_get(ens_table *t, const char *id, const char *user)
{
    pthread_mutex_lock(&t->lock);
    ens_entry *e = t->head;
    while (e && !visible(e, id, user))
        e = e->next;
    if (e) e->refs++;
    pthread_mutex_unlock(&t->lock);
    return e;
}

size_t ens_table_list(ens_table *t, const char *user, ens_entry ***out)
{
    *out = NULL;
    pthread_mutex_lock(&t->lock);
    size_t n = 0;
    for (ens_entry *e = t->head; e; e = e->next)
        n += strcmp(e->user, user) == 0;
    ens_entry **v = n ? malloc(n * sizeof *v) : NULL;
    size_t k = 0;
    for (ens_entry *e = t->head; v && e; e = e->next)
        if (strcmp(e->user, user) == 0) {
            e->refs++;
            v[k++] = e;
        }
    pthread_mutex_unlock(&t->lock);
    *out = v;
    return k;
}

/* Take e off the queue if it has not started, ending it as cancelled; caller holds t->lock.
 * (One between slices stays queued with its cancel set: the runner ends it next.) */
static void dequeue_locked(ens_table *t, ens_entry *e)
{
    if (e->state != ENS_QUEUED) return;
    unqueue_locked(t, e);
    e->state = ENS_CANCELLED;
    e->t_start = e->t_end = sess_now();
    sess_table_shrink(t->sessions, e->running_bytes);
    e->reserved -= e->running_bytes;
}

sess_status ens_table_remove(ens_table *t, const char *id, const char *user)
{
    pthread_mutex_lock(&t->lock);
    ens_entry **p = &t->head, *prev = NULL;
    while (*p && !visible(*p, id, user)) {
        prev = *p;
        p = &(*p)->next;
    }
    ens_entry *e = *p;
    ev_ring *ev = NULL;
    bool last = false;
    if (e) {
        *p = e->next;
        if (t->tail == e) t->tail = prev;
        e->in_table = false;
        dequeue_locked(t, e);
        atomic_store(&e->cancel, true);
        last = unref_locked(e);
        /* the runner may free e as soon as the lock is let go: keep its ring */
        if (!last && (ev = e->events)) ev_ring_retain(ev);
    }
    pthread_mutex_unlock(&t->lock);
    if (ev) { /* its streams end now */
        ev_ring_close(ev, "deleted");
        ev_ring_release(ev);
    }
    if (last) entry_free(t, e);
    return e ? SESS_OK : SESS_ENOTFOUND;
}

bool ens_entry_cancel(ens_table *t, ens_entry *e)
{
    pthread_mutex_lock(&t->lock);
    bool live = e->state == ENS_QUEUED || e->state == ENS_RUNNING;
    dequeue_locked(t, e);
    if (live) atomic_store(&e->cancel, true);
    pthread_mutex_unlock(&t->lock);
    return live;
}

json_t *ens_entry_state(ens_table *t, ens_entry *e)
{
    return state_json(t, e, true);
}

static json_t *state_json(ens_table *t, ens_entry *e, bool provenance)
{
    pthread_mutex_lock(&t->lock);
    ens_state st = e->state;
    double now = sess_now(), t0 = e->t_start, t1 = st <= ENS_RUNNING ? now : e->t_end;
    char error[256];
    snprintf(error, sizeof error, "%s", e->error);
    size_t reserved = e->reserved;
    pthread_mutex_unlock(&t->lock);
    const ens_spec *s = &e->spec.spec;
    uint64_t total = s->replicas * (uint64_t)s->ntimes;
    uint64_t points = atomic_load(&e->points_done), reps = atomic_load(&e->replicas_done);
    double elapsed = st == ENS_QUEUED ? 0 : t1 - t0;
    json_t *eta = json_null();
    if (st == ENS_RUNNING && points > 0 && points <= total)
        eta = json_real(elapsed * (double)(total - points) / (double)points);
    else if (st == ENS_DONE)
        eta = json_real(0);
    char link[64];
    snprintf(link, sizeof link, "/v1/ensembles/%s/result", e->id);
    json_t *o =
        json_pack("{s:s,s:s,s:s,s:I,s:I,s:I,s:i,s:b,s:I,s:I,s:I,s:f,s:o,s:s}", "id", e->id, "model",
                  s->cls->name, "preset", s->params.preset, "seed", (json_int_t)s->params.seed,
                  "cells", (json_int_t)s->params.cells, "replicas", (json_int_t)s->replicas, "K",
                  (int)s->kmax, "paths", e->spec.paths, "times", (json_int_t)s->ntimes,
                  "replicas_done", (json_int_t)reps, "points_done", (json_int_t)points,
                  "elapsed_seconds", elapsed, "eta_seconds", eta, "result", link);
    if (o) json_object_set_new(o, "state", json_string(state_names[st]));
    if (o) json_object_set_new(o, "where", json_string(e->ranks ? "cluster" : "local"));
    if (o && e->ranks) json_object_set_new(o, "ranks", json_integer((json_int_t)e->ranks));
    if (o) json_object_set_new(o, "memory_bytes", json_integer((json_int_t)reserved));
    if (o && st == ENS_FAILED) json_object_set_new(o, "error", json_string(error));
    if (o && provenance) json_object_set_new(o, "provenance", json_deep_copy(e->prov));
    return o;
}

ens_result_status ens_entry_result(ens_table *t, ens_entry *e, bool csv, const char **text,
                                   size_t *len, const char **state)
{
    pthread_mutex_lock(&t->lock);
    ens_result_status rc = ENS_RESULT_OK;
    *state = state_names[e->state];
    if (e->state != ENS_DONE) {
        rc = ENS_RESULT_NOT_DONE;
    } else { /* set once when it ended, freed with e: the caller's handle keeps it */
        *text = csv ? e->csv : e->json;
        *len = csv ? e->csv_len : e->json_len;
    }
    pthread_mutex_unlock(&t->lock);
    return rc;
}

struct ev_ring *ens_entry_events(ens_entry *e)
{
    if (e->events) ev_ring_retain(e->events);
    return e->events;
}

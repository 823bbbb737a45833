/* session.c -- the session table: limits, handles, per-session locks and step operations.
 *
 * Locking: the table mutex guards the list, the per-user counts, the memory reservation
 * and the operation count; each session's mutex guards its fields. A running operation
 * owns the model (busy = true) and steps it without holding the lock, one chunk at a
 * time; between chunks it takes the lock to publish a snapshot, so readers never wait
 * for a step. Lock order: table, then session. */
#define _GNU_SOURCE /* gettid, setpriority per thread */
#include "session.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/resource.h>
#include <unistd.h>
#include <time.h>

#include "events.h"
#include "jsonmodel.h"
#include "jsonsession.h"
#include "provenance.h"
#include "series.h"

#define MAX_DIAG 64    /* diagnostics fields a session reports */
#define RENDER_SLOTS 2 /* kinds of cached renders a session keeps */

/* A cached text rendered from one snapshot version. */
typedef struct render_slot {
    sess_render_fn fn; /* NULL: empty slot */
    char *text;
    size_t len;
    uint64_t ver;
} render_slot;

/* Someone waiting for the running step to end (a cancel answering with the state reached). */
typedef struct idle_waiter {
    sess_done_fn fn;
    void *ctx;
    struct idle_waiter *next;
} idle_waiter;

/* id, owner, cls, preset, seed, options, reserved and created are fixed at insertion.
 * Everything below lock is guarded by it. The model belongs to the running operation while
 * busy (no one else touches it) and to the lock holder otherwise. */
struct session {
    char id[24];
    char owner[64];
    const model_class *cls;
    model *m;
    char preset[32];
    uint64_t seed;
    json_t *options;       /* the model options as given at creation */
    json_t *options_brief; /* options with large inputs as references (prov_brief), or NULL */
    json_t *provenance;    /* provenance.c's object, set at creation, never changed */
    size_t reserved;       /* bytes reserved from the memory budget */
    double created;        /* wall clock, seconds since the epoch */

    pthread_mutex_t lock;
    bool busy;          /* an operation owns the model */
    bool removed;       /* out of the table: no new step starts */
    bool attaching;     /* a series being attached is committed to the store: no step starts */
    bool pending;       /* inserted, not yet published (sess_table_publish): under the table lock */
    atomic_bool cancel; /* polled by the model during a step (and by op_run between chunks) */
    sess_op op;
    idle_waiter *waiters; /* called once the running operation ends */
    /* last consistent state, refreshed between chunks for readers while busy */
    model_summary snap;
    model_hist snap_hist;
    bool snap_hist_ok; /* snap_hist is the model's (false: its copy failed, see hist_locked) */
    json_t *snap_diag;
    size_t snap_mem;   /* model_get_mem_usage at the snapshot */
    uint64_t snap_ver; /* bumped by every snapshot refresh */
    render_slot renders[RENDER_SLOTS];
    int refs; /* table reference + handles held by requests/operations */
    /* the time series (series.h), stepped by the running operation; set only while idle,
     * with series_bytes (its reservation) under the table lock too */
    sess_series *series;
    size_t series_bytes;
    /* live progress (events.h): made by the first stream that asks, closed on removal; the
     * pointer is set once under lock and then fixed until the session is freed */
    ev_ring *events;
};

typedef struct user_count {
    char user[64];
    uint64_t n;
} user_count;

struct sess_table {
    const srv_config *cfg;
    pthread_mutex_t lock;
    pthread_cond_t ops_idle; /* signalled when running drops */
    session **v;
    size_t n, cap;
    user_count *users;
    size_t nusers;
    uint64_t reserved_sessions; /* reserved or inserted */
    size_t reserved_bytes;
    uint64_t running;
    uint64_t jobs;           /* work off the HTTP workers shutdown waits for (builds, renders) */
    uint64_t builds;         /* creates being built: operations too (max_operations) */
    atomic_bool stop_builds; /* set at shutdown: builds polling it stop (model_params.cancel) */
    bool stopping;
    sess_step_hook hook;
    void *hook_ctx;
    sess_persist_fn persist; /* the store's, with --data-dir */
    void *persist_ctx;
};

double sess_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

sess_table *sess_table_new(const srv_config *cfg)
{
    sess_table *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->cfg = cfg;
    atomic_init(&t->stop_builds, false);
    pthread_mutex_init(&t->lock, NULL);
    pthread_cond_init(&t->ops_idle, NULL);
    return t;
}

void sess_table_set_hook(sess_table *t, sess_step_hook hook, void *ctx)
{
    t->hook = hook;
    t->hook_ctx = ctx;
}

void sess_table_set_persist(sess_table *t, sess_persist_fn fn, void *ctx)
{
    t->persist = fn;
    t->persist_ctx = ctx;
}

static user_count *user_slot(sess_table *t, const char *user, bool create)
{
    for (size_t i = 0; i < t->nusers; i++)
        if (strcmp(t->users[i].user, user) == 0) return &t->users[i];
    if (!create) return NULL;
    user_count *u = realloc(t->users, (t->nusers + 1) * sizeof *u);
    if (!u) return NULL;
    t->users = u;
    u = &t->users[t->nusers++];
    snprintf(u->user, sizeof u->user, "%s", user);
    u->n = 0;
    return u;
}

sess_status sess_table_reserve(sess_table *t, const char *user, size_t bytes)
{
    sess_status st = SESS_OK;
    pthread_mutex_lock(&t->lock);
    user_count *u = user_slot(t, user, true);
    if (!u)
        st = SESS_ENOMEM;
    else if (t->reserved_sessions >= t->cfg->max_sessions)
        st = SESS_ETOTAL;
    else if (user[0] && u->n >= t->cfg->max_sessions_user) /* "": the one anonymous user */
        st = SESS_EUSER;
    else if (bytes > t->cfg->memory_budget || t->reserved_bytes > t->cfg->memory_budget - bytes)
        st = SESS_EMEMORY;
    if (st == SESS_OK) {
        u->n++;
        t->reserved_sessions++;
        t->reserved_bytes += bytes;
    }
    pthread_mutex_unlock(&t->lock);
    return st;
}

sess_status sess_table_reserve_bytes(sess_table *t, size_t bytes)
{
    pthread_mutex_lock(&t->lock);
    bool fits =
        bytes <= t->cfg->memory_budget && t->reserved_bytes <= t->cfg->memory_budget - bytes;
    if (fits) t->reserved_bytes += bytes;
    pthread_mutex_unlock(&t->lock);
    return fits ? SESS_OK : SESS_EMEMORY;
}

void sess_table_unreserve_bytes(sess_table *t, size_t bytes)
{
    pthread_mutex_lock(&t->lock);
    t->reserved_bytes -= bytes;
    pthread_mutex_unlock(&t->lock);
}

static void unreserve_locked(sess_table *t, const char *user, size_t bytes)
{
    user_count *u = user_slot(t, user, false);
    if (u && u->n) u->n--;
    t->reserved_sessions--;
    t->reserved_bytes -= bytes;
}

void sess_table_unreserve(sess_table *t, const char *user, size_t bytes)
{
    pthread_mutex_lock(&t->lock);
    unreserve_locked(t, user, bytes);
    pthread_mutex_unlock(&t->lock);
}

void sess_table_shrink(sess_table *t, size_t bytes)
{
    pthread_mutex_lock(&t->lock);
    t->reserved_bytes -= bytes < t->reserved_bytes ? bytes : t->reserved_bytes;
    pthread_mutex_unlock(&t->lock);
}

static void session_destroy(session *s)
{
    ev_ring_close(s->events, "deleted");
    ev_ring_release(s->events);
    series_free(s->series);
    model_free(s->m);
    json_decref(s->options);
    json_decref(s->options_brief);
    json_decref(s->provenance);
    json_decref(s->snap_diag);
    model_hist_free(&s->snap_hist);
    for (int i = 0; i < RENDER_SLOTS; i++)
        free(s->renders[i].text);
    pthread_mutex_destroy(&s->lock);
    free(s);
}

/* Build the diagnostics object of m (NULL on allocation failure). */
static json_t *diag_json(const model *m)
{
    model_field f[MAX_DIAG];
    size_t n = model_get_diagnostics(m, f, MAX_DIAG);
    json_t *o = json_object();
    for (size_t i = 0; o && i < n && i < MAX_DIAG; i++) {
        json_t *v = NULL;
        switch (f[i].type) {
        case MODEL_FIELD_REAL:
            v = isfinite(f[i].u.r) ? json_real(f[i].u.r) : json_null();
            break;
        case MODEL_FIELD_INT:
            v = json_integer((json_int_t)f[i].u.i);
            break;
        case MODEL_FIELD_BOOL:
            v = json_boolean(f[i].u.b);
            break;
        case MODEL_FIELD_STR:
            v = json_string(f[i].u.s ? f[i].u.s : "");
            break;
        }
        json_object_set_new(o, f[i].name, v ? v : json_null());
    }
    return o;
}

/* Publish the model's state for readers. Caller holds s->lock and owns the model. */
static void refresh_snapshot(session *s)
{
    model_get_summary(s->m, &s->snap);
    s->snap_mem = model_get_mem_usage(s->m);
    s->snap_ver++;
    s->snap_hist_ok = model_get_histogram(s->m, &s->snap_hist, NULL) == MODEL_OK;
    if (!s->snap_hist_ok) s->snap_hist.n = 0;
    json_t *d = diag_json(s->m);
    if (d) {
        json_decref(s->snap_diag);
        s->snap_diag = d;
    }
}

/* 0 if s->snap_hist holds the snapshot's histogram. A copy that failed (out of memory) is
 * taken again here once the model is idle (it is then the lock holder's), and the renders
 * cached from the empty one are dropped (snap_ver); while a step runs, -1 until its next
 * snapshot. Caller holds s->lock. */
static int hist_locked(session *s)
{
    if (s->snap_hist_ok || s->busy) return s->snap_hist_ok ? 0 : -1;
    if (model_get_histogram(s->m, &s->snap_hist, NULL) != MODEL_OK) {
        s->snap_hist.n = 0;
        return -1;
    }
    s->snap_hist_ok = true;
    s->snap_ver++;
    return 0;
}

/* sess_table_insert, with the id given (a restored session) or drawn (id NULL). */
static session *insert(sess_table *t, const char *id, const char *user, const model_class *cls,
                       model *m, const char *preset, uint64_t seed, json_t *options,
                       json_t *provenance, size_t bytes)
{
    session *s = calloc(1, sizeof *s);
    if (s && id) {
        snprintf(s->id, sizeof s->id, "%s", id);
    } else if (s) {
        uint8_t rnd[6] = {0};
        if (getrandom(rnd, sizeof rnd, 0) != (ssize_t)sizeof rnd) {
            uint64_t x = (uint64_t)(sess_now() * 1e9) ^ (uintptr_t)s;
            memcpy(rnd, &x, sizeof rnd);
        }
        snprintf(s->id, sizeof s->id, "s%02x%02x%02x%02x%02x%02x", rnd[0], rnd[1], rnd[2], rnd[3],
                 rnd[4], rnd[5]);
    }
    if (s) {
        snprintf(s->owner, sizeof s->owner, "%s", user);
        snprintf(s->preset, sizeof s->preset, "%s", preset);
        s->cls = cls;
        s->m = m;
        s->seed = seed;
        /* a large input (an imported foam) is kept once: in the options; answers refer to
         * it by its hash unless asked for it (sess_view_get_full) */
        json_t *pb = provenance ? prov_brief_spec(cls, provenance) : NULL;
        if (pb) {
            json_decref(provenance);
            provenance = pb;
        }
        s->options = options;
        s->options_brief = prov_brief(cls, options);
        s->provenance = provenance;
        s->reserved = bytes;
        s->created = (double)time(NULL);
        pthread_mutex_init(&s->lock, NULL);
        atomic_init(&s->cancel, false);
        s->refs = 2; /* the table's and the caller's */
        refresh_snapshot(s);
    }
    pthread_mutex_lock(&t->lock);
    if (s && t->n == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 64;
        session **v = realloc(t->v, cap * sizeof *v);
        if (v) {
            t->v = v;
            t->cap = cap;
        }
    }
    if (!s || t->n == t->cap) {
        unreserve_locked(t, user, bytes);
        pthread_mutex_unlock(&t->lock);
        if (s) {
            session_destroy(s);
        } else {
            model_free(m);
            json_decref(options);
            json_decref(provenance);
        }
        return NULL;
    }
    s->pending = id == NULL; /* a new session is found once its create is answered */
    t->v[t->n++] = s;
    pthread_mutex_unlock(&t->lock);
    return s;
}

void sess_table_publish(sess_table *t, session *s)
{
    pthread_mutex_lock(&t->lock);
    s->pending = false;
    pthread_mutex_unlock(&t->lock);
}

session *sess_table_insert(sess_table *t, const char *user, const model_class *cls, model *m,
                           const char *preset, uint64_t seed, json_t *options, json_t *provenance,
                           size_t bytes)
{
    return insert(t, NULL, user, cls, m, preset, seed, options, provenance, bytes);
}

session *sess_table_restore(sess_table *t, const char *id, const char *user, const model_class *cls,
                            model *m, const char *preset, uint64_t seed, json_t *options,
                            json_t *provenance, size_t bytes)
{
    return insert(t, id, user, cls, m, preset, seed, options, provenance, bytes);
}

session *sess_table_get(sess_table *t, const char *id, const char *user)
{
    session *found = NULL;
    pthread_mutex_lock(&t->lock);
    for (size_t i = 0; i < t->n; i++) {
        session *s = t->v[i];
        if (!s->pending && strcmp(s->id, id) == 0 && (!user || strcmp(s->owner, user) == 0)) {
            pthread_mutex_lock(&s->lock);
            s->refs++;
            pthread_mutex_unlock(&s->lock);
            found = s;
            break;
        }
    }
    pthread_mutex_unlock(&t->lock);
    return found;
}

void sess_retain(session *s)
{
    pthread_mutex_lock(&s->lock);
    s->refs++;
    pthread_mutex_unlock(&s->lock);
}

const char *sess_id(const session *s)
{
    return s->id;
}

const model_class *sess_class(const session *s)
{
    return s->cls;
}

/* Fill v from s; the caller holds s->lock. */
static int view_locked(session *s, sess_view *v, bool full)
{
    memset(v, 0, sizeof *v);
    snprintf(v->id, sizeof v->id, "%s", s->id);
    snprintf(v->preset, sizeof v->preset, "%s", s->preset);
    v->cls = s->cls;
    v->seed = s->seed;
    v->sum = s->snap;
    v->mem = s->snap_mem;
    v->busy = s->busy;
    v->op = s->op;
    /* copies, never shared references: a view lives in other threads, and a refcount one
     * thread changes while another reads it is a data race (jansson tests it unlocked) */
    v->options = json_deep_copy(full || !s->options_brief ? s->options : s->options_brief);
    v->diag = s->snap_diag ? json_deep_copy(s->snap_diag) : json_object();
    v->provenance = s->provenance ? json_deep_copy(s->provenance) : NULL;
    if (!v->options || !v->diag || (s->provenance && !v->provenance)) {
        sess_view_free(v);
        return -1;
    }
    return 0;
}

int sess_view_get(session *s, sess_view *v)
{
    pthread_mutex_lock(&s->lock);
    int rc = view_locked(s, v, false);
    pthread_mutex_unlock(&s->lock);
    return rc;
}

int sess_view_get_full(session *s, sess_view *v)
{
    pthread_mutex_lock(&s->lock);
    int rc = view_locked(s, v, true);
    pthread_mutex_unlock(&s->lock);
    return rc;
}

void sess_view_free(sess_view *v)
{
    json_decref(v->options);
    json_decref(v->diag);
    json_decref(v->provenance);
    v->options = v->diag = v->provenance = NULL;
}

static char *dup_text(const char *text, size_t len)
{
    char *c = malloc(len + 1);
    if (c) memcpy(c, text, len + 1);
    return c;
}

char *sess_render_cached(session *s, sess_render_fn fn, size_t *len)
{
    pthread_mutex_lock(&s->lock);
    if (hist_locked(s)) {
        pthread_mutex_unlock(&s->lock);
        return NULL;
    }
    render_slot *slot = NULL;
    for (int i = 0; i < RENDER_SLOTS && !slot; i++)
        if (s->renders[i].fn == fn || !s->renders[i].fn) slot = &s->renders[i];
    if (!slot) slot = &s->renders[0];
    if (slot->fn == fn && slot->text && slot->ver == s->snap_ver) {
        char *copy = dup_text(slot->text, slot->len);
        *len = slot->len;
        pthread_mutex_unlock(&s->lock);
        return copy;
    }
    /* render from a copy, without the lock: readers and the step's snapshots go on */
    uint64_t ver = s->snap_ver;
    model_summary sum = s->snap;
    model_hist h = {0};
    int rc = MODEL_OK;
    for (size_t i = 0; i < s->snap_hist.n && !rc; i++)
        rc = model_hist_push(&h, s->snap_hist.v[i].sides, s->snap_hist.v[i].count);
    pthread_mutex_unlock(&s->lock);
    char *text = rc ? NULL : fn(&sum, &h, len);
    model_hist_free(&h);
    if (!text) return NULL;
    char *keep = dup_text(text, *len);
    pthread_mutex_lock(&s->lock);
    if (keep && s->snap_ver == ver) { /* still current: cache it */
        free(slot->text);
        *slot = (render_slot){fn, keep, *len, ver};
        keep = NULL;
    }
    pthread_mutex_unlock(&s->lock);
    free(keep);
    return text;
}

sess_status sess_set_series(sess_table *t, session *s, sess_series *ser, size_t bytes,
                            sess_commit_fn commit, void *ctx, model_error *err)
{
    /* 1. check and take the points already reached; with a commit, hold off steps and keep
     *    the bytes reserved while it runs without the locks */
    pthread_mutex_lock(&t->lock);
    pthread_mutex_lock(&s->lock);
    sess_status st = SESS_OK;
    size_t others = t->reserved_bytes - s->series_bytes;
    if (s->busy || s->attaching)
        st = SESS_EBUSY;
    else if (bytes > t->cfg->memory_budget || others > t->cfg->memory_budget - bytes)
        st = SESS_EMEMORY;
    else if (series_catch_up(ser, s->m, err))
        st = SESS_ENOMEM;
    if (st == SESS_OK && commit) {
        s->attaching = true;
        t->reserved_bytes += bytes;
        pthread_mutex_unlock(&s->lock);
        pthread_mutex_unlock(&t->lock);
        /* 2. the store's record, the session's step count fixed meanwhile */
        int rc = commit(ctx, s->id, err->msg, sizeof err->msg);
        pthread_mutex_lock(&t->lock);
        pthread_mutex_lock(&s->lock);
        s->attaching = false;
        t->reserved_bytes -= bytes;
        others = t->reserved_bytes - s->series_bytes;
        if (rc) st = SESS_ECOMMIT;
    }
    /* 3. the new series replaces the old one */
    sess_series *old = NULL;
    if (st == SESS_OK) {
        old = s->series;
        s->series = ser;
        t->reserved_bytes = others + bytes;
        s->series_bytes = bytes;
    }
    pthread_mutex_unlock(&s->lock);
    pthread_mutex_unlock(&t->lock);
    series_free(st == SESS_OK ? old : ser);
    return st;
}

char *sess_series_text(session *s, bool csv, size_t *len, bool *none)
{
    uint64_t serial;
    size_t count, bound;
    *none = !sess_series_info(s, csv, &serial, &count, &bound);
    if (*none) return NULL;
    bool gone = false;
    series_copy *c = sess_series_copy(s, serial, count, &gone);
    size_t plen = 0;
    char *prov = c && !csv ? jm_dumps(s->provenance, &plen) : NULL;
    char *text = c && (csv || prov) ? series_copy_render(c, s->cls, prov, plen, csv, len) : NULL;
    free(prov);
    series_copy_free(c);
    return text;
}

bool sess_series_info(session *s, bool csv, uint64_t *serial, size_t *count, size_t *bound)
{
    pthread_mutex_lock(&s->lock);
    bool has = s->series != NULL;
    if (has) {
        *serial = series_serial(s->series);
        *count = series_count(s->series);
        *bound = series_text_bound(s->series, *count, csv);
    }
    pthread_mutex_unlock(&s->lock);
    return has;
}

series_copy *sess_series_copy(session *s, uint64_t serial, size_t count, bool *gone)
{
    pthread_mutex_lock(&s->lock);
    *gone = !s->series || series_serial(s->series) != serial;
    series_copy *c = *gone ? NULL : series_copy_take(s->series, count);
    pthread_mutex_unlock(&s->lock);
    return c;
}

uint64_t sess_version(session *s)
{
    pthread_mutex_lock(&s->lock);
    uint64_t v = s->snap_ver;
    pthread_mutex_unlock(&s->lock);
    return v;
}

const json_t *sess_provenance(const session *s)
{
    return s->provenance;
}

sess_status sess_with_model(session *s, sess_model_fn fn, void *ctx, int *rc)
{
    pthread_mutex_lock(&s->lock);
    bool busy = s->busy;
    if (!busy) *rc = fn(s->m, ctx);
    pthread_mutex_unlock(&s->lock);
    return busy ? SESS_EBUSY : SESS_OK;
}

void sess_release(sess_table *t, session *s)
{
    pthread_mutex_lock(&s->lock);
    bool last = --s->refs == 0;
    pthread_mutex_unlock(&s->lock);
    if (last) {
        sess_table_unreserve(t, s->owner, s->reserved + s->series_bytes);
        session_destroy(s);
    }
}

sess_status sess_table_remove(sess_table *t, const char *id, const char *user)
{
    session *s = NULL;
    pthread_mutex_lock(&t->lock);
    for (size_t i = 0; i < t->n; i++) {
        if (strcmp(t->v[i]->id, id) == 0 &&
            (!user || (!t->v[i]->pending && strcmp(t->v[i]->owner, user) == 0))) {
            s = t->v[i];
            memmove(&t->v[i], &t->v[i + 1], (t->n - i - 1) * sizeof *t->v);
            t->n--;
            break;
        }
    }
    pthread_mutex_unlock(&t->lock);
    if (!s) return SESS_ENOTFOUND;
    pthread_mutex_lock(&s->lock);
    s->removed = true;
    atomic_store(&s->cancel, true); /* a running step stops within a cancel poll */
    ev_ring *ev = s->events;
    pthread_mutex_unlock(&s->lock);
    /* streams end at once; a running step's last events are dropped by the closed ring */
    ev_ring_close(ev, "deleted");
    sess_release(t, s);
    return SESS_OK;
}

size_t sess_table_list(sess_table *t, const char *user, session ***out)
{
    *out = NULL;
    pthread_mutex_lock(&t->lock);
    session **v = t->n ? malloc(t->n * sizeof *v) : NULL;
    size_t k = 0;
    for (size_t i = 0; v && i < t->n; i++) {
        session *s = t->v[i];
        if (s->pending || (user && strcmp(s->owner, user) != 0)) continue;
        pthread_mutex_lock(&s->lock);
        s->refs++;
        pthread_mutex_unlock(&s->lock);
        v[k++] = s;
    }
    pthread_mutex_unlock(&t->lock);
    if (!k)
        free(v);
    else
        *out = v;
    return k;
}

size_t sess_table_count(sess_table *t, const char *model_name)
{
    size_t k = 0;
    pthread_mutex_lock(&t->lock);
    for (size_t i = 0; i < t->n; i++)
        if (strcmp(t->v[i]->cls->name, model_name) == 0) k++;
    pthread_mutex_unlock(&t->lock);
    return k;
}

size_t sess_table_memory(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    size_t b = t->reserved_bytes;
    pthread_mutex_unlock(&t->lock);
    return b;
}

uint64_t sess_table_running(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    uint64_t r = t->running;
    pthread_mutex_unlock(&t->lock);
    return r;
}

/* ---- operations ---- */

typedef struct op_job {
    sess_table *t;
    session *s;
    model_step_req req;
    sess_done_fn done;
    void *ctx;
    idle_waiter *waiters; /* taken from the session as the step ends */
    sess_view end;        /* the state it ended at (if end_ok) */
    bool end_ok;
} op_job;

/* Have the store commit the ended step (performed ruptures in all) before anything of its
 * end is published. 0 if stored (or no store); else -1 with the operation's error and
 * problem type in op, the model put back at its stored state by the store when it could,
 * and *ser the series to keep (the store's copy of the stored one, or s->series). The
 * step's thread owns the model here and s->lock is not held. */
static int persist_step(sess_table *t, session *s, const model_step_req *req, uint64_t performed,
                        sess_series **ser, sess_op *op)
{
    *ser = s->series; /* fixed while busy; renders read it under the lock */
    if (!t->persist) return 0;
    int rc = t->persist(t->persist_ctx, s->id, &s->m, ser, req, performed,
                        sess_now() - s->op.t_start, op->error, sizeof op->error);
    if (!rc) return 0;
    snprintf(op->problem, sizeof op->problem, "%s",
             rc == SESS_PERSIST_FULL ? "storage-full" : "storage-failed");
    return -1;
}

/* ---- live progress (events.h) ---- */

/* The progress of s's step (the snapshot and the operation's state). Caller holds s->lock. */
static json_t *progress_json(session *s)
{
    json_t *o = json_object();
    if (!o) return NULL;
    json_object_set_new(o, "state", json_string(jm_op_state_name(s->op.state)));
    json_object_set_new(o, "done", json_integer((json_int_t)s->op.done));
    if (s->op.target != UINT64_MAX)
        json_object_set_new(o, "target", json_integer((json_int_t)s->op.target));
    if (s->op.state != OP_RUNNING)
        json_object_set_new(o, "stop", json_string(jm_stop_name(&s->op)));
    json_object_set_new(o, "ruptures", json_integer((json_int_t)s->snap.ruptures));
    json_object_set_new(o, "time", json_real(s->snap.time));
    json_object_set_new(o, "cells", json_real(s->snap.cells));
    json_object_set_new(o, "gel_fraction", json_real(s->snap.gel_fraction));
    return o;
}

/* After a chunk: each point it recorded (in order), then its progress (stolen). Called by
 * the step's thread without s->lock; *points counts the points announced. */
static void announce_chunk(session *s, ev_ring *ev, json_t *progress, size_t *points)
{
    size_t n = s->series ? series_count(s->series) : 0;
    for (; *points < n; ++*points)
        ev_ring_push(ev, "point", series_point_json(s->series, s->cls, *points));
    ev_ring_push(ev, "progress", progress);
}

static int budget_reserve(void *ctx, size_t bytes)
{
    return sess_table_reserve_bytes(ctx, bytes) == SESS_OK ? 0 : -1;
}

static void budget_release(void *ctx, size_t bytes)
{
    sess_table_unreserve_bytes(ctx, bytes);
}

void sess_table_event_budget(sess_table *t, ev_budget *out)
{
    *out = (ev_budget){budget_reserve, budget_release, t};
}

ev_ring *sess_events(sess_table *t, session *s)
{
    ev_budget b;
    sess_table_event_budget(t, &b);
    pthread_mutex_lock(&s->lock);
    if (!s->events && !s->removed) s->events = ev_ring_new((size_t)t->cfg->event_ring, &b);
    ev_ring *ev = s->removed ? NULL : s->events;
    if (ev) ev_ring_retain(ev);
    pthread_mutex_unlock(&s->lock);
    return ev;
}

/* How a step ended, held by its thread until the end is committed and published. */
typedef struct op_end {
    op_state state;
    model_stop stop;
    uint64_t done; /* ruptures performed in all */
    char error[sizeof(((sess_op *)0)->error)];
} op_end;

/* Publish a chunk that did not end the step: its snapshot and points, then its progress
 * event. Called by the step's thread without s->lock. */
static void publish_chunk(session *s, uint64_t performed, size_t *points)
{
    pthread_mutex_lock(&s->lock);
    s->op.done += performed;
    if (s->series) series_publish(s->series);
    refresh_snapshot(s);
    ev_ring *ev = s->events;
    json_t *progress = ev ? progress_json(s) : NULL;
    pthread_mutex_unlock(&s->lock);
    if (ev) announce_chunk(s, ev, progress, points);
}

/* Step s->m in chunks until the request is met, the model stops, or cancel is set; the
 * ending is left in *end, unpublished (readers still see the last chunk before it). */
static void op_chunks(op_job *j, op_end *end, size_t *points)
{
    sess_table *t = j->t;
    session *s = j->s;
    model_summary sum;
    model_get_summary(s->m, &sum);
    /* chunks: at least chunk_ruptures, and at least 1/256 of the time scale, so continuous
     * models advance in bounded time steps; fixed by the request alone (reproducible) */
    uint64_t chunk = t->cfg->chunk_ruptures;
    if (sum.initial_cells / 256 > chunk) chunk = sum.initial_cells / 256;
    uint64_t remaining = j->req.ruptures;
    end->done = 0;
    for (;;) {
        if (atomic_load(&s->cancel)) {
            end->state = OP_CANCELLED;
            return;
        }
        model_step_req q = {.ruptures = remaining < chunk ? remaining : chunk,
                            .until_time = j->req.until_time,
                            .cancel = &s->cancel};
        model_step_result res;
        model_error err = {0};
        double c0 = sess_now();
        int rc = s->series ? series_step(s->series, s->m, &q, &res, &err)
                           : model_step(s->m, &q, &res, &err);
        double c1 = sess_now();
        remaining -= res.performed;
        end->done += res.performed;
        if (t->hook) t->hook(t->hook_ctx, s->cls->name, res.performed, c1 - c0, false);
        if (rc) {
            end->state = OP_FAILED;
            snprintf(end->error, sizeof end->error, "%s", err.msg);
            return;
        }
        if (res.stop != MODEL_STOP_DONE || remaining == 0) {
            end->state = res.stop == MODEL_STOP_CANCELLED ? OP_CANCELLED : OP_DONE;
            end->stop = res.stop;
            return;
        }
        publish_chunk(s, res.performed, points);
    }
}

/* Run the step, commit it, then publish its end: the operation's state, the snapshot, the
 * series' last points and the events all show the end only once the store has it. If the
 * commit fails, they show the state the store holds (the step undone) and the operation
 * fails with the store's problem. */
static void op_run(op_job *j)
{
    sess_table *t = j->t;
    session *s = j->s;
    size_t points = s->series ? series_count(s->series) : 0; /* those announced already */
    op_end end = {0};
    op_chunks(j, &end, &points);
    sess_series *ser;
    sess_op fail = {0};
    int stored = persist_step(t, s, &j->req, end.done, &ser, &fail);
    pthread_mutex_lock(&s->lock);
    sess_series *old = ser != s->series ? s->series : NULL; /* undone with the step */
    s->series = ser;
    s->op.done = end.done;
    s->op.state = end.state;
    s->op.stop = end.stop;
    if (end.state == OP_FAILED) {
        snprintf(s->op.error, sizeof s->op.error, "%s", end.error);
        snprintf(s->op.problem, sizeof s->op.problem, "step-failed");
    }
    if (stored) {
        s->op.state = OP_FAILED;
        memcpy(s->op.error, fail.error, sizeof s->op.error);
        memcpy(s->op.problem, fail.problem, sizeof s->op.problem);
    }
    if (s->series) series_publish(s->series);
    refresh_snapshot(s);
    s->op.t_end = sess_now();
    s->busy = false;
    j->waiters = s->waiters;
    s->waiters = NULL;
    j->end_ok = view_locked(s, &j->end, false) == 0; /* the state the step ended at, for answers */
    double dur = s->op.t_end - s->op.t_start;
    ev_ring *ev = s->events;
    json_t *progress = ev ? progress_json(s) : NULL;
    json_t *fin = ev ? progress_json(s) : NULL;
    pthread_mutex_unlock(&s->lock);
    series_free(old);
    if (ev) announce_chunk(s, ev, progress, &points);
    ev_ring_push(ev, "end", fin);
    if (t->hook) t->hook(t->hook_ctx, s->cls->name, 0, dur, true);
}

/* Tell whoever waits for the step's end (the step's own request, cancels) how it ended. */
static void op_notify(op_job *j)
{
    const sess_view *end = j->end_ok ? &j->end : NULL;
    if (j->done) j->done(j->ctx, end);
    for (idle_waiter *w = j->waiters, *next; w; w = next) {
        next = w->next;
        w->fn(w->ctx, end);
        free(w);
    }
    if (j->end_ok) sess_view_free(&j->end);
}

static void *op_thread(void *arg)
{
    op_job *j = arg;
    sess_table *t = j->t;
    /* steps yield the CPU to the HTTP workers: queries stay fast while long steps run */
    if (t->cfg->step_nice) setpriority(PRIO_PROCESS, (id_t)gettid(), (int)t->cfg->step_nice);
    op_run(j);
    op_notify(j);
    sess_release(t, j->s);
    pthread_mutex_lock(&t->lock);
    t->running--;
    pthread_cond_broadcast(&t->ops_idle);
    pthread_mutex_unlock(&t->lock);
    free(j);
    return NULL;
}

sess_status sess_step(sess_table *t, session *s, const model_step_req *req, sess_done_fn done,
                      void *ctx)
{
    op_job *j = malloc(sizeof *j);
    if (!j) return SESS_ENOMEM;
    *j = (op_job){.t = t, .s = s, .req = *req, .done = done, .ctx = ctx};
    pthread_mutex_lock(&t->lock);
    pthread_mutex_lock(&s->lock);
    /* a busy session is the client's conflict (409) whatever the server's load */
    sess_status st = s->removed                ? SESS_ENOTFOUND
                     : s->busy || s->attaching ? SESS_EBUSY
                     : t->stopping || t->running + t->builds >= t->cfg->max_operations ? SESS_EOPS
                                                                                       : SESS_OK;
    if (st != SESS_OK) {
        pthread_mutex_unlock(&s->lock);
        pthread_mutex_unlock(&t->lock);
        free(j);
        return st;
    }
    s->busy = true;
    atomic_store(&s->cancel, false);
    memset(&s->op, 0, sizeof s->op);
    s->op.state = OP_RUNNING;
    s->op.target = req->ruptures;
    s->op.until_time = req->until_time;
    s->op.t_start = sess_now();
    s->op.time_start = s->snap.time;
    s->refs++; /* the operation's handle */
    t->running++;
    pthread_mutex_unlock(&s->lock);
    pthread_mutex_unlock(&t->lock);
    pthread_t th;
    pthread_attr_t at;
    pthread_attr_init(&at);
    pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED);
    int rc = pthread_create(&th, &at, op_thread, j);
    pthread_attr_destroy(&at);
    if (rc) { /* undo: the session never left its previous state */
        pthread_mutex_lock(&t->lock);
        t->running--;
        pthread_cond_broadcast(&t->ops_idle);
        pthread_mutex_unlock(&t->lock);
        pthread_mutex_lock(&s->lock);
        s->busy = false;
        s->op.state = OP_FAILED;
        snprintf(s->op.error, sizeof s->op.error, "could not start a thread");
        s->refs--;
        pthread_mutex_unlock(&s->lock);
        free(j);
        return SESS_ENOMEM;
    }
    return SESS_OK;
}

void sess_table_wait_idle(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    while (t->running || t->jobs)
        pthread_cond_wait(&t->ops_idle, &t->lock);
    pthread_mutex_unlock(&t->lock);
}

sess_status sess_table_build_begin(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    bool full = t->stopping || t->running + t->builds >= t->cfg->max_operations;
    if (!full) {
        t->builds++;
        t->jobs++;
    }
    pthread_mutex_unlock(&t->lock);
    return full ? SESS_EOPS : SESS_OK;
}

void sess_table_build_end(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    t->builds--;
    t->jobs--;
    pthread_cond_broadcast(&t->ops_idle);
    pthread_mutex_unlock(&t->lock);
}

const atomic_bool *sess_table_stop_flag(sess_table *t)
{
    return &t->stop_builds;
}

void sess_table_job_begin(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    t->jobs++;
    pthread_mutex_unlock(&t->lock);
}

void sess_table_job_end(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    t->jobs--;
    pthread_cond_broadcast(&t->ops_idle);
    pthread_mutex_unlock(&t->lock);
}

bool sess_cancel(session *s)
{
    pthread_mutex_lock(&s->lock);
    bool running = s->busy;
    if (running) atomic_store(&s->cancel, true);
    pthread_mutex_unlock(&s->lock);
    return running;
}

bool sess_when_idle(session *s, sess_done_fn done, void *ctx)
{
    idle_waiter *w = malloc(sizeof *w);
    if (!w) return false;
    pthread_mutex_lock(&s->lock);
    bool busy = s->busy;
    if (busy) {
        *w = (idle_waiter){done, ctx, s->waiters};
        s->waiters = w;
    }
    pthread_mutex_unlock(&s->lock);
    if (!busy) free(w);
    return busy;
}

void sess_table_free(sess_table *t)
{
    if (!t) return;
    sess_table_cancel_all(t); /* nothing new starts once stopping is set */
    sess_table_wait_idle(t);
    pthread_mutex_lock(&t->lock);
    session **v = t->v;
    size_t n = t->n;
    t->v = NULL;
    t->n = 0;
    pthread_mutex_unlock(&t->lock);
    for (size_t i = 0; i < n; i++)
        sess_release(t, v[i]);
    free(v);
    free(t->users);
    pthread_mutex_destroy(&t->lock);
    pthread_cond_destroy(&t->ops_idle);
    free(t);
}

/* Cancel every running operation (shutdown): they stop at their next chunk. */
void sess_table_cancel_all(sess_table *t)
{
    pthread_mutex_lock(&t->lock);
    t->stopping = true;
    atomic_store(&t->stop_builds, true);
    for (size_t i = 0; i < t->n; i++)
        atomic_store(&t->v[i]->cancel, true);
    pthread_mutex_unlock(&t->lock);
}

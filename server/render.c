/* render.c -- heavy answers built once, off the HTTP workers, counted against the memory
 * budget (render.h).
 *
 * Locking: the hub's mutex guards its list and every job's fields but fn and ctx (the render
 * thread's alone). A job is referenced by its render thread (until it has woken its
 * waiters), by each waiting request (r->wjob) and by each queued response (until MHD frees
 * it); the last reference unlists it and returns its reservation. Lock order: hub, then the
 * session table (reservations). */
#define _GNU_SOURCE /* gettid */
#include "render.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

/* A request suspended until its job is built. */
typedef struct waiter {
    http_req *r;
    struct waiter *next;
} waiter;

typedef struct render_job {
    render_hub *hub;
    srv *sv;
    char key[96];
    uint64_t version;
    const char *ctype;
    int refs;
    bool built, failed, listed;
    char *text;
    size_t len, reserved;
    render_error err;
    waiter *waiters;
    struct render_job *next;
    /* the render thread's */
    int (*fn)(void *ctx, char **text, size_t *len, render_error *err);
    void *ctx;
    void (*ctx_free)(void *ctx);
} render_job;

struct render_hub {
    pthread_mutex_t lock;
    render_job *head; /* listed jobs: being built, or built and held by responses */
    size_t building, held_bytes;
};

render_hub *render_hub_new(void)
{
    render_hub *h = calloc(1, sizeof *h);
    if (h) pthread_mutex_init(&h->lock, NULL);
    return h;
}

void render_hub_free(render_hub *h)
{
    if (!h) return;
    pthread_mutex_destroy(&h->lock);
    free(h);
}

void render_hub_counts(render_hub *h, size_t *building, size_t *held_bytes)
{
    pthread_mutex_lock(&h->lock);
    *building = h->building;
    *held_bytes = h->held_bytes;
    pthread_mutex_unlock(&h->lock);
}

static void unlist_locked(render_hub *h, render_job *j)
{
    if (!j->listed) return;
    render_job **p = &h->head;
    while (*p && *p != j)
        p = &(*p)->next;
    if (*p) *p = j->next;
    j->listed = false;
}

static void job_release(render_job *j)
{
    render_hub *h = j->hub;
    pthread_mutex_lock(&h->lock);
    bool last = --j->refs == 0;
    if (last) {
        unlist_locked(h, j);
        if (j->built && !j->failed) h->held_bytes -= j->len;
    }
    pthread_mutex_unlock(&h->lock);
    if (!last) return;
    if (j->reserved) sess_table_unreserve_bytes(j->sv->table, j->reserved);
    free(j->text);
    free(j);
}

static void response_freed(void *arg)
{
    job_release(arg);
}

/* Send j's text to r; the response holds the reference r had. */
static enum MHD_Result send_text(http_req *r, render_job *j)
{
    struct MHD_Response *resp =
        MHD_create_response_from_buffer_with_free_callback_cls(j->len, j->text, response_freed, j);
    if (!resp) {
        job_release(j);
        return MHD_NO;
    }
    MHD_add_response_header(resp, "Content-Type", j->ctype);
    return http_queue(r, 200, resp);
}

/* The answer of a request woken once its job is built. */
static enum MHD_Result answer(http_req *r)
{
    render_job *j = r->wjob;
    r->wjob = NULL;
    if (!j->failed) return send_text(r, j);
    render_error e = j->err;
    job_release(j);
    if (e.status == 503) r->retry_after = 1;
    return http_problem(r, e.status, e.type, "%s", e.msg);
}

/* Return what the text does not need of the reservation made for building it. */
static void shrink_locked(render_job *j)
{
    if (j->len >= j->reserved) return; /* bound exceeded: the reservation stays as it was */
    sess_table_unreserve_bytes(j->sv->table, j->reserved - j->len);
    j->reserved = j->len;
}

static void *render_thread(void *arg)
{
    render_job *j = arg;
    render_hub *h = j->hub;
    srv *sv = j->sv;
    /* as the steps do: the HTTP workers (health, small reads) go first */
    setpriority(PRIO_PROCESS, (id_t)gettid(), (int)sv->cfg.step_nice);
    char *text = NULL;
    size_t len = 0;
    render_error err = {503, "out-of-memory", "out of memory rendering the answer"};
    int rc = j->fn(j->ctx, &text, &len, &err);
    if (j->ctx_free) j->ctx_free(j->ctx);
    j->ctx = NULL;
    pthread_mutex_lock(&h->lock);
    j->built = true;
    if (rc) {
        j->failed = true;
        j->err = err;
        unlist_locked(h, j); /* a failure is not shared with later readers */
        free(text);
    } else {
        j->text = text;
        j->len = len;
        h->held_bytes += len;
        shrink_locked(j);
    }
    h->building--;
    waiter *w = j->waiters;
    j->waiters = NULL;
    pthread_mutex_unlock(&h->lock);
    atomic_fetch_sub(&sv->renders, 1);
    while (w) { /* each waiter holds its own reference */
        waiter *next = w->next;
        http_wake(w->r);
        free(w);
        w = next;
    }
    job_release(j);
    sess_table_job_end(sv->table);
    return NULL;
}

/* Add r to j's waiters (r holding a reference) and suspend it; caller holds the hub lock.
 * -1 on ENOMEM. */
static int add_waiter_locked(render_job *j, http_req *r)
{
    waiter *w = malloc(sizeof *w);
    if (!w) return -1;
    w->r = r;
    w->next = j->waiters;
    j->waiters = w;
    j->refs++;
    r->wjob = j;
    pthread_mutex_init(&r->wlock, NULL);
    r->wlock_init = true;
    return 0;
}

static render_job *find_locked(render_hub *h, const render_req *q)
{
    for (render_job *j = h->head; j; j = j->next)
        if (j->version == q->version && strcmp(j->key, q->key) == 0) return j;
    return NULL;
}

/* Start a new job for q with r as its first waiter; caller holds the hub lock. 0, or -1
 * with the refusal queued in *sent (q's ctx still the caller's). */
static int start_locked(render_hub *h, http_req *r, render_req *q, enum MHD_Result *sent)
{
    srv *sv = r->server;
    if (atomic_fetch_add(&sv->renders, 1) >= sv->cfg.max_renders) {
        atomic_fetch_sub(&sv->renders, 1);
        r->retry_after = 1;
        *sent = http_problem(r, 503, "limit-exceeded",
                             "max-renders = %llu answers are being built; retry",
                             (unsigned long long)sv->cfg.max_renders);
        return -1;
    }
    if (sess_table_reserve_bytes(sv->table, q->bound) != SESS_OK) {
        atomic_fetch_sub(&sv->renders, 1);
        *sent = http_problem(r, 503, "limit-exceeded",
                             "this answer needs about %zu bytes to build; with what is held that "
                             "exceeds memory-budget = %llu",
                             q->bound, (unsigned long long)sv->cfg.memory_budget);
        return -1;
    }
    render_job *j = calloc(1, sizeof *j);
    if (j) {
        *j = (render_job){.hub = h,
                          .sv = sv,
                          .version = q->version,
                          .ctype = q->ctype,
                          .refs = 1,
                          .listed = true,
                          .reserved = q->bound,
                          .fn = q->fn,
                          .ctx = q->ctx,
                          .ctx_free = q->ctx_free};
        snprintf(j->key, sizeof j->key, "%s", q->key);
    }
    pthread_attr_t attr;
    pthread_t tid;
    bool started = false;
    if (j && add_waiter_locked(j, r) == 0) {
        sess_table_job_begin(sv->table); /* shutdown waits for the thread */
        pthread_attr_init(&attr);
        pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
        started = pthread_create(&tid, &attr, render_thread, j) == 0;
        pthread_attr_destroy(&attr);
        if (!started) {
            sess_table_job_end(sv->table);
            free(j->waiters);
            pthread_mutex_destroy(&r->wlock);
            r->wlock_init = false;
            r->wjob = NULL;
        }
    }
    if (!started) {
        free(j);
        sess_table_unreserve_bytes(sv->table, q->bound);
        atomic_fetch_sub(&sv->renders, 1);
        *sent = http_problem(r, 503, "out-of-memory", "could not start building the answer");
        return -1;
    }
    j->next = h->head;
    h->head = j;
    h->building++;
    return 0;
}

enum MHD_Result render_answer(http_req *r, render_req *q)
{
    render_hub *h = r->server->renders_hub;
    pthread_mutex_lock(&h->lock);
    render_job *j = find_locked(h, q);
    enum MHD_Result sent = MHD_NO;
    bool wait = false, ready = false, owned = false;
    if (j && j->built) { /* being sent to others: share it */
        j->refs++;
        ready = true;
    } else if (j) { /* being built: wait for it */
        wait = add_waiter_locked(j, r) == 0;
        if (!wait) sent = http_problem(r, 503, "out-of-memory", "out of memory");
    } else if (start_locked(h, r, q, &sent) == 0) {
        wait = owned = true; /* the job owns ctx now */
    }
    pthread_mutex_unlock(&h->lock);
    if (!owned && q->ctx_free) q->ctx_free(q->ctx);
    if (ready) return send_text(r, j);
    return wait ? http_wait(r, answer) : sent;
}

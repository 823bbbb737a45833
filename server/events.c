/* events.c -- event rings and the streams that follow them (events.h).
 *
 * Locking: the hub mutex guards the list of open streams and their count; each ring's mutex
 * guards its events and the state of every stream following it (cursor, suspended, the
 * event being sent). Lock order: hub, then ring, then MHD's own (suspend/resume). A stream
 * holds a reference on its ring, never on the session, so a session deleted while streams
 * follow it only closes the ring; the stream and its ring go when MHD frees the response. */
#define _GNU_SOURCE /* POLLRDHUP */
#include "events.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "jsonmodel.h"

#define STREAM_BLOCK 4096  /* bytes MHD asks a stream for at a time */
#define HANGUP_POLL_MS 100 /* how often parked streams are checked for a client gone */
#define WAKE_TICK_MS 5     /* how late a parked stream may be resumed after an event */

typedef struct ev_item {
    char *text; /* "id: N\nevent: T\ndata: {...}\n\n" */
    size_t len;
} ev_item;

typedef struct ev_stream ev_stream;

struct ev_ring {
    atomic_int refs;
    pthread_mutex_t lock;
    ev_budget budget; /* what the kept texts are counted against (held bytes of them) */
    size_t held;
    size_t cap;
    ev_item *v;      /* event id i is at v[i % cap] while next - i <= cap */
    uint64_t next;   /* id of the next event (the first is 1) */
    bool closed;     /* the last event is in */
    ev_stream *subs; /* streams following the ring */
};

struct ev_stream {
    ev_hub *hub;
    ev_ring *ring;
    struct MHD_Connection *conn;
    uint64_t cursor; /* id of the last event sent (or skipped over) */
    bool suspended;  /* the connection waits for an event or a heartbeat */
    bool heartbeat;  /* a heartbeat is due */
    bool ended;      /* shutdown: end now */
    bool wake_due;   /* an event came while parked: the heartbeat thread resumes it */
    char *pend;      /* the event being sent (own copy) and how much of it went */
    size_t plen, poff;
    ev_stream *rnext, *rprev; /* in ring->subs */
    ev_stream *hnext, *hprev; /* in hub->all */
    char user[64];            /* whose stream ("" without --tokens) */
    char addr[64];            /* the client's address */
    int fd;                   /* the connection's socket (-1: unknown), watched for hang-ups */
};

struct ev_hub {
    const srv_config *cfg;
    pthread_mutex_t lock;
    pthread_cond_t wake;
    ev_stream *all;
    uint64_t count;
    atomic_bool pending; /* some parked stream has wake_due set */
    bool stopping;
    pthread_t beat;
    bool beat_started;
};

/* ---- rings ---- */

ev_ring *ev_ring_new(size_t cap, const ev_budget *budget)
{
    ev_ring *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    if (budget) r->budget = *budget;
    r->v = calloc(cap ? cap : 1, sizeof *r->v);
    if (!r->v) {
        free(r);
        return NULL;
    }
    r->cap = cap ? cap : 1;
    r->next = 1;
    atomic_init(&r->refs, 1);
    pthread_mutex_init(&r->lock, NULL);
    return r;
}

void ev_ring_retain(ev_ring *r)
{
    atomic_fetch_add(&r->refs, 1);
}

void ev_ring_release(ev_ring *r)
{
    if (!r || atomic_fetch_sub(&r->refs, 1) != 1) return;
    for (size_t i = 0; i < r->cap; i++)
        free(r->v[i].text);
    if (r->held && r->budget.release) r->budget.release(r->budget.ctx, r->held);
    free(r->v);
    pthread_mutex_destroy(&r->lock);
    free(r);
}

/* Resume a suspended stream's connection. Caller holds its ring's lock. */
static void wake_locked(ev_stream *st)
{
    st->wake_due = false;
    if (!st->suspended) return;
    st->suspended = false;
    MHD_resume_connection(st->conn);
}

/* "id: N\nevent: T\ndata: JSON\n\n" (malloc'd) or NULL. */
static char *format_event(uint64_t id, const char *type, json_t *data, size_t *len)
{
    size_t dlen;
    char *d = jm_dumps(data, &dlen); /* compact: one line, as SSE data needs */
    if (!d) return NULL;
    size_t cap = dlen + strlen(type) + 64;
    char *text = malloc(cap);
    if (text) {
        int n = snprintf(text, cap, "id: %llu\nevent: %s\ndata: %s\n\n", (unsigned long long)id,
                         type, d);
        *len = n > 0 ? (size_t)n : 0;
    }
    free(d);
    return text;
}

/* Mark r's parked streams for the heartbeat thread to resume: at most one resume per stream
 * per WAKE_TICK_MS however many events come (a resume is a system call and a poll cycle of
 * MHD's; one per event cost a reader at every rupture most of the step's time). */
static void wake_soon_locked(ev_ring *r)
{
    for (ev_stream *st = r->subs; st; st = st->rnext)
        if (st->suspended && !st->wake_due) {
            st->wake_due = true;
            atomic_store(&st->hub->pending, true);
        }
}

static void push_locked(ev_ring *r, const char *type, json_t *data)
{
    size_t len = 0;
    char *text = format_event(r->next, type, data, &len);
    /* the kept texts count against the budget: an event that does not fit is a hole */
    if (text && r->budget.reserve && r->budget.reserve(r->budget.ctx, len)) {
        free(text);
        text = NULL;
    }
    ev_item *it = &r->v[r->next % r->cap];
    if (it->text && r->budget.release) r->budget.release(r->budget.ctx, it->len);
    if (it->text) r->held -= it->len;
    free(it->text);
    it->text = text; /* NULL: a hole, read as an overrun */
    it->len = text ? len : 0;
    r->held += it->len;
    r->next++;
    wake_soon_locked(r);
}

void ev_ring_push(ev_ring *r, const char *type, json_t *data)
{
    if (!r) {
        json_decref(data);
        return;
    }
    pthread_mutex_lock(&r->lock);
    if (!r->closed && data) push_locked(r, type, data);
    pthread_mutex_unlock(&r->lock);
    json_decref(data);
}

void ev_ring_close(ev_ring *r, const char *why)
{
    if (!r) return;
    json_t *o = json_pack("{s:s}", "reason", why);
    pthread_mutex_lock(&r->lock);
    if (!r->closed) {
        if (o) push_locked(r, "closed", o);
        r->closed = true;
        for (ev_stream *st = r->subs; st; st = st->rnext)
            wake_locked(st);
    }
    pthread_mutex_unlock(&r->lock);
    json_decref(o);
}

/* ---- streams ---- */

/* Load the next thing st must send into st->pend: a missed-events reset, the next event, or
 * a due heartbeat. Caller holds the ring lock. Returns false if there is nothing. */
static bool next_chunk(ev_stream *st)
{
    ev_ring *r = st->ring;
    uint64_t oldest = r->next > r->cap ? r->next - r->cap : 1;
    free(st->pend);
    st->pend = NULL;
    st->plen = st->poff = 0;
    if (st->cursor + 1 < r->next) {
        ev_item *it = &r->v[(st->cursor + 1) % r->cap];
        if (st->cursor + 1 < oldest || !it->text) { /* fell behind the ring */
            uint64_t skip_to = st->cursor + 1 < oldest ? oldest - 1 : st->cursor + 1;
            char buf[160];
            int n = snprintf(buf, sizeof buf,
                             "id: %llu\nevent: reset\ndata: {\"missed_after\":%llu}\n\n",
                             (unsigned long long)skip_to, (unsigned long long)st->cursor);
            st->pend = malloc((size_t)n + 1);
            if (!st->pend) return false;
            memcpy(st->pend, buf, (size_t)n + 1);
            st->plen = (size_t)n;
            st->cursor = skip_to;
            return true;
        }
        st->pend = malloc(it->len);
        if (!st->pend) return false;
        memcpy(st->pend, it->text, it->len);
        st->plen = it->len;
        st->cursor++;
        return true;
    }
    if (st->heartbeat) {
        st->heartbeat = false;
        static const char hb[] = ": heartbeat\n\n";
        st->pend = malloc(sizeof hb);
        if (!st->pend) return false;
        memcpy(st->pend, hb, sizeof hb);
        st->plen = sizeof hb - 1;
        return true;
    }
    return false;
}

static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    ev_stream *st = cls;
    ev_ring *r = st->ring;
    size_t n = 0;
    pthread_mutex_lock(&r->lock);
    while (n < max && !st->ended) {
        if (st->poff == st->plen && !next_chunk(st)) break;
        size_t k = st->plen - st->poff < max - n ? st->plen - st->poff : max - n;
        memcpy(buf + n, st->pend + st->poff, k);
        st->poff += k;
        n += k;
    }
    bool caught_up = st->poff == st->plen && st->cursor + 1 >= r->next;
    ssize_t rc = (ssize_t)n;
    if (n == 0) {
        if (st->ended || (r->closed && caught_up)) {
            rc = MHD_CONTENT_READER_END_OF_STREAM;
        } else { /* nothing to send: park the connection until an event or a heartbeat */
            st->suspended = true;
            MHD_suspend_connection(st->conn);
        }
    }
    pthread_mutex_unlock(&r->lock);
    return rc;
}

static void stream_free(void *cls)
{
    ev_stream *st = cls;
    ev_hub *h = st->hub;
    pthread_mutex_lock(&h->lock);
    if (st->hprev)
        st->hprev->hnext = st->hnext;
    else
        h->all = st->hnext;
    if (st->hnext) st->hnext->hprev = st->hprev;
    h->count--;
    pthread_mutex_unlock(&h->lock);
    ev_ring *r = st->ring;
    pthread_mutex_lock(&r->lock);
    if (st->rprev)
        st->rprev->rnext = st->rnext;
    else
        r->subs = st->rnext;
    if (st->rnext) st->rnext->rprev = st->rprev;
    pthread_mutex_unlock(&r->lock);
    ev_ring_release(r);
    free(st->pend);
    free(st);
}

/* The cursor a stream starts at: after Last-Event-ID if it parses and is not ahead of the
 * ring, else before the oldest kept (from_start) or after the newest event. Caller holds the
 * ring lock. */
static uint64_t start_cursor(const ev_ring *r, const char *last_id, bool from_start)
{
    if (last_id && *last_id >= '0' && *last_id <= '9') {
        char *end;
        errno = 0;
        unsigned long long v = strtoull(last_id, &end, 10);
        if (!errno && *end == '\0' && v < r->next) return v;
    }
    if (from_start) return r->next > r->cap ? r->next - r->cap - 1 : 0;
    return r->next - 1;
}

/* The client address of conn as text ("" if unknown). */
static void client_address(struct MHD_Connection *conn, char *out, size_t cap)
{
    out[0] = '\0';
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    const struct sockaddr *sa = ci ? ci->client_addr : NULL;
    if (sa && sa->sa_family == AF_INET)
        inet_ntop(AF_INET, &((const struct sockaddr_in *)sa)->sin_addr, out, (socklen_t)cap);
    else if (sa && sa->sa_family == AF_INET6)
        inet_ntop(AF_INET6, &((const struct sockaddr_in6 *)sa)->sin6_addr, out, (socklen_t)cap);
}

uint64_t ev_address_limit(const srv_config *c)
{
    uint64_t room = c->max_connections_per_address > 1 ? c->max_connections_per_address - 1 : 1;
    return c->max_event_streams_address < room ? c->max_event_streams_address : room;
}

/* Which limit a new stream of user from addr would exceed (EV_OK: none). Caller holds the
 * hub lock. */
static ev_status over_limit_locked(const ev_hub *h, const char *user, const char *addr)
{
    if (h->stopping || h->count >= h->cfg->max_event_streams) return EV_FULL;
    uint64_t mine = 0, here = 0;
    for (const ev_stream *st = h->all; st; st = st->hnext) {
        mine += strcmp(st->user, user) == 0;
        here += strcmp(st->addr, addr) == 0;
    }
    if (user[0] && mine >= h->cfg->max_event_streams_user) return EV_FULL_USER;
    if (addr[0] && here >= ev_address_limit(h->cfg)) return EV_FULL_ADDRESS;
    return EV_OK;
}

ev_status ev_stream_open(ev_hub *h, ev_ring *r, struct MHD_Connection *conn, const char *user,
                         const char *last_id, bool from_start, struct MHD_Response **out)
{
    *out = NULL;
    ev_stream *st = calloc(1, sizeof *st);
    if (!st) return EV_NOMEM;
    snprintf(st->user, sizeof st->user, "%s", user);
    client_address(conn, st->addr, sizeof st->addr);
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
    st->fd = ci ? ci->connect_fd : -1;
    pthread_mutex_lock(&h->lock);
    ev_status full = over_limit_locked(h, st->user, st->addr);
    if (full) {
        pthread_mutex_unlock(&h->lock);
        free(st);
        return full;
    }
    struct MHD_Response *resp = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, STREAM_BLOCK,
                                                                  stream_read, st, stream_free);
    if (!resp) {
        pthread_mutex_unlock(&h->lock);
        free(st);
        return EV_NOMEM;
    }
    ev_ring_retain(r);
    st->hub = h;
    st->ring = r;
    st->conn = conn;
    st->hnext = h->all;
    if (h->all) h->all->hprev = st;
    h->all = st;
    h->count++;
    pthread_mutex_lock(&r->lock);
    st->cursor = start_cursor(r, last_id, from_start);
    st->rnext = r->subs;
    if (r->subs) r->subs->rprev = st;
    r->subs = st;
    pthread_mutex_unlock(&r->lock);
    pthread_mutex_unlock(&h->lock);
    *out = resp;
    return EV_OK;
}

/* ---- the hub ---- */

/* End the parked streams whose client has gone (a parked connection is not polled by MHD,
 * which would see the hang-up only at the next heartbeat): resumed with ended set, each ends
 * its answer and MHD frees it, and its slot. Caller holds the hub lock. */
static void end_hung_up_locked(ev_hub *h)
{
    for (ev_stream *st = h->all; st; st = st->hnext) {
        if (st->fd < 0) continue;
        pthread_mutex_lock(&st->ring->lock);
        if (st->suspended) {
            struct pollfd p = {.fd = st->fd, .events = POLLRDHUP};
            if (poll(&p, 1, 0) == 1 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR))) {
                st->ended = true;
                wake_locked(st);
            }
        }
        pthread_mutex_unlock(&st->ring->lock);
    }
}

/* Resume the parked streams an event came for. Caller holds the hub lock. */
static void resume_due_locked(ev_hub *h)
{
    for (ev_stream *st = h->all; st; st = st->hnext) {
        pthread_mutex_lock(&st->ring->lock);
        if (st->wake_due) wake_locked(st);
        pthread_mutex_unlock(&st->ring->lock);
    }
}

/* Every WAKE_TICK_MS while streams are open, resume those an event came for; every
 * HANGUP_POLL_MS, end the streams whose clients have gone; every heartbeat interval,
 * wake each idle stream to send a comment (proxies keep it). */
static void *beat_thread(void *arg)
{
    ev_hub *h = arg;
    pthread_mutex_lock(&h->lock);
    uint64_t ms = h->cfg->event_heartbeat_ms, since = 0, since_hangup = 0;
    while (!h->stopping) {
        uint64_t tick = h->count ? WAKE_TICK_MS : ms < HANGUP_POLL_MS ? ms : HANGUP_POLL_MS;
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_sec += (time_t)(tick / 1000);
        ts.tv_nsec += (long)(tick % 1000) * 1000000L;
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000L;
        }
        int rc = 0;
        while (!h->stopping && rc != ETIMEDOUT)
            rc = pthread_cond_timedwait(&h->wake, &h->lock, &ts);
        if (h->stopping) break;
        if (atomic_exchange(&h->pending, false)) resume_due_locked(h);
        since_hangup += tick;
        if (since_hangup >= HANGUP_POLL_MS) {
            since_hangup = 0;
            end_hung_up_locked(h);
        }
        since += tick;
        if (since < ms) continue;
        since = 0;
        for (ev_stream *st = h->all; st; st = st->hnext) {
            pthread_mutex_lock(&st->ring->lock);
            st->heartbeat = true;
            wake_locked(st);
            pthread_mutex_unlock(&st->ring->lock);
        }
    }
    pthread_mutex_unlock(&h->lock);
    return NULL;
}

ev_hub *ev_hub_new(const srv_config *cfg)
{
    ev_hub *h = calloc(1, sizeof *h);
    if (!h) return NULL;
    h->cfg = cfg;
    pthread_mutex_init(&h->lock, NULL);
    pthread_cond_init(&h->wake, NULL);
    if (pthread_create(&h->beat, NULL, beat_thread, h)) {
        pthread_cond_destroy(&h->wake);
        pthread_mutex_destroy(&h->lock);
        free(h);
        return NULL;
    }
    h->beat_started = true;
    return h;
}

void ev_hub_shutdown(ev_hub *h)
{
    if (!h) return;
    pthread_mutex_lock(&h->lock);
    h->stopping = true;
    pthread_cond_broadcast(&h->wake);
    for (ev_stream *st = h->all; st; st = st->hnext) {
        pthread_mutex_lock(&st->ring->lock);
        st->ended = true;
        wake_locked(st);
        pthread_mutex_unlock(&st->ring->lock);
    }
    pthread_mutex_unlock(&h->lock);
}

void ev_hub_free(ev_hub *h)
{
    if (!h) return;
    ev_hub_shutdown(h);
    if (h->beat_started) pthread_join(h->beat, NULL);
    pthread_cond_destroy(&h->wake);
    pthread_mutex_destroy(&h->lock);
    free(h);
}

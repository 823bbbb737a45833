/* headwatch.c -- the deadline on a connection's request heads (--header-deadline).
 *
 * libmicrohttpd 0.9 calls no foamd code until a request's headers are complete, and its idle
 * timeout restarts with every byte, so a client that trickles one header line every few
 * seconds holds a connection (and, hundreds of them, every slot) for as long as it likes.
 * MHD does tell when a connection is accepted and when it is closed (NOTIFY_CONNECTION): each
 * accepted connection gets an entry here, the access handler's first call marks its head
 * complete, and a sweeper thread, woken every 250 ms, shuts down (shutdown(2), SHUT_RDWR) the
 * socket of every connection whose head is still incomplete past the deadline. MHD then reads
 * end-of-file and closes the connection itself; no reply is sent.
 *
 * Locking and lifetime: one mutex guards the list and every entry's fields. An entry is
 * linked in at NOTIFY_STARTED and unlinked, under the lock, when the head is complete or at
 * NOTIFY_CLOSED, which frees it. MHD calls NOTIFY_CLOSED before it closes the socket, so
 * the sweeper, holding the lock, only ever shuts down an fd that still belongs to the
 * entry's connection (never one closed and reused). Every request of a connection is
 * watched: when one has been answered (the completion callback), hw_head_again links the
 * entry in again from that moment, so a keep-alive connection's next head is due within the
 * deadline too (libmicrohttpd does not say when its first byte arrives: the idle wait before
 * it counts). */
#include "headwatch.h"

#include <errno.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <time.h>

typedef struct hw_entry {
    struct hw_entry *prev, *next;
    int fd;    /* the connection's socket, open until NOTIFY_CLOSED frees the entry */
    double t0; /* accepted, CLOCK_MONOTONIC seconds */
    bool done; /* the head was complete (the access handler was called) */
    bool shut; /* shut down by the sweeper: waiting for MHD to close it */
    /* in the list (prev, next) until the head is complete or the connection closes */
} hw_entry;

struct headwatch {
    pthread_mutex_t lock; /* guards everything below and every entry */
    pthread_cond_t wake;  /* signalled by hw_stop */
    pthread_t thread;
    hw_entry *head;  /* connections whose head is incomplete or which were shut */
    double deadline; /* seconds */
    bool stopping;
};

static double mono_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void unlink_entry(headwatch *w, hw_entry *e)
{
    if (e->prev)
        e->prev->next = e->next;
    else if (w->head == e)
        w->head = e->next;
    if (e->next) e->next->prev = e->prev;
    e->prev = e->next = NULL;
}

/* shut down every connection past the deadline whose head is not complete */
static void sweep(headwatch *w)
{
    double now = mono_now();
    for (hw_entry *e = w->head; e; e = e->next) {
        if (e->done || e->shut || now - e->t0 <= w->deadline) continue;
        if (shutdown(e->fd, SHUT_RDWR) == 0 || errno == ENOTCONN) e->shut = true;
    }
}

static void *sweeper(void *arg)
{
    headwatch *w = arg;
    pthread_mutex_lock(&w->lock);
    while (!w->stopping) {
        struct timespec until;
        clock_gettime(CLOCK_MONOTONIC, &until);
        until.tv_nsec += 250000000L;
        if (until.tv_nsec >= 1000000000L) {
            until.tv_sec++;
            until.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&w->wake, &w->lock, &until);
        if (!w->stopping) sweep(w);
    }
    pthread_mutex_unlock(&w->lock);
    return NULL;
}

headwatch *hw_start(double deadline)
{
    headwatch *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_mutex_init(&w->lock, NULL);
    pthread_cond_init(&w->wake, &ca);
    pthread_condattr_destroy(&ca);
    w->deadline = deadline;
    if (pthread_create(&w->thread, NULL, sweeper, w) != 0) {
        pthread_cond_destroy(&w->wake);
        pthread_mutex_destroy(&w->lock);
        free(w);
        return NULL;
    }
    return w;
}

void hw_stop(headwatch *w)
{
    if (!w) return;
    pthread_mutex_lock(&w->lock);
    w->stopping = true;
    pthread_cond_signal(&w->wake);
    pthread_mutex_unlock(&w->lock);
    pthread_join(w->thread, NULL);
    while (w->head) {
        hw_entry *e = w->head;
        unlink_entry(w, e);
        free(e);
    }
    pthread_cond_destroy(&w->wake);
    pthread_mutex_destroy(&w->lock);
    free(w);
}

void *hw_opened(headwatch *w, int fd)
{
    hw_entry *e = calloc(1, sizeof *e);
    if (!e) return NULL; /* unwatched: only --connection-timeout holds it */
    e->fd = fd;
    e->t0 = mono_now();
    pthread_mutex_lock(&w->lock);
    e->next = w->head;
    if (w->head) w->head->prev = e;
    w->head = e;
    pthread_mutex_unlock(&w->lock);
    return e;
}

void hw_head_done(headwatch *w, void *token)
{
    hw_entry *e = token;
    if (!e) return;
    pthread_mutex_lock(&w->lock);
    e->done = true;
    unlink_entry(w, e); /* the sweeper never needs it again; hw_closed frees it */
    pthread_mutex_unlock(&w->lock);
}

void hw_head_again(headwatch *w, void *token)
{
    hw_entry *e = token;
    if (!e) return;
    pthread_mutex_lock(&w->lock);
    if (e->done && !e->shut) {
        e->done = false;
        e->t0 = mono_now();
        e->next = w->head;
        if (w->head) w->head->prev = e;
        w->head = e;
    }
    pthread_mutex_unlock(&w->lock);
}

void hw_closed(headwatch *w, void *token)
{
    hw_entry *e = token;
    if (!e) return;
    pthread_mutex_lock(&w->lock);
    unlink_entry(w, e); /* a no-op once hw_head_done took it out */
    pthread_mutex_unlock(&w->lock);
    free(e);
}

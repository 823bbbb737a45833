/* events.h -- live progress as Server-Sent Events: a bounded ring of recent events per
 * session, and the streams (GET .../events) that follow one.
 *
 * A step's thread only appends to its session's ring and marks the streams suspended on it,
 * which the heartbeat thread resumes within a few milliseconds (one resume for many events);
 * it never waits for a reader. Each stream is an MHD callback response that pulls from the
 * ring at its own pace, one event at a time (its only buffer), and suspends its connection
 * when it has caught up. A reader that falls more than the ring behind (or reconnects with an
 * older Last-Event-ID) gets a "reset" event: what it missed is gone, refetch the state and
 * the series. Every event carries an id (1, 2, ... per ring). */
#ifndef FOAMD_EVENTS_H
#define FOAMD_EVENTS_H

#include <jansson.h>
#include <microhttpd.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "config.h"

typedef struct ev_ring ev_ring;
typedef struct ev_hub ev_hub;

/* What a ring's kept event texts are counted against: reserve(ctx, bytes) returns 0, or
 * nonzero when they do not fit (the event is then dropped, read as an overrun: a "reset");
 * release(ctx, bytes) gives bytes back (also when the ring goes). */
typedef struct ev_budget {
    int (*reserve)(void *ctx, size_t bytes);
    void (*release)(void *ctx, size_t bytes);
    void *ctx;
} ev_budget;

/* A ring keeping the last cap events, counted against budget (NULL: nothing), with one
 * reference held by the caller. NULL on ENOMEM. */
ev_ring *ev_ring_new(size_t cap, const ev_budget *budget);
void ev_ring_retain(ev_ring *r);
void ev_ring_release(ev_ring *r); /* NULL is a no-op */
/* Append an event of type with data (stolen; an object) and wake its streams. An event that
 * cannot be formatted (ENOMEM) is dropped as if the ring had overrun. No-op once closed. */
void ev_ring_push(ev_ring *r, const char *type, json_t *data);
/* Append a last "closed" event saying why (the session was deleted); streams end once they
 * have sent it, and no event is added after. */
void ev_ring_close(ev_ring *r, const char *why);

/* Every open stream: their count (at most cfg->max_event_streams) and a heartbeat thread
 * writing a comment on idle streams every cfg->event_heartbeat_ms. NULL on failure. */
ev_hub *ev_hub_new(const srv_config *cfg);
/* End every open stream now (shutdown): each ends its answer at once. */
void ev_hub_shutdown(ev_hub *h);
/* After the HTTP daemon stopped (every stream freed). NULL is a no-op. */
void ev_hub_free(ev_hub *h);

typedef enum { EV_OK = 0, EV_FULL, EV_FULL_USER, EV_FULL_ADDRESS, EV_NOMEM } ev_status;
/* A response streaming r's events after last_id to conn (user's: "" without --tokens), which
 * it suspends and resumes. Without a usable last_id: from the oldest event kept if
 * from_start (a finished run's whole story), else only new events. EV_FULL at
 * max_event_streams, EV_FULL_USER at max_event_streams_user (named users only),
 * EV_FULL_ADDRESS at ev_address_limit streams from the client's address. A stream whose
 * client goes is ended within HANGUP_POLL_MS (events.c), its slot free. */
ev_status ev_stream_open(ev_hub *h, ev_ring *r, struct MHD_Connection *conn, const char *user,
                         const char *last_id, bool from_start, struct MHD_Response **out);
/* Streams one client address may have open: max_event_streams_address, and always fewer
 * than max_connections_per_address so that its ordinary requests have room. */
uint64_t ev_address_limit(const srv_config *c);

#endif

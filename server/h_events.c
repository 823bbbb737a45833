/* h_events.c -- GET /v1/sessions/{id}/events: the session's live progress as Server-Sent
 * Events (events.h): a "progress" event after every chunk of a running step, a "point"
 * event for each recorded series point as it is taken, an "end" event when a step ends, and
 * "closed" when the session is deleted. Last-Event-ID resumes after the event it names. */
#include "events.h"
#include "http.h"

enum MHD_Result h_session_events(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    struct ev_ring *ring = sess_events(r->server->table, s);
    sess_release(r->server->table, s);
    if (!ring) return http_problem(r, 404, "unknown-session", "no session '%s'", r->args[0]);
    const char *last = MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, "Last-Event-ID");
    struct MHD_Response *resp;
    ev_status st = ev_stream_open(r->server->events, ring, r->conn, last, &resp);
    ev_ring_release(ring);
    if (st == EV_FULL) {
        r->retry_after = 5;
        return http_problem(r, 503, "limit-exceeded",
                            "max-event-streams = %llu event streams are open already",
                            (unsigned long long)r->server->cfg.max_event_streams);
    }
    if (st) return http_problem(r, 503, "out-of-memory", "no memory for an event stream");
    MHD_add_response_header(resp, "Content-Type", "text/event-stream");
    MHD_add_response_header(resp, "Cache-Control", "no-cache");
    return http_queue(r, 200, resp);
}

/* h_events.c -- the live progress routes, as Server-Sent Events (events.h).
 *
 * GET /v1/sessions/{id}/events: "progress" after every chunk of a running step, "point" for
 * each recorded series point as it is taken, "end" when a step ends, "closed" when the
 * session is deleted. GET /v1/ensembles/{id}/events: "progress" (the ensemble's state) after
 * each replica, "end" with the final state, then "closed" and the stream ends; a stream
 * opened without Last-Event-ID starts from the oldest event kept. Last-Event-ID resumes
 * after the event it names. */
#include "ensemble_run.h"
#include "events.h"
#include "http.h"

/* Answer with a stream of ring (its reference is taken over), or a 503 at the limit. */
static enum MHD_Result stream_answer(http_req *r, struct ev_ring *ring, bool from_start)
{
    const char *last = MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, "Last-Event-ID");
    struct MHD_Response *resp;
    const srv_config *c = &r->server->cfg;
    ev_status st =
        ev_stream_open(r->server->events, ring, r->conn, r->user, last, from_start, &resp);
    ev_ring_release(ring);
    if (st == EV_FULL || st == EV_FULL_ADDRESS) {
        r->retry_after = 5;
        if (st == EV_FULL_ADDRESS)
            return http_problem(r, 503, "limit-exceeded",
                                "%llu event streams are open from your address already "
                                "(max-event-streams-per-address, below "
                                "max-connections-per-address = %llu)",
                                (unsigned long long)ev_address_limit(c),
                                (unsigned long long)c->max_connections_per_address);
        return http_problem(r, 503, "limit-exceeded",
                            "max-event-streams = %llu event streams are open already",
                            (unsigned long long)c->max_event_streams);
    }
    if (st == EV_FULL_USER) {
        r->retry_after = 5;
        return http_problem(r, 429, "limit-exceeded",
                            "you have max-event-streams-per-user = %llu event streams open",
                            (unsigned long long)c->max_event_streams_user);
    }
    if (st) return http_problem(r, 503, "out-of-memory", "no memory for an event stream");
    MHD_add_response_header(resp, "Content-Type", "text/event-stream");
    MHD_add_response_header(resp, "Cache-Control", "no-cache");
    MHD_add_response_header(resp, "X-Accel-Buffering", "no"); /* nginx: pass events at once */
    return http_queue(r, 200, resp);
}

enum MHD_Result h_session_events(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    struct ev_ring *ring = sess_events(r->server->table, s);
    sess_release(r->server->table, s);
    if (!ring) return http_problem(r, 404, "unknown-session", "no session '%s'", r->args[0]);
    return stream_answer(r, ring, false);
}

enum MHD_Result h_ensemble_events(http_req *r)
{
    ens_entry *e = ens_table_get(r->server->ensembles, r->args[0], r->user);
    if (!e) return http_problem(r, 404, "unknown-ensemble", "no ensemble '%s'", r->args[0]);
    struct ev_ring *ring = ens_entry_events(e);
    ens_entry_release(r->server->ensembles, e);
    if (!ring) return http_problem(r, 503, "out-of-memory", "the ensemble has no event ring");
    return stream_answer(r, ring, true); /* a run is short: its whole story */
}

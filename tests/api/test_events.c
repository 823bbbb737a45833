/* test_events.c -- live progress (GET /v1/sessions/{id}/events) against a real foamd: progress
 * while a step runs, then its end; recorded points in order with the values of GET .../series;
 * a resume with Last-Event-ID gets exactly the missed events; a reader further behind than
 * the ring gets a reset; a reader that reads nothing never holds a step up; another user's stream
 * is 404; the stream limit is 503; deleting the session ends its stream; the daemon exits with
 * streams open.
 *
 * The streams are read with a raw socket client (HTTP/1.0, so the body ends with the
 * connection, no chunking): the test helper's http_call waits for a whole answer. */
#define _GNU_SOURCE /* memmem */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

#define WAIT_MS 30000 /* bound on any wait for an event (a failure, not a timing check) */

typedef struct sse {
    int fd;
    long status;
    char headers[2048];
    char buf[65536]; /* bytes read and not yet parsed */
    size_t n;
} sse;

typedef struct sse_event {
    unsigned long long id;
    char type[32];
    char data[4096];
    json_t *json; /* parsed data */
} sse_event;

/* Open path's stream on port; token and last_id may be NULL. Returns 0 with the status and
 * headers read, -1 on a transport error. */
static int sse_open_rcvbuf(sse *s, int port, const char *path, const char *token,
                           const char *last_id, int rcvbuf)
{
    memset(s, 0, sizeof *s);
    s->fd = socket(AF_INET, SOCK_STREAM, 0);
    /* a small receive buffer (before connect: it bounds the window) for a reader that stalls */
    if (s->fd >= 0 && rcvbuf > 0) setsockopt(s->fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (s->fd < 0 || connect(s->fd, (struct sockaddr *)&a, sizeof a)) return -1;
    char req[512];
    int n =
        snprintf(req, sizeof req, "GET %s HTTP/1.0\r\nHost: 127.0.0.1\r\n%s%s%s%s%s%s\r\n", path,
                 token ? "Authorization: Bearer " : "", token ? token : "", token ? "\r\n" : "",
                 last_id ? "Last-Event-ID: " : "", last_id ? last_id : "", last_id ? "\r\n" : "");
    if (write(s->fd, req, (size_t)n) != n) return -1;
    for (;;) { /* the head */
        char *end = memmem(s->buf, s->n, "\r\n\r\n", 4);
        if (end) {
            size_t hl = (size_t)(end - s->buf);
            snprintf(s->headers, sizeof s->headers, "%.*s", (int)hl, s->buf);
            sscanf(s->buf, "HTTP/%*s %ld", &s->status);
            memmove(s->buf, end + 4, s->n - hl - 4);
            s->n -= hl + 4;
            return 0;
        }
        struct pollfd p = {s->fd, POLLIN, 0};
        if (poll(&p, 1, WAIT_MS) != 1) return -1;
        ssize_t k = read(s->fd, s->buf + s->n, sizeof s->buf - 1 - s->n);
        if (k <= 0) return -1;
        s->n += (size_t)k;
    }
}

static int sse_open(sse *s, int port, const char *path, const char *token, const char *last_id)
{
    return sse_open_rcvbuf(s, port, path, token, last_id, 0);
}

static void sse_close(sse *s)
{
    if (s->fd >= 0) close(s->fd);
    s->fd = -1;
}

/* The next event (comments skipped). 0, 1 at the end of the stream, -1 on a timeout. */
static int sse_next(sse *s, sse_event *e)
{
    memset(e, 0, sizeof *e);
    for (;;) {
        char *end = memmem(s->buf, s->n, "\n\n", 2);
        if (end) {
            size_t len = (size_t)(end - s->buf) + 2;
            char block[8192];
            snprintf(block, sizeof block, "%.*s", (int)(len - 1), s->buf);
            memmove(s->buf, s->buf + len, s->n - len);
            s->n -= len;
            bool any = false;
            for (char *save = NULL, *l = strtok_r(block, "\n", &save); l;
                 l = strtok_r(NULL, "\n", &save)) {
                if (strncmp(l, "id: ", 4) == 0) e->id = strtoull(l + 4, NULL, 10), any = true;
                if (strncmp(l, "event: ", 7) == 0)
                    snprintf(e->type, sizeof e->type, "%s", l + 7), any = true;
                if (strncmp(l, "data: ", 6) == 0)
                    snprintf(e->data, sizeof e->data, "%s", l + 6), any = true;
            }
            if (!any) continue; /* a heartbeat comment */
            e->json = json_loads(e->data, 0, NULL);
            return 0;
        }
        struct pollfd p = {s->fd, POLLIN, 0};
        if (poll(&p, 1, WAIT_MS) != 1) return -1;
        ssize_t k = read(s->fd, s->buf + s->n, sizeof s->buf - 1 - s->n);
        if (k <= 0) return 1;
        s->n += (size_t)k;
    }
}

/* Read events up to and including the first of type stop; keeps them in v (at most cap).
 * Returns how many, or -1 if the stream ended or stalled first. */
static int sse_until(sse *s, const char *stop, sse_event *v, int cap)
{
    for (int n = 0; n < cap; n++) {
        if (sse_next(s, &v[n])) return -1;
        if (strcmp(v[n].type, stop) == 0) return n + 1;
    }
    return -1;
}

static void free_events(sse_event *v, int n)
{
    for (int i = 0; i < n; i++)
        json_decref(v[i].json);
}

static int open_events(sse *s, const char *id, const char *token, const char *last_id)
{
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/events", id);
    return sse_open(s, D.port, p, token, last_id);
}

#define MAXEV 512

/* Progress while the step runs, then its end; ids count up by one; CORS headers present. */
static void test_progress_then_end(void)
{
    char id[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":3}", id);
    sse s;
    CHECK(open_events(&s, id, NULL, NULL) == 0);
    CHECKF(s.status == 200, "%ld", s.status);
    CHECK(strstr(s.headers, "text/event-stream") != NULL);
    CHECK(strstr(s.headers, "Access-Control-Allow-Origin: https://example.org") != NULL);
    step(id, "{\"until_time\":0.5}");
    static sse_event v[MAXEV];
    int n = sse_until(&s, "end", v, MAXEV);
    CHECKF(n >= 3, "%d events", n);
    int progress = 0, running = 0, gaps = 0;
    for (int i = 0; i < n; i++) {
        progress += strcmp(v[i].type, "progress") == 0;
        running += v[i].json && strcmp(jstr(v[i].json, "state"), "running") == 0;
        gaps += i > 0 && v[i].id != v[i - 1].id + 1;
    }
    CHECKF(progress >= 2, "%d progress events", progress); /* 50000 ruptures, 1000 a chunk */
    CHECK(running >= 1);
    CHECK(gaps == 0);
    if (n > 0) {
        json_t *end = v[n - 1].json;
        CHECK(strcmp(jstr(end, "state"), "done") == 0);
        CHECK(json_integer_value(json_object_get(end, "ruptures")) == 50000);
        CHECK_NEAR(json_number_value(json_object_get(end, "time")), 0.5, 1e-12);
        CHECK_NEAR(json_number_value(json_object_get(end, "cells")), 50000, 0);
    }
    free_events(v, n > 0 ? n : 0);
    sse_close(&s);
}

/* Recorded points arrive in order, each with the values GET .../series reports. */
static void test_points_match_series(void)
{
    char id[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":4,"
           "\"record\":{\"every\":0.05,\"K\":8}}",
           id);
    sse s;
    CHECK(open_events(&s, id, NULL, NULL) == 0);
    step(id, "{\"until_time\":0.35}");
    static sse_event v[MAXEV];
    int n = sse_until(&s, "end", v, MAXEV);
    CHECKF(n > 0, "%d", n);
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/series", id);
    test_resp r = call("GET", p, NULL);
    CHECK(r.status == 200 && r.json);
    size_t points = (size_t)json_integer_value(json_object_get(r.json, "points"));
    /* 0, 0.05, ..., 0.35: the grid's times are the decimals it names, so 0.35 is reached */
    CHECKF(points == 8, "%zu points", points);
    size_t next = 1, bad = 0; /* point 0 was taken at creation, before the stream */
    for (int i = 0; i < n; i++) {
        if (strcmp(v[i].type, "point") != 0) continue;
        json_t *pt = v[i].json;
        size_t idx = (size_t)json_integer_value(json_object_get(pt, "index"));
        CHECKF(idx == next, "point %zu where %zu was due", idx, next);
        next = idx + 1;
        const char *key;
        json_t *val;
        json_object_foreach(pt, key, val)
        {
            if (strcmp(key, "index") == 0) continue;
            json_t *arr = json_object_get(r.json, strcmp(key, "time") == 0 ? "times" : key);
            json_t *want = json_array_get(arr, idx);
            bad += !want || json_number_value(want) != json_number_value(val);
        }
    }
    CHECKF(next == points, "points announced up to %zu of %zu", next, points);
    CHECKF(bad == 0, "%zu values differ from the series", bad);
    test_resp_free(&r);
    free_events(v, n > 0 ? n : 0);
    sse_close(&s);
}

/* A client that drops after a few events and reconnects with Last-Event-ID gets exactly the
 * events it missed: the same ids and bytes as a stream that never dropped. */
static void test_resume(void)
{
    char id[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":5,"
           "\"record\":{\"every\":0.1}}",
           id);
    sse whole, part;
    CHECK(open_events(&whole, id, NULL, NULL) == 0);
    CHECK(open_events(&part, id, NULL, NULL) == 0);
    step(id, "{\"until_time\":0.4}");
    static sse_event a[MAXEV], b[MAXEV], c[3];
    int na = sse_until(&whole, "end", a, MAXEV);
    CHECKF(na > 5, "%d", na);
    for (int i = 0; i < 3; i++)
        CHECK(sse_next(&part, &c[i]) == 0);
    sse_close(&part); /* dropped after three events */
    char last[32];
    snprintf(last, sizeof last, "%llu", c[2].id);
    sse again;
    CHECK(open_events(&again, id, NULL, last) == 0);
    CHECK(again.status == 200);
    int nb = sse_until(&again, "end", b, MAXEV);
    CHECKF(nb == na - 3, "resumed with %d events, %d were missed", nb, na - 3);
    int diff = 0;
    for (int i = 0; i < nb && i + 3 < na; i++)
        diff += b[i].id != a[i + 3].id || strcmp(b[i].type, a[i + 3].type) != 0 ||
                strcmp(b[i].data, a[i + 3].data) != 0;
    for (int i = 0; i < 3; i++)
        diff += c[i].id != a[i].id || strcmp(c[i].data, a[i].data) != 0;
    CHECKF(diff == 0, "%d events differ", diff);
    free_events(a, na > 0 ? na : 0);
    free_events(b, nb > 0 ? nb : 0);
    free_events(c, 3);
    sse_close(&whole);
    sse_close(&again);
}

/* Deleting the session sends "closed" and ends the stream. */
static void test_delete_ends_stream(void)
{
    char id[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", id);
    sse s;
    CHECK(open_events(&s, id, NULL, NULL) == 0);
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s", id);
    test_resp r = call("DELETE", p, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
    sse_event e;
    CHECK(sse_next(&s, &e) == 0);
    CHECK(strcmp(e.type, "closed") == 0);
    json_decref(e.json);
    CHECK(sse_next(&s, &e) == 1); /* the end of the stream */
    sse_close(&s);
    snprintf(p, sizeof p, "/v1/sessions/%s/events", id);
    r = call("GET", p, NULL);
    CHECK(r.status == 404);
    test_resp_free(&r);
}

/* An ensemble's stream tells its whole story: the state after each replica (replicas_done
 * 1..R in order, with an ETA), the end with the final state, then closed and the end of the
 * stream; a resume with Last-Event-ID gets exactly the events after it. */
static void test_ensemble_events(void)
{
    test_resp r = call("POST", "/v1/ensembles",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":2000,"
                       "\"replicas\":6,\"seed\":9,\"times\":[0,0.3,0.6]}");
    CHECKF(r.status == 202, "%ld %s", r.status, r.body);
    char p[128];
    snprintf(p, sizeof p, "/v1/ensembles/%s/events", jstr(r.json, "id"));
    test_resp_free(&r);
    sse s;
    CHECK(sse_open(&s, D.port, p, NULL, NULL) == 0 && s.status == 200);
    static sse_event v[64];
    int n = sse_until(&s, "end", v, 64);
    CHECKF(n == 7, "%d events", n);
    int order = 0, eta = 0;
    for (int i = 0; i + 1 < n; i++) {
        json_t *st = v[i].json, *e = json_object_get(st, "eta_seconds");
        order += strcmp(v[i].type, "progress") == 0 &&
                 json_integer_value(json_object_get(st, "replicas_done")) == i + 1 &&
                 /* the other thread's replica may have points in already */
                 json_integer_value(json_object_get(st, "points_done")) >= 3 * (i + 1) &&
                 json_integer_value(json_object_get(st, "points_done")) <= 18 &&
                 /* a ring keeps these: no spec (an imported foam, perhaps) in each */
                 !json_object_get(st, "provenance");
        eta += json_is_number(e) && json_number_value(e) >= 0; /* known once points are in */
    }
    CHECKF(order == 6, "%d progress events in order", order);
    CHECKF(eta == 6, "%d progress events with an ETA", eta);
    if (n == 7) {
        CHECK(strcmp(jstr(v[6].json, "state"), "done") == 0);
        CHECK(json_is_object(json_object_get(v[6].json, "provenance")));
        CHECK(json_number_value(json_object_get(v[6].json, "eta_seconds")) == 0);
    }
    sse_event e;
    CHECK(sse_next(&s, &e) == 0 && strcmp(e.type, "closed") == 0);
    json_decref(e.json);
    CHECK(sse_next(&s, &e) == 1);
    sse_close(&s);
    /* a client that dropped after three events resumes with Last-Event-ID: the same events */
    if (n == 7) {
        char last[32];
        snprintf(last, sizeof last, "%llu", v[2].id);
        CHECK(sse_open(&s, D.port, p, NULL, last) == 0 && s.status == 200);
        static sse_event w[64];
        int m = sse_until(&s, "end", w, 64);
        CHECKF(m == 4, "resumed with %d events, 4 were missed", m);
        int diff = 0;
        for (int i = 0; i < m && i < 4; i++)
            diff += w[i].id != v[i + 3].id || strcmp(w[i].data, v[i + 3].data) != 0;
        CHECKF(diff == 0, "%d resumed events differ", diff);
        free_events(w, m > 0 ? m : 0);
        CHECK(sse_next(&s, &e) == 0 && strcmp(e.type, "closed") == 0);
        json_decref(e.json);
        sse_close(&s);
    }
    free_events(v, n > 0 ? n : 0);
}

/* A reader further behind than the ring (--event-ring 4) gets a reset, then what is kept. */
static void test_ring_overrun(void)
{
    test_daemon d;
    const char *const args[] = {"--event-ring", "4", "--chunk-ruptures", "1000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000}", NULL,
                    &r) == 0);
    char id[64], p[128];
    snprintf(id, sizeof id, "%s", jstr(r.json, "id"));
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/events", id);
    sse s;
    CHECK(sse_open(&s, d.port, p, NULL, NULL) == 0); /* makes the ring */
    sse_close(&s);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
    CHECK(http_call(d.url, "POST", p, "{\"ruptures\":20000}", NULL, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/events", id);
    CHECK(sse_open(&s, d.port, p, NULL, "0") == 0);
    static sse_event v[8];
    int n = sse_until(&s, "end", v, 8);
    CHECKF(n == 5, "%d events", n); /* reset, then the four kept, the last being the end */
    if (n == 5) {
        CHECK(strcmp(v[0].type, "reset") == 0);
        CHECK(v[1].id == v[0].id + 1 && v[4].id == v[0].id + 4);
        CHECK(strcmp(v[3].type, "progress") == 0);
    }
    free_events(v, n > 0 ? n : 0);
    sse_close(&s);
    CHECK(daemon_stop(&d) == 0);
}

/* A reader that reads nothing never holds a step up: with its socket's buffers full (about
 * 13 MB of events against an 8 KB receive buffer and the kernel's send buffer of at most
 * 4 MB) the step still ends with every point recorded; the reader, resuming, is told it
 * missed events (a reset, once or more: the kernel takes bytes in bursts), then gets the last
 * point and the end. If a step waited for its readers, the step call would not return. */
static void test_stalled_reader(void)
{
    test_daemon d;
    /* a long --connection-timeout: under sanitizers the stalled stream may wait over 60 s */
    const char *const args[] = {
        "--event-ring", "16", "--max-ensemble-times", "100000", "--connection-timeout",
        "600",          NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    test_resp r;
    /* a point every other rupture: t = 2k / 10^5, 45001 points of about 300 bytes each */
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":8,"
                    "\"record\":{\"every\":0.00002,\"to\":0.9}}",
                    NULL, &r) == 0);
    CHECKF(r.status == 201, "%ld %s", r.status, r.body);
    char id[64], p[128];
    snprintf(id, sizeof id, "%s", r.json ? jstr(r.json, "id") : "");
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/events", id);
    sse s;
    CHECK(sse_open_rcvbuf(&s, d.port, p, NULL, NULL, 4096) == 0 && s.status == 200);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
    CHECK(http_call(d.url, "POST", p, "{\"until_time\":0.9}", NULL, &r) == 0);
    CHECKF(r.status == 200 && json_integer_value(json_object_get(r.json, "ruptures")) == 90000,
           "the step with a stalled reader: %ld", r.status);
    test_resp_free(&r);
    /* now read: what the buffers held, a reset, the last events kept, the end */
    int resets = 0, events = 0, rc;
    sse_event e;
    long long last_point = -1, end_ruptures = -1;
    while ((rc = sse_next(&s, &e)) == 0) {
        events++;
        resets += strcmp(e.type, "reset") == 0;
        if (strcmp(e.type, "point") == 0)
            last_point = (long long)json_integer_value(json_object_get(e.json, "index"));
        bool end = strcmp(e.type, "end") == 0;
        if (end) end_ruptures = (long long)json_integer_value(json_object_get(e.json, "ruptures"));
        json_decref(e.json);
        if (end) break;
    }
    CHECKF(rc == 0 && resets >= 1, "%d resets in %d events (rc %d)", resets, events, rc);
    CHECKF(events < 45001, "%d events: the reader got everything", events);
    CHECKF(last_point == 45000, "the last point announced is %lld", last_point);
    CHECK(end_ruptures == 90000);
    sse_close(&s);
    CHECK(daemon_stop(&d) == 0);
}

/* Private streams: another user's is 404; the stream limit is 503; the daemon stops
 * promptly with streams open, ending them. */
static void test_tokens_limit_shutdown(void)
{
    char path[] = "/tmp/foamd-events-tokens-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    const char text[] = "tok-a alice\ntok-b bob\n";
    CHECK(write(fd, text, sizeof text - 1) == (ssize_t)(sizeof text - 1));
    close(fd);
    test_daemon d;
    const char *const args[] = {"--tokens", path, "--max-event-streams", "2", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    const char *const ha[] = {"Authorization: Bearer tok-a", NULL};
    const char *const hb[] = {"Authorization: Bearer tok-b", NULL};
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", ha, &r) == 0);
    char id[64], p[128];
    snprintf(id, sizeof id, "%s", jstr(r.json, "id"));
    test_resp_free(&r);
    snprintf(p, sizeof p, "/v1/sessions/%s/events", id);
    CHECK(http_call(d.url, "GET", p, NULL, hb, &r) == 0);
    CHECKF(r.status == 404, "bob's view of alice's stream: %ld", r.status);
    test_resp_free(&r);
    CHECK(http_call(d.url, "GET", p, NULL, NULL, &r) == 0);
    CHECK(r.status == 401);
    test_resp_free(&r);
    CHECK(http_call(d.url, "POST", "/v1/ensembles",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,"
                    "\"replicas\":1,\"times\":[0]}",
                    ha, &r) == 0);
    char ep[128];
    snprintf(ep, sizeof ep, "/v1/ensembles/%s/events", jstr(r.json, "id"));
    test_resp_free(&r);
    CHECK(http_call(d.url, "GET", ep, NULL, hb, &r) == 0);
    CHECKF(r.status == 404, "bob's view of alice's ensemble stream: %ld", r.status);
    test_resp_free(&r);
    sse s1, s2;
    CHECK(sse_open(&s1, d.port, p, "tok-a", NULL) == 0 && s1.status == 200);
    CHECK(sse_open(&s2, d.port, p, "tok-a", NULL) == 0 && s2.status == 200);
    CHECK(http_call(d.url, "GET", p, NULL, ha, &r) == 0);
    CHECKF(r.status == 503, "third stream: %ld", r.status);
    CHECK(strstr(r.body ? r.body : "", "max-event-streams") != NULL);
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0); /* with two streams open */
    sse_event e;
    CHECK(sse_next(&s1, &e) == 1);
    CHECK(sse_next(&s2, &e) == 1);
    sse_close(&s1);
    sse_close(&s2);
    unlink(path);
}

/* Streams are shared fairly: one user's are capped by --max-event-streams-per-user (429)
 * while another's still open; a stream's slot comes back when its client goes, not at the
 * next heartbeat; streams from one address leave room for its other requests. */
static void test_stream_fairness(void)
{
    char path[] = "/tmp/foamd-events-fair-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    const char text[] = "tok-a alice\ntok-b bob\n";
    CHECK(write(fd, text, sizeof text - 1) == (ssize_t)(sizeof text - 1));
    close(fd);
    test_daemon d;
    const char *const args[] = {"--tokens",
                                path,
                                "--max-event-streams",
                                "3",
                                "--max-event-streams-per-user",
                                "2",
                                "--event-heartbeat-ms",
                                "600000",
                                NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    const char *const ha[] = {"Authorization: Bearer tok-a", NULL};
    const char *const hb[] = {"Authorization: Bearer tok-b", NULL};
    char pa[128], pb[128];
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", ha, &r) == 0);
    snprintf(pa, sizeof pa, "/v1/sessions/%s/events", jstr(r.json, "id"));
    test_resp_free(&r);
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", hb, &r) == 0);
    snprintf(pb, sizeof pb, "/v1/sessions/%s/events", jstr(r.json, "id"));
    test_resp_free(&r);
    sse a1, a2, b1;
    CHECK(sse_open(&a1, d.port, pa, "tok-a", NULL) == 0 && a1.status == 200);
    CHECK(sse_open(&a2, d.port, pa, "tok-a", NULL) == 0 && a2.status == 200);
    CHECK(http_call(d.url, "GET", pa, NULL, ha, &r) == 0);
    check_problem(&r, 429, "alice's third stream");
    CHECK(strstr(r.body ? r.body : "", "max-event-streams-per-user = 2") != NULL);
    test_resp_free(&r);
    CHECK(sse_open(&b1, d.port, pb, "tok-b", NULL) == 0 && b1.status == 200);
    /* all 3 slots taken; alice's client goes: its slot is back long before the heartbeat */
    CHECK(http_call(d.url, "GET", pb, NULL, hb, &r) == 0 && r.status == 503);
    test_resp_free(&r);
    sse_close(&a1);
    sse b2 = {.fd = -1};
    for (int i = 0; i < 500; i++) { /* a bound on the wait (the heartbeat is 10 minutes) */
        sleep_ms(20);
        CHECK(sse_open(&b2, d.port, pb, "tok-b", NULL) == 0);
        if (b2.status == 200) break;
        sse_close(&b2);
    }
    CHECKF(b2.status == 200, "bob's second stream after alice's client left: %ld", b2.status);
    sse_close(&a2);
    sse_close(&b1);
    sse_close(&b2);
    CHECK(daemon_stop(&d) == 0);
    unlink(path);

    /* one address, --max-connections-per-address 6: at most 5 streams, health still answered */
    const char *const narrow[] = {"--max-connections-per-address", "6", NULL};
    CHECK(daemon_start(&d, narrow, NULL) == 0);
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", NULL, &r) == 0);
    snprintf(pa, sizeof pa, "/v1/sessions/%s/events", jstr(r.json, "id"));
    test_resp_free(&r);
    sse v[5];
    for (int i = 0; i < 5; i++)
        CHECK(sse_open(&v[i], d.port, pa, NULL, NULL) == 0 && v[i].status == 200);
    /* the connections of the calls before may not be closed on the server's side yet:
     * until they are, a sixth connection is refused whole (--max-connections-per-address) */
    int rc = -1;
    for (int i = 0; i < 100 && rc != 0; i++) {
        rc = http_call(d.url, "GET", pa, NULL, NULL, &r);
        if (rc) {
            test_resp_free(&r);
            sleep_ms(20);
        }
    }
    CHECK(rc == 0);
    check_problem(&r, 503, "a sixth stream from one address");
    CHECK(strstr(r.body ? r.body : "", "max-connections-per-address = 6") != NULL);
    test_resp_free(&r);
    long health = -1; /* once the server has seen the refused one's connection close */
    for (int i = 0; i < 100 && health != 200; i++) {
        health = call_status(d.url, "GET", "/v1/health", NULL, NULL);
        if (health != 200) sleep_ms(20);
    }
    CHECKF(health == 200, "health beside 5 streams from one address: %ld", health);
    for (int i = 0; i < 5; i++)
        sse_close(&v[i]);
    CHECK(daemon_stop(&d) == 0);
}

int main(void)
{
    const char *const args[] = {"--chunk-ruptures", "1000", "--cors-origin", "https://example.org",
                                NULL};
    int st = 0;
    if (daemon_start(&D, args, &st) != 0) {
        fprintf(stderr, "foamd did not start (status %d)\n", st);
        return 1;
    }
    test_progress_then_end();
    test_points_match_series();
    test_resume();
    test_delete_ends_stream();
    test_ensemble_events();
    CHECK(daemon_stop(&D) == 0);
    test_ring_overrun();
    test_stalled_reader();
    test_tokens_limit_shutdown();
    test_stream_fairness();
    return TEST_DONE();
}

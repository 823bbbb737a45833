/* test_hardening.c -- hostile and careless input against a real foamd: every reply is sent
 * and is problem+json with the right status, and nothing changes. Some requests are written
 * byte by byte on a raw socket (NUL bytes, Expect: 100-continue, a client that hangs up). */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

static void expect(const char *method, const char *path, const char *body,
                   const char *const *headers, long status)
{
    test_resp r;
    CHECKF(http_call(D.url, method, path, body, headers, &r) == 0, "%s %s: no reply", method, path);
    check_problem(&r, status, path);
    test_resp_free(&r);
}

/* Send len bytes on a new connection to port and read the reply until the server closes or
 * waits more than timeout_ms; the reply (NUL-terminated) in out[cap]. Returns its length. */
static size_t raw_exchange(int port, const char *req, size_t len, int timeout_ms, char *out,
                           size_t cap)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    size_t n = 0;
    out[0] = '\0';
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        if (fd >= 0) close(fd);
        return 0;
    }
    if (send(fd, req, len, MSG_NOSIGNAL) != (ssize_t)len) {
        close(fd);
        return 0;
    }
    struct pollfd p = {.fd = fd, .events = POLLIN};
    while (n + 1 < cap && poll(&p, 1, timeout_ms) == 1) {
        ssize_t k = recv(fd, out + n, cap - 1 - n, 0);
        if (k <= 0) break;
        n += (size_t)k;
        out[n] = '\0';
        if (strstr(out, "\r\n\r\n") && strstr(out, "Connection: close") == NULL && strstr(out, "}"))
            break; /* a complete small JSON answer on a kept-alive connection */
    }
    close(fd);
    return n;
}

static long raw_status(const char *reply)
{
    return strncmp(reply, "HTTP/1.1 ", 9) == 0 ? strtol(reply + 9, NULL, 10) : -1;
}

/* Bytes that are not UTF-8 end up in details: the reply still comes, as valid JSON. */
static void test_invalid_utf8(void)
{
    expect("GET", "/v1/sessions/%FF", NULL, NULL, 404);
    expect("GET", "/v1/%FF%FE/x", NULL, NULL, 404);
    /* a long non-ASCII model name: the detail is cut on a character boundary */
    char body[2048] = "{\"model\":\"";
    for (int i = 0; i < 300; i++)
        strcat(body, "\xc3\xa9"); /* é */
    strcat(body, "\",\"preset\":\"hex\"}");
    test_resp r;
    CHECK(http_call(D.url, "POST", "/v1/sessions", body, NULL, &r) == 0);
    check_problem(&r, 422, "long model name");
    const char *d = r.json ? jstr(r.json, "detail") : "";
    CHECK(strlen(d) > 400 && strstr(d, "\xc3\xa9\xc3\xa9"));
    test_resp_free(&r);
    /* invalid bytes inside a JSON string are jansson's to refuse: a 400, still sent */
    expect("POST", "/v1/sessions", "{\"model\":\"\xff\xfe\"}", NULL, 400);
    /* %FF through a session path the handlers echo */
    expect("POST", "/v1/sessions/s%FF%C3/step", "{\"ruptures\":1}", NULL, 404);
}

/* A NUL byte must not end a path or a token early. */
static void test_nul_bytes(void)
{
    char id[32], path[128];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", id);
    snprintf(path, sizeof path, "/v1/sessions/%s%%00../../x", id);
    expect("DELETE", path, NULL, NULL, 400);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    test_resp r;
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200); /* kept */
    test_resp_free(&r);
}

/* Valid JSON with an out-of-range number is 422, not malformed-json. */
static void test_huge_numbers(void)
{
    expect("POST", "/v1/sessions",
           "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":9223372036854775808}", NULL, 422);
    expect("POST", "/v1/sessions", "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1e400}",
           NULL, 422);
    char id[32], path[96];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", id);
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    expect("POST", path, "{\"until_time\":1e400}", NULL, 422);
    expect("POST", path, "{\"ruptures\":-9223372036854775809}", NULL, 422);
    expect("POST", path, "{\"ruptures\":", NULL, 400); /* truly malformed stays 400 */
}

/* Bodies must be JSON by type; Host must name this server (DNS rebinding). */
static void test_browser_guards(void)
{
    char out[4096];
    const char *req = "POST /v1/sessions HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                      "text/plain\r\nContent-Length: 48\r\nConnection: close\r\n\r\n"
                      "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}";
    size_t before = count_sessions();
    raw_exchange(D.port, req, strlen(req), 5000, out, sizeof out);
    CHECKF(raw_status(out) == 415 && strstr(out, "application/problem+json"), "%s", out);
    const char *charset[] = {"Content-Type: application/json; charset=utf-8", NULL};
    test_resp r;
    CHECK(http_call(D.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10}", charset, &r) == 0);
    CHECKF(r.status == 201, "charset: %ld %s", r.status, r.body);
    test_resp_free(&r);
    CHECK(count_sessions() == before + 1);
    const char *evil[] = {"Host: evil.example:8080", NULL};
    expect("GET", "/v1/sessions", NULL, evil, 421);
    const char *ok[] = {"Host: localhost:1234", NULL};
    CHECK(http_call(D.url, "GET", "/v1/health", NULL, ok, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    const char *v6[] = {"Host: [::1]:8080", NULL};
    CHECK(http_call(D.url, "GET", "/v1/health", NULL, v6, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    /* --allow-host names more */
    test_daemon d;
    const char *args[] = {"--allow-host", "foam.lab,other.lab", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    const char *lab[] = {"Host: FOAM.lab:80", NULL};
    CHECK(http_call(d.url, "GET", "/v1/health", NULL, lab, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    CHECK(http_call(d.url, "GET", "/v1/health", NULL, evil, &r) == 0 && r.status == 421);
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
}

/* An over-limit Content-Length is refused before the body: 413, never 100 Continue. */
static void test_expect_continue(void)
{
    char out[4096];
    const char *req = "POST /v1/sessions HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                      "application/json\r\nContent-Length: 1000000000\r\nExpect: "
                      "100-continue\r\n\r\n";
    raw_exchange(D.port, req, strlen(req), 5000, out, sizeof out);
    CHECKF(raw_status(out) == 413 && !strstr(out, "100 Continue") &&
               strstr(out, "application/problem+json"),
           "%s", out);
}

/* Numbers in shortest round-trip form. */
static void test_number_text(void)
{
    char id[32], path[96];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10,\"seed\":1}", id);
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    test_resp r;
    CHECK(http_call(D.url, "POST", path, "{\"ruptures\":4}", NULL, &r) == 0 && r.status == 200);
    CHECKF(strstr(r.body, "\"time\":0.4,") != NULL, "%s", r.body);
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s/histogram", id);
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
    CHECKF(strstr(r.body, "\"time\":0.4,") != NULL, "%s", r.body);
    test_resp_free(&r);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0);
    CHECKF(strstr(r.body, "\"ruptures\":4,") && strstr(r.body, "\"time\":0.4,"), "%s", r.body);
    test_resp_free(&r);
}

/* A custom histogram sent in descending key order: sorted in O(n log n), known answer. */
static void test_descending_histogram(void)
{
    char id[32], path[96];
    create("{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{\"9\":1,\"7\":2,"
           "\"5\":3,\"3\":4}}",
           id);
    snprintf(path, sizeof path, "/v1/sessions/%s/histogram", id);
    test_resp r;
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0);
    json_t *c = json_object_get(r.json, "counts");
    CHECK(json_integer_value(json_object_get(c, "3")) == 4 &&
          json_integer_value(json_object_get(c, "9")) == 1 && json_object_size(c) == 4);
    test_resp_free(&r);
    /* 90,000 keys, descending: sorted in O(n log n) (insertion sort took 11 s) and built
     * exactly; the time is printed as a figure, not asserted */
    size_t cap = 1 << 20, n = 0;
    char *big = malloc(cap);
    n += (size_t)snprintf(big + n, cap - n,
                          "{\"model\":\"meanfield\",\"preset\":\"custom\",\"histogram\":{");
    for (int k = 90002; k >= 3; k--)
        n += (size_t)snprintf(big + n, cap - n, "\"%d\":1%s", k, k > 3 ? "," : "}}");
    double t0 = now_s();
    CHECK(http_call(D.url, "POST", "/v1/sessions", big, NULL, &r) == 0);
    double dt = now_s() - t0;
    CHECKF(r.status == 201 &&
               json_integer_value(json_object_get(r.json, "initial_cells")) == 90000 &&
               json_integer_value(json_object_get(r.json, "total_sides")) == 4050225000LL &&
               json_integer_value(json_object_get(r.json, "max_sides")) == 90002,
           "%ld %.300s", r.status, r.body);
    printf("90,000-key descending histogram: %ld in %.0f ms\n", r.status, dt * 1e3);
    test_resp_free(&r);
    free(big);
}

/* --max-operations 1: a busy session is the client's conflict (409), not the server's load. */
static void test_busy_is_409(void)
{
    test_daemon d;
    const char *args[] = {"--max-operations", "1", "--chunk-ruptures", "1000000000000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000}", NULL,
                    &r) == 0);
    char path[96], cpath[96];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", jstr(r.json, "id"));
    snprintf(cpath, sizeof cpath, "/v1/sessions/%s/cancel", jstr(r.json, "id"));
    test_resp_free(&r);
    CHECK(http_call(d.url, "POST", path, "{\"ruptures\":4000000000,\"wait\":false}", NULL, &r) ==
              0 &&
          r.status == 202);
    test_resp_free(&r);
    CHECK(http_call(d.url, "POST", path, "{\"ruptures\":1}", NULL, &r) == 0);
    check_problem(&r, 409, "busy session at max-operations");
    test_resp_free(&r);
    CHECK(http_call(d.url, "POST", cpath, "{}", NULL, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
}

/* --max-cells-network is checked on the request's cells; the cells built are reported. */
static void test_network_cell_limit(void)
{
    test_daemon d;
    const char *args[] = {"--max-cells-network", "1000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    test_resp r;
    const char *ok[] = {"{\"model\":\"network\",\"preset\":\"hex\",\"cells\":990}",
                        "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":1000}"};
    for (int i = 0; i < 2; i++) {
        CHECK(http_call(d.url, "POST", "/v1/sessions", ok[i], NULL, &r) == 0);
        long built = r.status == 201 ? jint(r.json, "initial_cells") : -1;
        CHECKF(built >= 990 && jint(r.json, "cells") == built, "%s: %ld %s", ok[i], r.status,
               r.body);
        /* initial_cells is what was built (the lattice rounds): the histogram counts as many */
        char path[96];
        snprintf(path, sizeof path, "/v1/sessions/%s/histogram", jstr(r.json, "id"));
        test_resp_free(&r);
        CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
        long counted = 0;
        const char *k;
        json_t *v;
        json_object_foreach(json_object_get(r.json, "counts"), k, v) counted +=
            (long)json_integer_value(v);
        CHECKF(counted == built, "%s: %ld cells built, the histogram counts %ld", ok[i], built,
               counted);
        test_resp_free(&r);
    }
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":1001}", NULL, &r) == 0);
    check_problem(&r, 422, "over max-cells-network");
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
}

/* The session memory gauge from /metrics (-1 if absent). */
static long long memory_gauge(const char *base)
{
    test_resp r;
    long long v = -1;
    if (http_call(base, "GET", "/metrics", NULL, NULL, &r) == 0 && r.status == 200) {
        const char *p = strstr(r.body, "\nfoamd_session_memory_bytes ");
        if (p) v = strtoll(p + strlen("\nfoamd_session_memory_bytes "), NULL, 10);
    }
    test_resp_free(&r);
    return v;
}

/* A create whose client hung up before the answer is not kept. */
static void test_create_abandoned(void)
{
    size_t before = count_sessions();
    const char *body = "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":300000}";
    char req[512], out[64];
    int n = snprintf(req, sizeof req,
                     "POST /v1/sessions HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                     "application/json\r\nContent-Length: %zu\r\n\r\n%s",
                     strlen(body), body);
    long long m0 = memory_gauge(D.url), m = m0;
    raw_exchange(D.port, req, (size_t)n, 0, out, sizeof out); /* send and hang up */
    /* the create reserves its memory before building (seen here) and returns it once the
     * foam is built and nobody is there to learn its id */
    double t0 = now_s();
    while (m == m0 && now_s() - t0 < 5) {
        sleep_ms(5);
        m = memory_gauge(D.url);
    }
    CHECKF(m > m0, "the create was never seen reserving memory (%lld)", m);
    while (m != m0 && now_s() - t0 < 30) {
        sleep_ms(20);
        m = memory_gauge(D.url);
    }
    CHECKF(m == m0 && count_sessions() == before, "memory %lld (before %lld), %zu sessions (%zu)",
           m, m0, count_sessions(), before);
}

/* A snapshot.svg being sent is counted against the memory budget and holds one of
 * --max-renders slots until it is sent: a reader that does not read holds both. */
static void test_snapshot_budget(void)
{
    test_daemon d;
    const char *args[] = {"--max-renders", "1", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/sessions",
                    "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":300000,"
                    "\"geometry\":true}",
                    NULL, &r) == 0);
    char path[96];
    snprintf(path, sizeof path, "/v1/sessions/%s/snapshot.svg", jstr(r.json, "id"));
    test_resp_free(&r);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
    size_t svg = r.len;
    test_resp_free(&r);
    long long m0 = memory_gauge(d.url);
    /* a reader with a small receive buffer that reads nothing: the picture (megabytes)
     * cannot all leave the server */
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int small = 4096;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)d.port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    CHECK(connect(fd, (struct sockaddr *)&a, sizeof a) == 0);
    char req[256];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", path);
    CHECK(send(fd, req, (size_t)n, MSG_NOSIGNAL) == n);
    long long held = -1;
    for (int i = 0; i < 6000 && held < m0 + (long long)svg; i++) { /* sanitizers draw slowly */
        sleep_ms(10);
        held = memory_gauge(d.url);
    }
    CHECKF(held >= m0 + (long long)svg, "memory %lld, before %lld, picture %zu", held, m0, svg);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0);
    check_problem(&r, 503, "second picture over max-renders");
    CHECK(strstr(r.headers, "Retry-After: ") != NULL);
    test_resp_free(&r);
    close(fd); /* the reader goes: its slot and bytes come back */
    long long after = -1;
    for (int i = 0; i < 3000 && after != m0; i++) {
        sleep_ms(10);
        after = memory_gauge(d.url);
    }
    CHECKF(after == m0, "memory %lld after the reader left, %lld before", after, m0);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200 && r.len == svg);
    test_resp_free(&r);
    printf("snapshot of 3x10^5 cells: %zu bytes held against the budget while sent\n", svg);
    CHECK(daemon_stop(&d) == 0);
}

static int connect_to(int port)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd >= 0 && connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        close(fd);
        fd = -1;
    }
    return fd;
}

/* Slow clients: a body slower than --request-deadline has its connection closed (MHD cannot
 * answer while it reads a body); one address holds at most
 * --max-connections-per-address connections. */
static void test_slow_clients(void)
{
    test_daemon d;
    const char *args[] = {"--request-deadline", "1", "--max-connections-per-address", "4", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    /* eight idle connections from one address: the server closes all but four */
    int idle[8], closed = 0;
    bool gone[8] = {false};
    for (int i = 0; i < 8; i++)
        idle[i] = connect_to(d.port);
    /* the refusals arrive as the server's threads accept: count until four, then a while more
     * to see that no fifth comes */
    double t0 = now_s(), settled = -1;
    while (now_s() - t0 < 5 && (settled < 0 || now_s() - settled < 0.3)) {
        for (int i = 0; i < 8; i++) {
            struct pollfd q = {.fd = idle[i], .events = POLLIN};
            char c;
            if (!gone[i] &&
                (idle[i] < 0 || (poll(&q, 1, 0) == 1 && recv(idle[i], &c, 1, 0) <= 0))) {
                gone[i] = true;
                closed++;
            }
        }
        if (closed >= 4 && settled < 0) settled = now_s();
        sleep_ms(10);
    }
    CHECKF(closed == 4, "%d of 8 connections refused, want 4", closed);
    for (int i = 0; i < 8; i++)
        if (idle[i] >= 0) close(idle[i]);
    sleep_ms(300);
    int fd = connect_to(d.port);
    const char *head = "POST /v1/sessions HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                       "application/json\r\nContent-Length: 40\r\n\r\n{\"model\"";
    CHECK(send(fd, head, strlen(head), MSG_NOSIGNAL) == (ssize_t)strlen(head));
    sleep_ms(1500);
    CHECK(send(fd, ":", 1, MSG_NOSIGNAL) == 1);
    char out[4096] = "";
    size_t n = 0;
    struct pollfd p = {.fd = fd, .events = POLLIN};
    while (n + 1 < sizeof out && poll(&p, 1, 3000) == 1) {
        ssize_t k = recv(fd, out + n, sizeof out - 1 - n, 0);
        if (k <= 0) break;
        n += (size_t)k;
        out[n] = '\0';
    }
    close(fd);
    CHECKF(n == 0, "a body over the deadline was answered: %s", out); /* closed */
    test_resp r;
    long st = 0;
    for (int i = 0; i < 100 && st != 200; i++) { /* the closed connections free their share */
        if (i) sleep_ms(30);
        st = http_call(d.url, "GET", "/v1/health", NULL, NULL, &r) == 0 ? r.status : 0;
        test_resp_free(&r);
    }
    CHECK(st == 200);
    CHECK(daemon_stop(&d) == 0);
}

/* Slow headers (slowloris): connections that send a partial head and then one header line
 * every 0.5 s fill --max-connections; --header-deadline closes them (MHD's idle timeout
 * restarts with every line, so without the deadline they stay open) and a health request,
 * made while they trickle and waiting for a free slot meanwhile, is answered. */
typedef struct health_call {
    const char *url;
    long status;
    double took; /* seconds */
} health_call;

static void *call_health(void *arg)
{
    health_call *h = arg;
    double t0 = now_s();
    test_resp r;
    h->status = http_call(h->url, "GET", "/v1/health", NULL, NULL, &r) == 0 ? r.status : 0;
    test_resp_free(&r);
    h->took = now_s() - t0;
    return NULL;
}

static void test_slow_headers(void)
{
    enum { N = 8 };
    test_daemon d;
    const char *args[] = {"--header-deadline",
                          "1",
                          "--max-connections",
                          "8",
                          "--threads",
                          "1",
                          "--connection-timeout",
                          "300",
                          NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    int fd[N];
    bool gone[N] = {false};
    const char *head = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    for (int i = 0; i < N; i++) {
        fd[i] = connect_to(d.port);
        CHECK(fd[i] >= 0 && send(fd[i], head, strlen(head), MSG_NOSIGNAL) == (ssize_t)strlen(head));
    }
    sleep_ms(100);
    health_call h = {.url = d.url};
    pthread_t th;
    CHECK(pthread_create(&th, NULL, call_health, &h) == 0);
    /* trickle until every connection is closed by the server (EOF or reset), at most 8 s */
    double t0 = now_s(), last = 0;
    int closed = 0;
    while (closed < N && now_s() - t0 < 8) {
        bool tick = now_s() - last >= 0.5;
        for (int i = 0; i < N; i++) {
            struct pollfd q = {.fd = fd[i], .events = POLLIN};
            char buf[256];
            if (gone[i]) continue;
            if ((poll(&q, 1, 0) == 1 && recv(fd[i], buf, sizeof buf, 0) <= 0) ||
                (tick && send(fd[i], "X-Slow: 1\r\n", 11, MSG_NOSIGNAL) != 11)) {
                gone[i] = true;
                closed++;
            }
        }
        if (tick) last = now_s();
        sleep_ms(20);
    }
    double took = now_s() - t0;
    CHECKF(closed == N, "%d of %d trickling connections closed in %.1f s", closed, N, took);
    for (int i = 0; i < N; i++) /* frees the slots (so health ends) even when that failed */
        if (fd[i] >= 0) close(fd[i]);
    pthread_join(th, NULL);
    printf("%d trickling heads closed within %.1f s (deadline 1 s); health waited %.1f s: %ld\n",
           closed, took, h.took, h.status);
    CHECK(h.status == 200);
    CHECK(daemon_stop(&d) == 0);
}

/* Read one answer's head from fd (up to its blank line), at most timeout_ms per read. Its
 * status, or -1 when the connection closed or went quiet first. */
static long read_head(int fd, int timeout_ms)
{
    char out[4096];
    size_t n = 0;
    out[0] = '\0';
    struct pollfd p = {.fd = fd, .events = POLLIN};
    while (n + 1 < sizeof out && !strstr(out, "\r\n\r\n") && poll(&p, 1, timeout_ms) == 1) {
        ssize_t k = recv(fd, out + n, sizeof out - 1 - n, 0);
        if (k <= 0) return -1;
        n += (size_t)k;
        out[n] = '\0';
    }
    return strstr(out, "\r\n\r\n") ? raw_status(out) : -1;
}

/* --header-deadline holds every request head of a keep-alive connection, counted from the
 * previous answer: a next request sent at once is answered on the same connection, one that
 * trickles a header line every 0.5 s is closed (without the deadline, --connection-timeout
 * 300 would let it trickle for as long as it likes: the idle timeout restarts with every
 * line). */
static void test_keepalive_heads(void)
{
    test_daemon d;
    const char *args[] = {"--header-deadline", "1", "--connection-timeout", "300", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    const char *req = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    int fd = connect_to(d.port);
    CHECK(fd >= 0);
    for (int i = 0; i < 3; i++) { /* keep-alive works: three answers on one connection */
        CHECK(send(fd, req, strlen(req), MSG_NOSIGNAL) == (ssize_t)strlen(req));
        long st = read_head(fd, 5000);
        CHECKF(st == 200, "request %d on the connection: %ld", i, st);
        char body[256];
        struct pollfd p = {.fd = fd, .events = POLLIN};
        while (poll(&p, 1, 50) == 1 && recv(fd, body, sizeof body, MSG_DONTWAIT) > 0)
            ; /* the small JSON body */
    }
    const char *head = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    CHECK(send(fd, head, strlen(head), MSG_NOSIGNAL) == (ssize_t)strlen(head));
    double t0 = now_s();
    bool closed = false;
    while (!closed && now_s() - t0 < 8) {
        struct pollfd q = {.fd = fd, .events = POLLIN};
        char c;
        closed = (poll(&q, 1, 0) == 1 && recv(fd, &c, 1, 0) <= 0) ||
                 send(fd, "X-Slow: 1\r\n", 11, MSG_NOSIGNAL) != 11;
        if (!closed) sleep_ms(500);
    }
    double took = now_s() - t0;
    close(fd);
    CHECKF(closed, "a trickling second head still open after %.1f s (deadline 1 s)", took);
    printf("keep-alive: a trickling second head closed after %.1f s (deadline 1 s)\n", took);
    CHECK(daemon_stop(&d) == 0);
}

/* A number from /metrics on base: the sample whose line starts with name and a space (-1 if
 * absent). */
static long long metric(const char *base, const char *name)
{
    test_resp r;
    long long v = -1;
    char key[128];
    snprintf(key, sizeof key, "\n%s ", name);
    if (http_call(base, "GET", "/metrics", NULL, NULL, &r) == 0 && r.status == 200) {
        const char *p = strstr(r.body, key);
        if (p) v = strtoll(p + strlen(key), NULL, 10);
    }
    test_resp_free(&r);
    return v;
}

/* The kinetic memory reservation charges the implicit steppers' clamped automatic n_max: a
 * default msbdf session reserves what one at the clamp does, and a larger n_max_cap (16384
 * once asked for 10 GB and was refused) is accepted and reserves the same. */
static void test_kinetic_reservation(void)
{
    test_daemon d;
    CHECK(daemon_start(&d, NULL, NULL) == 0);
    const char *bodies[] = {
        "{\"model\":\"kinetic\",\"preset\":\"hex\",\"stepper\":\"msbdf\"}",
        "{\"model\":\"kinetic\",\"preset\":\"hex\",\"stepper\":\"msbdf\",\"n_max_cap\":16384}",
        "{\"model\":\"kinetic\",\"preset\":\"hex\",\"stepper\":\"msbdf\",\"n_max_cap\":1048576}",
        "{\"model\":\"kinetic\",\"preset\":\"hex\",\"stepper\":\"msbdf\",\"n_max_cap\":1024}",
    };
    long long res[4];
    for (int i = 0; i < 4; i++) {
        long long m0 = metric(d.url, "foamd_session_memory_bytes");
        test_resp r;
        CHECK(http_call(d.url, "POST", "/v1/sessions", bodies[i], NULL, &r) == 0);
        CHECKF(r.status == 201 && jint(json_object_get(r.json, "diagnostics"), "n_max_cap") == 1024,
               "%s: %ld %.300s", bodies[i], r.status, r.body);
        test_resp_free(&r);
        res[i] = metric(d.url, "foamd_session_memory_bytes") - m0;
    }
    for (int i = 0; i < 3; i++)
        CHECKF(res[i] == res[3], "%s reserves %lld bytes, at the clamp %lld", bodies[i], res[i],
               res[3]);
    CHECKF(res[3] > 0 && res[3] < 256LL << 20, "an msbdf session reserves %lld bytes", res[3]);
    printf("msbdf session reserves %.1f MB whatever n_max_cap\n", (double)res[3] / 1e6);
    CHECK(daemon_stop(&d) == 0);
}

typedef struct waiter {
    const char *url;
    char path[96];
    const char *body;
    long status;
    char stop[32];
    atomic_bool answered; /* read while the call may still wait */
} waiter;

static void *post_and_wait(void *arg)
{
    waiter *w = arg;
    test_resp r;
    w->status = http_call(w->url, "POST", w->path, w->body, NULL, &r) == 0 ? r.status : 0;
    snprintf(w->stop, sizeof w->stop, "%s", r.json ? jstr(r.json, "stop") : "");
    test_resp_free(&r);
    atomic_store(&w->answered, true);
    return NULL;
}

/* With one HTTP worker, waiting steps and cancels hold none: while three steps wait (each
 * would run for minutes) health is answered, and six cancels at once of one step are all
 * answered with the state it stopped at (issue 15: six cancels held the workers for 10 s). */
static void test_waits_hold_no_worker(void)
{
    enum { STEPS = 3, CANCELS = 6 };
    test_daemon d;
    const char *args[] = {"--threads", "1", "--chunk-ruptures", "1000000000000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    waiter steps[STEPS], cancels[CANCELS];
    pthread_t ts[STEPS], tc[CANCELS];
    for (int i = 0; i < STEPS; i++) {
        char id[32];
        create_at(d.url, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":10000000000}", id);
        steps[i] = (waiter){.url = d.url, .body = "{\"ruptures\":4000000000}"};
        snprintf(steps[i].path, sizeof steps[i].path, "/v1/sessions/%s/step", id);
        CHECK(pthread_create(&ts[i], NULL, post_and_wait, &steps[i]) == 0);
    }
    long long running = 0;
    for (double t0 = now_s(); running != STEPS && now_s() - t0 < 10; sleep_ms(5))
        running = metric(d.url, "foamd_operations_running");
    CHECKF(running == STEPS, "%lld steps running, %d expected", running, STEPS);
    test_resp r;
    CHECK(http_call(d.url, "GET", "/v1/health", NULL, NULL, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    for (int i = 0; i < STEPS; i++) /* the steps still wait: health did not wait for them */
        CHECKF(!atomic_load(&steps[i].answered), "step %d answered before its cancel", i);
    /* six cancels of the first step at once */
    char cpath[96];
    snprintf(cpath, sizeof cpath, "%.*s/cancel", (int)(strlen(steps[0].path) - strlen("/step")),
             steps[0].path);
    for (int i = 0; i < CANCELS; i++) {
        cancels[i] = (waiter){.url = d.url, .body = "{}"};
        snprintf(cancels[i].path, sizeof cancels[i].path, "%s", cpath);
        CHECK(pthread_create(&tc[i], NULL, post_and_wait, &cancels[i]) == 0);
    }
    CHECK(http_call(d.url, "GET", "/v1/health", NULL, NULL, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    for (int i = 0; i < CANCELS; i++) {
        pthread_join(tc[i], NULL);
        CHECKF(cancels[i].status == 200, "cancel %d: %ld", i, cancels[i].status);
    }
    pthread_join(ts[0], NULL);
    CHECKF(steps[0].status == 200 && strcmp(steps[0].stop, "cancelled") == 0, "step: %ld %s",
           steps[0].status, steps[0].stop);
    for (int i = 1; i < STEPS; i++) { /* the others: cancelled in turn, answered */
        char p[96];
        snprintf(p, sizeof p, "%.*s/cancel", (int)(strlen(steps[i].path) - strlen("/step")),
                 steps[i].path);
        CHECK(http_call(d.url, "POST", p, "{}", NULL, &r) == 0 && r.status == 200);
        test_resp_free(&r);
        pthread_join(ts[i], NULL);
        CHECKF(steps[i].status == 200 && strcmp(steps[i].stop, "cancelled") == 0, "step %d: %ld", i,
               steps[i].status);
    }
    CHECK(daemon_stop(&d) == 0);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) {
        fprintf(stderr, "could not start foamd\n");
        return 1;
    }
    test_invalid_utf8();
    test_nul_bytes();
    test_huge_numbers();
    test_browser_guards();
    test_expect_continue();
    test_number_text();
    test_descending_histogram();
    test_create_abandoned();
    CHECK(daemon_stop(&D) == 0);
    test_busy_is_409();
    test_network_cell_limit();
    test_snapshot_budget();
    test_slow_clients();
    test_slow_headers();
    test_keepalive_heads();
    test_kinetic_reservation();
    test_waits_hold_no_worker();
    return TEST_DONE();
}

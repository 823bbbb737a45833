/* test_budgets.c -- heavy answers against a real foamd, as a hostile client would ask for
 * them: readers that send a GET and never read. The daemon's resident memory (VmRSS from
 * /proc/PID/status) stays within --memory-budget + 64 MB + 1 MB per open connection; an
 * ensemble result is one text shared by its readers; a series is built off the HTTP workers
 * (health is answered while it is built, with one worker), once for its concurrent readers,
 * counted against the budget while it is held, bounded by --max-renders. */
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

#define MB (1024.0 * 1024.0)

/* The daemon's resident memory in bytes (VmRSS), or -1. */
static double rss_bytes(pid_t pid)
{
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
    FILE *f = fopen(path, "r");
    double v = -1;
    while (f && fgets(line, sizeof line, f))
        if (strncmp(line, "VmRSS:", 6) == 0) v = 1024.0 * strtod(line + 6, NULL);
    if (f) fclose(f);
    return v;
}

/* The memory reserved from the budget, from /metrics (-1 if absent). */
static long long reserved_bytes(const char *base)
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

/* A connection that sends GET path and reads nothing (a small receive buffer, so that the
 * answer stays in the server). -1 on failure. */
static int stalled_get(int port, const char *path)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int small = 4096;
    if (fd < 0) return -1;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    char req[256];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", path);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) || send(fd, req, (size_t)n, 0) != n) {
        close(fd);
        return -1;
    }
    return fd;
}

/* True if fd has bytes to read within ms milliseconds. */
static bool readable(int fd, int ms)
{
    struct pollfd p = {.fd = fd, .events = POLLIN};
    return poll(&p, 1, ms) == 1;
}

static void ensemble_done(const char *base, const char *id)
{
    char path[96];
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    for (int i = 0; i < 60000; i++) { /* a bound on the wait, not a timing check */
        test_resp r;
        CHECK(http_call(base, "GET", path, NULL, NULL, &r) == 0);
        bool done = r.json && strcmp(jstr(r.json, "state"), "done") == 0;
        bool over = r.json && strcmp(jstr(r.json, "state"), "running") != 0 &&
                    strcmp(jstr(r.json, "state"), "queued") != 0;
        test_resp_free(&r);
        if (done) return;
        CHECKF(!over, "ensemble %s ended but not done", id);
        if (over) return;
        sleep_ms(10);
    }
}

#define STALLED 20

/* 20 readers of a paths result that never read: one text for them all. */
static void test_result_readers(void)
{
    test_daemon d;
    const char *args[] = {"--memory-budget", "200000000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/ensembles",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":200,\"replicas\":100,"
                    "\"seed\":5,\"times\":{\"every\":0.0025,\"from\":0,\"to\":0.9975},\"K\":12,"
                    "\"paths\":true}",
                    NULL, &r) == 0);
    CHECKF(r.status == 202, "create: %ld %s", r.status, r.body);
    char id[32], path[96];
    snprintf(id, sizeof id, "%s", r.json ? jstr(r.json, "id") : "");
    test_resp_free(&r);
    ensemble_done(d.url, id);
    snprintf(path, sizeof path, "/v1/ensembles/%s/result", id);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
    size_t len = r.len;
    CHECK(r.json && json_array_size(json_object_get(r.json, "paths")) == 100);
    test_resp_free(&r);
    double rss0 = rss_bytes(d.pid);
    int fds[STALLED];
    for (int i = 0; i < STALLED; i++)
        CHECK((fds[i] = stalled_get(d.port, path)) >= 0);
    for (int i = 0; i < STALLED; i++) /* each is being answered */
        CHECK(readable(fds[i], 30000));
    double rss1 = rss_bytes(d.pid);
    /* a copy for each reader would be 20 x the text */
    CHECKF(rss1 - rss0 < 2.0 * (double)len + 32 * MB,
           "RSS %.0f MB with %d stalled readers of a %.1f MB result, %.0f MB before", rss1 / MB,
           STALLED, (double)len / MB, rss0 / MB);
    CHECKF(rss1 <= 200e6 + 64 * MB + STALLED * MB, "RSS %.0f MB over the budget", rss1 / MB);
    printf("result of %.1f MB, %d stalled readers: RSS %.0f -> %.0f MB\n", (double)len / MB,
           STALLED, rss0 / MB, rss1 / MB);
    /* deleted while they stall: the stream of bytes they get is still the text's */
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    CHECK(http_call(d.url, "DELETE", path, NULL, NULL, &r) == 0 && r.status == 204);
    test_resp_free(&r);
    for (int i = 0; i < STALLED; i++)
        close(fds[i]);
    CHECK(daemon_stop(&d) == 0);
}

/* A meanfield session of 10^5 cells recording 10^4 times, stepped through them: a series of
 * about 20 MB of JSON. */
static void big_series(const char *base, char *id)
{
    create_at(base,
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":3,"
              "\"record\":{\"every\":0.0001,\"to\":0.9999,\"K\":100}}",
              id);
    CHECK(step_at(base, id, "{\"until_time\":0.9999}") == 200);
}

/* With one HTTP worker, health is answered while a series is being built; readers that
 * stall share one text, which is counted against the budget until they are gone. */
static void test_series_off_worker(void)
{
    test_daemon d;
    const char *args[] = {"--threads", "1", "--max-ensemble-times", "100000", "--memory-budget",
                          "200000000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    char id[32], path[96];
    big_series(d.url, id);
    snprintf(path, sizeof path, "/v1/sessions/%s/series", id);
    long long m0 = reserved_bytes(d.url);
    double rss0 = rss_bytes(d.pid);
    int fds[STALLED];
    fds[0] = stalled_get(d.port, path);
    CHECK(fds[0] >= 0);
    /* the one worker is free while the series is built: health answers first */
    test_resp r;
    CHECK(http_call(d.url, "GET", "/v1/health", NULL, NULL, &r) == 0 && r.status == 200);
    test_resp_free(&r);
    CHECK(!readable(fds[0], 0));
    for (int i = 1; i < STALLED; i++)
        CHECK((fds[i] = stalled_get(d.port, path)) >= 0);
    for (int i = 0; i < STALLED; i++)
        CHECK(readable(fds[i], 60000));
    long long held = reserved_bytes(d.url);
    double rss1 = rss_bytes(d.pid);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
    size_t len = r.len;
    CHECK(r.json && jint(r.json, "points") == 10000);
    test_resp_free(&r);
    CHECKF(held >= m0 + (long long)len, "reserved %lld with the series held, %lld before", held,
           m0);
    CHECKF(rss1 - rss0 < 2.0 * (double)len + 32 * MB,
           "RSS %.0f MB with %d stalled readers of a %.1f MB series, %.0f MB before", rss1 / MB,
           STALLED, (double)len / MB, rss0 / MB);
    CHECKF(rss1 <= 200e6 + 64 * MB + STALLED * MB, "RSS %.0f MB over the budget", rss1 / MB);
    printf("series of %.1f MB, %d stalled readers: RSS %.0f -> %.0f MB, reserved +%lld\n",
           (double)len / MB, STALLED, rss0 / MB, rss1 / MB, held - m0);
    for (int i = 0; i < STALLED; i++)
        close(fds[i]);
    long long after = -1;
    for (int i = 0; i < 3000 && after != m0; i++) { /* the readers' bytes come back */
        sleep_ms(10);
        after = reserved_bytes(d.url);
    }
    CHECKF(after == m0, "reserved %lld after the readers left, %lld before", after, m0);
    /* the CSV is the same points */
    snprintf(path, sizeof path, "/v1/sessions/%s/series?format=csv", id);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
    size_t rows = 0;
    for (size_t i = 0; i < r.len; i++)
        rows += r.body[i] == '\n';
    CHECKF(rows == 10001, "%zu CSV lines", rows);
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
}

/* --max-renders 1: a second answer asked for while one is built is 503 with Retry-After;
 * a series larger than the budget left is 503 before anything is built. */
static void test_render_limits(void)
{
    test_daemon d;
    const char *args[] = {"--max-renders", "1", "--max-ensemble-times", "100000", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    char id[32], path[96];
    big_series(d.url, id);
    snprintf(path, sizeof path, "/v1/sessions/%s/series", id);
    int fd = stalled_get(d.port, path);
    CHECK(fd >= 0);
    sleep_ms(50); /* its head is read first */
    snprintf(path, sizeof path, "/v1/sessions/%s/series?format=csv", id);
    test_resp r;
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0);
    bool building = !readable(fd, 0); /* still built when the second was refused */
    if (building) {
        check_problem(&r, 503, "a second answer over max-renders");
        CHECK(strstr(r.headers, "Retry-After: ") != NULL);
    } else {
        printf("the first series was built before the second was asked for: not checked\n");
    }
    test_resp_free(&r);
    CHECK(readable(fd, 60000));
    close(fd);
    CHECK(daemon_stop(&d) == 0);

    /* a budget the session fits in, its series' answer not */
    const char *tight[] = {"--memory-budget", "30000000", NULL};
    CHECK(daemon_start(&d, tight, NULL) == 0);
    create_at(d.url,
              "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,\"seed\":3,"
              "\"record\":{\"every\":0.0001,\"to\":0.9999,\"K\":100}}",
              id);
    CHECK(id[0] && step_at(d.url, id, "{\"until_time\":0.9999}") == 200);
    snprintf(path, sizeof path, "/v1/sessions/%s/series", id);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0);
    check_problem(&r, 503, "series over the budget");
    CHECK(r.json && strstr(jstr(r.json, "detail"), "memory-budget = 30000000") != NULL);
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
}

/* A picture over the budget: the 503 names its size (it was read after the buffer was
 * freed: "0 bytes"). */
static void test_snapshot_over_budget(void)
{
    const char *body = "{\"model\":\"network\",\"preset\":\"hex\",\"cells\":20000,"
                       "\"seed\":9,\"geometry\":true}";
    test_daemon d;
    CHECK(daemon_start(&d, NULL, NULL) == 0);
    char id[32], path[96];
    create_at(d.url, body, id);
    long long held = reserved_bytes(d.url);
    snprintf(path, sizeof path, "/v1/sessions/%s/snapshot.svg", id);
    test_resp r;
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0 && r.status == 200);
    size_t svg = r.len;
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
    char budget[32], want[64];
    snprintf(budget, sizeof budget, "%lld", held + (long long)svg / 2);
    const char *args[] = {"--memory-budget", budget, NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    create_at(d.url, body, id);
    snprintf(path, sizeof path, "/v1/sessions/%s/snapshot.svg", id);
    CHECK(http_call(d.url, "GET", path, NULL, NULL, &r) == 0);
    check_problem(&r, 503, "picture over the budget");
    snprintf(want, sizeof want, "the picture (%zu bytes)", svg);
    CHECKF(r.json && strstr(jstr(r.json, "detail"), want), "detail: %.200s",
           r.json ? jstr(r.json, "detail") : "");
    test_resp_free(&r);
    CHECK(daemon_stop(&d) == 0);
}

/* A count of times too large to list is given as its magnitude. */
static void test_huge_time_count(void)
{
    CHECK(daemon_start(&D, NULL, NULL) == 0);
    test_resp r = call("POST", "/v1/ensembles",
                       "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,"
                       "\"replicas\":1,\"times\":{\"from\":0,\"to\":1,\"every\":1e-300}}");
    check_problem(&r, 413, "every 1e-300");
    const char *detail = r.json ? jstr(r.json, "detail") : "";
    CHECKF(strlen(detail) < 80 && strstr(detail, "about 1e+300 times"), "detail: %.400s", detail);
    test_resp_free(&r);
    r = call("POST", "/v1/ensembles",
             "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,\"replicas\":1,"
             "\"times\":{\"from\":0,\"to\":1e9,\"every\":1e-300}}"); /* 1e9: the largest time */
    check_problem(&r, 413, "an infinite count");
    CHECK(r.json && strstr(jstr(r.json, "detail"), "more than 1e308 times"));
    test_resp_free(&r);
    CHECK(daemon_stop(&D) == 0);
}

/* A connection that sends POST path with body and reads nothing yet. -1 on failure. */
static int raw_post(int port, const char *path, const char *body)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    char req[1024];
    int n = snprintf(req, sizeof req,
                     "POST %s HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                     "Content-Length: %zu\r\n\r\n%s",
                     path, strlen(body), body);
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a) ||
        send(fd, req, (size_t)n, 0) != n) {
        if (fd >= 0) close(fd);
        return -1;
    }
    return fd;
}

/* A state's "state" member after polling until it is not queued or running (at most ~30 s,
 * a bound on the wait, not a timing check). */
static void wait_state(const char *base, const char *path, char *st, size_t cap)
{
    snprintf(st, cap, "gone");
    for (int i = 0; i < 3000; i++) {
        test_resp r;
        if (http_call(base, "GET", path, NULL, NULL, &r) == 0 && r.json)
            snprintf(st, cap, "%s", jstr(r.json, "state"));
        test_resp_free(&r);
        if (strcmp(st, "queued") && strcmp(st, "running")) return;
        sleep_ms(10);
    }
}

/* A foam build (10^5 Voronoi sites and 100 Lloyd iterations: 101 diagrams) is an operation:
 * it counts in --max-operations, and SIGTERM stops it between two iterations: the daemon
 * exits within a few diagrams' time (measured first, with "lloyd": 1), not a hundred, the
 * create answered 503. An ensemble cancelled while its replica's foam is being built ends as
 * promptly. */
static void test_builds_stop(void)
{
    const char *slow = "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":100000,"
                       "\"lloyd\":100}";
    test_daemon d;
    const char *args[] = {"--max-operations", "1", NULL};
    CHECK(daemon_start(&d, args, NULL) == 0);
    char id[32];
    double t2 = now_s(); /* two diagrams */
    create_at(d.url, "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":100000,\"lloyd\":1}",
              id);
    t2 = now_s() - t2;
    double bound = 5 * t2 + 2; /* the build in flight, one more diagram, the shutdown */
    create_at(d.url, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", id);
    int fd = raw_post(d.port, "/v1/sessions", slow);
    CHECK(fd >= 0);
    long st = -1;
    for (int i = 0; i < 500 && st != 503; i++) { /* once the build has started */
        st = step_at(d.url, id, "{\"ruptures\":10}");
        if (st != 503) sleep_ms(10);
    }
    CHECKF(st == 503, "a step beside a build with --max-operations 1: %ld", st);
    double t0 = now_s();
    CHECK(daemon_stop(&d) == 0);
    double dt = now_s() - t0;
    CHECKF(dt < bound, "SIGTERM during a build: the daemon took %.1f s to exit (bound %.1f s)", dt,
           bound);
    char reply[2048] = "";
    ssize_t n = readable(fd, 1000) ? recv(fd, reply, sizeof reply - 1, 0) : -1;
    if (n > 0) reply[n] = '\0';
    CHECKF(strncmp(reply, "HTTP/1.1 503", 12) == 0 && strstr(reply, "stopping"),
           "the create's answer: %.200s", reply);
    close(fd);
    printf("SIGTERM during a Lloyd build: exit after %.2f s (two diagrams take %.2f s)\n", dt, t2);

    CHECK(daemon_start(&d, NULL, NULL) == 0);
    test_resp r;
    CHECK(http_call(d.url, "POST", "/v1/ensembles",
                    "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":100000,"
                    "\"lloyd\":100,\"replicas\":2,\"times\":[0]}",
                    NULL, &r) == 0);
    CHECKF(r.status == 202, "create: %ld", r.status);
    char path[96], state[32];
    snprintf(path, sizeof path, "/v1/ensembles/%s", r.json ? jstr(r.json, "id") : "");
    test_resp_free(&r);
    sleep_ms(300); /* its first replica's foam is being built */
    char cancel[128];
    snprintf(cancel, sizeof cancel, "%s/cancel", path);
    t0 = now_s();
    CHECK(http_call(d.url, "POST", cancel, "{}", NULL, &r) == 0 && r.status == 202);
    test_resp_free(&r);
    wait_state(d.url, path, state, sizeof state);
    dt = now_s() - t0;
    CHECKF(strcmp(state, "cancelled") == 0 && dt < bound,
           "ensemble cancelled during a build: %s after %.1f s (bound %.1f s)", state, dt, bound);
    printf("ensemble cancelled during a Lloyd build: cancelled after %.2f s\n", dt);
    CHECK(daemon_stop(&d) == 0);
}

int main(void)
{
    test_builds_stop();
    test_huge_time_count();
    test_snapshot_over_budget();
    test_result_readers();
    test_series_off_worker();
    test_render_limits();
    return TEST_DONE();
}

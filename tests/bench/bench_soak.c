/* bench_soak.c -- a long mixed workload against a foamd it starts itself: several client threads
 * create sessions of every model, step them, query them (session, histogram, gel, series,
 * statistics, snapshot), open and close their event streams and delete them; one client also
 * runs small ensembles to the end. Every request has one right answer (each client holds its
 * own sessions and waits for each step), so any other status is an error. Per interval it
 * prints the requests done by kind, the errors, the daemon's RSS (/proc/PID/status) and the
 * sessions it holds; at the end a verdict on the RSS between the second interval and the end.
 *
 * One more client is hostile: it records a large series (about 11 MB of JSON) and has
 * HOSTILE_READERS connections ask for that series, its CSV and the session list and never
 * read, a few seconds at a time. A prober asks for health and steps a small session of its
 * own every PROBE_MS. Each line also gives the largest RSS seen against the daemon's
 * --memory-budget (BUDGET) + 64 MB + 1 MB per connection the benchmark may hold open, and
 * the prober's p99 latencies; the verdicts at the end say whether RSS stayed within that bound
 * (for a plain build: an ASan build's RSS is several times larger), health p99 under 50 ms and
 * the small step within 2 s.
 * Meant for an ASan build of foamd (leaks are reported when it exits; exit status 1 then).
 * Usage: bench_soak FOAMD [SECONDS [CLIENTS [INTERVAL]]]   (default 600 4 60) */
#define _GNU_SOURCE /* memmem */
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench/wire.h"
#include "spawn.h"

#define MAX_CLIENTS 64
#define MAX_INTERVALS 10000
#define EVENT_WAIT_MS 10000 /* bound on the wait for an event stream's head */
#define BUDGET 200000000    /* foamd's --memory-budget */
#define HOSTILE_READERS 16  /* stalled readers the hostile client holds at a time */
#define PROBE_MS 20         /* between two of the prober's requests */
#define MAX_PROBES 200000

/* The kinds of request counted. */
enum { K_CREATE, K_STEP, K_QUERY, K_EVENTS, K_DELETE, K_ENSEMBLE, K_HOSTILE, NKINDS };
static const char *const kind_name[NKINDS] = {"create", "step",     "query",  "events",
                                              "delete", "ensemble", "hostile"};

static int port;
static atomic_bool stopping;
static atomic_ulong done[NKINDS];
static atomic_ulong errors;

/* An answer that was not the one expected: counted, and the first few printed. */
static void error(const char *what, const char *path, int st, const char *body)
{
    unsigned long n = atomic_fetch_add(&errors, 1);
    if (n < 20)
        fprintf(stderr, "soak: error: %s %s: status %d %.300s\n", what, path, st, body ? body : "");
}

/* One request on a fresh connection (so connections are opened and closed all along). */
static int call(const char *method, const char *path, const char *body, char *out, size_t cap)
{
    int fd = wire_connect("127.0.0.1", port);
    if (fd < 0) return -1;
    int st = wire_request(fd, method, path, body, out, cap);
    close(fd);
    return st;
}

/* call, counted under kind; true if the status is want. */
static bool expect(int kind, const char *method, const char *path, const char *body, int want,
                   char *out, size_t cap)
{
    static __thread char local[1 << 16];
    if (!out) out = local, cap = sizeof local;
    out[0] = '\0';
    int st = call(method, path, body, out, cap);
    /* every heavy answer's slot taken (the hostile client's series): retry, as told */
    for (int i = 0; i < 100 && st == 503 && strstr(out, "max-renders"); i++) {
        usleep(100000);
        st = call(method, path, body, out, cap);
    }
    atomic_fetch_add(&done[kind], 1);
    if (st != want) {
        error(method, path, st, out);
        return false;
    }
    return true;
}

/* GET path over HTTP/1.0 on a fresh connection, counted under kind: the head is read, then
 * the rest of the answer until the server closes (whole, any size) or, for an event stream
 * (whole = false), nothing more: the client closes it. True if the status is 200. */
static bool get_raw(int kind, const char *path, bool whole)
{
    char req[256], buf[4096];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n", path);
    int fd = wire_connect("127.0.0.1", port);
    size_t got = 0;
    int st = -1;
    bool ok = fd >= 0 && send(fd, req, (size_t)n, MSG_NOSIGNAL) == n;
    while (ok) {
        struct pollfd p = {fd, POLLIN, 0};
        char *dst = got + 1 < sizeof buf ? buf + got : buf; /* past the head: drop the bytes */
        size_t room = got + 1 < sizeof buf ? sizeof buf - 1 - got : sizeof buf - 1;
        ssize_t k = poll(&p, 1, EVENT_WAIT_MS) == 1 ? read(fd, dst, room) : -1;
        if (k < 0) ok = false;
        if (k <= 0) break;
        if (got + 1 < sizeof buf) {
            buf[got + (size_t)k] = '\0';
            if (st < 0 && memmem(buf, got + (size_t)k, "\r\n\r\n", 4))
                st = strncmp(buf, "HTTP/1.", 7) == 0 ? atoi(buf + 9) : 0;
        }
        got += (size_t)k;
        if (st >= 0 && !whole) break;
    }
    if (fd >= 0) close(fd);
    atomic_fetch_add(&done[kind], 1);
    if (!ok || st != 200) {
        error("GET", path, ok ? st : -1, got < sizeof buf ? buf : "");
        return false;
    }
    return true;
}

/* The value of "key":"..." in json (an id), or "" */
static void string_field(const char *json, const char *key, char *out, size_t cap)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\":\"", key);
    const char *p = strstr(json, pat);
    const char *e = p ? strchr(p + strlen(pat), '"') : NULL;
    if (!e) {
        out[0] = '\0';
        return;
    }
    p += strlen(pat);
    snprintf(out, cap, "%.*s", (int)(e - p), p);
}

/* What one round of a client does with a model: create, steps, queries, a stream, delete. */
typedef struct plan {
    const char *create; /* the request body, with %u for the seed */
    const char *steps[3];
    bool statistics, snapshot; /* the model answers these */
} plan;

static const plan plans[] = {
    {"{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":20000,\"seed\":%u,"
     "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8}}",
     {"{\"ruptures\":3000}", "{\"until_time\":0.5}", "{\"ruptures\":1}"},
     false,
     false},
    {"{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":3000,\"seed\":%u,\"geometry\":true,"
     "\"record\":{\"every\":0.2,\"to\":0.8,\"K\":8}}",
     {"{\"ruptures\":500}", "{\"until_time\":0.4}", "{\"ruptures\":7}"},
     true,
     true},
    {"{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000000,\"seed\":%u,"
     "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8}}",
     {"{\"until_time\":0.3}", "{\"until_time\":0.6}", "{\"ruptures\":1000}"},
     false,
     false},
};
#define NPLANS (sizeof plans / sizeof plans[0])

static void session_round(const plan *pl, unsigned seed, bool snapshot)
{
    char body[512], out[1 << 16], id[64], base[96], path[160];
    snprintf(body, sizeof body, pl->create, seed);
    if (!expect(K_CREATE, "POST", "/v1/sessions", body, 201, out, sizeof out)) return;
    string_field(out, "id", id, sizeof id);
    snprintf(base, sizeof base, "/v1/sessions/%s", id);
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s/step", base);
        expect(K_STEP, "POST", path, pl->steps[i], 200, NULL, 0);
        static const char *const q[] = {"", "/histogram", "/gel", "/series", "/series?format=csv"};
        for (size_t k = 0; k < sizeof q / sizeof q[0]; k++) {
            snprintf(path, sizeof path, "%s%s", base, q[k]);
            expect(K_QUERY, "GET", path, NULL, 200, NULL, 0);
        }
        if (pl->statistics) {
            snprintf(path, sizeof path, "%s/statistics", base);
            expect(K_QUERY, "GET", path, NULL, 200, NULL, 0);
        }
        if (pl->snapshot && snapshot) {
            snprintf(path, sizeof path, "%s/snapshot.svg", base);
            get_raw(K_QUERY, path, true);
        }
        snprintf(path, sizeof path, "%s/events", base);
        get_raw(K_EVENTS, path, false);
    }
    expect(K_DELETE, "DELETE", base, NULL, 204, NULL, 0);
}

/* A small ensemble run to its end: created, polled, its result read, deleted. */
static void ensemble_round(unsigned seed)
{
    char body[256], out[1 << 16], id[64], path[160];
    snprintf(body, sizeof body,
             "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":2000,\"replicas\":4,"
             "\"seed\":%u,\"times\":[0,0.3,0.6,0.9],\"K\":8}",
             seed);
    if (!expect(K_ENSEMBLE, "POST", "/v1/ensembles", body, 202, out, sizeof out)) return;
    string_field(out, "id", id, sizeof id);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    for (int i = 0; i < 6000; i++) { /* at most a minute */
        if (!expect(K_ENSEMBLE, "GET", path, NULL, 200, out, sizeof out)) return;
        if (!strstr(out, "\"state\":\"queued\"") && !strstr(out, "\"state\":\"running\"")) break;
        usleep(10000);
    }
    if (!strstr(out, "\"state\":\"done\"")) error("GET", path, 200, out);
    snprintf(path, sizeof path, "/v1/ensembles/%s/result", id);
    expect(K_ENSEMBLE, "GET", path, NULL, 200, NULL, 0);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    expect(K_ENSEMBLE, "DELETE", path, NULL, 204, NULL, 0);
}

static void *client(void *arg)
{
    unsigned k = (unsigned)(uintptr_t)arg, round = 0;
    while (!atomic_load(&stopping)) {
        session_round(&plans[(k + round) % NPLANS], 1000 * k + round, k == 0);
        if (k == 0) ensemble_round(round);
        round++;
    }
    return NULL;
}

/* ---- the hostile client and the prober ---- */

/* A connection that sends GET path and never reads (a small receive buffer keeps the answer
 * in the server); -1 on failure. */
static int stalled_get(const char *path)
{
    int fd = wire_connect("127.0.0.1", port);
    int small = 4096;
    char req[256];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", path);
    if (fd < 0) return -1;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    if (send(fd, req, (size_t)n, MSG_NOSIGNAL) != n) {
        close(fd);
        return -1;
    }
    return fd;
}

static void *hostile(void *arg)
{
    (void)arg;
    char out[1 << 16], id[64], base[96], path[160];
    for (unsigned round = 0; !atomic_load(&stopping); round++) {
        char body[256];
        snprintf(body, sizeof body,
                 "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":%u,"
                 "\"record\":{\"every\":0.0001,\"to\":0.9999,\"K\":100}}",
                 round);
        if (!expect(K_HOSTILE, "POST", "/v1/sessions", body, 201, out, sizeof out)) {
            sleep(1);
            continue;
        }
        string_field(out, "id", id, sizeof id);
        snprintf(base, sizeof base, "/v1/sessions/%s", id);
        snprintf(path, sizeof path, "%s/step", base);
        expect(K_HOSTILE, "POST", path, "{\"until_time\":0.9999}", 200, NULL, 0);
        int fds[HOSTILE_READERS];
        for (int i = 0; i < HOSTILE_READERS; i++) {
            static const char *const q[] = {"/series", "/series?format=csv", ""};
            if (i % 3 == 2)
                snprintf(path, sizeof path, "/v1/sessions");
            else
                snprintf(path, sizeof path, "%s%s", base, q[i % 3]);
            fds[i] = stalled_get(path);
            atomic_fetch_add(&done[K_HOSTILE], 1);
        }
        for (int i = 0; i < 30 && !atomic_load(&stopping); i++)
            usleep(100000);
        for (int i = 0; i < HOSTILE_READERS; i++)
            if (fds[i] >= 0) close(fds[i]);
        expect(K_HOSTILE, "DELETE", base, NULL, 204, NULL, 0);
    }
    return NULL;
}

/* The prober's latencies, in seconds. */
static double health_s[MAX_PROBES], step_s[MAX_PROBES];
static atomic_size_t nhealth, nstep;

static double p99(double *v, size_t n)
{
    if (n == 0) return 0;
    double *c = malloc(n * sizeof *c);
    if (!c) return -1;
    memcpy(c, v, n * sizeof *c);
    for (size_t i = 1; i < n; i++) /* insertion sort: a few thousand */
        for (size_t j = i; j > 0 && c[j - 1] > c[j]; j--) {
            double t = c[j];
            c[j] = c[j - 1];
            c[j - 1] = t;
        }
    double r = c[(size_t)(0.99 * (double)(n - 1))];
    free(c);
    return r;
}

static void *prober(void *arg)
{
    (void)arg;
    char out[4096], id[64], path[160];
    if (call("POST", "/v1/sessions", "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}",
             out, sizeof out) != 201)
        return NULL;
    string_field(out, "id", id, sizeof id);
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    while (!atomic_load(&stopping)) {
        double t = wire_now();
        int st = call("GET", "/v1/health", NULL, out, sizeof out);
        size_t k = atomic_load(&nhealth);
        if (st == 200 && k < MAX_PROBES)
            health_s[k] = wire_now() - t, atomic_store(&nhealth, k + 1);
        if (st != 200) error("GET", "/v1/health", st, out);
        t = wire_now();
        st = call("POST", path, "{\"ruptures\":1}", out, sizeof out);
        k = atomic_load(&nstep);
        if (st == 200 && k < MAX_PROBES) step_s[k] = wire_now() - t, atomic_store(&nstep, k + 1);
        /* an absorbed session (all but 2 cells gone) refuses nothing: steps stay 200 */
        if (st != 200) error("POST", path, st, out);
        usleep(PROBE_MS * 1000);
    }
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    call("DELETE", path, NULL, out, sizeof out);
    return NULL;
}

/* ---- the daemon, and what is measured of it ---- */

static pid_t start_foamd(const char *foamd)
{
    static const char *const args[] = {"--memory-budget", "200000000", "--max-ensemble-times",
                                       "100000", NULL};
    return foamd_spawn(foamd, args, &port, NULL);
}

/* The daemon's resident set in KiB, from /proc/PID/status (-1 if unreadable). */
static long rss_kib(pid_t pid)
{
    char file[64], line[256];
    snprintf(file, sizeof file, "/proc/%d/status", (int)pid);
    FILE *f = fopen(file, "r");
    long kib = -1;
    while (f && fgets(line, sizeof line, f))
        if (strncmp(line, "VmRSS:", 6) == 0) kib = strtol(line + 6, NULL, 10);
    if (f) fclose(f);
    return kib;
}

/* Sessions the daemon holds now (GET /v1/sessions), -1 on failure. */
static long sessions_held(void)
{
    static char out[1 << 16];
    if (call("GET", "/v1/sessions", NULL, out, sizeof out) != 200) return -1;
    long n = 0;
    for (const char *p = out; (p = strstr(p, "\"id\":\"")); p += 6)
        n++;
    return n;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_soak FOAMD [SECONDS [CLIENTS [INTERVAL]]]\n");
        return 2;
    }
    double seconds = argc > 2 ? atof(argv[2]) : 600;
    int clients = argc > 3 ? atoi(argv[3]) : 4;
    double interval = argc > 4 ? atof(argv[4]) : 60;
    if (seconds <= 0 || clients < 1 || clients > MAX_CLIENTS || interval <= 0 ||
        seconds / interval > MAX_INTERVALS) {
        fprintf(stderr, "bench_soak: SECONDS > 0, 1 <= CLIENTS <= %d, INTERVAL > 0\n", MAX_CLIENTS);
        return 2;
    }
    signal(SIGPIPE, SIG_IGN);
    pid_t pid = start_foamd(argv[1]);
    if (pid < 0) {
        fprintf(stderr, "bench_soak: %s did not start\n", argv[1]);
        return 1;
    }
    printf("soak: %s on port %d, %d clients, %.0f s, a line every %.0f s\n", argv[1], port, clients,
           seconds, interval);
    printf("%6s", "t_s");
    for (int k = 0; k < NKINDS; k++)
        printf(" %9s", kind_name[k]);
    printf(" %7s %10s %8s %10s %9s %9s\n", "errors", "rss_kib", "sessions", "bound_kib", "health99",
           "step99");
    /* the connections the benchmark may hold at once: each client's, the hostile readers and
     * the hostile and the prober's own */
    long bound_kib =
        (BUDGET + (64L << 20) + (long)(clients + HOSTILE_READERS + 2) * (1L << 20)) / 1024;
    long rss_max = 0;
    pthread_t th[MAX_CLIENTS + 2];
    for (int i = 0; i < clients; i++)
        pthread_create(&th[i], NULL, client, (void *)(uintptr_t)i);
    pthread_create(&th[clients], NULL, hostile, NULL);
    pthread_create(&th[clients + 1], NULL, prober, NULL);
    double t0 = wire_now();
    unsigned long last[NKINDS] = {0};
    bool gone = false;
    int st = 0;
    long rss_second = -1, rss_end = -1;
    for (int line = 1; wire_now() - t0 < seconds; line++) {
        double until = t0 + (line * interval < seconds ? line * interval : seconds);
        while (wire_now() < until && !gone)
            if (waitpid(pid, &st, WNOHANG) == pid)
                gone = true; /* the daemon died: the clients stop, the run fails */
            else
                usleep(100000);
        if (gone) {
            printf("soak: foamd exited during the run (%s %d)\n",
                   WIFEXITED(st) ? "status" : "signal",
                   WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st));
            break;
        }
        long rss = rss_kib(pid);
        printf("%6.0f", wire_now() - t0);
        for (int k = 0; k < NKINDS; k++) {
            unsigned long d = atomic_load(&done[k]);
            printf(" %9lu", d - last[k]);
            last[k] = d;
        }
        if (rss > rss_max) rss_max = rss;
        printf(" %7lu %10ld %8ld %10ld %7.1fms %7.1fms\n", atomic_load(&errors), rss,
               sessions_held(), bound_kib, 1e3 * p99(health_s, atomic_load(&nhealth)),
               1e3 * p99(step_s, atomic_load(&nstep)));
        fflush(stdout);
        if (line == 2) rss_second = rss;
        rss_end = rss;
    }
    atomic_store(&stopping, true);
    for (int i = 0; i < clients + 2; i++)
        pthread_join(th[i], NULL);
    long held = gone ? -1 : sessions_held();
    if (!gone) {
        kill(pid, SIGTERM);
        waitpid(pid, &st, 0);
    }
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    unsigned long total = 0;
    for (int k = 0; k < NKINDS; k++)
        total += atomic_load(&done[k]);
    printf("soak: %lu requests, %lu errors, %ld sessions held after the clients stopped, foamd "
           "exit %d\n",
           total, atomic_load(&errors), held, code);
    if (rss_second > 0 && !gone) {
        double growth = (double)(rss_end - rss_second) / (double)rss_second;
        printf("soak: RSS %ld KiB after interval 2, %ld KiB at the end: %+.1f%% (%s)\n", rss_second,
               rss_end, 100 * growth, growth < 0.05 ? "flat" : "GROWING");
    } else {
        printf("soak: fewer than 2 intervals, no RSS verdict\n");
    }
    double h99 = p99(health_s, atomic_load(&nhealth)), s99 = p99(step_s, atomic_load(&nstep));
    bool rss_ok = rss_max <= bound_kib, fair = h99 < 0.05 && s99 < 2;
    printf("soak: largest RSS %ld KiB, bound %ld KiB (budget + 64 MB + 1 MB a connection): %s\n",
           rss_max, bound_kib, rss_ok ? "within" : "OVER");
    printf("soak: health p99 %.1f ms (goal < 50), a small step's p99 %.1f ms (goal < 2000): %s\n",
           1e3 * h99, 1e3 * s99, fair ? "met" : "MISSED");
    /* the verdicts are figures (an ASan build's RSS is several times a plain one's): the exit
     * status is the errors', the sessions left's and the daemon's */
    return atomic_load(&errors) || held != 0 || code != 0 ? 1 : 0;
}

/* test_alloc_server.c -- the allocation-failure sweep of the server's request paths: the server
 * runs in this process (lifecycle.c, on a loopback port) and, for each request path (create
 * and step of every model, the queries, ensembles, event streams, and create and step with
 * --data-dir), the k-th allocation after the request is sent fails, for k = 1, 2, ... until
 * the request no longer reaches k allocations. Each failure must be answered 503 with the
 * out-of-memory problem, or the connection closed; the server stays up; the state stays
 * consistent (a session created or not as answered, a step applied or not as answered,
 * a query then answers as before); at the end, after an orderly shutdown, every block is
 * freed (and, with --data-dir, a restart restores what was answered).
 *
 * The program is linked with -Wl,--wrap for malloc, calloc, realloc, aligned_alloc,
 * posix_memalign and free (CMakeLists.txt), so the server's and the core's allocations go
 * through the wrappers of alloc_fail.h; jansson's and SQLite's allocators are pointed at them too.
 * libmicrohttpd's own allocations are not seen. The test's client uses raw sockets and stack
 * buffers only, so that no allocation of its own is made while a failure is armed.
 *
 * Run time: each path is swept at k = 1..8 and then up to FOAM_SWEEP_POINTS values of k
 * (default 40) spread evenly over the allocations the request makes; FOAM_SWEEP_STRIDE=1
 * sweeps every k. */
#define _GNU_SOURCE /* memmem, malloc_usable_size */
#include <arpa/inet.h>
#include <gsl/gsl_errno.h>
#include <jansson.h>
#include <malloc.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "alloc_fail.h"
#include "lifecycle.h"
#include "test.h"

/* jansson's and SQLite's allocators: the same wrappers (calls from this file are wrapped). */
static void *lib_malloc(size_t n)
{
    return malloc(n);
}
static void lib_free(void *p)
{
    free(p);
}
static void *sq_malloc(int n)
{
    return malloc((size_t)n);
}
static void *sq_realloc(void *p, int n)
{
    return realloc(p, (size_t)n);
}
static int sq_size(void *p)
{
    return (int)malloc_usable_size(p);
}
static int sq_roundup(int n)
{
    return (n + 7) & ~7;
}
static int sq_init(void *ctx)
{
    (void)ctx;
    return SQLITE_OK;
}
static void sq_shutdown(void *ctx)
{
    (void)ctx;
}

static void arm(long k) /* the k-th allocation from now fails (k >= 1) */
{
    alloc_fail_arm(k - 1);
}

static void disarm(void)
{
    alloc_fail_disarm();
}

/* ---- the client: raw HTTP on stack buffers ---- */

static srv S;

typedef struct answer {
    int status; /* -1: the connection closed with no answer */
    char text[1 << 17];
    const char *body; /* inside text, after the head */
} answer;

/* One request with Connection: close; reads until the server closes (or, with head_only, up
 * to the end of the head: an event stream). */
static void send_request(srv *s, const char *method, const char *path, const char *body,
                         bool head_only, answer *a)
{
    char req[2048];
    int n = snprintf(req, sizeof req,
                     "%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n%s%s%s%zu\r\n\r\n"
                     "%s",
                     method, path, body ? "Content-Type: application/json\r\n" : "",
                     "Content-Length", ": ", body ? strlen(body) : 0, body ? body : "");
    a->status = -1;
    a->text[0] = '\0';
    a->body = a->text;
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in sa = {.sin_family = AF_INET, .sin_port = htons((uint16_t)s->cfg.port)};
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || connect(fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
        if (fd >= 0) close(fd);
        return;
    }
    size_t got = 0;
    if (send(fd, req, (size_t)n, MSG_NOSIGNAL) == n)
        for (;;) {
            struct pollfd p = {fd, POLLIN, 0};
            if (poll(&p, 1, 60000) != 1) break; /* a hang: the status stays -1, a failure */
            ssize_t k = read(fd, a->text + got, sizeof a->text - 1 - got);
            if (k <= 0) break;
            got += (size_t)k;
            a->text[got] = '\0';
            if (head_only && strstr(a->text, "\r\n\r\n")) break;
            if (got + 1 == sizeof a->text) break;
        }
    close(fd);
    char *end = strstr(a->text, "\r\n\r\n");
    if (strncmp(a->text, "HTTP/1.1 ", 9) == 0 && end) {
        a->status = atoi(a->text + 9);
        a->body = end + 4;
    }
}

/* A 503 problem of type slug. */
static bool is_problem(const answer *a, const char *slug)
{
    char type[96];
    snprintf(type, sizeof type, "\"type\":\"/v1/problems/%s\"", slug);
    return a->status == 503 && strstr(a->text, "Content-Type: application/problem+json") &&
           strstr(a->body, type);
}

/* An unarmed request whose status must be want; its answer in a. */
static void must(srv *s, const char *method, const char *path, const char *body, int want,
                 answer *a)
{
    send_request(s, method, path, body, false, a);
    CHECKF(a->status == want, "%s %s: %d, want %d: %.300s", method, path, a->status, want, a->body);
}

/* The string value of key in a's JSON body ("" if none) into out. */
static void field(const answer *a, const char *key, char *out, size_t cap)
{
    json_t *j = json_loads(a->body, 0, NULL);
    const char *v = json_string_value(json_object_get(j, key));
    snprintf(out, cap, "%s", v ? v : "");
    json_decref(j);
}

/* ---- the sweep ---- */

#define FIRST_EVERY 8 /* the first allocations of a request (its head, its body) each fail */
static long points = 40, stride_env;
static long current_k; /* the allocation failed in the request being checked (0: none) */

/* One armed request per chosen k: the k-th allocation after the request is sent fails.
 * prepare (may be NULL) runs unarmed before each; check judges each answer (unarmed).
 * Stops when a request no longer reaches its k-th allocation. Returns the ks tried. */
typedef struct path_case {
    const char *name, *method;
    char path[160];
    const char *body;
    int ok_status;        /* the answer without a failure */
    const char *partial;  /* a 503 slug also allowed (a step stopped part way), or NULL */
    const char *partial2; /* another (a step the store could not record, undone), or NULL */
    bool head_only;
    void (*prepare)(srv *s, struct path_case *c);
    void (*check)(srv *s, struct path_case *c, const answer *a);
    char id[64]; /* what prepare made, for check */
} path_case;

static answer A, B; /* big buffers: static */

static long sweep(srv *s, path_case *c)
{
    /* how many allocations the request makes: the spread of the ks */
    if (c->prepare) c->prepare(s, c);
    alloc_fail_count_from_now();
    send_request(s, c->method, c->path, c->body, c->head_only, &A);
    long n = alloc_fail_seen();
    CHECKF(A.status == c->ok_status, "%s: %d without a failure: %.300s", c->name, A.status, A.body);
    if (c->check) c->check(s, c, &A);
    long stride = stride_env > 0 ? stride_env : (n + points - 1) / points;
    if (stride < 1) stride = 1;
    long tried = 0;
    for (long k = 1;; k += k < FIRST_EVERY ? 1 : stride) {
        if (c->prepare) c->prepare(s, c);
        arm(k);
        send_request(s, c->method, c->path, c->body, c->head_only, &A);
        disarm();
        current_k = k;
        bool hit = alloc_fail_injected() > 0;
        tried++;
        if (!hit) { /* the request made fewer than k allocations: swept */
            CHECKF(A.status == c->ok_status, "%s: %d with no failure injected", c->name, A.status);
            if (c->check) c->check(s, c, &A);
            break;
        }
        bool answered_ok = A.status == c->ok_status;
        CHECKF(answered_ok || is_problem(&A, "out-of-memory") ||
                   (c->partial && is_problem(&A, c->partial)) ||
                   (c->partial2 && is_problem(&A, c->partial2)) || A.status == -1,
               "%s: allocation %ld failed: answered %d: %.300s", c->name, k, A.status, A.body);
        if (c->check) c->check(s, c, &A);
        /* the server is still up */
        send_request(s, "GET", "/v1/health", NULL, false, &B);
        CHECKF(B.status == 200, "%s: allocation %ld failed: health %d", c->name, k, B.status);
        if (tried > 100000) break;
    }
    printf("%-28s %6ld allocations, %5ld failures injected (stride %ld)\n", c->name, n, tried - 1,
           stride);
    fflush(stdout);
    return tried;
}

/* ---- cases ---- */

static size_t count(srv *s, const char *list, const char *key)
{
    must(s, "GET", list, NULL, 200, &B);
    json_t *j = json_loads(B.body, 0, NULL);
    size_t n = json_array_size(json_object_get(j, key));
    json_decref(j);
    return n;
}

/* Delete every session but the fixtures (named by keep, NULL-terminated). */
static void delete_others(srv *s, const char *const *keep)
{
    must(s, "GET", "/v1/sessions", NULL, 200, &B);
    json_t *j = json_loads(B.body, 0, NULL), *v;
    size_t i;
    json_array_foreach(json_object_get(j, "sessions"), i, v)
    {
        const char *id = json_string_value(json_object_get(v, "id"));
        bool kept = false;
        for (size_t k = 0; keep && keep[k]; k++)
            kept |= strcmp(keep[k], id) == 0;
        if (kept) continue;
        char p[96];
        snprintf(p, sizeof p, "/v1/sessions/%s", id);
        answer *d = malloc(sizeof *d);
        send_request(s, "DELETE", p, NULL, false, d);
        CHECKF(d->status == 204, "DELETE %s: %d", p, d->status);
        free(d);
    }
    json_decref(j);
}

static const char *fixture_ids[3];
static size_t sessions_before;

static void create_prepare(srv *s, path_case *c)
{
    (void)c;
    delete_others(s, fixture_ids);
    sessions_before = count(s, "/v1/sessions", "sessions");
}

/* Created as answered: one more session after a 201, none after a 503. */
static void create_check(srv *s, path_case *c, const answer *a)
{
    size_t n = count(s, "/v1/sessions", "sessions");
    if (a->status == 201) CHECKF(n == sessions_before + 1, "%s: 201 but %zu sessions", c->name, n);
    if (a->status == 503) CHECKF(n == sessions_before, "%s: 503 but %zu sessions", c->name, n);
    CHECKF(n <= sessions_before + 1, "%s: %zu sessions", c->name, n);
}

/* A step case: a fresh session (create) before each request; its histogram after a 200 is
 * the reference stepped one (after), after a 503 the unstepped one (before). */
typedef struct step_case {
    path_case c;
    const char *create;
    char before[1 << 14], after[1 << 14];
} step_case;

static void histogram_of(srv *s, const char *id, char *out, size_t cap)
{
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/histogram", id);
    must(s, "GET", p, NULL, 200, &B);
    json_t *j = json_loads(B.body, 0, NULL);
    json_object_del(j, "provenance"); /* names the session */
    json_object_del(j, "id");
    char *t = json_dumps(j, JSON_SORT_KEYS | JSON_COMPACT);
    snprintf(out, cap, "%s", t ? t : "");
    free(t);
    json_decref(j);
}

static void step_prepare(srv *s, path_case *c)
{
    step_case *sc = (step_case *)c;
    delete_others(s, fixture_ids);
    must(s, "POST", "/v1/sessions", sc->create, 201, &B);
    field(&B, "id", c->id, sizeof c->id);
    snprintf(c->path, sizeof c->path, "/v1/sessions/%s/step", c->id);
}

static void step_check(srv *s, path_case *c, const answer *a)
{
    step_case *sc = (step_case *)c;
    static char h[1 << 14];
    /* a step answered or cut off may still be running: the histogram waits for its end */
    for (int i = 0; i < 2000; i++) {
        char p[128];
        snprintf(p, sizeof p, "/v1/sessions/%s", c->id);
        must(s, "GET", p, NULL, 200, &B);
        if (!strstr(B.body, "\"busy\":true")) break;
        struct timespec ts = {0, 5000000};
        nanosleep(&ts, NULL);
    }
    histogram_of(s, c->id, h, sizeof h);
    if (!sc->after[0]) { /* the first, unfailed run gives the references */
        snprintf(sc->after, sizeof sc->after, "%s", h);
        return;
    }
    unsigned long long held = 0;
    const char *at = strstr(a->body, "back at "), *after = strstr(a->body, "stopped after ");
    if (a->status == 200)
        CHECKF(strcmp(h, sc->after) == 0,
               "%s: allocation %ld: 200 but not the stepped state: %.300s", c->name, current_k, h);
    /* a step that failed or that the store could not record: the state it names (undone, or
     * stopped part way) */
    bool failed = is_problem(a, "step-failed") || is_problem(a, "storage-failed");
    if (failed)
        CHECKF((at && sscanf(at, "back at %llu", &held) == 1) ||
                   (after && sscanf(after, "stopped after %llu", &held) == 1),
               "%s: %s", c->name, a->body);
    if (failed) {
        char want[48];
        snprintf(want, sizeof want, "\"ruptures\":%llu,", held);
        CHECKF(strstr(h, want) != NULL, "%s: %s but %.200s", c->name, a->body, h);
    } else if (a->status == 503)
        CHECKF(strcmp(h, sc->before) == 0, "%s: 503 but the state changed: %.200s: %.150s", c->name,
               a->body, h);
    else
        CHECKF(strcmp(h, sc->after) == 0 || strcmp(h, sc->before) == 0,
               "%s: closed, and the state is neither before nor after the step", c->name);
}

static void step_cases(srv *s, const char *tag)
{
    static step_case cases[] = {
        {.c = {.method = "POST",
               .body = "{\"ruptures\":300}",
               .ok_status = 200,
               .partial = "step-failed",
               .partial2 = "storage-failed"},
         .create = "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":2000,\"seed\":7,"
                   "\"record\":{\"every\":0.05,\"to\":0.9,\"K\":8}}"},
        {.c = {.method = "POST",
               .body = "{\"ruptures\":40}",
               .ok_status = 200,
               .partial = "step-failed",
               .partial2 = "storage-failed"},
         .create = "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":120,\"seed\":7}"},
        {.c = {.method = "POST",
               .body = "{\"until_time\":0.2}",
               .ok_status = 200,
               .partial = "step-failed",
               .partial2 = "storage-failed"},
         .create = "{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000,\"seed\":7}"},
    };
    static const char *const names[] = {"meanfield", "network", "kinetic"};
    static char labels[3][64];
    for (size_t i = 0; i < 3; i++) {
        step_case *sc = &cases[i];
        snprintf(labels[i], sizeof labels[i], "%sstep %s", tag, names[i]);
        sc->c.name = labels[i];
        sc->c.prepare = step_prepare;
        sc->c.check = step_check;
        sc->after[0] = '\0';
        step_prepare(s, &sc->c);
        histogram_of(s, sc->c.id, sc->before, sizeof sc->before);
        sweep(s, &sc->c);
    }
}

static void create_cases(srv *s, const char *tag)
{
    static const char *const bodies[] = {
        "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":500,\"seed\":1,"
        "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8}}",
        "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":60,\"seed\":1,\"geometry\":true}",
        "{\"model\":\"kinetic\",\"preset\":\"hex\",\"cells\":1000,\"seed\":1}",
    };
    static const char *const names[] = {"meanfield", "network", "kinetic"};
    for (size_t i = 0; i < 3; i++) {
        path_case c = {.method = "POST",
                       .path = "/v1/sessions",
                       .body = bodies[i],
                       .ok_status = 201,
                       .partial = tag[0] ? "storage-failed" : NULL, /* not recorded: not made */
                       .prepare = create_prepare,
                       .check = create_check};
        char label[64];
        snprintf(label, sizeof label, "%screate %s", tag, names[i]);
        c.name = label;
        sweep(s, &c);
    }
    delete_others(s, fixture_ids);
}

/* A query of a fixture: after each, the same query unarmed gives the same body as before the
 * sweep (nothing cached half-built), and the fixture's histogram is unchanged. */
static char query_ref[1 << 17];

static void query_check(srv *s, path_case *c, const answer *a)
{
    (void)a;
    if (c->head_only) return; /* an event stream: its slot must come back (checked below) */
    send_request(s, c->method, c->path, c->body, false, &B);
    CHECKF(B.status == c->ok_status, "%s: then %d", c->name, B.status);
    if (c->id[0]) CHECKF(strcmp(B.body, query_ref) == 0, "%s: then another answer", c->name);
}

static void query_cases(srv *s, const char *mf, const char *net)
{
    /* "id" set: the answer is compared with the one before the sweep */
    struct {
        const char *fmt, *sid;
        bool same, head;
    } q[] = {
        {"/v1/sessions/%s", mf, false, false},
        {"/v1/sessions/%s/histogram", mf, true, false},
        {"/v1/sessions/%s/gel", mf, true, false},
        {"/v1/sessions/%s/series", mf, true, false},
        {"/v1/sessions/%s/series?format=csv", mf, true, false},
        {"/v1/sessions/%s/statistics", net, true, false},
        {"/v1/sessions/%s/snapshot.svg", net, true, false},
        {"/v1/sessions/%s/histogram", net, true, false},
        {"/v1/sessions", NULL, false, false},
        {"/v1/models", NULL, true, false},
        {"/metrics", NULL, false, false},
        {"/v1/sessions/%s/events", mf, false, true},
    };
    for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
        path_case c = {.method = "GET", .ok_status = 200, .check = query_check};
        snprintf(c.path, sizeof c.path, q[i].fmt, q[i].sid ? q[i].sid : "");
        c.head_only = q[i].head;
        char label[96];
        snprintf(label, sizeof label, "GET %s", q[i].fmt);
        c.name = label;
        if (q[i].same) {
            must(s, "GET", c.path, NULL, 200, &B);
            snprintf(query_ref, sizeof query_ref, "%s", B.body);
            snprintf(c.id, sizeof c.id, "same");
        }
        sweep(s, &c);
    }
    /* every event stream slot came back: as many streams as the limit open at once */
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/events", mf);
    for (unsigned i = 0; i < s->cfg.max_event_streams + 2; i++) {
        /* a closed stream's slot is given back once a heartbeat finds it closed */
        for (int t = 0; t < 300; t++) {
            send_request(s, "GET", p, NULL, true, &B);
            if (B.status == 200) break;
            struct timespec ts = {0, 10000000};
            nanosleep(&ts, NULL);
        }
        CHECKF(B.status == 200, "events after the sweep: %d", B.status);
    }
}

/* Ensembles: created as answered; a failure inside the run ends it failed or done, never
 * stuck; its result then reads. */
static void ensemble_wait(srv *s, const char *id, char *state, size_t cap)
{
    char p[128];
    snprintf(p, sizeof p, "/v1/ensembles/%s", id);
    state[0] = '\0';
    for (int i = 0; i < 4000; i++) {
        must(s, "GET", p, NULL, 200, &B);
        field(&B, "state", state, cap);
        if (strcmp(state, "queued") && strcmp(state, "running")) return;
        struct timespec ts = {0, 5000000};
        nanosleep(&ts, NULL);
    }
}

static size_t ensembles_before;

static void ens_delete_all(srv *s)
{
    must(s, "GET", "/v1/ensembles", NULL, 200, &B);
    json_t *j = json_loads(B.body, 0, NULL), *v;
    size_t i;
    json_array_foreach(json_object_get(j, "ensembles"), i, v)
    {
        char p[96], st[32];
        const char *id = json_string_value(json_object_get(v, "id"));
        ensemble_wait(s, id, st, sizeof st);
        CHECKF(!strcmp(st, "done") || !strcmp(st, "failed") || !strcmp(st, "cancelled"),
               "ensemble %s ended %s", id, st);
        snprintf(p, sizeof p, "/v1/ensembles/%s", id);
        answer *d = malloc(sizeof *d);
        send_request(s, "DELETE", p, NULL, false, d);
        CHECKF(d->status == 204, "DELETE %s: %d", p, d->status);
        free(d);
    }
    json_decref(j);
}

static void ens_prepare(srv *s, path_case *c)
{
    (void)c;
    ens_delete_all(s);
    ensembles_before = count(s, "/v1/ensembles", "ensembles");
}

static void ens_check(srv *s, path_case *c, const answer *a)
{
    size_t n = count(s, "/v1/ensembles", "ensembles");
    if (a->status == 202) CHECKF(n == ensembles_before + 1, "%s: 202 but %zu", c->name, n);
    if (a->status == 503) CHECKF(n == ensembles_before, "%s: 503 but %zu", c->name, n);
}

static void result_prepare(srv *s, path_case *c)
{
    if (c->id[0]) return;
    ens_delete_all(s);
    must(s, "POST", "/v1/ensembles", c->body ? c->body : "", 202, &B);
    c->body = NULL;
    field(&B, "id", c->id, sizeof c->id);
    char st[32];
    ensemble_wait(s, c->id, st, sizeof st);
    CHECKF(strcmp(st, "done") == 0, "ensemble %s", st);
    snprintf(c->path, sizeof c->path, "/v1/ensembles/%s/result", c->id);
}

static void ensemble_cases(srv *s)
{
    const char *spec = "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":300,"
                       "\"replicas\":3,\"seed\":5,\"times\":[0,0.3,0.6],\"K\":8}";
    path_case c = {.name = "create ensemble",
                   .method = "POST",
                   .path = "/v1/ensembles",
                   .body = spec,
                   .ok_status = 202,
                   .prepare = ens_prepare,
                   .check = ens_check};
    sweep(s, &c);
    path_case r = {.name = "GET ensemble result",
                   .method = "GET",
                   .body = spec,
                   .ok_status = 200,
                   .prepare = result_prepare};
    result_prepare(s, &r);
    sweep(s, &r);
    ens_delete_all(s);
}

/* ---- the servers ---- */

static void start(srv *s, const char *data_dir)
{
    char *args[] = {"foamd",
                    "--port",
                    "0",
                    "--quiet",
                    "--threads",
                    "2",
                    "--max-event-streams",
                    "4",
                    "--event-heartbeat-ms",
                    "20",
                    data_dir ? "--data-dir" : NULL,
                    (char *)data_dir,
                    NULL};
    int argc = data_dir ? 12 : 10;
    char err[512];
    memset(s, 0, sizeof *s);
    cfg_defaults(&s->cfg);
    if (cfg_parse(&s->cfg, argc, args, err, sizeof err) || srv_open(s, stderr, err, sizeof err)) {
        fprintf(stderr, "test_alloc_server: cannot start: %s\n", err);
        exit(1);
    }
}

static void make_fixtures(srv *s, char mf[64], char net[64])
{
    must(s, "POST", "/v1/sessions",
         "{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":3000,\"seed\":2,"
         "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":8}}",
         201, &B);
    field(&B, "id", mf, 64);
    must(s, "POST", "/v1/sessions",
         "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":150,\"seed\":2,"
         "\"geometry\":true}",
         201, &B);
    field(&B, "id", net, 64);
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/step", mf);
    must(s, "POST", p, "{\"until_time\":0.5}", 200, &B);
    snprintf(p, sizeof p, "/v1/sessions/%s/step", net);
    must(s, "POST", p, "{\"ruptures\":30}", 200, &B);
}

/* With --data-dir: create and step swept, then a restart restores every session as the last
 * answers left it. */
static void persistence(void)
{
    char dir[] = "/tmp/foamd-alloc-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    srv d;
    start(&d, dir);
    char mf[64], net[64];
    make_fixtures(&d, mf, net);
    fixture_ids[0] = mf;
    fixture_ids[1] = net;
    create_cases(&d, "data-dir ");
    step_cases(&d, "data-dir ");
    /* what the sessions are before the restart */
    must(&d, "GET", "/v1/sessions", NULL, 200, &B);
    json_t *list = json_loads(B.body, 0, NULL), *v;
    size_t i, n = json_array_size(json_object_get(list, "sessions"));
    char(*hist)[1 << 14] = calloc(n ? n : 1, sizeof *hist);
    json_array_foreach(json_object_get(list, "sessions"), i, v)
        histogram_of(&d, json_string_value(json_object_get(v, "id")), hist[i], sizeof hist[i]);
    srv_close(&d);
    start(&d, dir);
    CHECKF(count(&d, "/v1/sessions", "sessions") == n, "restored %zu of %zu sessions",
           count(&d, "/v1/sessions", "sessions"), n);
    static char h[1 << 14];
    json_array_foreach(json_object_get(list, "sessions"), i, v)
    {
        histogram_of(&d, json_string_value(json_object_get(v, "id")), h, sizeof h);
        CHECKF(strcmp(h, hist[i]) == 0, "session %s restored otherwise",
               json_string_value(json_object_get(v, "id")));
    }
    free(hist);
    json_decref(list);
    srv_close(&d);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
}

int main(void)
{
    const char *e = getenv("FOAM_SWEEP_POINTS");
    if (e && atol(e) > 0) points = atol(e);
    e = getenv("FOAM_SWEEP_STRIDE");
    if (e) stride_env = atol(e);
    static sqlite3_mem_methods mem = {sq_malloc,  lib_free, sq_realloc,  sq_size,
                                      sq_roundup, sq_init,  sq_shutdown, NULL};
    json_set_alloc_funcs(lib_malloc, lib_free);
    CHECK(sqlite3_config(SQLITE_CONFIG_MALLOC, &mem) == SQLITE_OK);
    gsl_set_error_handler_off();
    signal(SIGPIPE, SIG_IGN);
    printf("allocation-failure sweep, up to %ld points a path%s\n", points,
           stride_env > 0 ? " (fixed stride)" : "");
    fflush(stdout);
    long live0 = alloc_fail_live();

    start(&S, NULL);
    char mf[64], net[64];
    make_fixtures(&S, mf, net);
    fixture_ids[0] = mf;
    fixture_ids[1] = net;
    create_cases(&S, "");
    step_cases(&S, "");
    query_cases(&S, mf, net);
    ensemble_cases(&S);
    srv_close(&S);

    persistence();
    sqlite3_shutdown();
    long left = alloc_fail_live() - live0;
    CHECKF(left == 0, "%ld blocks still allocated after the servers stopped", left);
    return TEST_DONE();
}

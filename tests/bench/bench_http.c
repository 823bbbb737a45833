/* bench_http.c -- small-query throughput and latency of a running foamd: GET .../gel and
 * .../histogram over 64 keep-alive connections, alone and while two sessions run long steps.
 * Usage: bench_http [HOST [PORT [SECONDS [CONNECTIONS]]]]   (default 127.0.0.1 8080 3 64) */
#define _GNU_SOURCE /* strcasestr */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "bench/wire.h"

static const char *host = "127.0.0.1";
static int port = 8080;

typedef struct worker {
    const char *path;
    double until;
    double *lat;
    size_t n, cap;
    int errors;
} worker;

static void *run(void *arg)
{
    worker *w = arg;
    int fd = wire_connect(host, port);
    if (fd < 0) {
        w->errors++;
        return NULL;
    }
    while (wire_now() < w->until) {
        double t0 = wire_now();
        int st = wire_request(fd, "GET", w->path, NULL, NULL, 0);
        double dt = wire_now() - t0;
        if (st != 200) {
            w->errors++;
            close(fd);
            fd = wire_connect(host, port);
            if (fd < 0) break;
            continue;
        }
        if (w->n == w->cap) {
            w->cap = w->cap ? 2 * w->cap : 4096;
            w->lat = realloc(w->lat, w->cap * sizeof *w->lat);
        }
        w->lat[w->n++] = dt;
    }
    if (fd >= 0) close(fd);
    return NULL;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void measure(const char *label, const char *path, double seconds, int conns)
{
    worker *w = calloc((size_t)conns, sizeof *w);
    pthread_t *th = calloc((size_t)conns, sizeof *th);
    double t0 = wire_now();
    for (int i = 0; i < conns; i++) {
        w[i].path = path;
        w[i].until = t0 + seconds;
        pthread_create(&th[i], NULL, run, &w[i]);
    }
    size_t total = 0;
    int errors = 0;
    for (int i = 0; i < conns; i++) {
        pthread_join(th[i], NULL);
        total += w[i].n;
        errors += w[i].errors;
    }
    double el = wire_now() - t0;
    double *all = malloc((total ? total : 1) * sizeof *all);
    size_t k = 0;
    for (int i = 0; i < conns; i++) {
        memcpy(all + k, w[i].lat, w[i].n * sizeof *all);
        k += w[i].n;
        free(w[i].lat);
    }
    qsort(all, total, sizeof *all, cmp);
    double p50 = total ? all[total / 2] : 0,
           p99 = total ? all[(size_t)(0.99 * (double)(total - 1))] : 0;
    printf("%-44s %10.0f req/s   p50 %7.3f ms   p99 %7.3f ms   errors %d\n", label,
           (double)total / el, p50 * 1e3, p99 * 1e3, errors);
    free(all);
    free(w);
    free(th);
}

/* Create a session from body; its id goes to id. */
static int create(const char *body, char *id, size_t idlen)
{
    int fd = wire_connect(host, port);
    if (fd < 0) return -1;
    char out[4096];
    int st = wire_request(fd, "POST", "/v1/sessions", body, out, sizeof out);
    close(fd);
    const char *p = strstr(out, "\"id\":\"");
    if (st != 201 || !p) return -1;
    p += 6;
    size_t n = (size_t)(strchr(p, '"') - p);
    snprintf(id, idlen, "%.*s", (int)n, p);
    return 0;
}

static int post(const char *path, const char *body)
{
    int fd = wire_connect(host, port);
    if (fd < 0) return -1;
    int st = wire_request(fd, "POST", path, body, NULL, 0);
    close(fd);
    return st;
}

int main(int argc, char **argv)
{
    if (argc > 1) host = argv[1];
    if (argc > 2) port = atoi(argv[2]);
    double seconds = argc > 3 ? atof(argv[3]) : 3;
    int conns = argc > 4 ? atoi(argv[4]) : 64;
    char id[64], gel[128], hist[128];
    if (create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000,\"seed\":1}", id,
               sizeof id)) {
        fprintf(stderr, "bench_http: no foamd answering at %s:%d\n", host, port);
        return 1;
    }
    snprintf(gel, sizeof gel, "/v1/sessions/%s/step", id);
    post(gel, "{\"until_time\":0.8}");
    snprintf(gel, sizeof gel, "/v1/sessions/%s/gel", id);
    snprintf(hist, sizeof hist, "/v1/sessions/%s/histogram", id);
    printf("foamd at %s:%d, %d keep-alive connections, %.0f s per figure\n", host, port, conns,
           seconds);
    measure("GET gel (idle server)", gel, seconds, conns);
    measure("GET histogram (idle server)", hist, seconds, conns);
    /* two long steps elsewhere: each a background operation on its own session */
    for (int i = 0; i < 2; i++) {
        char other[64], p[128];
        if (create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000000000}", other,
                   sizeof other))
            return 1;
        snprintf(p, sizeof p, "/v1/sessions/%s/step", other);
        if (post(p, "{\"ruptures\":800000000,\"wait\":false}") != 202) return 1;
    }
    measure("GET gel (two long steps running)", gel, seconds, conns);
    measure("GET histogram (two long steps running)", hist, seconds, conns);
    return 0;
}

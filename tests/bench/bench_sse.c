/* bench_sse.c -- small-query latency of foamd while S subscribers follow a session's event
 * stream (GET /v1/sessions/{id}/events) and steps run on it, against the same with no
 * subscribers. Starts its own foamd on a free loopback port; stops by itself (< 60 s).
 * Usage: bench_sse FOAMD [SUBSCRIBERS [QUERIES]]   (default 200 2000) */
#define _GNU_SOURCE /* strcasestr, memmem */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench/wire.h"
#include "spawn.h"

#define PHASE_SECONDS 20.0 /* bound on the queries of one phase */
#define PACE_US 2000       /* between two queries, so they span the step */

static int port;

/* One request on a fresh connection. */
static int call(const char *method, const char *path, const char *body, char *out, size_t cap)
{
    int fd = wire_connect("127.0.0.1", port);
    if (fd < 0) return -1;
    int st = wire_request(fd, method, path, body, out, cap);
    close(fd);
    return st;
}

static int create(char *id, size_t idlen)
{
    char out[4096];
    int st = call("POST", "/v1/sessions",
                  "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000000,\"seed\":1,"
                  "\"record\":{\"every\":0.001}}",
                  out, sizeof out);
    const char *p = strstr(out, "\"id\":\"");
    if (st != 201 || !p) return -1;
    p += 6;
    snprintf(id, idlen, "%.*s", (int)(strchr(p, '"') - p), p);
    return 0;
}

/* The stepper: a long step, then another whenever the session is no longer busy. */
typedef struct stepper {
    const char *id;
    atomic_bool stop;
    int steps;
} stepper;

static void *run_steps(void *arg)
{
    stepper *s = arg;
    char step[128], sess[128], out[4096];
    snprintf(step, sizeof step, "/v1/sessions/%s/step", s->id);
    snprintf(sess, sizeof sess, "/v1/sessions/%s", s->id);
    if (call("POST", step, "{\"until_time\":0.9,\"wait\":false}", NULL, 0) == 202) s->steps++;
    while (!atomic_load(&s->stop)) {
        usleep(50000);
        if (call("GET", sess, NULL, out, sizeof out) == 200 && strstr(out, "\"busy\":false") &&
            call("POST", step, "{\"ruptures\":10000000,\"wait\":false}", NULL, 0) == 202)
            s->steps++;
    }
    return NULL;
}

/* The subscribers: one poll() loop drains every stream and counts its events. */
typedef struct subs {
    int n, *fd, ok;
    char (*tail)[8]; /* the last bytes of each stream, for a line split across reads */
    long events;
    atomic_bool stop;
} subs;

static void *drain(void *arg)
{
    subs *s = arg;
    struct pollfd *p = calloc((size_t)s->n, sizeof *p);
    char buf[65536 + 8];
    for (int i = 0; i < s->n; i++)
        p[i] = (struct pollfd){s->fd[i], POLLIN, 0};
    while (!atomic_load(&s->stop)) {
        if (poll(p, (nfds_t)s->n, 100) <= 0) continue;
        for (int i = 0; i < s->n; i++) {
            if (!(p[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            size_t t = strlen(s->tail[i]);
            memcpy(buf, s->tail[i], t);
            ssize_t k = read(p[i].fd, buf + t, 65536);
            if (k <= 0) {
                p[i].fd = -1; /* ended: poll ignores it */
                continue;
            }
            size_t len = t + (size_t)k;
            buf[len] = '\0';
            if (strncmp(buf, "HTTP/1.", 7) == 0 && atoi(buf + 9) == 200) s->ok++;
            for (char *q = buf; (q = memmem(q, len - (size_t)(q - buf), "\nevent: ", 8)); q += 8)
                s->events++;
            size_t keep = len < 7 ? len : 7;
            memcpy(s->tail[i], buf + len - keep, keep);
            s->tail[i][keep] = '\0';
        }
    }
    free(p);
    return NULL;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct figures {
    double p50, p99, max;
    int done, errors, steps, streams;
    long events;
} figures;

/* One phase: a fresh session, S subscribers on its stream, steps on it, Q queries of its gel. */
static int phase(int S, int Q, figures *f)
{
    memset(f, 0, sizeof *f);
    char id[64], path[128];
    if (create(id, sizeof id)) return -1;
    subs sb = {.n = S,
               .fd = calloc((size_t)S + 1, sizeof(int)),
               .tail = calloc((size_t)S + 1, sizeof *sb.tail)};
    snprintf(path, sizeof path, "/v1/sessions/%s/events", id);
    for (int i = 0; i < S; i++) {
        char req[256];
        int n = snprintf(req, sizeof req, "GET %s HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n", path);
        sb.fd[i] = wire_connect("127.0.0.1", port);
        if (sb.fd[i] < 0 || write(sb.fd[i], req, (size_t)n) != n) return -1;
    }
    pthread_t dt, st;
    if (S > 0) pthread_create(&dt, NULL, drain, &sb);
    for (double t0 = wire_now(); S > 0 && sb.ok < S && wire_now() - t0 < 10;)
        usleep(10000);
    if (sb.ok < S) fprintf(stderr, "bench_sse: only %d of %d streams opened\n", sb.ok, S);
    stepper sp = {.id = id};
    pthread_create(&st, NULL, run_steps, &sp);
    usleep(200000); /* the step under way */
    snprintf(path, sizeof path, "/v1/sessions/%s/gel", id);
    double *lat = malloc((size_t)Q * sizeof *lat), until = wire_now() + PHASE_SECONDS;
    int fd = wire_connect("127.0.0.1", port);
    while (f->done < Q && wire_now() < until && fd >= 0) {
        double t0 = wire_now();
        int code = wire_request(fd, "GET", path, NULL, NULL, 0);
        double dt1 = wire_now() - t0;
        if (code != 200) {
            f->errors++;
            close(fd);
            fd = wire_connect("127.0.0.1", port);
            continue;
        }
        lat[f->done++] = dt1;
        usleep(PACE_US);
    }
    if (fd >= 0) close(fd);
    atomic_store(&sp.stop, true);
    pthread_join(st, NULL);
    if (S > 0) {
        atomic_store(&sb.stop, true);
        pthread_join(dt, NULL);
    }
    for (int i = 0; i < S; i++)
        close(sb.fd[i]);
    qsort(lat, (size_t)f->done, sizeof *lat, cmp);
    if (f->done > 0) {
        f->p50 = lat[f->done / 2];
        f->p99 = lat[(size_t)(0.99 * (double)(f->done - 1))];
        f->max = lat[f->done - 1];
    }
    f->events = sb.events;
    f->steps = sp.steps;
    f->streams = sb.ok;
    free(lat);
    free(sb.fd);
    free(sb.tail);
    char del[128];
    snprintf(del, sizeof del, "/v1/sessions/%s", id);
    call("DELETE", del, NULL, NULL, 0);
    return f->done > 0 ? 0 : -1;
}

/* Start foamd on a free port with room for the subscribers; its pid, or -1. */
static pid_t start(const char *foamd)
{
    const char *const args[] = {"--max-event-streams",
                                "512",
                                "--max-connections",
                                "2048",
                                "--max-connections-per-address",
                                "1024",
                                "--max-event-streams-per-address",
                                "1023",
                                NULL};
    return foamd_spawn(foamd, args, &port, NULL);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_sse FOAMD [SUBSCRIBERS [QUERIES]]\n");
        return 2;
    }
    int S = argc > 2 ? atoi(argv[2]) : 200, Q = argc > 3 ? atoi(argv[3]) : 2000;
    signal(SIGPIPE, SIG_IGN);
    pid_t pid = start(argv[1]);
    if (pid < 0) {
        fprintf(stderr, "bench_sse: %s did not start\n", argv[1]);
        return 1;
    }
    figures base, load;
    int rc = phase(0, Q, &base) || phase(S, Q, &load);
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    if (rc) {
        fprintf(stderr, "bench_sse: a phase failed\n");
        return 1;
    }
    printf("foamd on 127.0.0.1:%d, meanfield 1e8 cells stepping, %d GET .../gel over one "
           "keep-alive connection, one every %d us\n",
           port, Q, PACE_US);
    printf("%-12s %8s %8s %8s %8s %6s %8s %9s\n", "subscribers", "p50 ms", "p99 ms", "max ms",
           "queries", "steps", "streams", "events");
    const figures *v[2] = {&base, &load};
    int subs_n[2] = {0, S};
    for (int i = 0; i < 2; i++)
        printf("%-12d %8.3f %8.3f %8.3f %8d %6d %8d %9ld\n", subs_n[i], v[i]->p50 * 1e3,
               v[i]->p99 * 1e3, v[i]->max * 1e3, v[i]->done, v[i]->steps, v[i]->streams,
               v[i]->events);
    printf("ratio %d/0 subscribers: p50 %.2f  p99 %.2f  max %.2f; errors %d + %d\n", S,
           load.p50 / base.p50, load.p99 / base.p99, load.max / base.max, base.errors, load.errors);
    return 0;
}

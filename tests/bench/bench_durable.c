/* bench_durable.c -- what --data-dir costs: small queries and small steps per second with
 * and without it (concurrent clients, so the store's grouped commits show), the latency of
 * an acknowledged step, and the time to restore many sessions at start (from checkpoints
 * after an orderly stop, by replay after SIGKILL; from checkpoints with one restore thread
 * and with two).
 * Usage: bench_durable FOAMD [SECONDS [CLIENTS [SESSIONS [CELLS]]]]
 *        (default 3 s, 8 clients (below max-operations), 100 network sessions of 10000 cells for
 * the restore) */
#define _GNU_SOURCE /* strcasestr */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <signal.h>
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

static const char *foamd;
static int port;

/* ---- a daemon ---- */

/* Start foamd with args (NULL-terminated) on a free port; its pid, or -1. */
static pid_t start(const char *const *args)
{
    return foamd_spawn(foamd, args, &port, NULL);
}

static void stop(pid_t pid, int sig)
{
    foamd_stop(pid, sig);
}

/* ---- HTTP/1.1 keep-alive requests (as bench_http.c) ---- */

/* Create a session from body; its id in id[32]. */
static int create(int fd, const char *body, char id[32])
{
    char out[4096];
    if (wire_request(fd, "POST", "/v1/sessions", body, out, sizeof out) != 201) return -1;
    const char *p = strstr(out, "\"id\":\"");
    if (!p) return -1;
    snprintf(id, 32, "%.*s", (int)strcspn(p + 6, "\""), p + 6);
    return 0;
}

/* ---- throughput ---- */

typedef struct client {
    char id[32];
    bool steps; /* POST small steps, else GET the histogram */
    double until, busy;
    long n, errors;
} client;

static void *client_run(void *arg)
{
    client *c = arg;
    int fd = wire_connect("127.0.0.1", port);
    char path[96];
    snprintf(path, sizeof path, c->steps ? "/v1/sessions/%s/step" : "/v1/sessions/%s/histogram",
             c->id);
    while (fd >= 0 && wire_now() < c->until) {
        double t0 = wire_now();
        int st = c->steps ? wire_request(fd, "POST", path, "{\"ruptures\":100}", NULL, 0)
                          : wire_request(fd, "GET", path, NULL, NULL, 0);
        c->busy += wire_now() - t0;
        if (st == 200)
            c->n++;
        else
            c->errors++;
    }
    if (fd >= 0) close(fd);
    return NULL;
}

/* Queries and steps per second (rate[0], rate[1]) of a daemon in memory or on dir. */
static void throughput(const char *label, const char *dir, double seconds, int clients,
                       double rate[2])
{
    const char *args[] = {"--data-dir", dir, NULL};
    pid_t pid = start(dir ? args : NULL);
    if (pid < 0) {
        fprintf(stderr, "bench_durable: %s did not start\n", foamd);
        exit(1);
    }
    client *c = calloc((size_t)clients, sizeof *c);
    pthread_t *th = calloc((size_t)clients, sizeof *th);
    int fd = wire_connect("127.0.0.1", port);
    for (int i = 0; i < clients; i++)
        create(fd, "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100000}", c[i].id);
    close(fd);
    for (int pass = 0; pass < 2; pass++) {
        double t0 = wire_now();
        for (int i = 0; i < clients; i++) {
            c[i].steps = pass == 1;
            c[i].until = t0 + seconds;
            c[i].n = c[i].errors = 0;
            c[i].busy = 0;
            pthread_create(&th[i], NULL, client_run, &c[i]);
        }
        long n = 0, errors = 0;
        double busy = 0;
        for (int i = 0; i < clients; i++) {
            pthread_join(th[i], NULL);
            n += c[i].n;
            errors += c[i].errors;
            busy += c[i].busy;
        }
        double el = wire_now() - t0;
        rate[pass] = (double)n / el;
        printf("%-10s %-22s %9.0f /s  mean %.3f ms  (%d clients, %ld errors)\n", label,
               pass ? "steps of 100 ruptures" : "histogram queries", (double)n / el,
               n ? 1e3 * busy / (double)n : 0, clients, errors);
    }
    stop(pid, SIGTERM);
    free(c);
    free(th);
}

/* ---- restore ---- */

/* Start on the store in dir (with --restore-threads threads unless NULL); seconds to the
 * port opening. */
static double timed_start(const char *dir, const char *threads, pid_t *pid)
{
    const char *args[] = {"--data-dir", dir, threads ? "--restore-threads" : NULL, threads, NULL};
    double t0 = wire_now();
    *pid = start(args);
    if (*pid < 0) {
        fprintf(stderr, "bench_durable: %s did not start on %s\n", foamd, dir);
        exit(1);
    }
    return wire_now() - t0;
}

static void restore(const char *dir, const char *model, int sessions, long cells, long ruptures)
{
    pid_t pid;
    timed_start(dir, NULL, &pid);
    int fd = wire_connect("127.0.0.1", port);
    char body[256], path[96], step[64];
    snprintf(body, sizeof body, "{\"model\":\"%s\",\"preset\":\"%s\",\"cells\":%ld}", model,
             strcmp(model, "network") == 0 ? "voronoi" : "hex", cells);
    snprintf(step, sizeof step, "{\"ruptures\":%ld}", ruptures);
    double t0 = wire_now();
    for (int i = 0; i < sessions; i++) {
        char id[32];
        if (create(fd, body, id)) {
            fprintf(stderr, "bench_durable: create failed\n");
            exit(1);
        }
        snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
        for (int k = 0; k < 10; k++)
            wire_request(fd, "POST", path, step, NULL, 0);
    }
    double built = wire_now() - t0;
    close(fd);
    stop(pid, SIGKILL); /* no shutdown checkpoints: the restart replays */
    double killed = timed_start(dir, NULL, &pid);
    stop(pid, SIGTERM); /* checkpoints where the model has them */
    double orderly = timed_start(dir, NULL, &pid);
    stop(pid, SIGTERM);
    printf("restore    %d %s sessions x %ld cells, 10 steps of %ld ruptures each (built in %.2f "
           "s): start after SIGKILL (replay) %.2f s, then after SIGTERM (checkpoints) %.2f s\n",
           sessions, model, cells, ruptures, built, killed, orderly);
    /* the same checkpoints again, restored by one thread and by two (nothing stepped since:
     * an orderly stop adds no checkpoint) */
    double t1 = timed_start(dir, "1", &pid);
    stop(pid, SIGTERM);
    double t2 = timed_start(dir, "2", &pid);
    stop(pid, SIGTERM);
    printf("restore    %d %s sessions from checkpoints: --restore-threads 1 %.2f s, 2 %.2f s "
           "(x%.2f)\n",
           sessions, model, t1, t2, t2 > 0 ? t1 / t2 : 0);
}

static void remove_store(const char *dir)
{
    const char *files[] = {"foamd.db", "foamd.db-wal", "foamd.db-shm", "foamd.lock"};
    char p[512];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, files[i]);
        unlink(p);
    }
    rmdir(dir);
}

#define THROUGHPUT_ROUNDS 3

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_durable FOAMD [SECONDS [CLIENTS [SESSIONS [CELLS]]]]\n");
        return 2;
    }
    setvbuf(stdout, NULL, _IOLBF, 0); /* figures as they come */
    foamd = argv[1];
    double seconds = argc > 2 ? atof(argv[2]) : 3;
    int clients = argc > 3 ? atoi(argv[3]) : 8;
    int sessions = argc > 4 ? atoi(argv[4]) : 100;
    long cells = argc > 5 ? atol(argv[5]) : 10000;
    /* alternated rounds, each store new, so that a shared machine's load drifting between
     * the two does not pass for the store's cost: the median of the rounds' ratios */
    double ratio[2][THROUGHPUT_ROUNDS];
    for (int k = 0; k < THROUGHPUT_ROUNDS; k++) {
        char dir[] = "/tmp/bench-durable-XXXXXX";
        if (!mkdtemp(dir)) return 1;
        double mem[2], disk[2];
        throughput("in memory", NULL, seconds, clients, mem);
        throughput("data-dir", dir, seconds, clients, disk);
        remove_store(dir);
        for (int q = 0; q < 2; q++)
            ratio[q][k] = mem[q] > 0 ? disk[q] / mem[q] : 0;
    }
    for (int q = 0; q < 2; q++) {
        qsort(ratio[q], THROUGHPUT_ROUNDS, sizeof ratio[q][0], cmp_double);
        printf("data-dir / in memory, %s: median %.2f (range %.2f..%.2f over %d rounds)\n",
               q ? "steps" : "queries", ratio[q][THROUGHPUT_ROUNDS / 2], ratio[q][0],
               ratio[q][THROUGHPUT_ROUNDS - 1], THROUGHPUT_ROUNDS);
    }
    char d2[] = "/tmp/bench-durable-XXXXXX", d3[] = "/tmp/bench-durable-XXXXXX";
    if (!mkdtemp(d2) || !mkdtemp(d3)) return 1;
    restore(d2, "network", sessions, cells, cells / 20);
    restore(d3, "meanfield", sessions, 100 * cells, 10 * cells);
    remove_store(d2);
    remove_store(d3);
    return 0;
}

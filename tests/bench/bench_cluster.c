/* bench_cluster.c -- cluster ensembles against the daemon's own threads: replicas per second
 * of one spec run locally (--ensemble-threads 2) and through mpirun as --cluster-launcher at
 * 1 and 2 ranks, in alternating rounds in one daemon, and the fixed cost of a launch: the
 * time from the POST to the first replica done, and the wall time of a one-replica ensemble
 * of 100 cells, locally and through the launcher.
 *
 *   build/bench_cluster FOAMD FOAM_ENSEMBLE [MPIRUN [ROUNDS]]
 *
 * Prints one line per run and the medians; the figures of docs/benchmarks.md. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench/wire.h"
#include "spawn.h"

static int port;

static int call(const char *method, const char *path, const char *body, char *out, size_t cap)
{
    int fd = wire_connect("127.0.0.1", port);
    if (fd < 0) return -1;
    int st = wire_request(fd, method, path, body, out, cap);
    close(fd);
    return st;
}

static long field(const char *json, const char *name)
{
    char key[64];
    snprintf(key, sizeof key, "\"%s\":", name);
    const char *p = strstr(json, key);
    return p ? strtol(p + strlen(key), NULL, 10) : -1;
}

/* Run spec (where appended) to its end: wall seconds, and the seconds to the first replica. */
static int run(const char *spec, const char *where, double *wall, double *first)
{
    char body[1024], out[65536], id[64] = "", path[128];
    snprintf(body, sizeof body, "%.*s%s}", (int)strlen(spec) - 1, spec, where);
    double t0 = wire_now();
    if (call("POST", "/v1/ensembles", body, out, sizeof out) != 202) return -1;
    const char *p = strstr(out, "\"id\":\"");
    if (!p) return -1;
    snprintf(id, sizeof id, "%.17s", p + 6);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    *first = -1;
    for (;;) {
        if (call("GET", path, NULL, out, sizeof out) != 200) return -1;
        double t = wire_now();
        if (*first < 0 && field(out, "replicas_done") > 0) *first = t - t0;
        if (strstr(out, "\"state\":\"done\"")) {
            *wall = t - t0;
            break;
        }
        if (!strstr(out, "\"state\":\"running\"") && !strstr(out, "\"state\":\"queued\""))
            return -1;
        nanosleep(&(struct timespec){0, 2000000}, NULL);
    }
    call("DELETE", path, NULL, NULL, 0);
    return 0;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s FOAMD FOAM_ENSEMBLE [MPIRUN [ROUNDS]]\n", argv[0]);
        return 2;
    }
    const char *mpirun = argc > 3 ? argv[3] : "mpirun";
    int rounds = argc > 4 ? atoi(argv[4]) : 3;
    if (rounds < 1 || rounds > 50) rounds = 3;
    char launcher[1024];
    snprintf(launcher, sizeof launcher, "%s --allow-run-as-root --oversubscribe -np {ranks}",
             mpirun);
    const char *args[] = {"--ensemble-threads",
                          "2",
                          "--cluster-launcher",
                          launcher,
                          "--cluster-program",
                          argv[2],
                          NULL};
    pid_t pid = foamd_spawn(argv[1], args, &port, NULL);
    if (pid < 0) {
        fprintf(stderr, "bench_cluster: foamd did not start\n");
        return 1;
    }
    static const char spec[] = "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":30000,"
                               "\"replicas\":16,\"seed\":5,\"times\":{\"from\":0,\"to\":0.9,"
                               "\"every\":0.01}}";
    static const char tiny[] = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":100,"
                               "\"replicas\":1,\"seed\":5,\"times\":[0,0.5]}";
    const char *modes[] = {",\"where\":\"local\"", ",\"where\":\"cluster\",\"ranks\":1",
                           ",\"where\":\"cluster\",\"ranks\":2"};
    const char *names[] = {"local, 2 threads", "cluster, 1 rank", "cluster, 2 ranks"};
    double rate[3][50], first[3][50], tiny_wall[2][50];
    int rc = 0;
    printf("network 3x10^4 Voronoi cells, 16 replicas, 91 times; %d alternating rounds\n", rounds);
    for (int k = 0; k < rounds && !rc; k++) {
        for (int m = 0; m < 3 && !rc; m++) {
            double wall, f;
            if (run(spec, modes[m], &wall, &f)) {
                rc = 1;
                break;
            }
            rate[m][k] = 16.0 / wall;
            first[m][k] = f;
            printf("round %d %-18s wall %7.3f s  %6.2f replicas/s  first replica %.3f s\n", k,
                   names[m], wall, rate[m][k], f);
        }
        for (int m = 0; m < 2 && !rc; m++) {
            double f;
            if (run(tiny, m ? modes[2] : modes[0], &tiny_wall[m][k], &f)) rc = 1;
        }
        if (!rc)
            printf("round %d one 100-cell replica: local %.3f s, cluster (2 ranks) %.3f s\n", k,
                   tiny_wall[0][k], tiny_wall[1][k]);
    }
    if (!rc) {
        double r[3], f[3];
        for (int m = 0; m < 3; m++) {
            r[m] = median(rate[m], rounds);
            f[m] = median(first[m], rounds);
        }
        printf("medians: replicas/s local %.2f, 1 rank %.2f (x%.2f), 2 ranks %.2f (x%.2f)\n", r[0],
               r[1], r[1] / r[0], r[2], r[2] / r[0]);
        printf("medians: first replica local %.3f s, 1 rank %.3f s, 2 ranks %.3f s\n", f[0], f[1],
               f[2]);
        printf("medians: one 100-cell replica local %.3f s, through the launcher %.3f s\n",
               median(tiny_wall[0], rounds), median(tiny_wall[1], rounds));
    } else {
        fprintf(stderr, "bench_cluster: a run failed\n");
    }
    foamd_stop(pid, 15);
    return rc;
}

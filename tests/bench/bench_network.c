/* bench_network.c -- network model throughput: ruptures per second to t = 0.9 from Voronoi and
 * hexagonal starts at 10^4..10^7 cells, bytes per cell, and the paper's experiment (50 runs of
 * 3x10^4 Voronoi cells, 2.7x10^4 ruptures each, generation included).
 *
 * usage: bench_network [max_cells (default 1000000; 10000000 adds 10^7)] [reps (default 3)]
 * Times are CPU seconds of this process (the box is shared); the best of reps is shown. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "model.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double wall_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static model *create(const char *preset, uint64_t cells, uint64_t seed)
{
    const model_class *cls = model_find("network");
    model_params p = {.preset = preset, .cells = cells, .seed = seed};
    model *m = NULL;
    model_error err;
    if (!cls || model_create(cls, &p, &m, &err)) {
        fprintf(stderr, "create %s %llu failed: %s\n", preset, (unsigned long long)cells,
                cls ? err.msg : "no network class");
        exit(1);
    }
    return m;
}

static void one_size(const char *preset, uint64_t cells, int reps)
{
    double best_gen = 1e300, best_run = 1e300, wall_run = 0;
    uint64_t rup = 0;
    size_t bytes = 0;
    double p3 = 0, gel = 0;
    for (int r = 0; r < reps; r++) {
        double t0 = cpu_now();
        model *m = create(preset, cells, 1 + (uint64_t)r);
        double t1 = cpu_now(), w1 = wall_now();
        model_step_req rq = {.ruptures = UINT64_MAX, .until_time = 0.9};
        model_step_result res;
        model_step(m, &rq, &res, NULL);
        double t2 = cpu_now(), w2 = wall_now();
        if (t1 - t0 < best_gen) best_gen = t1 - t0;
        if (t2 - t1 < best_run) best_run = t2 - t1, wall_run = w2 - w1;
        rup = res.performed;
        bytes = model_get_mem_usage(m);
        model_summary s;
        model_get_summary(m, &s);
        model_hist h = {0};
        model_get_histogram(m, &h, NULL);
        p3 = h.n && h.v[0].sides == 3 ? h.v[0].count / s.cells : 0;
        gel = s.gel_fraction;
        model_hist_free(&h);
        model_free(m);
    }
    printf("%-8s %9llu cells: generate %7.3f s, %9llu ruptures in %7.3f s cpu (%7.3f s wall) = "
           "%6.2f M ruptures/s; %5.1f bytes/cell; t=0.9: p3 %.3f gel %.4f\n",
           preset, (unsigned long long)cells, best_gen, (unsigned long long)rup, best_run, wall_run,
           (double)rup / best_run / 1e6, (double)bytes / (double)cells, p3, gel);
    fflush(stdout);
}

int main(int argc, char **argv)
{
    uint64_t max = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000;
    int reps = argc > 2 ? atoi(argv[2]) : 3;
    if (reps < 1) reps = 1;
    const char *presets[] = {"voronoi", "hex"};
    for (int k = 0; k < 2; k++)
        for (uint64_t n = 10000; n <= max; n *= 10)
            one_size(presets[k], n, n >= 10000000 ? 1 : reps);

    /* the paper's experiment: 50 runs of 3x10^4 cells, 2.7x10^4 ruptures each */
    double best = 1e300, wall = 0;
    for (int r = 0; r < reps; r++) {
        double t0 = cpu_now(), w0 = wall_now();
        uint64_t total = 0;
        for (uint64_t s = 0; s < 50; s++) {
            model *m = create("voronoi", 30000, 100 + s);
            model_step_req rq = {.ruptures = 27000, .until_time = -1};
            model_step_result res;
            model_step(m, &rq, &res, NULL);
            total += res.performed;
            model_free(m);
        }
        double t1 = cpu_now();
        if (t1 - t0 < best) best = t1 - t0, wall = wall_now() - w0;
        if (total != 50 * 27000ULL)
            fprintf(stderr, "only %llu ruptures\n", (unsigned long long)total);
    }
    printf("paper experiment: 50 x (3e4-cell Voronoi + 2.7e4 ruptures) in %.3f s cpu (%.3f s "
           "wall); the paper's Python took ~20 min\n",
           best, wall);
    return 0;
}

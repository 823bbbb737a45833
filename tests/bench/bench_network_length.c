/* bench_network_length.c -- length-weighted against uniform rupture selection, paired: the
 * same Voronoi start (square, with geometry) stepped to t = 0.9 under each law in turn, CPU
 * seconds of the steps only, and their ratio per pair (goal: length within 2x of uniform).
 * Relaxation (relax_every) is timed apart: one spring sweep over the start, per vertex.
 *
 * usage: bench_network_length [max_cells (default 1000000)] [pairs (default 3)] */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dcel.h"
#include "geom.h"
#include "model.h"
#include "network.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static model *create(uint64_t cells, uint64_t seed, const char *selection)
{
    model_option_value opts[2] = {
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = true},
        {.name = "selection", .type = MODEL_OPT_STRING, .u.s = selection},
    };
    model_params p = {.preset = "voronoi", .cells = cells, .seed = seed, .opts = opts, .nopts = 2};
    model *m = NULL;
    model_error err;
    if (model_create(&network_class, &p, &m, &err)) {
        fprintf(stderr, "create failed: %s\n", err.msg);
        exit(1);
    }
    return m;
}

/* CPU seconds to step m to t = 0.9; *done gets the ruptures. */
static double run(model *m, uint64_t *done)
{
    model_step_req rq = {.ruptures = UINT64_MAX, .until_time = 0.9};
    model_step_result res;
    double t0 = cpu_now();
    model_step(m, &rq, &res, NULL);
    *done = res.performed;
    return cpu_now() - t0;
}

int main(int argc, char **argv)
{
    uint64_t max = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000;
    int pairs = argc > 2 ? atoi(argv[2]) : 3;
    if (pairs < 1) pairs = 1;
    for (uint64_t n = 100000; n <= max; n *= 10) {
        double su = 0, sl = 0, ratio_min = 1e300, ratio_max = 0;
        uint64_t ru = 0, rl = 0;
        for (int k = 0; k < pairs; k++) {
            /* alternate which law runs first so drift on the shared box cancels */
            const char *first = k % 2 ? "length" : "uniform";
            const char *second = k % 2 ? "uniform" : "length";
            model *a = create(n, 1 + (uint64_t)k, first);
            double ta = run(a, k % 2 ? &rl : &ru);
            model_free(a);
            model *b = create(n, 1 + (uint64_t)k, second);
            double tb = run(b, k % 2 ? &ru : &rl);
            model_free(b);
            double tu = k % 2 ? tb : ta, tl = k % 2 ? ta : tb;
            su += tu, sl += tl;
            if (tl / tu < ratio_min) ratio_min = tl / tu;
            if (tl / tu > ratio_max) ratio_max = tl / tu;
        }
        printf("%8llu cells, %d pairs: uniform %.3f s (%.2f M ruptures/s), length %.3f s "
               "(%.2f M ruptures/s); length/uniform %.2f (pairs %.2f..%.2f)\n",
               (unsigned long long)n, pairs, su / pairs, (double)ru * pairs / su / 1e6, sl / pairs,
               (double)rl * pairs / sl / 1e6, sl / su, ratio_min, ratio_max);
        model *m = create(n, 1, "uniform");
        dcel *d = (dcel *)net_dcel(m); /* the benchmark relaxes the instance's store */
        double t0 = cpu_now();
        geom_relax(d, 5);
        double t = (cpu_now() - t0) / 5;
        printf("%8llu cells: one spring sweep %.4f s (%.1f ns per vertex)\n", (unsigned long long)n,
               t, 1e9 * t / d->live_v);
        model_free(m);
        fflush(stdout);
    }
    return 0;
}

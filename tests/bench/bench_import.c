/* bench_import.c -- the import preset's cost: a Voronoi foam (square, geometry) exported as
 * vertices and loops, then imported (every check and the build) against generating the same
 * Voronoi diagram, CPU seconds. Goal: O(N log N) (the side sort), within 5x of generating
 * the diagram; measured 4.1x at 10^6 cells (4.3 s against 1.0 s). Also the square tilings
 * (lay out with a margin, clip, import): 7.1 s at 10^6 cells.
 *
 * usage: bench_import [max_cells (default 1000000)] */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dcel.h"
#include "import.h"
#include "tiling.h"
#include "voronoi.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    uint64_t max = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000;
    char msg[256];
    printf("%10s  %12s  %12s  %12s\n", "cells", "voronoi s", "import s", "4.6.12 sq s");
    for (uint64_t n = 10000; n <= max; n *= 10) {
        dcel *g = NULL, *d = NULL, *t = NULL;
        double t0 = cpu_now();
        if (vor_generate((uint32_t)n, 1, DCEL_SQUARE, true, &g, msg, sizeof msg)) {
            fprintf(stderr, "voronoi: %s\n", msg);
            return 1;
        }
        double t1 = cpu_now();
        model_foam f;
        if (import_export(g, &f)) return 1;
        double t2 = cpu_now();
        if (import_build(&f, true, &d, msg, sizeof msg)) {
            fprintf(stderr, "import: %s\n", msg);
            return 1;
        }
        double t3 = cpu_now();
        if (tiling_build("4.6.12", (uint32_t)n, DCEL_SQUARE, true, &t, msg, sizeof msg)) {
            fprintf(stderr, "tiling: %s\n", msg);
            return 1;
        }
        double t4 = cpu_now();
        printf("%10llu  %12.3f  %12.3f  %12.3f\n", (unsigned long long)n, t1 - t0, t3 - t2,
               t4 - t3);
        fflush(stdout);
        import_export_free(&f);
        dcel_free(g);
        dcel_free(d);
        dcel_free(t);
    }
    return 0;
}

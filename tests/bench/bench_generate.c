/* bench_generate.c -- time and memory of the network initial conditions (Voronoi, honeycomb)
 * at 1e4 .. 1e7 cells in the square. Usage: bench_generate [max_cells] [repeats]. */
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

#include "dcel.h"
#include "lattice.h"
#include "model.h"
#include "voronoi.h"

static double wall_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    uint64_t maxn = argc > 1 ? strtoull(argv[1], NULL, 10) : 10000000;
    int reps = argc > 2 ? atoi(argv[2]) : 3;
    printf("%-8s %10s %10s %10s %10s %12s %12s %8s\n", "preset", "cells", "wall_s", "cpu_s",
           "best_wall", "dcel_B/cell", "peak_RSS_MB", "valid");
    for (int preset = 0; preset < 2; preset++)
        for (uint64_t n = 10000; n <= maxn; n *= 10) {
            double wsum = 0, csum = 0, best = 1e30;
            size_t bytes = 0;
            uint32_t cells = 0;
            const char *valid = "-";
            for (int rep = 0; rep < reps; rep++) {
                char msg[256];
                dcel *g;
                double w0 = wall_now(), c0 = cpu_now();
                int r = preset == 0 ? vor_generate((uint32_t)n, 1 + rep, DCEL_SQUARE, false, &g,
                                                   msg, sizeof msg)
                                    : lat_hex((uint32_t)n, DCEL_SQUARE, false, &g, msg, sizeof msg);
                double w = wall_now() - w0, c = cpu_now() - c0;
                if (r) {
                    fprintf(stderr, "n=%llu: error %d: %s\n", (unsigned long long)n, r, msg);
                    return 1;
                }
                wsum += w;
                csum += c;
                best = w < best ? w : best;
                bytes = dcel_bytes(g);
                cells = g->live_f;
                if (rep == 0 && n <= 1000000) /* validation is not part of the timing */
                    valid = dcel_validate(g, msg, sizeof msg) == 0 ? "yes" : "NO";
                dcel_free(g);
            }
            struct rusage ru;
            getrusage(RUSAGE_SELF, &ru);
            printf("%-8s %10u %10.3f %10.3f %10.3f %12.1f %12.1f %8s\n", preset ? "hex" : "voronoi",
                   cells, wsum / reps, csum / reps, best, (double)bytes / cells,
                   ru.ru_maxrss / 1024.0, valid);
            fflush(stdout);
        }
    return 0;
}

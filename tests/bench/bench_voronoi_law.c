/* bench_voronoi_law.c -- the Poisson-Voronoi n-gon law of the infinite plane, by Monte Carlo:
 * the program that wrote core/pvlaw.c's table.
 *
 * Usage: bench_voronoi_law [diagrams] [sites] [first_seed] [threads]
 * (defaults 100, 1000000, 1, 2). It draws `diagrams` Voronoi diagrams of `sites` uniform sites
 * on the flat torus (no walls, so every cell is a typical cell of the Poisson process up to
 * O(1/sites) from fixing the number of sites), seeds first_seed, first_seed + 1, ..., and
 * prints for each side number n the pooled frequency p_n, its standard error from the spread
 * between diagrams, and mu2 = sum (n - 6)^2 p_n with its standard error. Counts are summed as
 * integers, so the figures do not depend on the thread count. The last block is the table in
 * the form core/pvlaw.c holds it. CPU: about 0.75 s per 10^6 sites. */
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcel.h"
#include "voronoi.h"

#define LAW_SIDES 40 /* side numbers tallied (no Poisson-Voronoi cell in 10^10 has 25) */

typedef struct {
    uint32_t sites;
    uint64_t first_seed, diagrams;
    unsigned threads, id;
    uint64_t count[LAW_SIDES];  /* cells with n sides, over this thread's diagrams */
    uint64_t count2[LAW_SIDES]; /* sum over diagrams of (cells with n sides)^2 */
    uint64_t dev2, dev4;        /* sum over diagrams of sum (n-6)^2 and of its square */
    uint64_t over, done;        /* cells with >= LAW_SIDES sides; diagrams drawn */
    int rc;
    char msg[200];
} law_part;

static void *law_thread(void *arg)
{
    law_part *w = arg;
    for (uint64_t d = w->id; d < w->diagrams; d += w->threads) {
        dcel *g;
        w->rc =
            vor_generate(w->sites, w->first_seed + d, DCEL_TORUS, false, &g, w->msg, sizeof w->msg);
        if (w->rc) return NULL;
        uint64_t c[LAW_SIDES] = {0}, dev = 0;
        for (uint32_t f = 0; f < g->nf; f++) {
            uint32_t k = g->sides[f];
            if (k < LAW_SIDES)
                c[k]++;
            else
                w->over++;
            dev += (uint64_t)(((int64_t)k - 6) * ((int64_t)k - 6));
        }
        dcel_free(g);
        for (int k = 0; k < LAW_SIDES; k++) {
            w->count[k] += c[k];
            w->count2[k] += c[k] * c[k];
        }
        w->dev2 += dev;
        w->dev4 += dev * dev;
        w->done++;
    }
    return NULL;
}

/* Mean and standard error of a per-diagram frequency x/sites from its sums over R diagrams. */
static void mean_se(uint64_t sum, uint64_t sum2, uint64_t R, double sites, double *mean, double *se)
{
    double m = (double)sum / (double)R, var = ((double)sum2 - (double)R * m * m) / (double)(R - 1);
    *mean = m / sites;
    *se = var > 0 ? sqrt(var / (double)R) / sites : 0;
}

int main(int argc, char **argv)
{
    uint64_t diagrams = argc > 1 ? strtoull(argv[1], NULL, 10) : 100;
    uint32_t sites = argc > 2 ? (uint32_t)strtoul(argv[2], NULL, 10) : 1000000;
    uint64_t first = argc > 3 ? strtoull(argv[3], NULL, 10) : 1;
    unsigned threads = argc > 4 ? (unsigned)atoi(argv[4]) : 2;
    if (diagrams < 2 || sites < 1000 || threads < 1 || threads > 64) {
        fprintf(stderr, "usage: bench_voronoi_law [diagrams >= 2] [sites >= 1000] [first_seed] "
                        "[threads 1..64]\n");
        return 2;
    }
    law_part *w = calloc(threads, sizeof *w);
    pthread_t *th = calloc(threads, sizeof *th);
    if (!w || !th) return 1;
    for (unsigned i = 0; i < threads; i++) {
        w[i] = (law_part){
            .sites = sites, .first_seed = first, .diagrams = diagrams, .threads = threads, .id = i};
        pthread_create(&th[i], NULL, law_thread, &w[i]);
    }
    law_part t = {0};
    for (unsigned i = 0; i < threads; i++) {
        pthread_join(th[i], NULL);
        if (w[i].rc) {
            fprintf(stderr, "diagram: error %d: %s\n", w[i].rc, w[i].msg);
            return 1;
        }
        for (int k = 0; k < LAW_SIDES; k++) {
            t.count[k] += w[i].count[k];
            t.count2[k] += w[i].count2[k];
        }
        t.dev2 += w[i].dev2;
        t.dev4 += w[i].dev4;
        t.over += w[i].over;
        t.done += w[i].done;
    }
    printf("# %" PRIu64 " torus diagrams of %u sites (seeds %" PRIu64 "..%" PRIu64 "): %" PRIu64
           " cells, %" PRIu64 " with >= %d sides\n",
           t.done, sites, first, first + diagrams - 1, t.done * sites, t.over, LAW_SIDES);
    printf("%4s %14s %12s %14s\n", "n", "p_n", "std_error", "cells");
    int top = 3;
    for (int k = 3; k < LAW_SIDES; k++) {
        if (!t.count[k]) continue;
        double p, se;
        mean_se(t.count[k], t.count2[k], t.done, sites, &p, &se);
        printf("%4d %14.9f %12.3g %14" PRIu64 "\n", k, p, se, t.count[k]);
        top = k;
    }
    double mu2, mu2_se;
    mean_se(t.dev2, t.dev4, t.done, sites, &mu2, &mu2_se);
    printf("mu2 %.7f +- %.2g\n", mu2, mu2_se);
    printf("# table (n = 3..%d): cells with n sides, of %" PRIu64 "\n", top, t.done * sites);
    for (int k = 3; k <= top; k++)
        printf("    %" PRIu64 ",%s", t.count[k], (k - 2) % 4 == 0 || k == top ? "\n" : "");
    free(w);
    free(th);
    return 0;
}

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
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcel.h"
#include "rng.h"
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
    bool overflow;              /* a sum of squares would pass 2^64 */
    int rc;
    char msg[200];
} law_part;

/* x += y, or *overflow set (and x kept) if the sum would pass 2^64. */
static void add_checked(uint64_t *x, uint64_t y, bool *overflow)
{
    if (y > UINT64_MAX - *x)
        *overflow = true;
    else
        *x += y;
}

static void *law_thread(void *arg)
{
    law_part *w = arg;
    for (uint64_t d = w->id; d < w->diagrams && !w->overflow; d += w->threads) {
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
        /* c[k] <= sites < 2^32, so c[k]^2 fits; dev^2 fits while dev < 2^32 */
        if (dev > UINT32_MAX) w->overflow = true;
        for (int k = 0; k < LAW_SIDES; k++) {
            w->count[k] += c[k];
            add_checked(&w->count2[k], c[k] * c[k], &w->overflow);
        }
        w->dev2 += dev;
        add_checked(&w->dev4, dev * dev, &w->overflow);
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

/* argv[i], a whole decimal number in [lo, hi], into *v (def if absent); false if it is not. */
static bool arg(int argc, char **argv, int i, uint64_t lo, uint64_t hi, uint64_t def, uint64_t *v)
{
    *v = def;
    if (argc <= i) return true;
    char *end;
    errno = 0;
    unsigned long long x = strtoull(argv[i], &end, 10);
    if (errno || end == argv[i] || *end || argv[i][0] == '-' || x < lo || x > hi) return false;
    *v = x;
    return true;
}

/* Run the threads and sum their parts into *t; false (said on stderr) if any failed. */
static bool tally(law_part *w, unsigned threads, law_part *t)
{
    pthread_t th[64];
    unsigned started = 0;
    while (started < threads && !pthread_create(&th[started], NULL, law_thread, &w[started]))
        started++;
    bool ok = started == threads;
    if (!ok) fprintf(stderr, "could not start %u threads\n", threads);
    for (unsigned i = 0; i < started; i++) {
        pthread_join(th[i], NULL);
        if (w[i].rc) fprintf(stderr, "diagram: error %d: %s\n", w[i].rc, w[i].msg);
        if (w[i].overflow) fprintf(stderr, "a sum of squares passes 2^64: fewer diagrams\n");
        ok = ok && !w[i].rc && !w[i].overflow;
        for (int k = 0; k < LAW_SIDES; k++) {
            t->count[k] += w[i].count[k];
            add_checked(&t->count2[k], w[i].count2[k], &t->overflow);
        }
        t->dev2 += w[i].dev2;
        add_checked(&t->dev4, w[i].dev4, &t->overflow);
        t->over += w[i].over;
        t->done += w[i].done;
    }
    if (t->overflow) fprintf(stderr, "a sum of squares passes 2^64: fewer diagrams\n");
    return ok && !t->overflow;
}

int main(int argc, char **argv)
{
    uint64_t diagrams, sites, first, threads;
    if (argc > 5 || !arg(argc, argv, 1, 2, 1000000, 100, &diagrams) ||
        !arg(argc, argv, 2, 1000, VOR_CELLS_MAX, 1000000, &sites) ||
        !arg(argc, argv, 3, 0, RNG_SEED_MAX, 1, &first) ||
        !arg(argc, argv, 4, 1, 64, 2, &threads) || first + diagrams - 1 > RNG_SEED_MAX) {
        fprintf(stderr,
                "usage: bench_voronoi_law [diagrams 2..1000000] [sites 1000..%u] [first_seed] "
                "[threads 1..64] (seeds at most %llu)\n",
                VOR_CELLS_MAX, (unsigned long long)RNG_SEED_MAX);
        return 2;
    }
    law_part *w = calloc((size_t)threads, sizeof *w), t = {0};
    if (!w) return 1;
    for (unsigned i = 0; i < threads; i++)
        w[i] = (law_part){.sites = (uint32_t)sites,
                          .first_seed = first,
                          .diagrams = diagrams,
                          .threads = (unsigned)threads,
                          .id = i};
    bool ok = tally(w, (unsigned)threads, &t);
    free(w);
    if (!ok) return 1;
    printf("# %" PRIu64 " torus diagrams of %" PRIu64 " sites (seeds %" PRIu64 "..%" PRIu64
           "): %" PRIu64 " cells, %" PRIu64 " with >= %d sides\n",
           t.done, sites, first, first + diagrams - 1, t.done * sites, t.over, LAW_SIDES);
    printf("%4s %14s %12s %14s\n", "n", "p_n", "std_error", "cells");
    int top = 3;
    for (int k = 3; k < LAW_SIDES; k++) {
        if (!t.count[k]) continue;
        double p, se;
        mean_se(t.count[k], t.count2[k], t.done, (double)sites, &p, &se);
        printf("%4d %14.9f %12.3g %14" PRIu64 "\n", k, p, se, t.count[k]);
        top = k;
    }
    double mu2, mu2_se;
    mean_se(t.dev2, t.dev4, t.done, (double)sites, &mu2, &mu2_se);
    printf("mu2 %.7f +- %.2g\n", mu2, mu2_se);
    printf("# table (n = 3..%d): cells with n sides, of %" PRIu64 "\n", top, t.done * sites);
    for (int k = 3; k <= top; k++)
        printf("    %" PRIu64 ",%s", t.count[k], (k - 2) % 8 == 0 || k == top ? "\n" : "");
    return 0;
}

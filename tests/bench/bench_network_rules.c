/* bench_network_rules.c -- gelation under typical and relaxed rules (the paper conjectures
 * more gelation without the restriction to typical edges): the same Voronoi start (square)
 * for each seed run to absorption under each rule, the gel fraction (largest cell's sides
 * over all sides) read at t = 0.1, ..., 0.9 and at absorption, the times at which it first
 * passes 0.005, 0.01 and 0.02, and under relaxed rules the share of each atypical reaction.
 * Figures are means +- standard errors over the seeds (seeds 1..S, chain stream seed + 1000).
 *
 * usage: bench_network_rules [cells (default 30000)] [seeds (default 8)] */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "chain.h"
#include "dcel.h"
#include "rng.h"
#include "voronoi.h"

#define NT 9   /* read-out times 0.1 .. 0.9 */
#define NTHR 3 /* gel thresholds */
#define SEEDS_MAX 64

static const double thresholds[NTHR] = {0.005, 0.01, 0.02};

typedef struct run_out {
    double gel[NT], gel_end, t_end, t_thr[NTHR]; /* t_thr: -1 if never passed */
    double cpu;                                  /* seconds of the steps */
    uint64_t kinds[CHAIN_KINDS], ruptures;
} run_out;

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double gel_of(const chain *c)
{
    chain_stats st;
    chain_get_stats(c, &st);
    return st.total_sides ? (double)st.max_sides / (double)st.total_sides : 0;
}

static int run(uint32_t cells, uint64_t seed, chain_rules rules, run_out *o)
{
    dcel *d = NULL;
    char msg[256];
    if (vor_generate(cells, seed, DCEL_SQUARE, false, &d, msg, sizeof msg)) {
        fprintf(stderr, "generate: %s\n", msg);
        return -1;
    }
    uint32_t N = d->live_f;
    chain *c = chain_new_rules(d, rules);
    rng *r = rng_alloc(seed + 1000);
    if (!c || !r) return -1;
    for (int k = 0; k < NTHR; k++)
        o->t_thr[k] = -1;
    uint64_t m = 0, got = 1;
    int next_t = 0;
    double t0 = cpu_now();
    while (got) {
        chain_step(c, r, 1, &got);
        m += got;
        double t = (double)m / N, g = gel_of(c);
        for (int k = 0; k < NTHR; k++)
            if (o->t_thr[k] < 0 && g >= thresholds[k]) o->t_thr[k] = t;
        while (next_t < NT && (m >= (uint64_t)ceil(0.1 * (next_t + 1) * N) || !got))
            o->gel[next_t++] = g;
    }
    o->cpu = cpu_now() - t0;
    o->gel_end = gel_of(c);
    o->t_end = (double)m / N;
    chain_stats st;
    chain_get_stats(c, &st);
    for (int k = 0; k < CHAIN_KINDS; k++)
        o->kinds[k] = st.by_type[k];
    o->ruptures = st.ruptures;
    chain_free(c);
    rng_free(r);
    dcel_free(d);
    return 0;
}

/* mean and standard error of x[0..n) */
static void mse(const double *x, int n, double *mean, double *se)
{
    double s = 0, q = 0;
    for (int i = 0; i < n; i++)
        s += x[i];
    *mean = n ? s / n : 0;
    for (int i = 0; i < n; i++)
        q += (x[i] - *mean) * (x[i] - *mean);
    *se = n > 1 ? sqrt(q / (n - 1) / n) : 0;
}

static void print_pm(const char *label, const double *x, int n)
{
    double m, se;
    mse(x, n, &m, &se);
    printf("  %-24s %.5f +- %.5f (n = %d)\n", label, m, se, n);
}

int main(int argc, char **argv)
{
    uint32_t cells = argc > 1 ? (uint32_t)strtoul(argv[1], NULL, 10) : 30000;
    int seeds = argc > 2 ? atoi(argv[2]) : 8;
    if (seeds < 1) seeds = 1;
    if (seeds > SEEDS_MAX) seeds = SEEDS_MAX;
    static run_out out[2][SEEDS_MAX];
    static const char *const names[2] = {"typical", "relaxed"};
    for (int s = 0; s < seeds; s++)
        for (int k = 0; k < 2; k++) /* alternate the order so drift on a shared box cancels */
        {
            int rule = (s + k) % 2;
            if (run(cells, 1 + (uint64_t)s, (chain_rules)rule, &out[rule][s])) return 1;
        }
    printf("Voronoi square, %u cells, %d seeds: gel fraction (max sides / total sides)\n", cells,
           seeds);
    printf("  t     typical              relaxed              relaxed - typical (paired)\n");
    for (int i = 0; i < NT; i++) {
        double a[SEEDS_MAX], b[SEEDS_MAX], dlt[SEEDS_MAX], ma, sa, mb, sb, md, sd;
        for (int s = 0; s < seeds; s++)
            a[s] = out[0][s].gel[i], b[s] = out[1][s].gel[i], dlt[s] = b[s] - a[s];
        mse(a, seeds, &ma, &sa), mse(b, seeds, &mb, &sb), mse(dlt, seeds, &md, &sd);
        printf("  %.1f   %.5f +- %.5f   %.5f +- %.5f   %+.5f +- %.5f\n", 0.1 * (i + 1), ma, sa, mb,
               sb, md, sd);
    }
    for (int rule = 0; rule < 2; rule++) {
        printf("%s:\n", names[rule]);
        double x[SEEDS_MAX], cpu = 0;
        uint64_t rup = 0;
        for (int s = 0; s < seeds; s++)
            x[s] = out[rule][s].t_end, cpu += out[rule][s].cpu, rup += out[rule][s].ruptures;
        print_pm("absorbed at t", x, seeds);
        for (int s = 0; s < seeds; s++)
            x[s] = out[rule][s].gel_end;
        print_pm("gel fraction at the end", x, seeds);
        for (int k = 0; k < NTHR; k++) {
            int n = 0;
            for (int s = 0; s < seeds; s++)
                if (out[rule][s].t_thr[k] >= 0) x[n++] = out[rule][s].t_thr[k];
            char label[64];
            snprintf(label, sizeof label, "t at gel >= %.3f", thresholds[k]);
            print_pm(label, x, n);
        }
        printf("  %.2f M ruptures/s (one rupture per call, gel read after each)\n",
               (double)rup / cpu / 1e6);
    }
    static const char *const kinds[CHAIN_KINDS] = {"interior",
                                                   "one wall",
                                                   "two walls",
                                                   "halo",
                                                   "isthmus neighbour",
                                                   "isthmus neighbour + wall",
                                                   "two isthmus neighbours",
                                                   "isthmus",
                                                   "isthmus + wall"};
    uint64_t tot[CHAIN_KINDS] = {0}, all = 0;
    for (int s = 0; s < seeds; s++)
        for (int k = 0; k < CHAIN_KINDS; k++)
            tot[k] += out[1][s].kinds[k], all += out[1][s].kinds[k];
    printf("relaxed reactions by kind (share of all ruptures):\n");
    for (int k = 0; k < CHAIN_KINDS; k++)
        printf("  %-26s %.5f\n", kinds[k], all ? (double)tot[k] / (double)all : 0);
    return 0;
}

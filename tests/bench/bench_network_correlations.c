/* bench_network_correlations.c -- the mean-field assumption measured on the network: the
 * mean-field chain draws the neighbours of a rupture independently of the cell, so it
 * predicts m(n) = <n^2>/<n> for every n (m_uncorrelated) and no neighbour correlation. This
 * prints, over time, the network's m(n) for n = 3..8, that prediction, Pearson's r of
 * neighbouring side numbers and the fitted Aboav parameter a, averaged over seeds with
 * standard errors (Voronoi start on the torus, uniform selection).
 *
 * usage: bench_network_correlations [cells (default 100000)] [seeds (default 4)] */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "network.h"

#define NT 7
static const double times[NT] = {0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.9};
#define NCOL 9 /* m(3..8), m_uncorrelated, r, a */

static double field(const model_stats *s, const char *name)
{
    for (size_t i = 0; i < s->nfields; i++)
        if (strcmp(s->field[i].name, name) == 0) return s->field[i].u.r;
    return NAN;
}

/* One seed's row at the current time: m(3..8) (NaN when absent), the prediction, r, a. */
static void row(const model *m, double *v)
{
    model_stats s;
    model_error err;
    for (int c = 0; c < NCOL; c++)
        v[c] = NAN;
    if (model_get_statistics(m, &s, &err)) return;
    for (size_t t = 0; t < s.ntables; t++) {
        if (strcmp(s.table[t].name, "aboav_weaire")) continue;
        for (size_t r = 0; r < s.table[t].nrows; r++) {
            int n = (int)s.table[t].v[4 * r];
            if (n >= 3 && n <= 8) v[n - 3] = s.table[t].v[4 * r + 2];
        }
    }
    v[6] = field(&s, "m_uncorrelated");
    v[7] = field(&s, "neighbour_side_correlation");
    v[8] = field(&s, "aboav_a");
    model_stats_free(&s);
}

int main(int argc, char **argv)
{
    uint64_t cells = argc > 1 ? strtoull(argv[1], NULL, 10) : 100000;
    int seeds = argc > 2 ? atoi(argv[2]) : 4;
    if (seeds < 1) seeds = 1;
    double sum[NT][NCOL] = {{0}}, sq[NT][NCOL] = {{0}};
    int cnt[NT][NCOL] = {{0}};
    for (int k = 0; k < seeds; k++) {
        model_option_value opt = {.name = "domain", .type = MODEL_OPT_STRING, .u.s = "torus"};
        model_params p = {
            .preset = "voronoi", .cells = cells, .seed = 1 + (uint64_t)k, .opts = &opt, .nopts = 1};
        model *m = NULL;
        model_error err;
        if (model_create(&network_class, &p, &m, &err)) {
            fprintf(stderr, "create: %s\n", err.msg);
            return 1;
        }
        for (int t = 0; t < NT; t++) {
            model_step_result res;
            model_step(m, &(model_step_req){.ruptures = UINT64_MAX, .until_time = times[t]}, &res,
                       &err);
            double v[NCOL];
            row(m, v);
            for (int c = 0; c < NCOL; c++)
                if (!isnan(v[c])) sum[t][c] += v[c], sq[t][c] += v[c] * v[c], cnt[t][c]++;
        }
        model_free(m);
    }
    printf("network, Voronoi start on the torus, %llu cells, %d seeds: mean (standard error)\n",
           (unsigned long long)cells, seeds);
    printf("%4s", "t");
    const char *head[NCOL] = {"m(3)", "m(4)", "m(5)", "m(6)", "m(7)", "m(8)", "<n2>/<n>", "r", "a"};
    for (int c = 0; c < NCOL; c++)
        printf(" %15s", head[c]);
    printf("\n");
    for (int t = 0; t < NT; t++) {
        printf("%4.2f", times[t]);
        for (int c = 0; c < NCOL; c++) {
            int n = cnt[t][c];
            double mean = n ? sum[t][c] / n : NAN;
            double se = n > 1 ? sqrt((sq[t][c] - n * mean * mean) / (n - 1) / n) : NAN;
            printf(" %7.3f (%5.3f)", mean, se);
        }
        printf("\n");
    }
    return 0;
}

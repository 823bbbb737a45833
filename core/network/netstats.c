/* netstats.c -- network statistics (see netstats.h), in three named steps: neighbour
 * correlations, Lewis's law with areas and perimeters, the area Gini coefficient. */
#include "netstats.h"

#include <math.h>
#include <stdlib.h>

#include "geom.h"

/* Weighted least squares y = a + b x over k points; false if the x are all equal. */
static bool fit_line(const double *x, const double *y, const double *w, size_t k, double *a,
                     double *b)
{
    double sw = 0, sx = 0, sy = 0;
    for (size_t i = 0; i < k; i++)
        sw += w[i], sx += w[i] * x[i], sy += w[i] * y[i];
    if (sw <= 0) return false;
    double mx = sx / sw, my = sy / sw, sxx = 0, sxy = 0;
    for (size_t i = 0; i < k; i++)
        sxx += w[i] * (x[i] - mx) * (x[i] - mx), sxy += w[i] * (x[i] - mx) * (y[i] - my);
    if (!(sxx > 0)) return false;
    *b = sxy / sxx;
    *a = my - *b * mx;
    return true;
}

static uint32_t max_sides(const dcel *d)
{
    uint32_t m = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f] > m) m = d->sides[f];
    return m;
}

/* ---- neighbour correlations (Aboav-Weaire) ---- */

static const char *const aw_cols[] = {"n", "cells", "m", "n_m"};

static int aboav_weaire(const dcel *d, uint32_t nmax, model_stats *out)
{
    /* per n: cells, neighbour sides summed, neighbours counted (exact integers) */
    uint64_t *cnt = calloc(3 * ((size_t)nmax + 1), sizeof *cnt);
    if (!cnt) return MODEL_ENOMEM;
    uint64_t *nsum = cnt + nmax + 1, *ncnt = nsum + nmax + 1;
    uint64_t pairs = 0, sa = 0, saa = 0, sab = 0; /* over ordered pairs (n, n') */
    uint64_t cells = 0, s1 = 0, sq = 0;
    for (uint32_t f = 0; f < d->nf; f++) {
        uint32_t n = d->sides[f];
        if (!n) continue;
        cnt[n]++, cells++, s1 += n, sq += (uint64_t)n * n;
        /* every loop of f: fhalf's, then its holes' (relaxed rules, dcel.h) */
        uint32_t r = d->fhole ? d->fhole[f] : DCEL_NONE;
        for (uint32_t h0 = d->fhalf[f];; h0 = d->hole[r].half, r = d->hole[r].next) {
            uint32_t h = h0;
            do {
                uint32_t g = d->he[h ^ 1u].face;
                if (g != DCEL_OUTER) {
                    uint64_t k = d->sides[g];
                    nsum[n] += k, ncnt[n]++;
                    pairs++, sa += n, saa += (uint64_t)n * n, sab += n * k;
                }
                h = d->he[h].next;
            } while (h != h0);
            if (r == DCEL_NONE) break;
        }
    }
    size_t rows = 0;
    for (uint32_t n = 0; n <= nmax; n++)
        rows += ncnt[n] > 0;
    double *t = model_stats_table(out, "aboav_weaire", aw_cols, 4, rows);
    double *x = malloc((rows ? rows : 1) * 3 * sizeof *x);
    if (!t || !x) {
        free(cnt);
        free(x);
        return MODEL_ENOMEM;
    }
    double *y = x + rows, *w = y + rows, weaire = 0;
    size_t r = 0;
    for (uint32_t n = 0; n <= nmax; n++) {
        if (!ncnt[n]) continue;
        double m = (double)nsum[n] / (double)ncnt[n];
        t[4 * r] = n, t[4 * r + 1] = (double)cnt[n], t[4 * r + 2] = m, t[4 * r + 3] = n * m;
        x[r] = n, y[r] = n * m, w[r] = (double)cnt[n];
        weaire += (double)cnt[n] * n * m;
        r++;
    }
    double a0, b0;
    if (fit_line(x, y, w, rows, &a0, &b0)) {
        double a = 6 - b0;
        model_stats_real(out, "aboav_a", a);
        model_stats_real(out, "aboav_mu2", a0 - 6 * a);
    }
    if (cells) {
        model_stats_real(out, "weaire_mean_n_m", weaire / (double)cells);
        model_stats_real(out, "m_uncorrelated", (double)sq / (double)s1);
    }
    if (pairs) { /* both coordinates have the same marginal: each pair is seen both ways */
        double np = (double)pairs, mean = (double)sa / np;
        double var = (double)saa / np - mean * mean, cov = (double)sab / np - mean * mean;
        if (var > 0) model_stats_real(out, "neighbour_side_correlation", cov / var);
    }
    free(x);
    free(cnt);
    return MODEL_OK;
}

/* ---- Lewis's law, areas and perimeters ---- */

static const char *const lewis_cols[] = {"n", "cells", "mean_area", "area_over_mean",
                                         "mean_perimeter"};
static const char *const per_cols[] = {"lo", "hi", "cells"};

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Gini coefficient of v[0..n) (sorted here): sum_i (2i - n - 1) v_(i) / (n sum v). */
static double gini(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
    double num = 0, sum = 0;
    for (size_t i = 0; i < n; i++) {
        num += (2.0 * (double)(i + 1) - (double)n - 1.0) * v[i];
        sum += v[i];
    }
    return sum != 0 ? num / ((double)n * sum) : 0;
}

static int geometry_stats(const dcel *d, uint32_t nmax, model_stats *out)
{
    size_t k = (size_t)nmax + 1;
    double *acc = calloc(3 * k, sizeof *acc); /* per n: cells, area, perimeter */
    double *areas = malloc((d->live_f ? d->live_f : 1) * sizeof *areas);
    double *per = malloc((d->live_f ? d->live_f : 1) * sizeof *per);
    int rc = MODEL_ENOMEM;
    if (!acc || !areas || !per) goto done;
    size_t nc = 0;
    uint64_t nonpos = 0;
    double total = 0, ptotal = 0, pmax = 0;
    for (uint32_t f = 0; f < d->nf; f++) {
        uint32_t n = d->sides[f];
        if (!n) continue;
        double a = geom_cell_area(d, f), p = geom_cell_perimeter(d, f);
        acc[3 * n]++, acc[3 * n + 1] += a, acc[3 * n + 2] += p;
        areas[nc] = a, per[nc] = p, nc++;
        total += a, ptotal += p, nonpos += a <= 0;
        if (p > pmax) pmax = p;
    }
    size_t rows = 0;
    for (size_t n = 0; n < k; n++)
        rows += acc[3 * n] > 0;
    double *t = model_stats_table(out, "lewis", lewis_cols, 5, rows);
    double *pd =
        model_stats_table(out, "perimeter_distribution", per_cols, 3, NETSTATS_PERIMETER_BINS);
    if (!t || !pd) goto done;
    double mean_a = nc ? total / (double)nc : 0, mean_p = nc ? ptotal / (double)nc : 0;
    size_t r = 0;
    for (size_t n = 0; n < k; n++) {
        double c = acc[3 * n];
        if (!c) continue;
        double *row = t + 5 * r++;
        row[0] = (double)n, row[1] = c, row[2] = acc[3 * n + 1] / c;
        row[3] = mean_a != 0 ? row[2] / mean_a : 0, row[4] = acc[3 * n + 2] / c;
    }
    /* Lewis: A(n)/<A> against n, weighted by cells (x, y, w reuse the per-n sums) */
    for (size_t i = 0; i < rows; i++) {
        acc[i] = t[5 * i], acc[k + i] = t[5 * i + 3], acc[2 * k + i] = t[5 * i + 1];
    }
    double a0, b0;
    if (fit_line(acc, acc + k, acc + 2 * k, rows, &a0, &b0)) {
        model_stats_real(out, "lewis_slope", b0);
        model_stats_real(out, "lewis_intercept", a0);
    }
    model_stats_real(out, "area_total", total);
    model_stats_int(out, "cells_nonpositive_area", (int64_t)nonpos);
    model_stats_real(out, "perimeter_mean", mean_p);
    double top = mean_p > 0 ? pmax / mean_p : 1, width = top / NETSTATS_PERIMETER_BINS;
    for (size_t b = 0; b < NETSTATS_PERIMETER_BINS; b++)
        pd[3 * b] = (double)b * width, pd[3 * b + 1] = (double)(b + 1) * width;
    for (size_t i = 0; i < nc && mean_p > 0; i++) {
        size_t b = (size_t)(per[i] / mean_p / width);
        pd[3 * (b < NETSTATS_PERIMETER_BINS ? b : NETSTATS_PERIMETER_BINS - 1) + 2]++;
    }
    if (nc) model_stats_real(out, "area_gini", gini(areas, nc));
    rc = MODEL_OK;
done:
    free(acc);
    free(areas);
    free(per);
    return rc;
}

int netstats_add(const dcel *d, model_stats *out, model_error *err)
{
    uint32_t nmax = max_sides(d);
    int rc = aboav_weaire(d, nmax, out);
    if (!rc && geom_present(d)) rc = geometry_stats(d, nmax, out);
    if (rc) return model_error_set(err, rc, "out of memory for the statistics");
    return MODEL_OK;
}

const char *const netstats_scalars[] = {"aboav_a",
                                        "aboav_mu2",
                                        "weaire_mean_n_m",
                                        "m_uncorrelated",
                                        "neighbour_side_correlation",
                                        "lewis_slope",
                                        "lewis_intercept",
                                        "area_total",
                                        "area_gini",
                                        "cells_nonpositive_area",
                                        "perimeter_mean",
                                        NULL};

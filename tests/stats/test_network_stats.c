/* test_network_stats.c -- the statistics method against known answers: the regular
 * honeycomb (mu2 = 0, m(6) = 6, equal areas: Gini 0), a Poisson-Voronoi start (p_6 and mu2
 * against their known values, tolerances from the sample's own variance), Weaire's identity
 * on the torus (mean of n m(n) = 36 + mu2 exactly, at any time), the mean-field model's
 * mu2 from its histogram, Lloyd-relaxed starts (mu2 falling), and the Archimedean tilings'
 * exact values. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "dcel.h"
#include "network.h"
#include "test.h"

/* Known Poisson-Voronoi values (Hilhorst; Lazar, Mason, MacPherson and Srolovitz 2013). */
#define PV_P6 0.294680
#define PV_MU2 1.78081

static model *make(const model_class *cls, const char *preset, uint64_t cells, const char *dom,
                   bool geometry, uint64_t seed)
{
    model_option_value opts[2] = {
        {.name = "domain", .type = MODEL_OPT_STRING, .u.s = dom},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = geometry},
    };
    model_params p = {
        .preset = preset, .cells = cells, .seed = seed, .opts = opts, .nopts = dom ? 2 : 0};
    model *m = NULL;
    model_error err;
    if (model_create(cls, &p, &m, &err)) fprintf(stderr, "create: %s\n", err.msg);
    return m;
}

static const model_field *field(const model_stats *s, const char *name)
{
    for (size_t i = 0; i < s->nfields; i++)
        if (strcmp(s->field[i].name, name) == 0) return &s->field[i];
    return NULL;
}

static double real(const model_stats *s, const char *name)
{
    const model_field *f = field(s, name);
    return !f ? NAN : f->type == MODEL_FIELD_REAL ? f->u.r : (double)f->u.i;
}

static const model_table *table(const model_stats *s, const char *name)
{
    for (size_t i = 0; i < s->ntables; i++)
        if (strcmp(s->table[i].name, name) == 0) return &s->table[i];
    return NULL;
}

static void test_honeycomb(void)
{
    model *m = make(&network_class, "hex", 900, "torus", true, 1);
    model_stats s;
    model_error err;
    CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
    CHECK(real(&s, "mu2") == 0 && real(&s, "mean_sides") == 6);
    const model_table *aw = table(&s, "aboav_weaire");
    CHECK(aw && aw->nrows == 1 && aw->v[0] == 6 && aw->v[2] == 6 && aw->v[3] == 36);
    CHECK(!field(&s, "aboav_a")); /* one side number: no fit */
    CHECK(!field(&s, "neighbour_side_correlation"));
    CHECK(real(&s, "weaire_mean_n_m") == 36 && real(&s, "m_uncorrelated") == 6);
    CHECK_NEAR(real(&s, "area_total"), 1.0, 1e-12);
    CHECK_NEAR(real(&s, "area_gini"), 0.0, 1e-6); /* sites on the integer grid: ~1e-8 */
    const model_table *lw = table(&s, "lewis"), *pd = table(&s, "perimeter_distribution");
    CHECK(lw && lw->nrows == 1 && fabs(lw->v[3] - 1) < 1e-9);
    CHECK(pd && pd->nrows == 20 && pd->v[3 * 19 + 2] == real(&s, "cells"));
    CHECK(real(&s, "cells_nonpositive_area") == 0);
    model_stats_free(&s);
    model_free(m);
}

/* Poisson-Voronoi on the torus (no wall effects), 2x10^5 cells. The tolerance is five
 * standard errors: for p_6 the binomial sqrt(p(1-p)/N), for mu2 sqrt((mu4 - mu2^2)/N) with
 * mu4 from the sample (neighbouring cells are correlated; the test checks known values,
 * not the error model, so five of these is the margin). */
static void test_poisson_voronoi(void)
{
    const uint64_t N = 200000;
    model *m = make(&network_class, "voronoi", N, "torus", false, 3);
    model_stats s;
    model_error err;
    CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
    const model_table *aw = table(&s, "aboav_weaire");
    double p6 = 0, mu4 = 0, mu2 = real(&s, "mu2");
    for (size_t r = 0; aw && r < aw->nrows; r++) {
        double n = aw->v[4 * r], c = aw->v[4 * r + 1];
        if (n == 6) p6 = c / (double)N;
        mu4 += c * pow(n - 6, 4) / (double)N;
    }
    double tol6 = 5 * sqrt(PV_P6 * (1 - PV_P6) / (double)N);
    double tol2 = 5 * sqrt((mu4 - mu2 * mu2) / (double)N);
    CHECKF(fabs(p6 - PV_P6) < tol6, "p6 %.5f, known %.5f, tolerance %.5f", p6, PV_P6, tol6);
    CHECKF(fabs(mu2 - PV_MU2) < tol2, "mu2 %.4f, known %.4f, tolerance %.4f", mu2, PV_MU2, tol2);
    /* many-sided cells have fewer-sided neighbours (Aboav): a > 0, a negative correlation,
     * m(n) falling from n = 4 to n = 9 (thousands of cells in each class here) */
    double a = real(&s, "aboav_a"), r = real(&s, "neighbour_side_correlation"), m4 = 0, m9 = 0;
    for (size_t k = 0; aw && k < aw->nrows; k++) {
        if (aw->v[4 * k] == 4) m4 = aw->v[4 * k + 2];
        if (aw->v[4 * k] == 9) m9 = aw->v[4 * k + 2];
    }
    printf("Poisson-Voronoi, %llu cells: p6 %.5f mu2 %.4f aboav a %.3f r %.4f m(4) %.3f m(9) "
           "%.3f\n",
           (unsigned long long)N, p6, mu2, a, r, m4, m9);
    CHECKF(a > 0 && r < 0 && m4 > m9, "aboav a = %g, r = %g", a, r);
    model_stats_free(&s);
    model_free(m);
}

/* Weaire's identity: on the torus <n> = 6 and sum_n N_n n m(n) = sum_cells n^2, so the mean
 * of n m(n) is 36 + mu2 exactly, at any time (checked to rounding). */
static void test_weaire_identity(void)
{
    model *m = make(&network_class, "voronoi", 5000, "torus", true, 9);
    uint64_t chunks[] = {0, 1, 100, 1000, 2000, 1500};
    for (size_t i = 0; i < sizeof chunks / sizeof chunks[0]; i++) {
        model_step_result res;
        model_error err;
        if (chunks[i])
            CHECK(model_step(m, &(model_step_req){.ruptures = chunks[i], .until_time = -1}, &res,
                             &err) == MODEL_OK);
        model_stats s;
        CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
        double lhs = real(&s, "weaire_mean_n_m"), rhs = 36 + real(&s, "mu2");
        CHECKF(fabs(lhs - rhs) <= 1e-12 * rhs, "after %zu chunks: %.15g vs %.15g", i, lhs, rhs);
        CHECK(real(&s, "mean_sides") == 6);
        CHECK_NEAR(real(&s, "area_total"), 1.0, 1e-11);
        model_stats_free(&s);
    }
    model_free(m);
}

/* The mean-field model has no neighbours: its statistics are the side moments, mu2 from its
 * histogram (hex: 0; a custom-free Voronoi start: as the histogram says). */
static void test_meanfield(void)
{
    const model_class *mf = model_find("meanfield");
    CHECK(mf != NULL);
    if (!mf) return;
    model *m = make(mf, "voronoi", 20000, NULL, false, 2);
    model_stats s;
    model_error err;
    CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
    model_hist h = {0};
    CHECK(model_get_histogram(m, &h, &err) == MODEL_OK);
    double n0 = 0, n1 = 0, n2 = 0;
    for (size_t i = 0; i < h.n; i++) {
        n0 += h.v[i].count;
        n1 += h.v[i].count * (double)h.v[i].sides;
        n2 += h.v[i].count * (double)h.v[i].sides * (double)h.v[i].sides;
    }
    CHECK_NEAR(real(&s, "mu2"), n2 / n0 - (n1 / n0) * (n1 / n0), 1e-9);
    CHECK(real(&s, "cells") == n0 && s.ntables == 0 && !field(&s, "aboav_a"));
    model_hist_free(&h);
    model_stats_free(&s);
    model_free(m);
}

/* Lloyd iterations: mu2 falls at every iteration, to well below 1.78 within three (measured
 * 1.77, 1.13, 0.91, 0.78 at 2x10^4 cells, against a standard error of about 0.02); every
 * foam valid with all its cells, areas summing to 1; square and torus. */
static void test_lloyd(const char *dom)
{
    double prev = 1e9;
    for (int64_t k = 0; k <= 3; k++) {
        model_option_value opts[3] = {
            {.name = "domain", .type = MODEL_OPT_STRING, .u.s = dom},
            {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = true},
            {.name = "lloyd", .type = MODEL_OPT_INT, .u.i = k},
        };
        model_params p = {.preset = "voronoi", .cells = 20000, .seed = 5, .opts = opts, .nopts = 3};
        model *m = NULL;
        model_error err;
        CHECK(model_create(&network_class, &p, &m, &err) == MODEL_OK);
        if (!m) return;
        model_stats s;
        CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
        double mu2 = real(&s, "mu2");
        CHECKF(mu2 < prev - 0.05, "%s lloyd %lld: mu2 %g after %g", dom, (long long)k, mu2, prev);
        prev = mu2;
        CHECK(real(&s, "cells") == 20000);
        CHECK_NEAR(real(&s, "area_total"), 1.0, 1e-11);
        CHECK(real(&s, "cells_nonpositive_area") == 0);
        char msg[256];
        CHECK(dcel_validate(net_dcel(m), msg, sizeof msg) == 0);
        model_stats_free(&s);
        model_free(m);
    }
    CHECKF(prev < 1.0, "%s: mu2 %g after three Lloyd iterations", dom, prev);
    model_option_value bad[1] = {{.name = "lloyd", .type = MODEL_OPT_INT, .u.i = 2}};
    model_params p = {.preset = "hex", .cells = 100, .seed = 1, .opts = bad, .nopts = 1};
    model *m = NULL;
    model_error err;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL && !m &&
          strstr(err.msg, "voronoi"));
}

/* The Archimedean tilings have exact statistics: per lattice point 4.8.8 has an octagon
 * and a square, 4.6.12 a 12-gon, two hexagons and three squares, 3.12.12 a 12-gon and two
 * triangles; each cell's neighbours are known, hence mu2 and m(n) (36 + mu2 = the mean of
 * n m(n) follows). Then ruptures to absorption keep the foam valid and the areas summing
 * to 1. */
static void test_tilings(void)
{
    struct {
        const char *name;
        double mu2;
        int n[3];
        double p[3], m[3];
        double area_ratio; /* mean area of the last class over the first, edge e: exact */
    } t[] = {
        {"4.8.8", 4, {4, 8, 0}, {0.5, 0.5, 0}, {8, 6, 0}, 2 * (1 + sqrt(2.0))},
        {"4.6.12", 8, {4, 6, 12}, {0.5, 1.0 / 3, 1.0 / 6}, {9, 8, 5}, 3 * (2 + sqrt(3.0))},
        {"3.12.12", 18, {3, 12, 0}, {2.0 / 3, 1.0 / 3, 0}, {12, 7.5, 0}, 12 + 8 * sqrt(3.0)},
    };
    for (size_t k = 0; k < 3; k++) {
        model *m = make(&network_class, t[k].name, 2000, "torus", true, 1);
        CHECK(m != NULL);
        if (!m) continue;
        model_stats s;
        model_error err;
        CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
        double N = real(&s, "cells");
        CHECKF(fabs(real(&s, "mu2") - t[k].mu2) < 1e-12, "%s: mu2 %g", t[k].name, real(&s, "mu2"));
        CHECK(real(&s, "mean_sides") == 6);
        CHECK_NEAR(real(&s, "weaire_mean_n_m"), 36 + t[k].mu2, 1e-12);
        const model_table *aw = table(&s, "aboav_weaire"), *lw = table(&s, "lewis");
        size_t rows = t[k].n[2] ? 3 : 2;
        CHECK(aw && aw->nrows == rows && lw && lw->nrows == rows);
        for (size_t r = 0; aw && r < aw->nrows && r < rows; r++) {
            CHECK(aw->v[4 * r] == t[k].n[r]);
            CHECK_NEAR(aw->v[4 * r + 1] / N, t[k].p[r], 1e-12);
            CHECK_NEAR(aw->v[4 * r + 2], t[k].m[r], 1e-12);
        }
        if (lw && lw->nrows == rows)
            CHECKF(fabs(lw->v[5 * (rows - 1) + 2] / lw->v[2] - t[k].area_ratio) < 1e-6,
                   "%s: area ratio %.9g, exact %.9g", t[k].name,
                   lw->v[5 * (rows - 1) + 2] / lw->v[2], t[k].area_ratio);
        CHECK_NEAR(real(&s, "area_total"), 1.0, 1e-12);
        model_stats_free(&s);
        model_step_result res;
        CHECK(model_step(m, &(model_step_req){.ruptures = UINT64_MAX, .until_time = -1}, &res,
                         &err) == MODEL_OK);
        char msg[256];
        CHECK(res.stop == MODEL_STOP_ABSORBED && res.performed > 0);
        CHECK(dcel_validate(net_dcel(m), msg, sizeof msg) == 0);
        CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
        CHECK_NEAR(real(&s, "area_total"), 1.0, 1e-11);
        CHECK_NEAR(real(&s, "weaire_mean_n_m"), 36 + real(&s, "mu2"), 1e-9);
        model_stats_free(&s);
        model_free(m);
    }
    /* on the square, clipped to the box: every cell away from the walls is one of the
     * tiling's polygons, the cut ones add about 4 sqrt(N) cells, areas sum to 1, and the foam
     * stays valid to absorption */
    for (size_t k = 0; k < 3; k++) {
        model *m = make(&network_class, t[k].name, 2000, "square", true, 1);
        CHECK(m != NULL);
        if (!m) continue;
        const dcel *d = net_dcel(m);
        CHECKF(d->live_f >= 2000 && d->live_f <= 2000 + 8 * sqrt(2000.0), "%s: %u cells", t[k].name,
               d->live_f);
        uint32_t inner = 0;
        for (uint32_t f = 0; f < d->nf; f++) {
            uint32_t h = d->fhalf[f], h0 = h;
            bool walls = false;
            do {
                walls = walls || d->vwall[d->he[h].origin];
                h = d->he[h].next;
            } while (h != h0);
            if (walls) continue;
            inner++;
            CHECKF(d->sides[f] == (uint32_t)t[k].n[0] || d->sides[f] == (uint32_t)t[k].n[1] ||
                       d->sides[f] == (uint32_t)t[k].n[2],
                   "%s: inner cell %u has %u sides", t[k].name, f, d->sides[f]);
        }
        CHECK(inner > d->live_f / 2);
        model_stats s;
        model_error err;
        CHECK(model_get_statistics(m, &s, &err) == MODEL_OK);
        CHECK_NEAR(real(&s, "area_total"), 1.0, 1e-11);
        model_stats_free(&s);
        model_step_result res;
        CHECK(model_step(m, &(model_step_req){.ruptures = UINT64_MAX, .until_time = -1}, &res,
                         &err) == MODEL_OK);
        char msg[256];
        CHECK(res.stop == MODEL_STOP_ABSORBED && res.performed > 0);
        CHECKF(dcel_validate(net_dcel(m), msg, sizeof msg) == 0, "%s: %s", t[k].name, msg);
        model_free(m);
    }
}

int main(void)
{
    test_tilings();
    test_lloyd("square");
    test_lloyd("torus");
    test_honeycomb();
    test_poisson_voronoi();
    test_weaire_identity();
    test_meanfield();
    return TEST_DONE();
}

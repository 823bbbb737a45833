/* test_meanfield_paper.c -- the mean-field chain against the paper's findings (hexagonal
 * start): gelation between t = 0.7 and 0.85, and the known t = 0.85/0.9 fractions. */
#include "meanfield.h"
#include "test.h"

static model *hex(uint64_t n, uint64_t seed)
{
    model_params p = {.preset = "hex", .cells = n, .seed = seed};
    model *m = NULL;
    CHECK(model_create(&meanfield_class, &p, &m, NULL) == MODEL_OK);
    return m;
}

static void to_time(model *m, double t)
{
    model_step_req q = {.ruptures = UINT64_MAX, .until_time = t};
    model_step_result r;
    CHECK(model_step(m, &q, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_TIME);
}

int main(void)
{
    /* N = 10^5, five seeds: gel fraction below 0.01 up to t = 0.7, above 0.1 from 0.85 */
    for (uint64_t seed = 1; seed <= 5; seed++) {
        model *m = hex(100000, seed);
        model_summary s;
        for (double t = 0.05; t <= 0.7 + 1e-9; t += 0.05) {
            to_time(m, t);
            model_get_summary(m, &s);
            CHECKF(s.gel_fraction < 0.01, "seed %llu t = %.2f gel %.4f", (unsigned long long)seed,
                   t, s.gel_fraction);
        }
        to_time(m, 0.85);
        model_get_summary(m, &s);
        CHECKF(s.gel_fraction > 0.1, "seed %llu t = 0.85 gel %.4f", (unsigned long long)seed,
               s.gel_fraction);
        to_time(m, 0.9);
        model_get_summary(m, &s);
        CHECK(s.gel_fraction > 0.1);
        model_free(m);
    }
    /* N = 10^6: the values docs/models.md §5 quotes for the chain and the gel kinetic system at
     * t = 0.85 (3-gons 0.597, gel 0.231) and 0.9 (0.806, 0.376). The 3-gon fraction of
     * ~10^5 remaining cells fluctuates by ~0.002; the gel, one cell, by ~0.01. */
    double t[2] = {0.85, 0.9}, p3[2] = {0.597, 0.806}, gel[2] = {0.231, 0.376};
    model *m = hex(1000000, 2026);
    for (int i = 0; i < 2; i++) {
        to_time(m, t[i]);
        model_summary s;
        model_get_summary(m, &s);
        double f3 = (double)mf_count(m, 3) / s.cells;
        printf("t = %.2f: 3-gon fraction %.4f (expected %.3f), gel %.4f (expected %.3f)\n", t[i],
               f3, p3[i], s.gel_fraction, gel[i]);
        CHECK_NEAR(f3, p3[i], 0.01);
        CHECK_NEAR(s.gel_fraction, gel[i], 0.03);
    }
    model_free(m);

    /* disordered start: the n-gon counts of a clipped Voronoi diagram of 10^5 sites (the
     * paper's mean-field voronoi start); gelation near t = 0.75 */
    model_params vp = {.preset = "voronoi", .cells = 100000, .seed = 3};
    CHECK(model_create(&meanfield_class, &vp, &m, NULL) == MODEL_OK);
    model_summary s;
    model_get_summary(m, &s);
    double f6 = (double)mf_count(m, 6) / s.cells;
    printf("voronoi start: 6-gon fraction %.4f, mean sides %.4f\n", f6, s.total_sides / s.cells);
    CHECK(s.cells == 100000 && s.total_sides < 6 * s.cells);
    CHECK_NEAR(f6, 0.295, 0.01); /* Poisson-Voronoi 0.295; walls shift it by ~1/sqrt(N) */
    double tg = 0;
    for (double t = 0.5; t < 0.95 && !tg; t += 0.01) {
        to_time(m, t);
        model_get_summary(m, &s);
        if (s.gel_fraction > 0.05) tg = t;
    }
    printf("voronoi start: gel fraction first above 0.05 at t = %.2f\n", tg);
    CHECK(tg > 0.7 && tg < 0.82);
    model_free(m);
    return TEST_DONE();
}

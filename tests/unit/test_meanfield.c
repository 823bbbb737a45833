/* test_meanfield.c -- unit tests of the mean-field chain: exact draw law, invariants,
 * absorption, chunked determinism, custom presets and the sparse side store. */
#include "meanfield.h"
#include "test.h"

#include <string.h>

#define MAXK 8 /* distinct side counts in a draw-law test state */

static model *make_custom(const int64_t *sides, const double *counts, size_t n, uint64_t seed)
{
    model_hist_entry e[32];
    for (size_t i = 0; i < n; i++)
        e[i] = (model_hist_entry){sides[i], counts[i]};
    model_option_value o = {.name = "histogram", .type = MODEL_OPT_HISTOGRAM, .u.h = {e, n}};
    model_params p = {.preset = "custom", .seed = seed, .opts = &o, .nopts = 1};
    model *m = NULL;
    model_error err;
    int rc = model_create(&meanfield_class, &p, &m, &err);
    CHECKF(rc == MODEL_OK, "create: %s", err.msg);
    return m;
}

static model *make_hex(uint64_t cells, uint64_t seed)
{
    model_params p = {.preset = "hex", .cells = cells, .seed = seed};
    model *m = NULL;
    model_error err;
    CHECK(model_create(&meanfield_class, &p, &m, &err) == MODEL_OK);
    return m;
}

/* Exact law of (nu1, nu2, s1, s2) over the K distinct side counts sv[] with counts L[],
 * computed directly from the definition: Q~, Q~ without replacement, then (Q, Q)
 * conditioned on != (3,3). P is indexed by compact indices, ((a*K + b)*K + i)*K + j. */
static void exact_law(const int64_t *sv, const double *L, int K, double *P)
{
    double pool[MAXK];
    memset(P, 0, sizeof(double) * K * K * K * K);
    double w4 = 0;
    for (int n = 0; n < K; n++)
        if (sv[n] >= 4) w4 += sv[n] * L[n];
    for (int a = 0; a < K; a++) {
        if (!L[a] || sv[a] < 4) continue;
        double pa = sv[a] * L[a] / w4;
        memcpy(pool, L, (size_t)K * sizeof *pool);
        pool[a]--;
        double w4b = w4 - sv[a];
        for (int b = 0; b < K; b++) {
            if (!pool[b] || sv[b] < 4) continue;
            double pb = sv[b] * pool[b] / w4b;
            pool[b]--;
            double W = 0;
            for (int n = 0; n < K; n++)
                W += sv[n] * pool[n];
            double joint[MAXK][MAXK] = {{0}}, Z = 0;
            for (int i = 0; i < K; i++) {
                if (!pool[i]) continue;
                for (int j = 0; j < K; j++) {
                    double cj = pool[j] - (i == j);
                    if (cj <= 0 || (sv[i] == 3 && sv[j] == 3)) continue;
                    joint[i][j] = (sv[i] * pool[i] / W) * (sv[j] * cj / (W - sv[i]));
                    Z += joint[i][j];
                }
            }
            for (int i = 0; i < K; i++)
                for (int j = 0; j < K; j++)
                    if (joint[i][j]) P[((a * K + b) * K + i) * K + j] += pa * pb * joint[i][j] / Z;
            pool[b]++;
        }
    }
}

static int index_of(const int64_t *sv, int K, uint64_t side)
{
    for (int k = 0; k < K; k++)
        if ((uint64_t)sv[k] == side) return k;
    return -1;
}

/* Chi-square quantile at upper tail 1e-4 (Wilson-Hilferty): a fixed-seed test that fails
 * only if the sampler's law differs from the exact one. */
static double chi2_crit(int df)
{
    double z = 3.719, h = 2.0 / (9.0 * df);
    double c = 1 - h + z * sqrt(h);
    return df * c * c * c;
}

static void test_draw_law(const int64_t *sides, const double *counts, size_t n, bool literal,
                          int trials)
{
    int K = (int)n;
    static double P[MAXK * MAXK * MAXK * MAXK], obs[MAXK * MAXK * MAXK * MAXK];
    exact_law(sides, counts, K, P);
    memset(obs, 0, sizeof obs);
    for (int t = 0; t < trials; t++) {
        model *m = make_custom(sides, counts, n, (uint64_t)t + (literal ? 1000000 : 0));
        uint64_t tr[4];
        CHECK(mf_rupture_traced(m, tr, literal) == MODEL_OK);
        int k0 = index_of(sides, K, tr[0]), k1 = index_of(sides, K, tr[1]),
            k2 = index_of(sides, K, tr[2]), k3 = index_of(sides, K, tr[3]);
        CHECK(k0 >= 0 && k1 >= 0 && k2 >= 0 && k3 >= 0);
        if (k0 < 0 || k1 < 0 || k2 < 0 || k3 < 0) break;
        size_t k = (size_t)((k0 * K + k1) * K + k2) * K + k3;
        CHECKF(P[k] > 0, "impossible outcome (%llu,%llu,%llu,%llu)", (unsigned long long)tr[0],
               (unsigned long long)tr[1], (unsigned long long)tr[2], (unsigned long long)tr[3]);
        obs[k]++;
        model_free(m);
    }
    double chi2 = 0, psum = 0;
    int cells = 0;
    for (size_t k = 0; k < (size_t)(K * K * K * K); k++) {
        if (P[k] <= 0) continue;
        double e = P[k] * trials;
        chi2 += (obs[k] - e) * (obs[k] - e) / e;
        psum += P[k];
        cells++;
    }
    CHECK_NEAR(psum, 1.0, 1e-12);
    CHECK(cells >= 4);
    double crit = chi2_crit(cells - 1);
    CHECKF(chi2 < crit, "chi2 = %.1f over %d outcomes (crit %.1f), literal=%d", chi2, cells, crit,
           literal);
    printf("draw law (%s): %d outcomes, chi2 = %.1f (crit %.1f)\n",
           literal ? "literal rejection" : "default sampler", cells, chi2, crit);
}

static void test_invariants(void)
{
    model *m = make_hex(2000, 3);
    model_summary s0, s1;
    model_get_summary(m, &s0);
    CHECK(s0.cells == 2000 && s0.total_sides == 12000 && s0.ruptures == 0 && !s0.absorbed);
    model_step_req one = {.ruptures = 1, .until_time = -1};
    for (;;) {
        model_step_result r;
        CHECK(model_step(m, &one, &r, NULL) == MODEL_OK);
        model_get_summary(m, &s1);
        if (r.performed == 0) {
            CHECK(r.stop == MODEL_STOP_ABSORBED && s1.absorbed);
            break;
        }
        CHECK(s1.cells == s0.cells - 1);
        CHECK(s1.total_sides == s0.total_sides - 6);
        CHECK(s1.ruptures == s0.ruptures + 1);
        s0 = s1;
    }
    /* absorbed exactly when fewer than 3 cells have >= 4 sides or fewer than 4 cells */
    uint64_t c4 = (uint64_t)s1.cells - mf_count(m, 3);
    CHECK(c4 < 3 || s1.cells < 4);
    CHECK(s1.time == (double)s1.ruptures / 2000.0);
    /* a further step performs nothing */
    model_step_result r;
    model_step_req ten = {.ruptures = 10, .until_time = -1};
    CHECK(model_step(m, &ten, &r, NULL) == MODEL_OK && r.performed == 0 &&
          r.stop == MODEL_STOP_ABSORBED);
    model_free(m);
}

static bool same_hist(const model *a, const model *b)
{
    model_hist ha = {0}, hb = {0};
    CHECK(model_get_histogram(a, &ha, NULL) == MODEL_OK);
    CHECK(model_get_histogram(b, &hb, NULL) == MODEL_OK);
    bool same = ha.n == hb.n && memcmp(ha.v, hb.v, ha.n * sizeof *ha.v) == 0;
    model_hist_free(&ha);
    model_hist_free(&hb);
    return same;
}

static void test_chunking(void)
{
    model *a = make_hex(100000, 7), *b = make_hex(100000, 7), *c = make_hex(100000, 8);
    model_step_result r;
    model_step_req k10 = {.ruptures = 10, .until_time = -1},
                   k20 = {.ruptures = 20, .until_time = -1};
    model_step(a, &k10, &r, NULL);
    model_step(a, &k10, &r, NULL);
    model_step(b, &k20, &r, NULL);
    CHECK(same_hist(a, b));
    /* uneven chunks deep into gelation */
    uint64_t chunks[] = {1, 999, 33333, 12345, 27322};
    for (size_t i = 0; i < 5; i++) {
        model_step_req q = {.ruptures = chunks[i], .until_time = -1};
        model_step(a, &q, &r, NULL);
        CHECK(r.performed == chunks[i]);
    }
    model_step_req big = {.ruptures = 1 + 999 + 33333 + 12345 + 27322, .until_time = -1};
    model_step(b, &big, &r, NULL);
    model_step(c, &k20, &r, NULL);
    CHECK(same_hist(a, b));
    CHECK(!same_hist(b, c)); /* a different seed gives a different path */
    model_free(a);
    model_free(b);
    model_free(c);
}

static void test_until_time(void)
{
    model *m = make_hex(100000, 1);
    model_step_req q = {.ruptures = UINT64_MAX, .until_time = 0.9};
    model_step_result r;
    CHECK(model_step(m, &q, &r, NULL) == MODEL_OK);
    model_summary s;
    model_get_summary(m, &s);
    CHECK(r.stop == MODEL_STOP_TIME && r.performed == 90000 && s.ruptures == 90000);
    CHECK(s.time == 0.9);
    /* already there: nothing to do */
    CHECK(model_step(m, &q, &r, NULL) == MODEL_OK && r.performed == 0 && r.stop == MODEL_STOP_TIME);
    CHECK(model_ruptures_until(3, 0, 1.0 / 3.0) == 1);
    CHECK(model_ruptures_until(10, 5, 0.5) == 0);
    CHECK(model_ruptures_until(10, 5, 0.51) == 1);
    model_free(m);
}

static void test_custom_and_errors(void)
{
    int64_t s[] = {5, 6, 7};
    double c[] = {10, 80, 10};
    model *m = make_custom(s, c, 3, 1);
    model_summary sm;
    model_get_summary(m, &sm);
    CHECK(sm.initial_cells == 100 && sm.total_sides == 600 && sm.max_sides == 7);
    CHECK_NEAR(sm.gel_fraction, 7.0 / 600.0, 1e-15);
    CHECK(mf_count(m, 6) == 80 && mf_count(m, 4) == 0);
    model_free(m);

    model_error err;
    model *x = NULL;
    model_hist_entry bad[] = {{6, 2.5}};
    model_option_value o = {.name = "histogram", .type = MODEL_OPT_HISTOGRAM, .u.h = {bad, 1}};
    model_params p = {.preset = "custom", .seed = 1, .opts = &o, .nopts = 1};
    CHECK(model_create(&meanfield_class, &p, &x, &err) == MODEL_EINVAL && !x);
    model_hist_entry two[] = {{2, 5}};
    o.u.h.v = two;
    CHECK(model_create(&meanfield_class, &p, &x, &err) == MODEL_EINVAL); /* 2-gons are not cells */
    p.preset = "hex";
    p.cells = 10;
    o.u.h.v = bad;
    CHECK(model_create(&meanfield_class, &p, &x, &err) == MODEL_EINVAL); /* histogram with hex */
    model_params q = {.preset = "custom", .seed = 1};
    CHECK(model_create(&meanfield_class, &q, &x, &err) == MODEL_EINVAL); /* custom, no histogram */
    model_params r = {.preset = "hex", .cells = 0, .seed = 1};
    CHECK(model_create(&meanfield_class, &r, &x, &err) == MODEL_EINVAL);
    r.cells = MF_CELLS_MAX + 1;
    CHECK(model_create(&meanfield_class, &r, &x, &err) == MODEL_EINVAL);
    r.cells = 10;
    r.seed = 1ULL << 40;
    CHECK(model_create(&meanfield_class, &r, &x, &err) == MODEL_EINVAL);
    model_params t = {.preset = "voronoi!", .cells = 10};
    CHECK(model_create(&meanfield_class, &t, &x, &err) == MODEL_EINVAL);
    CHECK(strstr(err.msg, "voronoi!") != NULL);
    /* tiny states: absorbing from the start */
    int64_t s3[] = {3, 4};
    double c3[] = {5, 2};
    m = make_custom(s3, c3, 2, 1);
    model_get_summary(m, &sm);
    CHECK(sm.absorbed);
    model_free(m);
}

static void test_sparse_store(void)
{
    /* run deep past gelation: one giant cell whose side count changes every merge */
    model *m = make_hex(200000, 11);
    model_step_req q = {.ruptures = UINT64_MAX, .until_time = 0.99};
    model_step_result r;
    CHECK(model_step(m, &q, &r, NULL) == MODEL_OK);
    model_summary s;
    model_get_summary(m, &s);
    model_hist h = {0};
    CHECK(model_get_histogram(m, &h, NULL) == MODEL_OK);
    double cells = 0, sides = 0, mx = 0;
    for (size_t i = 0; i < h.n; i++) {
        CHECK(h.v[i].count > 0 && h.v[i].sides >= 3);
        if (i) CHECK(h.v[i].sides > h.v[i - 1].sides);
        cells += h.v[i].count;
        sides += h.v[i].count * (double)h.v[i].sides;
        mx = (double)h.v[i].sides;
    }
    CHECK(cells == s.cells && sides == s.total_sides && mx == s.max_sides);
    CHECK(s.max_sides > 10000); /* a gel holding a macroscopic share of the sides */
    /* memory follows distinct side counts present, not the giant cell's size */
    CHECKF(model_get_mem_usage(m) < 64 * 1024 + 48 * h.n, "mem %zu for %zu distinct sides",
           model_get_mem_usage(m), h.n);
    model_hist_free(&h);
    model_free(m);
}

static void test_voronoi_preset(void)
{
    model_params p = {.preset = "voronoi", .cells = 2000, .seed = 5};
    model *a = NULL, *b = NULL, *c = NULL;
    CHECK(model_create(&meanfield_class, &p, &a, NULL) == MODEL_OK);
    CHECK(model_create(&meanfield_class, &p, &b, NULL) == MODEL_OK);
    p.seed = 6;
    CHECK(model_create(&meanfield_class, &p, &c, NULL) == MODEL_OK);
    model_summary s;
    model_get_summary(a, &s);
    CHECK(s.cells == 2000 && s.total_sides < 12000 && mf_count(a, 6) > 0);
    CHECK(same_hist(a, b) && !same_hist(a, c)); /* the seed alone fixes the start */
    model_step_req q = {.ruptures = 1000, .until_time = -1};
    model_step_result r;
    model_step(a, &q, &r, NULL);
    model_step(b, &q, &r, NULL);
    CHECK(same_hist(a, b));
    model_free(a);
    model_free(b);
    model_free(c);
    model_error err;
    p.cells = 200000000;
    CHECK(model_create(&meanfield_class, &p, &a, &err) == MODEL_ELIMIT && !a);
    CHECK(mf_mem_estimate(&p) > 200000000ULL * 200); /* the transient diagram is counted */
}

int main(void)
{
    test_voronoi_preset();
    test_invariants();
    test_chunking();
    test_until_time();
    test_custom_and_errors();
    test_sparse_store();
    /* exact draw law on small states, both samplers; the second is almost all 3-gons */
    int64_t sa[] = {3, 4, 5, 7};
    double ca[] = {2, 1, 2, 1};
    test_draw_law(sa, ca, 4, false, 60000);
    test_draw_law(sa, ca, 4, true, 60000);
    int64_t sb[] = {3, 4, 9};
    double cb[] = {12, 3, 1};
    test_draw_law(sb, cb, 3, false, 60000);
    test_draw_law(sb, cb, 3, true, 60000);
    /* side counts in both stores (dense below 68, sparse slots above) */
    int64_t sc[] = {3, 5, 66, 70, 300};
    double cc[] = {4, 2, 1, 2, 1};
    test_draw_law(sc, cc, 5, false, 60000);
    test_draw_law(sc, cc, 5, true, 60000);
    /* 3-gons hold over half the sides after any edge merges: the default sampler takes the
     * exact conditional draw here (sa and sc exercise its loop), across both stores */
    int64_t sd[] = {3, 5, 70, 90};
    double cd[] = {60, 2, 1, 1};
    test_draw_law(sd, cd, 4, false, 60000);
    return TEST_DONE();
}

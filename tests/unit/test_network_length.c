/* test_network_length.c -- length-weighted rupture selection: the sum tree's exact law, the
 * chain's draw law by chi-square on a small foam with known lengths (and the same test
 * rejecting the uniform law, so it has power), weights kept bit for bit through ruptures and
 * relaxations, a step equal to draw + rupture, chunking, and the option's errors. */
#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "chain.h"
#include "dcel.h"
#include "geom.h"
#include "model.h"
#include "network.h"
#include "rng.h"
#include "sumtree.h"
#include "test.h"
#include "voronoi.h"

static char msg[512];

/* The leaf the per-level law picks, from the leaves alone: at each level the node's 8
 * children's sums are summed directly over the leaves they cover, and child c taken where
 * u_j x (node's sum) falls among their running sums. *near is set when some level's point
 * lies within tol of a boundary (then rounding may legitimately decide the other way). */
static uint32_t reference_draw(const double *v, uint32_t n, uint32_t depth, const double *u,
                               double tol, bool *near)
{
    uint64_t span = 1; /* leaves under one child at the current level */
    for (uint32_t j = 1; j < depth; j++)
        span *= 8;
    uint64_t lo = 0; /* first leaf of the current node */
    for (uint32_t j = 0; j < depth; j++, span /= 8) {
        double g[8], sum = 0;
        for (int c = 0; c < 8; c++) {
            g[c] = 0;
            for (uint64_t i = lo + c * span; i < lo + (c + 1) * span && i < n; i++)
                g[c] += v[i];
            sum += g[c];
        }
        double x = u[j] * sum, acc = 0;
        int c = 0;
        while (c < 7 && (g[c] == 0 || acc + g[c] <= x)) {
            acc += g[c];
            if (fabs(acc - x) < tol) *near = true;
            c++;
        }
        if (fabs(acc + g[c] - x) < tol) *near = true;
        lo += c * span;
    }
    return (uint32_t)lo;
}

/* Hand-built tree: weights 0, 1, 2, 0, 3, 4 (total 10), one level above the leaves; u picks
 * the leaf whose prefix interval [P_i, P_i + w_i) holds 10u; zero-weight leaves are never
 * returned. */
static void test_sumtree(void)
{
    sumtree *t = sumtree_new(6);
    CHECK(sumtree_depth(t) == 1);
    double w[6] = {0, 1, 2, 0, 3, 4};
    for (uint32_t i = 0; i < 6; i++)
        sumtree_set(t, i, w[i]);
    CHECK(sumtree_total(t) == 10);
    struct {
        double u;
        uint32_t leaf;
    } cases[] = {{0.0, 1}, {0.0999, 1}, {0.1, 2}, {0.2999, 2},
                 {0.3, 4}, {0.5999, 4}, {0.6, 5}, {0.99999, 5}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++)
        CHECKF(sumtree_draw(t, &cases[k].u) == cases[k].leaf, "u=%g gives %u", cases[k].u,
               sumtree_draw(t, &cases[k].u));
    sumtree_set(t, 5, 0); /* the last leaf gone: u near 1 must not land on it */
    CHECK(sumtree_total(t) == 6 && sumtree_draw(t, &(double){0.9999999}) == 4);
    /* bulk fill gives the same sums as updates, bit for bit */
    sumtree *b = sumtree_new(6);
    for (uint32_t i = 0; i < 6; i++)
        sumtree_put(b, i, sumtree_get(t, i));
    sumtree_rebuild(b);
    CHECK(sumtree_total(b) == sumtree_total(t));
    sumtree_free(b);
    sumtree_free(t);
    /* four levels of 8-ary nodes: every draw is the leaf the per-level law picks from the
     * leaves themselves; sumtree_fix after puts equals sumtree_set, bit for bit */
    const uint32_t n = 1000;
    t = sumtree_new(n);
    b = sumtree_new(n);
    CHECK(sumtree_depth(t) == 4);
    double *v = malloc(n * sizeof *v), total = 0;
    rng *r = rng_alloc(3);
    for (uint32_t i = 0; i < n; i++) {
        v[i] = i % 7 == 3 ? 0 : rng_uniform(r);
        sumtree_set(t, i, v[i]);
        sumtree_put(b, i, v[i]);
    }
    sumtree_rebuild(b);
    for (uint32_t i = 0; i < n; i++)
        total += v[i];
    CHECK_NEAR(sumtree_total(t), total, 1e-12 * total);
    uint32_t wrong = 0, far = 0;
    for (int k = 0; k < 20000; k++) {
        double u[4];
        for (int j = 0; j < 4; j++)
            u[j] = rng_uniform(r);
        bool near = false;
        uint32_t want = reference_draw(v, n, 4, u, 1e-9, &near), got = sumtree_draw(t, u);
        wrong += (got != want && !near) || v[got] == 0;
        far += !near;
    }
    CHECK(wrong == 0 && far > 19900);
    /* a batch of changes, some leaves repeated, some in one group, one far off */
    uint32_t list[] = {5, 6, 7, 5, 999, 64, 0, 6}, nl = sizeof list / sizeof list[0];
    for (uint32_t k = 0; k < nl; k++) {
        double w = (double)(k + 1) / 3;
        sumtree_set(t, list[k], w);
        sumtree_put(b, list[k], w);
    }
    sumtree_fix(b, list, nl);
    bool same = true;
    for (uint32_t i = 0; i < n; i++)
        same = same && sumtree_get(b, i) == sumtree_get(t, i);
    CHECK(same && sumtree_total(b) == sumtree_total(t));
    for (int k = 0; k < 1000; k++) {
        double u[4] = {rng_uniform(r), rng_uniform(r), rng_uniform(r), rng_uniform(r)};
        same = same && sumtree_draw(b, u) == sumtree_draw(t, u);
    }
    CHECK(same);
    rng_free(r);
    free(v);
    sumtree_free(b);
    sumtree_free(t);
}

static double pearson_p(const uint64_t *obs, const double *expct, uint32_t k)
{
    double x2 = 0;
    for (uint32_t i = 0; i < k; i++)
        x2 += (obs[i] - expct[i]) * (obs[i] - expct[i]) / expct[i];
    return gsl_cdf_chisq_Q(x2, k - 1);
}

/* The draw law on a 40-cell torus foam (lengths from its coordinates): 2x10^5 draws against
 * len/sum by Pearson's chi-square (fixed seed; the test fails at p < 10^-3), and the uniform
 * law on the same draws rejected at p < 10^-9 (lengths vary by a factor ~10 here). */
static void test_draw_law(void)
{
    dcel *d;
    CHECK(vor_generate(40, 3, DCEL_TORUS, true, &d, msg, sizeof msg) == MODEL_OK);
    chain *c = chain_new(d);
    CHECK(chain_use_lengths(c) == 0);
    uint32_t k = chain_count(c), ne = d->nh / 2;
    double *len = calloc(ne, sizeof *len), sum = 0;
    uint32_t *slot = malloc(ne * sizeof *slot);
    for (uint32_t i = 0; i < k; i++) {
        uint32_t e = chain_edge_at(c, i);
        len[e] = geom_edge_length(d, e);
        slot[e] = i;
        sum += len[e];
    }
    CHECK_NEAR(chain_length_total(c), sum, 1e-12 * sum);
    const uint64_t M = 200000;
    uint64_t *obs = calloc(k, sizeof *obs);
    double *ex = malloc(k * sizeof *ex), *exu = malloc(k * sizeof *exu);
    rng *r = rng_alloc(99);
    uint32_t outside = 0;
    for (uint64_t j = 0; j < M; j++) {
        uint32_t e = chain_length_draw(c, r);
        if (!chain_is_rupturable(c, e))
            outside++;
        else
            obs[slot[e]]++;
    }
    for (uint32_t i = 0; i < k; i++) {
        ex[i] = (double)M * len[chain_edge_at(c, i)] / sum;
        exu[i] = (double)M / k;
    }
    CHECK(outside == 0 && k > 40);
    double p = pearson_p(obs, ex, k), pu = pearson_p(obs, exu, k);
    CHECKF(p > 1e-3, "chi-square p = %g for the length law over %u edges", p, k);
    CHECKF(pu < 1e-9, "uniform law not rejected: p = %g", pu);
    rng_free(r);
    free(obs);
    free(ex);
    free(exu);
    free(len);
    free(slot);
    chain_free(c);
    dcel_free(d);
}

/* A step is a draw and a rupture; the weights stay exact (chain_check compares every leaf
 * with the edge's length bit for bit) through ruptures to absorption and through relaxation. */
static void test_step_is_draw_rupture(dcel_domain dom)
{
    dcel *a, *b;
    CHECK(vor_generate(400, 5, dom, true, &a, msg, sizeof msg) == MODEL_OK);
    CHECK(vor_generate(400, 5, dom, true, &b, msg, sizeof msg) == MODEL_OK);
    chain *ca = chain_new(a), *cb = chain_new(b);
    CHECK(chain_use_lengths(ca) == 0 && chain_use_lengths(cb) == 0);
    rng *ra = rng_alloc(17), *rb = rng_alloc(17);
    uint32_t bad = 0;
    for (int round = 0; round < 40 && chain_count(ca) > 0; round++) {
        uint64_t done;
        CHECK(chain_step_length(ca, ra, 10, &done) == 0);
        for (uint64_t i = 0; i < done; i++)
            CHECK(chain_rupture(cb, chain_length_draw(cb, rb), NULL) == 0);
        if (chain_check(ca, msg, sizeof msg) || dcel_validate(a, msg, sizeof msg)) {
            fprintf(stderr, "round %d: %s\n", round, msg);
            bad++;
            break;
        }
        if (round % 8 == 7) { /* relax both */
            geom_relax(a, 2);
            geom_relax(b, 2);
            chain_lengths_changed(ca);
            chain_lengths_changed(cb);
        }
    }
    CHECK(bad == 0);
    CHECK(memcmp(a->he, b->he, a->nh * sizeof *a->he) == 0);
    CHECK(chain_length_total(ca) == chain_length_total(cb));
    rng_free(ra);
    rng_free(rb);
    chain_free(ca);
    chain_free(cb);
    dcel_free(a);
    dcel_free(b);
}

static model *make(const char *sel, bool geometry, int64_t relax, model_error *err)
{
    model_option_value opts[4] = {
        {.name = "domain", .type = MODEL_OPT_STRING, .u.s = "torus"},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = geometry},
        {.name = "selection", .type = MODEL_OPT_STRING, .u.s = sel},
        {.name = "relax_every", .type = MODEL_OPT_INT, .u.i = relax},
    };
    model_params p = {
        .preset = "voronoi", .cells = 2000, .seed = 4, .opts = opts, .nopts = relax ? 4 : 3};
    model *m = NULL;
    model_error e;
    model_create(&network_class, &p, &m, err ? err : &e);
    return m;
}

/* Chunking: 1500 ruptures at once or in uneven parts give the same foam (with relaxation). */
static void test_chunking(void)
{
    model *a = make("length", true, 64, NULL), *b = make("length", true, 64, NULL);
    CHECK(a && b);
    if (!a || !b) return;
    model_step_result res;
    model_error err;
    CHECK(model_step(a, &(model_step_req){.ruptures = 1500, .until_time = -1}, &res, &err) == 0);
    uint64_t parts[] = {1, 63, 1, 700, 5, 730};
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++)
        CHECK(model_step(b, &(model_step_req){.ruptures = parts[i], .until_time = -1}, &res,
                         &err) == 0);
    const dcel *da = net_dcel(a), *db = net_dcel(b);
    CHECK(memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0);
    CHECK(memcmp(da->x, db->x, da->nv * sizeof(double)) == 0);
    CHECK(chain_check(net_chain(a), msg, sizeof msg) == 0);
    model_free(a);
    model_free(b);
}

/* Long films break first: after the same number of ruptures from the same start, the
 * length-weighted run has removed more length per rupture than the uniform one. */
static void test_removes_long_films(void)
{
    model *u = make("uniform", true, 0, NULL), *l = make("length", true, 0, NULL);
    double total0 = 0;
    const dcel *d = net_dcel(u);
    for (uint32_t e = 0; e < d->nh / 2; e++)
        total0 += geom_edge_length(d, e);
    model_step_result res;
    model_error err;
    model_step(u, &(model_step_req){.ruptures = 600, .until_time = -1}, &res, &err);
    model_step(l, &(model_step_req){.ruptures = 600, .until_time = -1}, &res, &err);
    double tu = 0, tl = 0;
    const dcel *du = net_dcel(u), *dl = net_dcel(l);
    for (uint32_t e = 0; e < du->nh / 2; e++) {
        if (du->he[2 * e].origin != DCEL_NONE) tu += geom_edge_length(du, e);
        if (dl->he[2 * e].origin != DCEL_NONE) tl += geom_edge_length(dl, e);
    }
    CHECKF(tl < tu && tu < total0, "film length %g at start, %g uniform, %g length-weighted",
           total0, tu, tl);
    model_free(u);
    model_free(l);
}

static void test_options(void)
{
    model_error err = {0};
    CHECK(make("length", false, 0, &err) == NULL && err.code == MODEL_EINVAL &&
          strstr(err.msg, "geometry"));
    CHECK(make("heaviest", true, 0, &err) == NULL && err.code == MODEL_EINVAL);
    dcel *d;
    CHECK(vor_generate(50, 1, DCEL_SQUARE, false, &d, msg, sizeof msg) == MODEL_OK);
    chain *c = chain_new(d);
    CHECK(chain_use_lengths(c) == CHAIN_ENOGEOM);
    chain_free(c);
    dcel_free(d);
}

int main(void)
{
    test_sumtree();
    test_draw_law();
    test_step_is_draw_rupture(DCEL_SQUARE);
    test_step_is_draw_rupture(DCEL_TORUS);
    test_chunking();
    test_removes_long_films();
    test_options();
    return TEST_DONE();
}

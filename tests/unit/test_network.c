/* test_network.c -- the network model class: options, stepping, bookkeeping, determinism, SVG. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "chain.h"
#include "dcel.h"
#include "model.h"
#include "network.h"
#include "test.h"
#include "voronoi.h"

static char msg[512];

static model *make(const char *preset, uint64_t cells, uint64_t seed, const char *domain,
                   bool geometry, int *rc_out)
{
    model_option_value opts[2] = {
        {.name = "domain", .type = MODEL_OPT_STRING, .u.s = domain},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = geometry},
    };
    model_params p = {.preset = preset, .cells = cells, .seed = seed, .opts = opts, .nopts = 2};
    model *m = NULL;
    model_error err = {0};
    int rc = model_create(&network_class, &p, &m, &err);
    if (rc_out)
        *rc_out = rc;
    else if (rc)
        fprintf(stderr, "create %s %llu: %s\n", preset, (unsigned long long)cells, err.msg);
    return m;
}

static int64_t diag_int(const model *m, const char *name)
{
    model_field f[32];
    size_t n = model_get_diagnostics(m, f, 32);
    for (size_t i = 0; i < n && i < 32; i++)
        if (strcmp(f[i].name, name) == 0) return f[i].u.i;
    return -1;
}

static bool valid(const model *m)
{
    int rc = dcel_validate(net_dcel(m), msg, sizeof msg);
    if (rc) fprintf(stderr, "invalid dcel: %s\n", msg);
    int rc2 = chain_check(net_chain(m), msg, sizeof msg);
    if (rc2) fprintf(stderr, "chain check: %s\n", msg);
    return rc == 0 && rc2 == 0;
}

static void test_options(void)
{
    CHECK(model_has_preset(&network_class, "voronoi") && model_has_preset(&network_class, "hex"));
    CHECK(model_option_find(&network_class, "domain") &&
          model_option_find(&network_class, "geometry"));
    int rc;
    model *m = make("voronoi", 0, 1, "square", false, &rc);
    CHECK(!m && rc == MODEL_EINVAL);
    m = make("voronoi", (uint64_t)NET_CELLS_MAX + 1, 1, "square", false, &rc);
    CHECK(!m && rc == MODEL_ELIMIT);
    m = make("voronoi", 100, 1, "sphere", false, &rc);
    CHECK(!m && rc == MODEL_EINVAL);
    m = make("voronoi", VOR_TORUS_MIN - 1, 1, "torus", false, &rc); /* too few for a torus */
    CHECK(!m && rc == MODEL_EINVAL);
    model_free(m);
    model_params p = {.preset = "voronoi", .cells = 1000, .seed = 1};
    size_t est = network_class.mem_estimate(&p);
    m = make("voronoi", 1000, 1, "square", false, NULL);
    CHECK(m != NULL);
    if (!m) return;
    size_t use = model_get_mem_usage(m);
    CHECKF(use <= est && use < 300 * 1000, "usage %zu estimate %zu", use, est);
    model_summary s;
    model_get_summary(m, &s);
    CHECK(s.initial_cells == 1000 && s.cells == 1000 && s.ruptures == 0 && s.time == 0);
    CHECK(!s.absorbed && s.integral && s.max_sides >= 6 && s.total_sides > 5000);
    CHECK_NEAR(s.gel_fraction, s.max_sides / s.total_sides, 1e-15);
    model_hist h = {0};
    CHECK(model_get_histogram(m, &h, NULL) == MODEL_OK);
    double cells = 0, sides = 0;
    for (size_t i = 0; i < h.n; i++) {
        cells += h.v[i].count;
        sides += h.v[i].count * (double)h.v[i].sides;
        CHECK(h.v[i].sides >= 3 && h.v[i].count > 0 && (i == 0 || h.v[i].sides > h.v[i - 1].sides));
    }
    CHECK(cells == 1000 && sides == s.total_sides && h.v[h.n - 1].sides == (int64_t)s.max_sides);
    CHECK(diag_int(m, "rupturable_edges") > 1000 && diag_int(m, "doubled_edge_excluded") == 0);
    model_buf b = {0};
    model_error err;
    CHECK(model_get_svg(m, &b, &err) == MODEL_ENOTSUP);
    model_hist_free(&h);
    model_free(m);
    /* hand-built invalid foam is refused */
    dcel *d = dcel_alloc(4, 4, 1, false, false);
    memset(d->he, 0xff, 8 * sizeof *d->he);
    memset(d->vhalf, 0xff, 4 * sizeof *d->vhalf);
    d->live_f = 1;
    m = NULL;
    CHECK(net_create_from(d, 1, &m, &err) == MODEL_EINVAL && !m);
}

/* Step one rupture at a time with full validation: cells -1, vertices -2, edges -3, sides
 * -6, -5 or -4 by reaction type, until absorption. */
static void run_checked(const char *preset, uint64_t cells, uint64_t seed, const char *dom,
                        int every)
{
    model *m = make(preset, cells, seed, dom, false, NULL);
    CHECKF(m != NULL, "%s %llu %s", preset, (unsigned long long)cells, dom);
    if (!m) return;
    CHECK(valid(m));
    const dcel *d = net_dcel(m);
    model_summary s0, s1;
    model_get_summary(m, &s0);
    for (uint64_t i = 0;; i++) {
        int64_t t0 = diag_int(m, "reactions_interior"), t1 = diag_int(m, "reactions_one_wall");
        uint32_t V = d->live_v, E = d->live_e;
        model_step_req rq = {.ruptures = 1, .until_time = -1};
        model_step_result res;
        CHECK(model_step(m, &rq, &res, NULL) == MODEL_OK);
        model_get_summary(m, &s1);
        if (res.performed == 0) {
            CHECK(res.stop == MODEL_STOP_ABSORBED && s1.absorbed);
            CHECK(diag_int(m, "rupturable_edges") == 0);
            break;
        }
        int type = diag_int(m, "reactions_interior") > t0   ? 0
                   : diag_int(m, "reactions_one_wall") > t1 ? 1
                                                            : 2;
        bool ok = s1.cells == s0.cells - 1 && d->live_v == V - 2 && d->live_e == E - 3 &&
                  s1.total_sides == s0.total_sides - (6 - type) && s1.ruptures == s0.ruptures + 1;
        CHECKF(ok, "%s %llu seed %llu step %llu", preset, (unsigned long long)cells,
               (unsigned long long)seed, (unsigned long long)i);
        if (strcmp(dom, "torus") == 0) CHECK(type == 0);
        if (!ok) break;
        if (every && (i % (uint64_t)every == 0)) {
            bool v = valid(m);
            CHECKF(v, "seed %llu step %llu", (unsigned long long)seed, (unsigned long long)i);
            if (!v) break;
        }
        s0 = s1;
    }
    CHECK(valid(m));
    model_free(m);
}

static void test_random(void)
{
    for (uint64_t seed = 1; seed <= 40; seed++) {
        run_checked("voronoi", 2 + seed % 12, seed, "square",
                    1); /* the smallest diagrams, 2..13 sites */
        run_checked("voronoi", VOR_TORUS_MIN + seed % 40, seed, "torus", 1);
        run_checked("voronoi", 50 + 7 * seed, seed, "square", 1);
    }
    for (uint64_t seed = 1; seed <= 6; seed++) {
        run_checked("voronoi", 3000, seed, "square", 97);
        run_checked("voronoi", 3000, seed, "torus", 97);
        run_checked("hex", 50 * seed, seed, "square", 1);
        run_checked("hex", 50 * seed, seed, "torus", 1);
    }
    run_checked("hex", 2500, 3, "square", 101);
}

/* Time targets and chunking determinism: k1 then k2 ruptures equal k1 + k2 bit for bit. */
static void test_chunking(void)
{
    const char *doms[] = {"square", "torus"};
    for (int k = 0; k < 2; k++) {
        model *a = make("voronoi", 5000, 42, doms[k], true, NULL);
        model *b = make("voronoi", 5000, 42, doms[k], true, NULL);
        CHECK(a && b);
        if (!a || !b) return;
        model_step_req r1 = {.ruptures = 4000, .until_time = 0.5},
                       r2 = {.ruptures = 1234, .until_time = -1};
        model_step_result res;
        CHECK(model_step(a, &r1, &res, NULL) == MODEL_OK);
        CHECK(res.performed == 2500 && res.stop == MODEL_STOP_TIME);
        model_summary s;
        model_get_summary(a, &s);
        CHECK(s.time == 0.5 && s.ruptures == 2500);
        CHECK(model_step(a, &r1, &res, NULL) == MODEL_OK && res.performed == 0 &&
              res.stop == MODEL_STOP_TIME);
        CHECK(model_step(a, &r2, &res, NULL) == MODEL_OK && res.performed == 1234 &&
              res.stop == MODEL_STOP_DONE);
        /* b: many small chunks to the same count */
        uint64_t total = 0;
        for (uint64_t c = 1; total < 3734; c = c * 3 + 1) {
            model_step_req rq = {.ruptures = c < 3734 - total ? c : 3734 - total, .until_time = -1};
            CHECK(model_step(b, &rq, &res, NULL) == MODEL_OK);
            total += res.performed;
        }
        const dcel *da = net_dcel(a), *db = net_dcel(b);
        CHECK(memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0);
        CHECK(memcmp(da->sides, db->sides, da->nf * 4) == 0);
        model_buf ba = {0}, bb = {0};
        CHECK(model_get_svg(a, &ba, NULL) == MODEL_OK && model_get_svg(b, &bb, NULL) == MODEL_OK);
        CHECK(ba.len == bb.len && memcmp(ba.data, bb.data, ba.len) == 0);
        /* and the futures agree: run both to absorption */
        model_step_req all = {.ruptures = UINT64_MAX, .until_time = -1};
        model_step_result ra, rb;
        model_step(a, &all, &ra, NULL);
        model_step(b, &all, &rb, NULL);
        CHECK(ra.stop == MODEL_STOP_ABSORBED && rb.stop == MODEL_STOP_ABSORBED);
        CHECK(ra.performed == rb.performed && memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0);
        CHECK(valid(a));
        model_buf_free(&ba), model_buf_free(&bb);
        model_free(a), model_free(b);
    }
    /* different seeds differ */
    model *a = make("voronoi", 2000, 1, "square", false, NULL);
    model *b = make("voronoi", 2000, 2, "square", false, NULL);
    model_step_req rq = {.ruptures = 100, .until_time = -1};
    model_step_result res;
    model_step(a, &rq, &res, NULL), model_step(b, &rq, &res, NULL);
    CHECK(memcmp(net_dcel(a)->sides, net_dcel(b)->sides, 2000 * 4) != 0);
    model_free(a), model_free(b);
}

/* A foam large enough for the chain's ring-by-ring prefetch of the steps drawn ahead (at
 * least 2^17 edge slots): chunking still changes nothing and the set stays exact. */
static void test_chunking_large(void)
{
    const char *doms[] = {"square", "torus"};
    for (int k = 0; k < 2; k++) {
        model *a = make("voronoi", 60000, 7, doms[k], false, NULL);
        model *b = make("voronoi", 60000, 7, doms[k], false, NULL);
        CHECK(a && b && net_dcel(a)->nh / 2 >= (1u << 17));
        if (!a || !b) return;
        model_step_req one = {.ruptures = 30000, .until_time = -1};
        model_step_result res;
        CHECK(model_step(a, &one, &res, NULL) == MODEL_OK && res.performed == 30000);
        uint64_t total = 0;
        for (uint64_t c = 1; total < 30000; c = c * 2 + 1) {
            model_step_req rq = {.ruptures = c < 30000 - total ? c : 30000 - total,
                                 .until_time = -1};
            CHECK(model_step(b, &rq, &res, NULL) == MODEL_OK);
            total += res.performed;
        }
        const dcel *da = net_dcel(a), *db = net_dcel(b);
        CHECK(memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0);
        CHECK(valid(a) && valid(b));
        model_free(a), model_free(b);
    }
}

static size_t count_str(const char *s, const char *pat)
{
    size_t n = 0;
    for (const char *p = strstr(s, pat); p; p = strstr(p + 1, pat))
        n++;
    return n;
}

static void test_svg(void)
{
    const char *doms[] = {"square", "torus"};
    for (int k = 0; k < 2; k++) {
        model *m = make("voronoi", 2000, 5, doms[k], true, NULL);
        CHECK(m != NULL);
        if (!m) return;
        model_step_req rq = {.ruptures = 1000, .until_time = -1};
        model_step_result res;
        model_step(m, &rq, &res, NULL);
        model_buf b = {0};
        CHECK(model_get_svg(m, &b, NULL) == MODEL_OK);
        CHECK(b.len > 1000 && strncmp(b.data, "<svg", 4) == 0 && strstr(b.data, "</svg>"));
        /* one subpath per cell on the square (at least one on the torus) */
        size_t subpaths = count_str(b.data, "M");
        CHECKF(k == 0 ? subpaths == 1000 : subpaths >= 1000, "%zu subpaths", subpaths);
        CHECK(strstr(b.data, "3: ") != NULL); /* legend */
        model_buf_free(&b);
        model_free(m);
    }
    /* size at 10^5 cells: a few MB */
    model *m = make("voronoi", 100000, 9, "square", true, NULL);
    model_buf b = {0};
    CHECK(m && model_get_svg(m, &b, NULL) == MODEL_OK);
    CHECKF(b.len < 5000000, "%zu bytes", b.len);
    printf("svg at 1e5 cells: %zu bytes\n", b.len);
    model_buf_free(&b);
    model_free(m);
    /* hex square at t = 0 is drawable and has 6-gons */
    m = make("hex", 400, 1, "square", true, NULL);
    CHECK(m && model_get_svg(m, &b, NULL) == MODEL_OK && strstr(b.data, "6: "));
    model_buf_free(&b);
    model_free(m);
}

int main(void)
{
    test_options();
    test_random();
    test_chunking();
    test_chunking_large();
    test_svg();
    return TEST_DONE();
}

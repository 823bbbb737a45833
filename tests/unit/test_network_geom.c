/* test_network_geom.c -- geometry through ruptures: exact areas and perimeters, the foam
 * valid after every rupture, spring relaxation against known fixed points, relaxation at the
 * same rupture counts however steps are split, and the options rejected without geometry. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "chain.h"
#include "dcel.h"
#include "geom.h"
#include "lattice.h"
#include "model.h"
#include "network.h"
#include "rng.h"
#include "test.h"
#include "voronoi.h"

static char msg[512];

static model *make(const char *preset, uint64_t cells, const char *domain, bool geometry,
                   int64_t relax_every, model_error *err)
{
    model_option_value opts[3] = {
        {.name = "domain", .type = MODEL_OPT_STRING, .u.s = domain},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = geometry},
        {.name = "relax_every", .type = MODEL_OPT_INT, .u.i = relax_every},
    };
    model_params p = {
        .preset = preset, .cells = cells, .seed = 7, .opts = opts, .nopts = relax_every ? 3 : 2};
    model *m = NULL;
    model_error e = {0};
    if (model_create(&network_class, &p, &m, err ? err : &e) && !err)
        fprintf(stderr, "create: %s\n", e.msg);
    return m;
}

static double area_sum(const dcel *d, uint32_t *negative)
{
    double a = 0;
    *negative = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f]) {
            double af = geom_cell_area(d, f);
            a += af;
            *negative += af <= 0;
        }
    return a;
}

/* Perimeters: each interior edge is on two cells, each wall edge on one, and the walls are
 * the square's boundary (length 4) whatever ruptured. */
static void check_perimeters(const dcel *d)
{
    double per = 0, inner = 0, wall = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f]) per += geom_cell_perimeter(d, f);
    for (uint32_t e = 0; e < d->nh / 2; e++) {
        if (d->he[2 * e].origin == DCEL_NONE) continue;
        bool w = d->he[2 * e].face == DCEL_OUTER || d->he[2 * e + 1].face == DCEL_OUTER;
        *(w ? &wall : &inner) += geom_edge_length(d, e);
    }
    CHECK_NEAR(per, 2 * inner + wall, 1e-9 * per);
    if (d->domain == DCEL_SQUARE)
        CHECK_NEAR(wall, 4.0, 1e-12);
    else
        CHECK(wall == 0);
}

/* Rupture a small foam one edge at a time, validating the store and the chain and checking
 * that the areas sum to 1 after every rupture, until no edge is rupturable. */
static void test_every_rupture(dcel_domain dom)
{
    dcel *d;
    CHECK(vor_generate(300, 11, dom, true, &d, msg, sizeof msg) == MODEL_OK);
    chain *c = chain_new(d);
    rng *r = rng_alloc(5);
    uint32_t neg, bad = 0, steps = 0;
    CHECK_NEAR(area_sum(d, &neg), 1.0, 1e-13);
    CHECK(neg == 0); /* a Voronoi diagram: every cell convex, counterclockwise */
    while (chain_count(c) > 0) {
        uint32_t e = chain_edge_at(c, (uint32_t)rng_below(r, chain_count(c)));
        CHECK(chain_rupture(c, e, NULL) == 0);
        steps++;
        if (dcel_validate(d, msg, sizeof msg) || chain_check(c, msg, sizeof msg)) {
            fprintf(stderr, "after %u ruptures: %s\n", steps, msg);
            bad++;
            break;
        }
        double a = area_sum(d, &neg);
        if (fabs(a - 1.0) > 1e-12) {
            fprintf(stderr, "after %u ruptures: areas sum to %.17g\n", steps, a);
            bad++;
            break;
        }
    }
    CHECK(bad == 0 && steps > 150);
    check_perimeters(d);
    rng_free(r);
    chain_free(c);
    dcel_free(d);
}

/* Through the model, in chunks, with and without relaxation: areas sum to 1 at any time. */
static void test_model_areas(const char *dom, int64_t every)
{
    model *m = make("voronoi", 2000, dom, true, every, NULL);
    CHECK(m != NULL);
    if (!m) return;
    uint64_t chunks[] = {1, 9, 90, 400, 800, 100000};
    for (size_t i = 0; i < sizeof chunks / sizeof chunks[0]; i++) {
        model_step_req req = {.ruptures = chunks[i], .until_time = -1};
        model_step_result res;
        model_error err;
        CHECK(model_step(m, &req, &res, &err) == MODEL_OK);
        uint32_t neg;
        CHECK_NEAR(area_sum(net_dcel(m), &neg), 1.0, 1e-11);
        check_perimeters(net_dcel(m));
    }
    CHECK(dcel_validate(net_dcel(m), msg, sizeof msg) == 0);
    model_free(m);
}

static double spring_energy(const dcel *d)
{
    double e2 = 0;
    for (uint32_t e = 0; e < d->nh / 2; e++)
        if (d->he[2 * e].origin != DCEL_NONE) {
            double l = geom_edge_length(d, e);
            e2 += l * l;
        }
    return e2;
}

/* The fixed point of the relaxation on the periodic honeycomb is an affine image of the
 * regular one: every cell then has area exactly 1/N, however the start was distorted. */
static void test_relax_fixed_point(void)
{
    dcel *d;
    CHECK(lat_hex(64, DCEL_TORUS, true, &d, msg, sizeof msg) == MODEL_OK);
    uint32_t n = d->live_f, neg;
    d->x[n / 2] += 0.03, d->y[n / 2] -= 0.02; /* about a third of an edge */
    d->x[3] -= 0.02;
    CHECK_NEAR(area_sum(d, &neg), 1.0, 1e-13);
    geom_relax(d, 3000);
    double dev = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f]) dev = fmax(dev, fabs(geom_cell_area(d, f) * n - 1));
    CHECKF(dev < 1e-9, "relaxed honeycomb: cell areas off 1/N by %g relative", dev);
    CHECK_NEAR(area_sum(d, &neg), 1.0, 1e-13);
    for (uint32_t w = 0; w < d->nv; w++)
        CHECK(d->x[w] >= 0 && d->x[w] < 1 && d->y[w] >= 0 && d->y[w] < 1);
    CHECK(dcel_validate(d, msg, sizeof msg) == 0);
    dcel_free(d);
}

/* Each sweep lowers the spring energy (sum of squared edge lengths) or keeps it, after
 * ruptures left long straight films; areas still sum to 1. */
static void test_relax_energy(const char *dom)
{
    model *m = make("voronoi", 3000, dom, true, 0, NULL);
    model_step_req req = {.ruptures = 2400, .until_time = -1};
    model_step_result res;
    model_error err;
    CHECK(model_step(m, &req, &res, &err) == MODEL_OK);
    dcel *d = (dcel *)net_dcel(m); /* the test relaxes the instance's own store */
    double e0 = spring_energy(d);
    uint32_t rises = 0, neg;
    for (int s = 0; s < 20; s++) {
        geom_relax(d, 1);
        double e1 = spring_energy(d);
        rises += e1 > e0 * (1 + 1e-12);
        e0 = e1;
    }
    CHECK(rises == 0);
    CHECK_NEAR(area_sum(d, &neg), 1.0, 1e-11);
    check_perimeters(d);
    model_free(m);
}

/* Relaxations fall at the same rupture counts however the steps are split. */
static void test_relax_chunking(void)
{
    model *a = make("voronoi", 1000, "torus", true, 37, NULL);
    model *b = make("voronoi", 1000, "torus", true, 37, NULL);
    model_step_result res;
    model_error err;
    CHECK(model_step(a, &(model_step_req){.ruptures = 500, .until_time = -1}, &res, &err) == 0);
    uint64_t parts[] = {1, 36, 1, 37, 111, 200, 114};
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++)
        CHECK(model_step(b, &(model_step_req){.ruptures = parts[i], .until_time = -1}, &res,
                         &err) == 0);
    const dcel *da = net_dcel(a), *db = net_dcel(b);
    CHECK(da->nv == db->nv);
    CHECK(memcmp(da->x, db->x, da->nv * sizeof(double)) == 0);
    CHECK(memcmp(da->y, db->y, da->nv * sizeof(double)) == 0);
    CHECK(memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0);
    model_field f[32];
    size_t n = model_get_diagnostics(a, f, 32);
    for (size_t i = 0; i < n && i < 32; i++)
        if (strcmp(f[i].name, "relaxations") == 0) CHECK(f[i].u.i == 500 / 37);
    model_free(a);
    model_free(b);
}

static long long relaxations(const model *m)
{
    model_field f[32];
    size_t n = model_get_diagnostics(m, f, 32);
    for (size_t i = 0; i < n && i < 32; i++)
        if (strcmp(f[i].name, "relaxations") == 0) return (long long)f[i].u.i;
    return -1;
}

static void *set_later(void *arg)
{
    nanosleep(&(struct timespec){.tv_nsec = 5000000L}, NULL);
    atomic_store((atomic_bool *)arg, true);
    return NULL;
}

/* A foam relaxed at every rupture polls cancel after each relaxation: a step cancelled by
 * another thread stops after a whole relaxation (as many as ruptures done), and stepping on
 * to the same count gives the uncancelled foam bit for bit. */
static void test_relax_cancel(void)
{
    enum { K = 3000 };
    model *a = make("voronoi", 4000, "torus", true, 1, NULL);
    model *b = make("voronoi", 4000, "torus", true, 1, NULL);
    if (!a || !b) return;
    atomic_bool flag = false;
    pthread_t th;
    CHECK(pthread_create(&th, NULL, set_later, &flag) == 0);
    model_step_result res;
    model_error err;
    CHECK(model_step(a, &(model_step_req){.ruptures = K, .until_time = -1, .cancel = &flag}, &res,
                     &err) == 0);
    pthread_join(th, NULL);
    uint64_t done = res.performed;
    CHECKF(res.stop == MODEL_STOP_CANCELLED ? done < K : done == K, "stop %d after %llu",
           (int)res.stop, (unsigned long long)done);
    CHECKF(relaxations(a) == (long long)done, "%lld relaxations after %llu ruptures",
           relaxations(a), (unsigned long long)done);
    if (done < K)
        CHECK(model_step(a, &(model_step_req){.ruptures = K - done, .until_time = -1}, &res,
                         &err) == 0 &&
              res.performed == K - done);
    CHECK(model_step(b, &(model_step_req){.ruptures = K, .until_time = -1}, &res, &err) == 0);
    const dcel *da = net_dcel(a), *db = net_dcel(b);
    CHECK(da->nv == db->nv && da->nh == db->nh);
    CHECK(memcmp(da->x, db->x, da->nv * sizeof(double)) == 0);
    CHECK(memcmp(da->y, db->y, da->nv * sizeof(double)) == 0);
    CHECK(memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0);
    CHECK(relaxations(a) == K && relaxations(b) == K);
    printf("relaxed foam: cancelled after %llu of %d ruptures, then equal\n",
           (unsigned long long)done, K);
    model_free(a);
    model_free(b);
}

static void test_options(void)
{
    model_error err = {0};
    CHECK(make("voronoi", 100, "square", false, 10, &err) == NULL && err.code == MODEL_EINVAL &&
          strstr(err.msg, "geometry"));
    model_option_value opts[2] = {
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = true},
        {.name = "relax_sweeps", .type = MODEL_OPT_INT, .u.i = 5},
    };
    model_params p = {.preset = "hex", .cells = 100, .seed = 1, .opts = opts, .nopts = 2};
    model *m = NULL;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL && !m &&
          strstr(err.msg, "relax_every"));
    opts[1] = (model_option_value){.name = "relax_every", .type = MODEL_OPT_INT, .u.i = -1};
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL && !m);
    CHECK(model_option_find(&network_class, "relax_every") &&
          model_option_find(&network_class, "relax_sweeps"));
}

int main(void)
{
    test_every_rupture(DCEL_SQUARE);
    test_every_rupture(DCEL_TORUS);
    test_model_areas("square", 0);
    test_model_areas("torus", 0);
    test_model_areas("square", 50);
    test_model_areas("torus", 50);
    test_relax_fixed_point();
    test_relax_energy("square");
    test_relax_energy("torus");
    test_relax_chunking();
    test_relax_cancel();
    test_options();
    return TEST_DONE();
}

/* test_import.c -- the import preset: a hand-built four-cell foam with known sides, its
 * clockwise (image) form and explicit loop closing accepted, one bad case per rule with the
 * cell or vertex its error must name, and the round trip (export a Lloyd-relaxed Voronoi
 * foam, import it in photograph coordinates, same histogram and statistics, and stepping
 * gives a valid foam); a rectangular box (the domain scaled to area 1, areas summing to it
 * through ruptures); walls marked explicitly (snapped onto the box, each bad list refused). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcel.h"
#include "geom.h"
#include "import.h"
#include "lloyd.h"
#include "model.h"
#include "network.h"
#include "rng.h"
#include "test.h"

/* The box [0, 2]^2 cut into four cells by a short film 8-9 and four films to the walls:
 *   3 ---- 5 ---- 2       A = 0 4 8 6 (4 sides), B = 4 1 7 9 8 (5)
 *   |  D    \  C  |       C = 9 7 2 5 (4),       D = 6 8 9 5 3 (5)
 *   6 ---- 8-9 -- 7
 *   |  A   /   B  |
 *   0 ---- 4 ---- 1 */
static double bx[11] = {0, 2, 2, 0, 1, 1, 0, 2, 0.8, 1.2, 1};
static double by[11] = {0, 0, 2, 2, 0, 2, 1, 1, 1, 1, 1.5};
static const uint32_t base_loops[] = {0, 4, 8, 6, 4, 1, 7, 9, 8, 9, 7, 2, 5, 6, 8, 9, 5, 3};
static const size_t base_start[] = {0, 4, 9, 13, 18};

typedef struct foam_buf { /* a mutable copy of the base foam */
    double x[16], y[16];
    uint32_t loops[32];
    size_t start[8];
    model_foam f;
} foam_buf;

static void base(foam_buf *b)
{
    memcpy(b->x, bx, sizeof bx);
    memcpy(b->y, by, sizeof by);
    memcpy(b->loops, base_loops, sizeof base_loops);
    memcpy(b->start, base_start, sizeof base_start);
    b->f = (model_foam){
        .x = b->x, .y = b->y, .nv = 10, .loops = b->loops, .start = b->start, .ncells = 4};
}

/* Import b, expecting MODEL_EINVAL with a message holding n1 (and n2 unless NULL). */
static void expect_bad(const foam_buf *b, const char *what, const char *n1, const char *n2)
{
    char msg[256] = "";
    dcel *d = (dcel *)1;
    int rc = import_build(&b->f, true, &d, msg, sizeof msg);
    CHECKF(rc == MODEL_EINVAL && d == NULL, "%s: rc %d", what, rc);
    CHECKF(strstr(msg, n1) != NULL, "%s: '%s' lacks '%s'", what, msg, n1);
    if (n2) CHECKF(strstr(msg, n2) != NULL, "%s: '%s' lacks '%s'", what, msg, n2);
    dcel_free(rc ? NULL : d);
}

static void test_good(void)
{
    foam_buf b;
    base(&b);
    char msg[256];
    dcel *d = NULL;
    CHECKF(import_build(&b.f, true, &d, msg, sizeof msg) == MODEL_OK, "%s", msg);
    if (!d) return;
    CHECK(d->live_f == 4 && d->live_v == 10 && d->live_e == 13);
    const uint32_t sides[4] = {4, 5, 4, 5};
    for (int c = 0; c < 4; c++)
        CHECK(d->sides[c] == sides[c]);
    CHECK(d->vwall[4] && d->vwall[0] && !d->vwall[8] && !d->vwall[9]);
    CHECK(d->x[2] == 1 && d->y[2] == 1 && d->x[8] == 0.4 && d->y[8] == 0.5); /* unit square */
    CHECK(dcel_validate(d, msg, sizeof msg) == 0);
    dcel_free(d);

    /* image coordinates (y down): every loop clockwise, read backwards; same foam */
    for (int v = 0; v < 10; v++)
        b.y[v] = 2 - b.y[v];
    CHECKF(import_build(&b.f, false, &d, msg, sizeof msg) == MODEL_OK, "clockwise: %s", msg);
    if (d) {
        for (int c = 0; c < 4; c++)
            CHECK(d->sides[c] == sides[c]);
        CHECK(d->x == NULL); /* no geometry asked */
        dcel_free(d);
    }

    /* a loop closed explicitly (first vertex repeated at the end) */
    base(&b);
    uint32_t closed[] = {0, 4, 8, 6, 0, 4, 1, 7, 9, 8, 9, 7, 2, 5, 6, 8, 9, 5, 3};
    size_t cs[] = {0, 5, 10, 14, 19};
    memcpy(b.loops, closed, sizeof closed);
    memcpy(b.start, cs, sizeof cs);
    CHECKF(import_build(&b.f, true, &d, msg, sizeof msg) == MODEL_OK, "closed: %s", msg);
    if (d) CHECK(d->sides[0] == 4);
    dcel_free(d);
}

/* Replace cell c's loop by l (n entries), shifting the later cells. */
static void set_loop(foam_buf *b, size_t c, const uint32_t *l, size_t n)
{
    uint32_t tmp[32];
    size_t old[8], k = 0;
    memcpy(old, b->start, sizeof old);
    for (size_t i = 0; i < b->f.ncells; i++) {
        b->start[i] = k;
        const uint32_t *src = i == c ? l : b->loops + old[i];
        size_t len = i == c ? n : old[i + 1] - old[i];
        memcpy(tmp + k, src, len * sizeof *src);
        k += len;
    }
    b->start[b->f.ncells] = k;
    memcpy(b->loops, tmp, k * sizeof *tmp);
}

static void test_bad(void)
{
    foam_buf b;
    base(&b);
    b.x[8] = NAN;
    expect_bad(&b, "nan", "vertex 8", "not finite");

    base(&b);
    for (int v = 0; v < 10; v++)
        b.y[v] *= 17;
    expect_bad(&b, "long box", "longer than 16 times", NULL);

    base(&b);
    for (int v = 0; v < 10; v++)
        b.y[v] = 1;
    expect_bad(&b, "flat box", "positive width and height", NULL);

    base(&b);
    set_loop(&b, 1, (uint32_t[]){4, 1}, 2);
    expect_bad(&b, "short loop", "cell 1 has 2 vertices", NULL);

    base(&b);
    set_loop(&b, 2, (uint32_t[]){9, 7, 2, 10, 5}, 5);
    b.f.nv = 10; /* index 10 is one past the vertices */
    expect_bad(&b, "index range", "cell 2: vertex index 10 is out of range", NULL);

    base(&b);
    set_loop(&b, 1, (uint32_t[]){4, 1, 7, 9, 1, 8}, 6);
    expect_bad(&b, "repeat", "cell 1 visits vertex 1 twice", NULL);

    base(&b);
    set_loop(&b, 0, (uint32_t[]){0, 4, 1}, 3);
    expect_bad(&b, "zero area", "cell 0 has zero area", NULL);

    base(&b);
    set_loop(&b, 2, (uint32_t[]){5, 2, 7, 9}, 4);
    expect_bad(&b, "orientation", "cell 2 runs clockwise but cell 0 runs counterclockwise", NULL);

    base(&b); /* cell D replaced by a second copy of A */
    set_loop(&b, 3, (uint32_t[]){0, 4, 8, 6}, 4);
    expect_bad(&b, "overlap", "cell 3: side 0 -> 4 is also a side of cell 0", NULL);

    base(&b); /* cell D left out: a hole */
    b.f.ncells = 3;
    expect_bad(&b, "gap", "cell 0: side 8 -> 6 borders no other cell", NULL);

    base(&b); /* a vertex no cell uses */
    b.f.nv = 11;
    expect_bad(&b, "unused vertex", "vertex 10 belongs to no cell", NULL);

    base(&b); /* the film 8-9 shrunk to one vertex: a fourfold vertex */
    set_loop(&b, 1, (uint32_t[]){4, 1, 7, 8}, 4);
    set_loop(&b, 2, (uint32_t[]){8, 7, 2, 5}, 4);
    set_loop(&b, 3, (uint32_t[]){6, 8, 5, 3}, 4);
    expect_bad(&b, "degree", "vertex 8 at (0.8, 1) has degree 4", NULL);

    base(&b); /* vertex 8 moved up and right: film 4-8 crosses film 9-7 */
    b.x[8] = 1.5, b.y[8] = 1.5;
    expect_bad(&b, "crossing", "cell 0: side 4 -> 8 crosses", "not planar");

    base(&b); /* vertex 9 moved onto the middle of side 4 -> 8: film 8-9 lies along it */
    b.x[9] = 0.9, b.y[9] = 0.5;
    expect_bad(&b, "touching", "crosses or touches", "not planar");

    /* size limits */
    base(&b);
    b.f.ncells = 0;
    expect_bad(&b, "no cells", "1 to", NULL);
}

/* A valid foam the planarity grid refuses rather than check in quadratic time: 2000 strips
 * of width 1e-6 along the left wall (every film from the bottom wall to the top in the same
 * column of buckets) and one wide cell. */
static void test_crowded(void)
{
    enum { N = 2000 };
    double *x = malloc((2 * N + 4) * sizeof *x), *y = malloc((2 * N + 4) * sizeof *y);
    uint32_t *l = malloc(4 * (N + 1) * sizeof *l);
    size_t *st = malloc((N + 2) * sizeof *st);
    for (uint32_t i = 0; i <= N; i++) /* bottom 2i, top 2i + 1 */
        x[2 * i] = x[2 * i + 1] = i * 1e-6, y[2 * i] = 0, y[2 * i + 1] = 1;
    x[2 * N + 2] = 1, y[2 * N + 2] = 0, x[2 * N + 3] = 1, y[2 * N + 3] = 1;
    for (uint32_t c = 0; c <= N; c++) {
        uint32_t b = 2 * c, nb = c < N ? 2 * c + 2 : 2 * N + 2;
        st[c] = 4 * c;
        l[4 * c] = b, l[4 * c + 1] = nb, l[4 * c + 2] = nb + 1, l[4 * c + 3] = b + 1;
    }
    st[N + 1] = 4 * (N + 1);
    model_foam f = {.x = x, .y = y, .nv = 2 * N + 4, .loops = l, .start = st, .ncells = N + 1};
    char msg[256] = "";
    dcel *d = NULL;
    CHECK(import_build(&f, false, &d, msg, sizeof msg) == MODEL_EINVAL && d == NULL);
    CHECKF(strstr(msg, "too many sides crowd") != NULL, "%s", msg);
    /* the same comb with 50 strips is checked, and valid */
    f.nv = 2 * 50 + 4, f.ncells = 51;
    for (uint32_t i = 0; i < 4; i++)
        x[2 * 50 + 2 + i / 2] = 1, y[2 * 50 + 2 + i / 2] = i / 2;
    l[4 * 50 + 1] = 2 * 50 + 2, l[4 * 50 + 2] = 2 * 50 + 3;
    CHECKF(import_build(&f, false, &d, msg, sizeof msg) == MODEL_OK, "%s", msg);
    if (d) CHECK(d->live_f == 51);
    dcel_free(d);
    free(x), free(y), free(l), free(st);
}

/* The round trip: a Lloyd-relaxed Voronoi foam, exported, moved into photograph
 * coordinates (640 px, y down), imported: same sides, histogram, statistics; then steps. */
static void test_round_trip(void)
{
    rng *r = rng_alloc(11);
    dcel *g = NULL;
    char msg[256];
    CHECK(lloyd_generate(150, r, DCEL_SQUARE, 2, true, &g, msg, sizeof msg) == MODEL_OK);
    rng_free(r);
    if (!g) return;
    model_foam f;
    CHECK(import_export(g, &f) == MODEL_OK);
    double *px = malloc(f.nv * sizeof *px), *py = malloc(f.nv * sizeof *py);
    for (size_t v = 0; v < f.nv; v++)
        px[v] = 640 * f.x[v] + 17, py[v] = 640 * (1 - f.y[v]) - 3;
    model_foam photo = f;
    photo.x = px, photo.y = py;

    model_option_value opts[] = {
        {.name = "foam", .type = MODEL_OPT_FOAM, .u.f = photo},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = true},
    };
    model_params p = {.preset = "import", .seed = 5, .opts = opts, .nopts = 2};
    model *m = NULL, *ref = NULL;
    model_error err = {0};
    CHECKF(model_create(&network_class, &p, &m, &err) == MODEL_OK, "%s", err.msg);
    CHECK(net_create_from(g, 5, &ref, &err) == MODEL_OK);
    if (!m || !ref) {
        model_free(m);
        model_free(ref);
        goto out;
    }
    const dcel *d = net_dcel(m), *e = net_dcel(ref);
    CHECK(d->live_f == e->live_f && d->live_v == e->live_v && d->live_e == e->live_e);
    for (uint32_t c = 0; c < d->live_f; c++)
        CHECK(d->sides[c] == e->sides[c]);
    model_hist h1 = {0}, h2 = {0};
    CHECK(model_get_histogram(m, &h1, &err) == 0 && model_get_histogram(ref, &h2, &err) == 0);
    CHECK(h1.n == h2.n);
    for (size_t i = 0; i < h1.n && i < h2.n; i++)
        CHECK(h1.v[i].sides == h2.v[i].sides && h1.v[i].count == h2.v[i].count);
    model_hist_free(&h1);
    model_hist_free(&h2);
    model_stats s1 = {0}, s2 = {0};
    CHECK(model_get_statistics(m, &s1, &err) == 0 && model_get_statistics(ref, &s2, &err) == 0);
    CHECK(s1.nfields == s2.nfields && s1.ntables == s2.ntables);
    for (size_t i = 0; i < s1.nfields && i < s2.nfields; i++) {
        CHECK(strcmp(s1.field[i].name, s2.field[i].name) == 0);
        double a = s1.field[i].type == MODEL_FIELD_INT ? (double)s1.field[i].u.i : s1.field[i].u.r,
               b = s2.field[i].type == MODEL_FIELD_INT ? (double)s2.field[i].u.i : s2.field[i].u.r;
        CHECKF(fabs(a - b) <= 1e-9 * (1 + fabs(b)), "%s: %g vs %g", s1.field[i].name, a, b);
    }
    model_stats_free(&s1);
    model_stats_free(&s2);

    model_step_req req = {.ruptures = 60, .until_time = -1};
    model_step_result res;
    CHECK(model_step(m, &req, &res, &err) == MODEL_OK && res.performed == 60);
    CHECKF(dcel_validate(net_dcel(m), msg, sizeof msg) == 0, "%s", msg);
    model_free(m);
    model_free(ref);
out:
    free(px);
    free(py);
    import_export_free(&f);
}

static double area_sum(const dcel *d)
{
    double a = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f]) a += geom_cell_area(d, f);
    return a;
}

/* A 2 x 3 box: the domain is sqrt(2/3) x sqrt(3/2) (area 1), the corners exactly on it; a
 * Lloyd foam stretched to 3 x 1 in photograph coordinates imports, keeps its areas summing
 * to 1 through ruptures and relaxations, and stays valid; its snapshot has the box's shape. */
static void test_rectangle(void)
{
    foam_buf b;
    base(&b);
    for (int v = 0; v < 10; v++)
        b.y[v] *= 1.5;
    char msg[256];
    dcel *d = NULL;
    CHECKF(import_build(&b.f, true, &d, msg, sizeof msg) == MODEL_OK, "%s", msg);
    if (!d) return;
    double W = sqrt(2.0 / 3.0), H = sqrt(1.5);
    CHECKF(fabs(d->width - W) < 1e-15 && fabs(d->height - H) < 1e-15, "%.17g x %.17g", d->width,
           d->height);
    CHECK(d->x[2] == d->width && d->y[2] == d->height && d->x[0] == 0 && d->y[0] == 0);
    CHECKF(fabs(area_sum(d) - 1) < 1e-14, "areas sum to %.17g", area_sum(d));
    CHECK(dcel_validate(d, msg, sizeof msg) == 0);
    dcel_free(d);

    rng *r = rng_alloc(12);
    dcel *g = NULL;
    CHECK(lloyd_generate(300, r, DCEL_SQUARE, 1, true, &g, msg, sizeof msg) == MODEL_OK);
    rng_free(r);
    if (!g) return;
    model_foam f;
    CHECK(import_export(g, &f) == MODEL_OK);
    double *px = malloc(f.nv * sizeof *px), *py = malloc(f.nv * sizeof *py);
    for (size_t v = 0; v < f.nv; v++)
        px[v] = 1200 * f.x[v], py[v] = 400 * (1 - f.y[v]); /* 1200 x 400 px, y down */
    model_foam photo = f;
    photo.x = px, photo.y = py;
    photo.walls_marked = false; /* inferred from the box */
    model_option_value opts[] = {
        {.name = "foam", .type = MODEL_OPT_FOAM, .u.f = photo},
        {.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = true},
        {.name = "relax_every", .type = MODEL_OPT_INT, .u.i = 25},
    };
    model_params p = {.preset = "import", .seed = 3, .opts = opts, .nopts = 3};
    model *m = NULL;
    model_error err = {0};
    CHECKF(model_create(&network_class, &p, &m, &err) == MODEL_OK, "%s", err.msg);
    if (m) {
        const dcel *md = net_dcel(m);
        CHECK(fabs(md->width - sqrt(3.0)) < 1e-12 && fabs(md->height - 1 / sqrt(3.0)) < 1e-12);
        int bad = 0;
        for (int k = 0; k < 8; k++) {
            model_step_result res;
            CHECK(model_step(m, &(model_step_req){.ruptures = 25, .until_time = -1}, &res, &err) ==
                  MODEL_OK);
            bad += !(fabs(area_sum(md) - 1) < 1e-9);
            bad += dcel_validate(md, msg, sizeof msg) != 0;
        }
        CHECKF(bad == 0, "areas or validity lost through ruptures: %s", msg);
        model_buf svg = {0};
        CHECK(model_get_svg(m, &svg, &err) == MODEL_OK);
        CHECK(svg.data && strstr(svg.data, "<rect width=\"10000\" height=\"3333\""));
        model_buf_free(&svg);
    }
    model_free(m);
    free(px);
    free(py);
    import_export_free(&f);
    dcel_free(g);
}

/* Walls marked: exactly the listed vertices, each snapped onto its side of the box (or its
 * corner) from within 1% of the box; the same foam with the walls inferred is refused; each
 * bad list with its own error. */
static void test_walls_marked(void)
{
    foam_buf b;
    base(&b);
    uint32_t walls[16] = {0, 1, 2, 3, 4, 5, 6, 7};
    b.f.walls_marked = true, b.f.walls = walls, b.f.nwalls = 8;
    b.x[6] = 0.015, b.y[4] = 0.018, b.y[5] = 1.985, b.x[7] = 1.99; /* a photograph's wobble */
    char msg[256];
    dcel *d = NULL;
    CHECKF(import_build(&b.f, true, &d, msg, sizeof msg) == MODEL_OK, "%s", msg);
    if (d) {
        CHECK(d->x[6] == 0 && d->y[6] == 0.5 && d->y[4] == 0 && d->y[5] == 1 && d->x[7] == 1);
        CHECK(d->vwall[6] && d->vwall[7] && !d->vwall[8]);
        CHECKF(fabs(area_sum(d) - 1) < 1e-14, "areas sum to %.17g", area_sum(d));
        dcel_free(d);
    }
    b.f.walls_marked = false; /* inferred: vertex 6 is off the wall, its sides border nothing */
    expect_bad(&b, "wobble inferred", "borders no other cell", NULL);

    base(&b);
    b.f.walls_marked = true, b.f.walls = walls, b.f.nwalls = 8;
    walls[7] = 10;
    expect_bad(&b, "wall index", "walls entry 7: vertex index 10 is out of range", NULL);
    walls[7] = 3;
    expect_bad(&b, "wall twice", "walls entry 7: vertex 3 is listed twice", NULL);
    walls[7] = 8;
    expect_bad(&b, "inner wall", "wall vertex 8 at (0.8, 1) is not within 1% of a side", NULL);
    b.f.nwalls = 0;
    expect_bad(&b, "no walls", "'walls' lists no vertex", NULL);
    b.f.nwalls = 8, walls[7] = 7;
    b.x[3] = 0.1; /* a corner (in cell D only) 5% off */
    expect_bad(&b, "corner off", "wall vertex 3 at (0.1, 2) is in one cell only", "corner");
    base(&b); /* vertex 5 (on the top wall) not listed: its wall sides border nothing */
    b.f.walls_marked = true, b.f.walls = walls, b.f.nwalls = 7;
    walls[5] = 7;
    expect_bad(&b, "wall missing", "cell 2: side 2 -> 5 borders no other cell", NULL);
}

/* What the network class refuses around the preset. */
static void test_options(void)
{
    foam_buf b;
    base(&b);
    model_option_value opts[] = {
        {.name = "foam", .type = MODEL_OPT_FOAM, .u.f = b.f},
        {.name = "domain", .type = MODEL_OPT_STRING, .u.s = "torus"},
    };
    model_params p = {.preset = "import", .opts = opts, .nopts = 1};
    model *m = NULL;
    model_error err = {0};
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_OK);
    CHECK(m && net_dcel(m)->live_f == 4);
    model_free(m);
    p.cells = 5;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL);
    CHECK(strstr(err.msg, "the foam has 4 cells") != NULL);
    p.cells = 0;
    p.nopts = 2;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL);
    CHECK(strstr(err.msg, "domain must be square") != NULL);
    p.nopts = 0;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL);
    CHECK(strstr(err.msg, "needs 'foam'") != NULL);
    p.preset = "voronoi";
    p.cells = 10;
    p.nopts = 1;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL);
    CHECK(strstr(err.msg, "import preset only") != NULL);
    /* the shape bounds of model_params_check: a loop over MODEL_FOAM_LOOP_MAX */
    p.preset = "import";
    p.cells = 0;
    size_t st[2] = {0, MODEL_FOAM_LOOP_MAX + 1};
    opts[0].u.f.start = st;
    opts[0].u.f.ncells = 1;
    CHECK(model_create(&network_class, &p, &m, &err) == MODEL_EINVAL);
    CHECK(strstr(err.msg, "cell 0 has more than") != NULL);
}

int main(void)
{
    test_good();
    test_bad();
    test_crowded();
    test_round_trip();
    test_rectangle();
    test_walls_marked();
    test_options();
    return TEST_DONE();
}

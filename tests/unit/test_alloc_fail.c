/* test_alloc_fail.c -- every allocation the core makes fails in turn: each call reports
 * MODEL_ENOMEM (never crashes or reports another error), frees what it took, and leaves an
 * instance it was given consistent and able to go on.
 *
 * The program is linked with -Wl,--wrap for malloc, calloc, realloc, aligned_alloc,
 * posix_memalign and free (see CMakeLists.txt): the wrappers of alloc_fail.h count live
 * blocks and make the k-th allocation from now fail. Allocations inside GSL are not seen. */
#include <gsl/gsl_errno.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "kinetic.h"
#include "meanfield.h"
#include "model.h"
#include "network.h"
#include "alloc_fail.h"
#include "test.h"

/* ---- scenarios: each returns a MODEL_* code and frees everything it allocated ---- */

typedef struct scene {
    const char *name;
    const model_class *cls;
    const char *preset;
    uint64_t cells;
    model_option_value opts[4];
    size_t nopts;
    model_step_req step; /* what the step scenarios run */
    bool retry_same;     /* a request retried after ENOMEM ends where one never failed does */
} scene;

static int create(const scene *sc, model **m)
{
    model_params p = {
        .preset = sc->preset, .cells = sc->cells, .seed = 5, .opts = sc->opts, .nopts = sc->nopts};
    model_error err = {0};
    *m = NULL;
    int rc = model_create(sc->cls, &p, m, &err);
    CHECKF(rc == MODEL_OK || rc == MODEL_ENOMEM, "%s: create gave %d (%s)", sc->name, rc, err.msg);
    CHECKF(rc != MODEL_OK || *m, "%s", sc->name);
    CHECKF(rc == MODEL_OK || !*m, "%s: an instance after a failed create", sc->name);
    return rc;
}

/* Is m consistent? Network: the full validator and the chain's own check. All: the
 * summary is finite and the histogram adds up to the cells. */
static bool consistent(const scene *sc, const model *m)
{
    char msg[256];
    if (sc->cls == &network_class) {
        if (dcel_validate(net_dcel(m), msg, sizeof msg) ||
            chain_check(net_chain(m), msg, sizeof msg)) {
            fprintf(stderr, "%s: %s\n", sc->name, msg);
            return false;
        }
    }
    model_summary s;
    model_get_summary(m, &s);
    long saved = alloc_fail_disarm();
    model_hist h = {0};
    bool ok = model_get_histogram(m, &h, NULL) == MODEL_OK && isfinite(s.cells) && isfinite(s.time);
    double cells = 0;
    for (size_t i = 0; i < h.n; i++)
        cells += h.v[i].count;
    if (s.integral) ok = ok && cells == s.cells;
    model_hist_free(&h);
    alloc_fail_rearm(saved);
    return ok;
}

/* Do a and b hold the same state? The summary, the histogram and the model's own arrays
 * (network: the half-edges; kinetic: the state vector). */
static bool same(const scene *sc, const model *a, const model *b)
{
    model_summary x, y;
    model_get_summary(a, &x);
    model_get_summary(b, &y);
    bool ok = x.cells == y.cells && x.ruptures == y.ruptures && x.time == y.time &&
              x.total_sides == y.total_sides && x.max_sides == y.max_sides;
    long saved = alloc_fail_disarm();
    model_hist ha = {0}, hb = {0};
    ok = ok && model_get_histogram(a, &ha, NULL) == MODEL_OK &&
         model_get_histogram(b, &hb, NULL) == MODEL_OK && ha.n == hb.n &&
         memcmp(ha.v, hb.v, ha.n * sizeof *ha.v) == 0;
    model_hist_free(&ha);
    model_hist_free(&hb);
    alloc_fail_rearm(saved);
    if (ok && sc->cls == &network_class) {
        const dcel *da = net_dcel(a), *db = net_dcel(b);
        ok = da->nh == db->nh && memcmp(da->he, db->he, da->nh * sizeof *da->he) == 0;
    }
    if (ok && sc->cls == &kinetic_class)
        ok = kin_dim(a) == kin_dim(b) &&
             memcmp(kin_state(a), kin_state(b), kin_dim(a) * sizeof(double)) == 0;
    return ok;
}

/* Fail the k-th allocation of create (k = 0, 1, ...) until create needs fewer. */
static void sweep_create(const scene *sc)
{
    long base = alloc_fail_live(), k = 0;
    for (;; k++) {
        alloc_fail_arm(k);
        model *m;
        int rc = create(sc, &m);
        bool hit = alloc_fail_injected() > 0;
        alloc_fail_disarm();
        if (m) {
            CHECKF(consistent(sc, m), "%s", sc->name);
            model_free(m);
        }
        CHECKF(alloc_fail_live() == base, "%s: %ld blocks leaked with allocation %ld failing",
               sc->name, alloc_fail_live() - base, k);
        base = alloc_fail_live();
        if (!hit) {
            CHECKF(rc == MODEL_OK, "%s: create failed without an injected failure", sc->name);
            break;
        }
        CHECKF(rc == MODEL_ENOMEM, "%s: allocation %ld failed, create gave %d", sc->name, k, rc);
    }
    printf("%-28s create: %ld allocations, each failed once\n", sc->name, k);
}

/* Fail the k-th allocation of a step (and of the queries after it) on a fresh instance;
 * then the instance must be consistent and finish the same request without failures. A
 * step that succeeds despite a failure (the code worked around it) must give exactly what
 * the step without failures gives: an allocation failure is never swallowed or reported
 * as something else. */
static void sweep_step(const scene *sc)
{
    long k = 0;
    model *m, *refm;
    if (create(sc, &refm) != MODEL_OK) return;
    model_step_result ref;
    CHECK(model_step(refm, &sc->step, &ref, NULL) == MODEL_OK);
    long base = alloc_fail_live();
    for (;; k++) {
        if (create(sc, &m) != MODEL_OK) break;
        alloc_fail_arm(k);
        model_step_result res;
        model_error err = {0};
        int rc = model_step(m, &sc->step, &res, &err);
        model_hist h = {0};
        int rh = model_get_histogram(m, &h, NULL);
        model_hist_free(&h);
        model_buf b = {0};
        int rs = model_get_svg(m, &b, NULL);
        model_buf_free(&b);
        bool hit = alloc_fail_injected() > 0;
        alloc_fail_disarm();
        CHECKF(rc == MODEL_OK || rc == MODEL_ENOMEM, "%s: step gave %d (%s)", sc->name, rc,
               err.msg);
        CHECKF(rh == MODEL_OK || rh == MODEL_ENOMEM, "%s: histogram gave %d", sc->name, rh);
        CHECKF(rs == MODEL_OK || rs == MODEL_ENOMEM || rs == MODEL_ENOTSUP, "%s: svg gave %d",
               sc->name, rs);
        CHECKF(hit || (rc == MODEL_OK && rh == MODEL_OK && rs != MODEL_ENOMEM),
               "%s: a failure without an injected one", sc->name);
        CHECKF(rc != MODEL_OK ||
                   (res.stop == ref.stop && res.performed == ref.performed && same(sc, m, refm)),
               "%s: allocation %ld failed, yet the step succeeded with another result", sc->name,
               k);
        CHECKF(consistent(sc, m), "%s: inconsistent after allocation %ld failed", sc->name, k);
        if (rc == MODEL_ENOMEM) {
            /* the rest of the request goes through once memory is back */
            model_summary s;
            model_get_summary(m, &s);
            model_step_req rest = sc->step;
            if (rest.until_time < 0) rest.ruptures -= res.performed;
            CHECKF(model_step(m, &rest, &res, &err) == MODEL_OK, "%s: %s", sc->name, err.msg);
            CHECKF(consistent(sc, m), "%s: inconsistent after the retry", sc->name);
            CHECKF(!sc->retry_same || same(sc, m, refm),
                   "%s: allocation %ld failed, and the retry ended elsewhere", sc->name, k);
        }
        model_free(m);
        CHECKF(alloc_fail_live() == base, "%s: %ld blocks leaked with allocation %ld failing",
               sc->name, alloc_fail_live() - base, k);
        base = alloc_fail_live();
        if (!hit) break;
    }
    model_free(refm);
    printf("%-28s step+queries: %ld allocations, each failed once\n", sc->name, k);
}

#define S(n, v)                                                                                    \
    {                                                                                              \
        .name = n, .type = MODEL_OPT_STRING, .u.s = v                                              \
    }
#define B(n, v)                                                                                    \
    {                                                                                              \
        .name = n, .type = MODEL_OPT_BOOL, .u.b = v                                                \
    }
#define I(n, v)                                                                                    \
    {                                                                                              \
        .name = n, .type = MODEL_OPT_INT, .u.i = v                                                 \
    }
#define R(n, v)                                                                                    \
    {                                                                                              \
        .name = n, .type = MODEL_OPT_REAL, .u.r = v                                                \
    }

int main(void)
{
    gsl_set_error_handler_off();
    const model_step_req all = {.ruptures = UINT64_MAX, .until_time = 0.95};
    static const model_hist_entry custom[] = {
        {.sides = 5, .count = 40}, {.sides = 7, .count = 40}, {.sides = 200, .count = 1}};
    /* the box [0, 2]^2 cut into four cells (test_import.c draws it) */
    static const double fx[] = {0, 2, 2, 0, 1, 1, 0, 2, 0.8, 1.2},
                        fy[] = {0, 0, 2, 2, 0, 2, 1, 1, 1, 1};
    static const uint32_t loops[] = {0, 4, 8, 6, 4, 1, 7, 9, 8, 9, 7, 2, 5, 6, 8, 9, 5, 3};
    static const size_t starts[] = {0, 4, 9, 13, 18};
    const model_foam foam = {
        .x = fx, .y = fy, .nv = 10, .loops = loops, .start = starts, .ncells = 4};
    scene scenes[] = {
        {"meanfield hex", &meanfield_class, "hex", 5000, {{0}}, 0, all, false},
        {"meanfield voronoi", &meanfield_class, "voronoi", 3000, {{0}}, 0, all, false},
        {"meanfield custom",
         &meanfield_class,
         "custom",
         0,
         {{.name = "histogram", .type = MODEL_OPT_HISTOGRAM, .u.h = {custom, 3}}},
         1,
         all,
         false},
        {"network voronoi square", &network_class, "voronoi", 3000, {{0}}, 0, all, false},
        {"network voronoi torus+geom",
         &network_class,
         "voronoi",
         2000,
         {S("domain", "torus"), B("geometry", true)},
         2,
         all,
         false},
        {"network hex square+geom",
         &network_class,
         "hex",
         1500,
         {B("geometry", true)},
         1,
         all,
         false},
        {"network hex torus", &network_class, "hex", 1500, {S("domain", "torus")}, 1, all, false},
        {"network 4.6.12 square+geom",
         &network_class,
         "4.6.12",
         300,
         {B("geometry", true)},
         1,
         all,
         false},
        {"network import",
         &network_class,
         "import",
         0,
         {{.name = "foam", .type = MODEL_OPT_FOAM, .u.f = foam}, B("geometry", true)},
         2,
         all,
         false},
        {"kinetic hex (n_max grows)",
         &kinetic_class,
         "hex",
         1000000,
         {I("n_max_cap", 256)},
         1,
         {.ruptures = 850000, .until_time = -1},
         true},
        {"kinetic hex cvode (the window halves)",
         &kinetic_class,
         "hex",
         1000000,
         {I("n_max_cap", 512), R("atol", 1e-4), R("rtol", 1e-5)},
         3,
         {.ruptures = 900000, .until_time = -1},
         true},
        {"kinetic voronoi msbdf",
         &kinetic_class,
         "voronoi",
         2000,
         {S("stepper", "msbdf"), I("n_max", 48), I("sites", 2000)},
         3,
         {.ruptures = 1000, .until_time = -1},
         false},
    };
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
        sweep_create(&scenes[i]);
        sweep_step(&scenes[i]);
    }
    return TEST_DONE();
}

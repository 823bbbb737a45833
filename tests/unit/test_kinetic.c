/* test_kinetic.c -- the kinetic model: Jacobian against finite differences, the moment
 * identities of the right-hand side, agreement of all steppers, conservation, stiff and
 * singular starts, n_max extremes, tolerances, zero and absurd steps, option checks. */
#include <malloc.h> /* mallinfo2 (glibc) */
#include <stdint.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "kinetic.h"
#include "kinetic_test.h"
#include "model.h"
#include "pvlaw.h"
#include "test.h"
#include "voronoi.h"

/* Jacobian against central differences, and the moment identities of f. */
static void check_jacobian(const char *eq, double t)
{
    model *m = mk(&(spec){.eq = eq, .nmax = 40});
    if (!m) return;
    CHECK(go(m, t) == MODEL_STOP_TIME);
    size_t d = kin_dim(m);
    double *y = malloc(d * sizeof *y), *f = malloc(d * sizeof *f), *J = malloc(d * d * sizeof *J);
    double *fp = malloc(d * sizeof *fp), *fm = malloc(d * sizeof *fm);
    memcpy(y, kin_state(m), d * sizeof *y);
    for (size_t i = 2; i < d; i++)
        y[i] += 1e-4 / (double)(i * i); /* no exact zeros */
    CHECK(kin_eval(m, y, f, J) == KIN_REGULAR);
    /* sum_n du_n + d(cells lost) = -1; sum_n n du_n + dG = -6 */
    double s0 = f[1], s1 = f[0];
    for (size_t n = 3; n <= d; n++) {
        s0 += f[n - 1];
        s1 += (double)n * f[n - 1];
    }
    CHECKF(fabs(s0 + 1) < 1e-12 && fabs(s1 + 6) < 1e-11, "%s: cells %.17g sides %.17g", eq, s0, s1);
    double scale = 0, worst = 0;
    for (size_t i = 0; i < d * d; i++)
        scale = fmax(scale, fabs(J[i]));
    for (size_t j = 0; j < d; j++) {
        if (j == 1) continue; /* cells lost feeds nothing: column identically 0 */
        double h = 1e-6 * fmax(fabs(y[j]), 1e-3), keep = y[j];
        y[j] = keep + h;
        CHECK(kin_eval(m, y, fp, NULL) == KIN_REGULAR);
        y[j] = keep - h;
        CHECK(kin_eval(m, y, fm, NULL) == KIN_REGULAR);
        y[j] = keep;
        for (size_t i = 0; i < d; i++)
            worst = fmax(worst, fabs((fp[i] - fm[i]) / (2 * h) - J[i * d + j]));
    }
    CHECKF(worst <= 1e-6 * scale, "%s t=%g: Jacobian off by %.3g (scale %.3g)", eq, t, worst,
           scale);
    for (size_t i = 0; i < d; i++)
        CHECK(J[i * d + 1] == 0);
    if (strcmp(eq, "gel") == 0) CHECK(y[0] > 0.01); /* the gel terms were exercised */
    free(y);
    free(f);
    free(J);
    free(fp);
    free(fm);
    model_free(m);
}

/* All steppers agree with rk8pd at tight tolerance before gelation; conservation holds. */
static void check_steppers(void)
{
    const char *st[] = {"rk8pd", "rkf45", "rkck", "msadams", "msbdf", "bsimp", "cvode"};
    double ref[21] = {0};
    for (int k = 0; k < 7; k++) {
        model *m = mk(&(spec){.stepper = st[k], .nmax = 64, .rtol = 1e-11, .atol = 1e-15});
        if (!m) continue;
        CHECK(go(m, 0.5) == MODEL_STOP_TIME);
        double worst = 0;
        for (int n = 3; n <= 20; n++) {
            if (k == 0) ref[n] = kin_u(m, n);
            worst = fmax(worst, fabs(kin_u(m, n) - ref[n]));
        }
        CHECKF(worst < 1e-8, "%s differs from rk8pd by %.3g", st[k], worst);
        /* before gelation: m0 = 1 - t up to the (tiny) truncation loss, S + G = 6 - 6 t */
        CHECK(fabs(dg(m, "m0_defect") + dg(m, "cells_lost")) < 1e-9);
        CHECK(fabs(dg(m, "side_defect")) < 1e-9);
        CHECK(dg(m, "steps") > 0 && dg(m, "rhs_evals") > dg(m, "steps"));
        if (k >= 4) CHECK(dg(m, "jac_evals") > 0);
        CHECK(strcmp(ds(m, "stepper"), st[k]) == 0);
        check_sane(m);
        model_free(m);
    }
}

/* Paper and gel systems coincide before gelation (G only collects truncation loss). */
static void check_systems_agree(void)
{
    model *a = mk(&(spec){.eq = "paper", .nmax = 512});
    model *b = mk(&(spec){.eq = "gel", .nmax = 512});
    if (!a || !b) return;
    go(a, 0.5);
    go(b, 0.5);
    for (int n = 3; n <= 30; n++)
        CHECK_NEAR(kin_u(a, n), kin_u(b, n), 1e-11);
    CHECK(dg(a, "gel") < 1e-9 && dg(b, "gel") < 1e-9);
    model_free(a);
    model_free(b);
}

/* Tolerances 1e-3 .. 1e-12 against rtol 1e-13: the error follows the tolerance. */
static void check_tolerances(void)
{
    model *r = mk(&(spec){.nmax = 64, .rtol = 1e-13, .atol = 1e-16});
    if (!r) return;
    go(r, 0.5);
    for (double tol = 1e-3; tol >= 1e-12; tol *= 0.1) {
        model *m = mk(&(spec){.nmax = 64, .rtol = tol, .atol = tol * 1e-3});
        if (!m) continue;
        CHECK(go(m, 0.5) == MODEL_STOP_TIME);
        double worst = 0;
        for (int n = 3; n <= 20; n++)
            worst = fmax(worst, fabs(kin_u(m, n) - kin_u(r, n)));
        /* rk8pd's global error stays within a modest multiple of the local tolerance */
        CHECKF(worst <= 100 * tol + 1e-12, "rtol %.0e: error %.3g", tol, worst);
        model_free(m);
    }
    model_free(r);
}

/* Monodisperse, nearly singular and lopsided starts end correctly or with a clear status. */
static void check_starts(void)
{
    int sides[] = {4, 6, 12};
    for (int k = 0; k < 3; k++) {
        model_hist_entry h[1] = {{sides[k], 1}};
        model *m = mk(&(spec){.preset = "custom", .h = h, .nh = 1, .nmax = 256});
        if (!m) continue;
        model_stop st = go(m, 0.95);
        const char *status = ds(m, "status");
        CHECKF(st == MODEL_STOP_TIME || (st == MODEL_STOP_NUMERIC && strstr(status, "singular")),
               "%d-gons: stop %d status %s", sides[k], st, status);
        /* S + G = S0 - 6 t holds throughout for the gel system */
        CHECKF(fabs(dg(m, "side_defect")) < 1e-8, "%d-gons: side defect %.3g", sides[k],
               dg(m, "side_defect"));
        check_sane(m);
        model_free(m);
    }
    /* almost all 3-gons: the last 4-gons vanish quickly and the system becomes singular */
    model_hist_entry h3[2] = {{3, 1}, {4, 1e-6}};
    model *m = mk(&(spec){.preset = "custom", .h = h3, .nh = 2, .nmax = 16});
    if (m) {
        CHECK(go(m, 0.5) == MODEL_STOP_NUMERIC);
        CHECKF(strstr(ds(m, "status"), "singular") || strstr(ds(m, "status"), "underflow"),
               "status %s", ds(m, "status"));
        CHECK(dg(m, "t") < 0.01);
        check_sane(m);
        /* the instance stays queryable and refuses further steps */
        model_step_req rq = {.ruptures = 10, .until_time = -1};
        model_step_result r;
        CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_NUMERIC &&
              r.performed == 0);
        model_free(m);
    }
    /* all 3-gons: singular from the start */
    model_hist_entry h0[1] = {{3, 5}};
    m = mk(&(spec){.preset = "custom", .h = h0, .nh = 1, .nmax = 16});
    if (m) {
        CHECK(strstr(ds(m, "status"), "singular at t = 0") != NULL);
        CHECK(go(m, 0.1) == MODEL_STOP_NUMERIC && dg(m, "t") == 0);
        check_sane(m);
        model_free(m);
    }
    /* one huge cell among hexagons */
    model_hist_entry hb[2] = {{6, 1}, {1000, 1e-3}};
    m = mk(&(spec){.preset = "custom", .h = hb, .nh = 2, .rtol = 1e-10, .atol = 1e-14});
    if (m) {
        CHECK(dg(m, "n_max") >= 1000);
        CHECK(go(m, 0.3) == MODEL_STOP_TIME);
        CHECKF(fabs(dg(m, "side_defect")) < 1e-7, "huge cell: side defect %.3g",
               dg(m, "side_defect"));
        CHECKF(fabs(dg(m, "m0_defect") + dg(m, "cells_lost")) < 1e-7, "huge cell: m0 defect %.3g",
               dg(m, "m0_defect") + dg(m, "cells_lost"));
        check_sane(m);
        model_free(m);
    }
}

/* n_max tiny and large; integration past gelation for both systems. */
static void check_nmax(void)
{
    for (int k = 0; k < 2; k++) {
        const char *eq = k ? "paper" : "gel";
        model *m = mk(&(spec){.eq = eq, .nmax = 10});
        if (!m) continue;
        for (double t = 0.2; t < 0.95; t += 0.2) {
            model_stop st = go(m, t);
            CHECK(st == MODEL_STOP_TIME || st == MODEL_STOP_NUMERIC);
            CHECKF(fabs(dg(m, "side_defect")) < 1e-8, "%s n_max 10 t %g: side defect %.3g", eq, t,
                   dg(m, "side_defect"));
            CHECK(fabs(dg(m, "m0_defect") + dg(m, "cells_lost")) < 1e-8);
            check_sane(m);
            if (k && st == MODEL_STOP_TIME && dg(m, "gel") > 1e-5) /* lost mass: says so */
                CHECKF(strstr(ds(m, "status"), "losing side mass above n_max") != NULL, "status %s",
                       ds(m, "status"));
            if (st != MODEL_STOP_TIME) {
                CHECKF(strstr(ds(m, "status"), "singular") != NULL, "status %s", ds(m, "status"));
                break;
            }
        }
        CHECK(dg(m, "gel") > 0.01); /* n_max = 10 loses mass early */
        model_free(m);
    }
    /* n_max = 10^4 (FFT) against n_max = 64 at a time where the truncation is nil */
    model *a = mk(&(spec){.nmax = 10000, .rtol = 1e-10, .atol = 1e-13});
    model *b = mk(&(spec){.nmax = 64, .rtol = 1e-10, .atol = 1e-13});
    if (a && b) {
        CHECK(strcmp(ds(a, "convolution"), "fft") == 0 &&
              strcmp(ds(b, "convolution"), "direct") == 0);
        go(a, 0.05);
        go(b, 0.05);
        for (int n = 3; n <= 20; n++)
            CHECK_NEAR(kin_u(a, n), kin_u(b, n), 1e-9);
        check_sane(a);
    }
    model_free(a);
    model_free(b);
    /* automatic n_max grows with the tail and stays within its cap */
    model *c = mk(&(spec){.rtol = 1e-8, .atol = 1e-12, .cap = 512});
    if (c) {
        CHECK(dg(c, "n_max") == 32);
        go(c, 0.72);
        CHECK(dg(c, "n_max") > 32 && dg(c, "n_max") <= 512);
        model_free(c);
    }
}

/* Zero, tiny and absurd requests. */
static void check_requests(void)
{
    model *m = mk(&(spec){.nmax = 64});
    if (!m) return;
    model_step_req rq = {.ruptures = 0, .until_time = -1};
    model_step_result r;
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.performed == 0 &&
          r.stop == MODEL_STOP_DONE);
    CHECK(dg(m, "t") == 0);
    rq.ruptures = 1;
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.performed == 1 &&
          r.stop == MODEL_STOP_DONE);
    model_summary s;
    model_get_summary(m, &s);
    CHECK(s.time == 1e-6 && s.ruptures == 1);
    rq.ruptures = 1000;
    rq.until_time = 0; /* already past */
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.performed == 0 &&
          r.stop == MODEL_STOP_TIME);
    rq.until_time = -1;
    rq.ruptures = 499999; /* to t = 0.5 exactly */
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.performed == 499999);
    model_get_summary(m, &s);
    CHECK(s.time == 0.5 && s.ruptures == 500000);
    CHECK_NEAR(s.cells, 1e6 * (0.5 - dg(m, "cells_lost")), 1e-3); /* cells m0, m0 = 1 - t - lost */
    model_hist h = {0};
    CHECK(model_get_histogram(m, &h, NULL) == MODEL_OK && h.n > 5);
    double tot = 0;
    for (size_t i = 0; i < h.n; i++)
        tot += h.v[i].count;
    CHECK_NEAR(tot, s.cells, 1e-3 * s.cells);
    model_hist_free(&h);
    /* absurd: every rupture there is; ends at the singular point, queryable */
    rq.ruptures = UINT64_MAX;
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_NUMERIC);
    CHECK(strstr(ds(m, "status"), "singular") != NULL);
    CHECK(strstr(ds(m, "stop_reason"), "singular") != NULL);
    model_get_summary(m, &s);
    CHECK(s.absorbed && s.time > 0.9 && s.time < 1);
    CHECK(fabs(dg(m, "side_defect")) < 1e-8);
    check_sane(m);
    model_free(m);
}

/* Voronoi start from one diagram (option sites): frequencies of a clipped diagram, near the
 * Poisson-Voronoi law; the seed draws the diagram. */
static void check_voronoi(void)
{
    model_option_value o[2] = {{.name = "n_max", .type = MODEL_OPT_INT, .u.i = 64},
                               {.name = "sites", .type = MODEL_OPT_INT, .u.i = 20000}};
    model_params p = {.preset = "voronoi", .cells = 20000, .seed = 3, .opts = o, .nopts = 2};
    model *m = NULL;
    model_error e;
    CHECKF(model_create(&kinetic_class, &p, &m, &e) == MODEL_OK, "%s", e.msg);
    if (!m) return;
    double sum = 0;
    for (int n = 3; n <= 64; n++)
        sum += kin_u(m, n);
    CHECK_NEAR(sum, 1, 1e-12);
    /* Poisson-Voronoi p5 .259, p6 .295, p7 .199 (docs/models.md §4); walls shift them a little */
    CHECK_NEAR(kin_u(m, 5), 0.259, 0.03);
    CHECK_NEAR(kin_u(m, 6), 0.295, 0.03);
    CHECK_NEAR(kin_u(m, 7), 0.199, 0.03);
    CHECK(go(m, 0.5) == MODEL_STOP_TIME);
    CHECK(fabs(dg(m, "side_defect")) < 1e-8);
    check_sane(m);
    /* another seed draws another diagram */
    p.seed = 4;
    model *m4 = NULL;
    CHECKF(model_create(&kinetic_class, &p, &m4, &e) == MODEL_OK, "%s", e.msg);
    if (m4) {
        double d = 0;
        for (int n = 3; n <= 20; n++)
            d += fabs(kin_u(m4, n) - kin_u(m, n));
        CHECKF(d > 1e-4, "seeds 3 and 4 gave starts %.3g apart", d);
        model_free(m4);
    }
    model_free(m);
}

/* The default Voronoi start is the infinite-plane law of pvlaw.h, whatever the seed and cells;
 * 'sites' is refused for the other presets. */
static void check_voronoi_law(void)
{
    model_option_value o[1] = {{.name = "n_max", .type = MODEL_OPT_INT, .u.i = 64}};
    double law[64] = {0};
    pv_law(law, 64);
    for (uint64_t seed = 1; seed <= 2; seed++) {
        model_params p = {
            .preset = "voronoi", .cells = seed * 1000, .seed = seed, .opts = o, .nopts = 1};
        model *m = NULL;
        model_error e;
        CHECKF(model_create(&kinetic_class, &p, &m, &e) == MODEL_OK, "%s", e.msg);
        if (!m) return;
        double sum = 0, mu2 = 0;
        for (int n = 3; n < 64; n++) {
            CHECKF(kin_u(m, n) == law[n], "u_%d %.17g, law %.17g", n, kin_u(m, n), law[n]);
            sum += kin_u(m, n);
            mu2 += (n - 6) * (n - 6) * kin_u(m, n);
        }
        CHECK_NEAR(sum, 1, 1e-14);
        CHECK_NEAR(mu2, 1.78, 0.01); /* docs/models.md §4: about 1.78 */
        model_free(m);
    }
    /* the memory estimate counts a diagram only when 'sites' asks for one */
    model_option_value os[2] = {{.name = "n_max", .type = MODEL_OPT_INT, .u.i = 64},
                                {.name = "sites", .type = MODEL_OPT_INT, .u.i = 20000}};
    model_params law_p = {.preset = "voronoi", .cells = 1000, .seed = 1, .opts = os, .nopts = 1},
                 site_p = {.preset = "voronoi", .cells = 1000, .seed = 1, .opts = os, .nopts = 2};
    size_t b_law = kinetic_class.mem_estimate(&law_p), b_site = kinetic_class.mem_estimate(&site_p);
    CHECKF(b_law > 0 && b_site == b_law + 20000 * (size_t)VOR_PEAK_BYTES_PER_SITE,
           "estimates %zu (law), %zu (20000 sites)", b_law, b_site);
    model_option_value h[2] = {{.name = "n_max", .type = MODEL_OPT_INT, .u.i = 64},
                               {.name = "sites", .type = MODEL_OPT_INT, .u.i = 100}};
    model_params p = {.preset = "hex", .cells = 100, .seed = 1, .opts = h, .nopts = 2};
    model *m = NULL;
    model_error e;
    CHECK(model_create(&kinetic_class, &p, &m, &e) == MODEL_EINVAL && !m);
    CHECKF(strstr(e.msg, "sites") != NULL, "message: %s", e.msg);
}

/* Chunked requests give bit for bit what one request gives, for every stepper, through
 * n_max growth and past gelation (gel system); a request's end is still reached exactly. */
static void check_chunks_exact(void)
{
    static const char *const st[] = {"rk8pd", "rkf45", "rkck", "msadams",
                                     "msbdf", "bsimp", "cvode"};
    for (int k = 0; k < 7; k++) {
        /* past gelation with a growing n_max (explicit and cvode: cheap enough) */
        bool gel = k == 0 || k == 6;
        spec sp = {.stepper = st[k],
                   .nmax = gel ? 0 : 48,
                   .cap = gel ? 256 : 0,
                   .rtol = 1e-8,
                   .atol = 1e-12};
        uint64_t total = gel ? 900000 : 500000;
        model *a = mk(&sp), *b = mk(&sp), *c = mk(&sp);
        if (!a || !b || !c) return;
        model_step_req rq = {.ruptures = total, .until_time = -1};
        model_step_result r;
        CHECK(model_step(a, &rq, &r, NULL) == MODEL_OK && r.performed == total &&
              r.stop == MODEL_STOP_DONE);
        /* b: uneven rupture chunks, some shorter than one solver step */
        uint64_t done = 0;
        for (uint64_t ch = 1; done < total; ch = ch * 7 + 3) {
            rq.ruptures = ch < total - done ? ch : total - done;
            CHECK(model_step(b, &rq, &r, NULL) == MODEL_OK && r.performed == rq.ruptures);
            done += r.performed;
        }
        /* c: time targets, then the rest in ruptures */
        for (double t = 0.05; t < (double)total / 1e6; t += 0.1) {
            model_step_req tq = {.ruptures = UINT64_MAX / 2, .until_time = t};
            CHECK(model_step(c, &tq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_TIME);
            CHECK(dg(c, "t") == t);
        }
        model_summary sc;
        model_get_summary(c, &sc);
        rq.ruptures = total - sc.ruptures;
        CHECK(model_step(c, &rq, &r, NULL) == MODEL_OK);
        CHECKF(same_state(a, b), "%s: rupture chunks", st[k]);
        CHECKF(same_state(a, c), "%s: time chunks", st[k]);
        CHECK(dg(a, "t") == (double)total / 1e6);
        if (gel) CHECK(kin_dim(a) > 48 && dg(a, "gel_fraction") > 0.3);
        /* and the futures agree */
        rq.ruptures = 20000;
        model_step(a, &rq, &r, NULL), model_step(b, &rq, &r, NULL);
        CHECK(same_state(a, b));
        model_free(a), model_free(b), model_free(c);
    }
}

/* Heap bytes in use (glibc's statistics; 0 under a sanitizer's allocator). */
static size_t heap_used(void)
{
    struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}

/* The memory estimate (which the server checks against its budget before creating) bounds
 * what an instance really holds, GSL's integrators included, for every stepper. */
static void check_memory_estimate(void)
{
    static const char *const st[] = {"rk8pd", "rkf45", "rkck", "msadams",
                                     "msbdf", "bsimp", "cvode"};
    for (int k = 0; k < 7; k++)
        for (int64_t N = 16; N <= (k < 4 || k == 6 ? 4096 : 64); N *= 4) {
            /* cvode over the whole n_max: its window would stay at 32 for 200 ruptures */
            model_option_value o[3] = {{.name = "stepper", .type = MODEL_OPT_STRING, .u.s = st[k]},
                                       {.name = "n_max", .type = MODEL_OPT_INT, .u.i = N},
                                       {.name = "window", .type = MODEL_OPT_BOOL, .u.b = false}};
            model_params p = {
                .preset = "hex", .cells = 1000000, .opts = o, .nopts = k == 6 ? 3 : 2};
            size_t u0 = heap_used();
            model *m = NULL;
            CHECK(model_create(&kinetic_class, &p, &m, NULL) == MODEL_OK);
            if (!m) continue;
            model_step_req rq = {.ruptures = 200, .until_time = -1}; /* bsimp is slow here */
            model_step_result r;
            CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK);
            size_t used = heap_used() - u0;
            CHECKF(used <= kinetic_class.mem_estimate(&p) && used <= model_get_mem_usage(m),
                   "%s n_max %lld: %zu bytes held, estimate %zu", st[k], (long long)N, used,
                   kinetic_class.mem_estimate(&p));
            model_free(m);
        }
}

/* Estimate for stepper st with n_max nm (0 = automatic) and cap (0 = default). */
static size_t estimate(const char *st, int64_t nm, int64_t cap)
{
    model_option_value o[3] = {{.name = "stepper", .type = MODEL_OPT_STRING, .u.s = st},
                               {.name = "n_max", .type = MODEL_OPT_INT, .u.i = nm},
                               {.name = "n_max_cap", .type = MODEL_OPT_INT, .u.i = cap}};
    model_params p = {.preset = "hex", .cells = 1000000, .opts = o, .nopts = cap ? 3 : 2};
    return kinetic_class.mem_estimate(&p);
}

/* The implicit steppers clamp the automatic n_max to KIN_IMPLICIT_NMAX: the estimate charges
 * the clamped size (not the cap asked for), and an instance at that size fits it with at most
 * a third to spare. A fixed n_max above the clamp is refused: no estimate. */
static void check_memory_estimate_implicit(void)
{
    static const char *const st[] = {"msbdf", "bsimp"};
    for (int k = 0; k < 2; k++) {
        size_t at_clamp = estimate(st[k], KIN_IMPLICIT_NMAX, 0);
        CHECK(estimate(st[k], 0, 0) == at_clamp);
        CHECK(estimate(st[k], 0, 16384) == at_clamp);
        CHECK(estimate(st[k], 0, KIN_NMAX_MAX) == at_clamp);
        CHECK(estimate(st[k], 0, 512) == estimate(st[k], 512, 0));
        CHECK(estimate(st[k], 4096, 0) == 0);
        model *m = NULL;
        model_error e;
        CHECK(make(&(spec){.stepper = st[k], .cap = 16384}, &m, &e) == MODEL_OK);
        CHECK(m && dg(m, "n_max_cap") == KIN_IMPLICIT_NMAX);
        model_free(m);
    }
    /* an msbdf instance created at the clamp (GSL allocates its matrices there) */
    size_t est = estimate("msbdf", 0, 16384), u0 = heap_used();
    model *m = mk(&(spec){.stepper = "msbdf", .nmax = KIN_IMPLICIT_NMAX});
    size_t used = heap_used() - u0;
    CHECKF(used == 0 || (used <= est && est <= used + used / 3),
           "msbdf at n_max %d: %zu bytes held, estimate %zu", KIN_IMPLICIT_NMAX, used, est);
    model_free(m);
}

/* Near the hex start's singular state (t ~ 0.933) the system is stiff: the explicit leg to
 * a request's end stalls and the implicit stepper's own method finishes it; still bit for
 * bit what one request gives. */
static void check_chunks_stiff(void)
{
    spec sp = {.stepper = "bsimp", .nmax = 128, .rtol = 1e-8, .atol = 1e-12};
    model *a = mk(&sp), *b = mk(&sp);
    if (!a || !b) return;
    model_step_req rq = {.ruptures = 925000, .until_time = -1};
    model_step_result r;
    CHECK(model_step(a, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_DONE);
    rq.ruptures = 900000;
    CHECK(model_step(b, &rq, &r, NULL) == MODEL_OK);
    rq.ruptures = 1000;
    for (int i = 0; i < 25; i++)
        CHECK(model_step(b, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_DONE);
    CHECK(same_state(a, b));
    CHECKF(dg(b, "end_legs_implicit") > 0, "%g implicit legs", dg(b, "end_legs_implicit"));
    CHECK(dg(b, "end_legs") >= 26 && dg(a, "end_legs") <= 1);
    model_free(a), model_free(b);
}

/* The step budget stops and resumes; the memory estimate bounds the usage. */
static void check_chunks_budget(void)
{
    model_step_req rq;
    model_step_result r;
    /* under a tiny budget, requests of random length: the reported time never goes back
     * (the trajectory can stop behind the previous request's end) and the ruptures follow */
    static const char *const steppers[] = {"rk8pd", "bsimp"};
    for (int k = 0; k < 2; k++) {
        model_option_value o[3] = {
            {.name = "max_steps", .type = MODEL_OPT_INT, .u.i = 1 + k},
            {.name = "n_max", .type = MODEL_OPT_INT, .u.i = 48},
            {.name = "stepper", .type = MODEL_OPT_STRING, .u.s = steppers[k]}};
        model_params p = {.preset = "hex", .cells = 1000000, .opts = o, .nopts = 3};
        model *m = NULL;
        CHECK(model_create(&kinetic_class, &p, &m, NULL) == MODEL_OK);
        if (!m) return;
        uint64_t x = 12345;
        double tprev = 0;
        int back = 0, ahead = 0;
        for (int i = 0; i < 400; i++) {
            x = x * 6364136223846793005ULL + 1442695040888963407ULL;
            rq = (model_step_req){.ruptures = 1 + (x >> 33) % 20000, .until_time = -1};
            model_step(m, &rq, &r, NULL);
            model_summary s;
            model_get_summary(m, &s);
            back += s.time < tprev;
            ahead += (double)s.ruptures > floor(s.time * 1e6) + 1;
            tprev = s.time;
        }
        CHECKF(back == 0 && ahead == 0, "%s: time went back %d times, ruptures ahead %d",
               steppers[k], back, ahead);
        CHECK(tprev > 0.05);
        model_free(m);
    }
    model_option_value o[2] = {{.name = "max_steps", .type = MODEL_OPT_INT, .u.i = 3},
                               {.name = "n_max", .type = MODEL_OPT_INT, .u.i = 64}};
    model_params p = {.preset = "hex", .cells = 1000, .opts = o, .nopts = 2};
    model *m = NULL;
    CHECK(model_create(&kinetic_class, &p, &m, NULL) == MODEL_OK);
    if (!m) return;
    CHECK(kinetic_class.mem_estimate(&p) >= model_get_mem_usage(m));
    rq = (model_step_req){.ruptures = 500, .until_time = -1};
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_NUMERIC);
    CHECK(strstr(ds(m, "stop_reason"), "step budget") != NULL);
    CHECK(r.performed < 500 && dg(m, "t") > 0 && dg(m, "t") < 0.5);
    int calls = 0;
    uint64_t done = r.performed;
    while (dg(m, "t") < 0.5 && calls++ < 1000) { /* resumable: the same target, in pieces */
        rq.ruptures = 500 - done;
        CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK);
        done += r.performed;
    }
    CHECK(dg(m, "t") == 0.5 && done == 500 && strcmp(ds(m, "status"), "ok") == 0);
    model_free(m);
}

static void check_options(void)
{
    model *m = NULL;
    model_error e;
    CHECK(make(&(spec){.stepper = "msbdf", .nmax = 4096}, &m, &e) == MODEL_ELIMIT && !m);
    CHECK(make(&(spec){.preset = "custom"}, &m, &e) == MODEL_EINVAL && !m);
    model_hist_entry h[1] = {{40, 1}};
    CHECK(make(&(spec){.preset = "custom", .h = h, .nh = 1, .nmax = 20}, &m, &e) == MODEL_EINVAL);
    CHECK(make(&(spec){.h = h, .nh = 1}, &m, &e) == MODEL_EINVAL);
    model_hist_entry z[1] = {{5, 0}};
    CHECK(make(&(spec){.preset = "custom", .h = z, .nh = 1}, &m, &e) == MODEL_EINVAL);
    CHECK(make(&(spec){.stepper = "euler"}, &m, &e) == MODEL_EINVAL);
    CHECK(make(&(spec){.atol = 1e-20}, &m, &e) == MODEL_EINVAL); /* below the FFT floor */
    /* implicit steppers cap the automatic n_max */
    CHECK(make(&(spec){.stepper = "bsimp", .cap = 100000}, &m, &e) == MODEL_OK);
    CHECK(dg(m, "n_max_cap") == KIN_IMPLICIT_NMAX);
    model_free(m);
}

int main(void)
{
    gsl_set_error_handler_off();
    check_jacobian("paper", 0.6);
    check_jacobian("gel", 0.85);
    check_steppers();
    check_systems_agree();
    check_tolerances();
    check_starts();
    check_nmax();
    check_requests();
    check_voronoi();
    check_voronoi_law();
    check_chunks_exact();
    check_chunks_stiff();
    check_memory_estimate();
    check_memory_estimate_implicit();
    check_chunks_budget();
    check_options();
    return TEST_DONE();
}

/* test_kinetic_cvode.c -- the kinetic model's Newton-Krylov stepper (cvode): the matrix-free
 * Jacobian-vector product against the dense Jacobian, agreement with rk8pd at n_max 512 before
 * and after gelation, the hex start's singular stop near t = 0.933, stiff and extreme cases
 * ending in an answer or a clear status (never NaN, never a hang), and cancellation. */
#include <float.h>
#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "kinetic.h"
#include "kinetic_rhs.h"
#include "kinetic_test.h"
#include "model.h"
#include "test.h"

/* kin_rhs_jv and kin_rhs_psolve against the dense Jacobian of the same evaluation, both
 * systems, at a state past gelation (gel terms exercised) with no zero entries. */
static void check_jv(kin_system sys, const char *eq, double t)
{
    model *m = mk(&(spec){.eq = eq, .nmax = 300});
    if (!m) return;
    CHECK(go(m, t) == MODEL_STOP_TIME);
    size_t d = kin_dim(m);
    double *y = malloc(d * sizeof *y), *f = malloc(d * sizeof *f), *J = malloc(d * d * sizeof *J);
    double *v = malloc(d * sizeof *v), *jv = malloc(d * sizeof *jv), *z = malloc(d * sizeof *z);
    memcpy(y, kin_state(m), d * sizeof *y);
    for (size_t i = 2; i < d; i++)
        y[i] += 1e-4 / (double)(i * i);
    kin_rhs *r = kin_rhs_alloc(sys, d, CONV_FFT);
    CHECK(r && kin_rhs_want_jv(r) == 0);
    CHECK(kin_rhs_eval(r, y, f, J) == KIN_REGULAR);
    uint64_t x = 99;
    for (size_t i = 0; i < d; i++) {
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        v[i] = ((double)(x >> 11) / 9007199254740992.0 - 0.5) / (double)(i + 1);
    }
    CHECK(kin_rhs_jv(r, v, jv) == KIN_REGULAR);
    double worst = 0, scale = 0;
    for (size_t i = 0; i < d; i++) {
        double ref = 0;
        for (size_t j = 0; j < d; j++)
            ref += J[i * d + j] * v[j];
        scale = fmax(scale, fabs(ref));
        worst = fmax(worst, fabs(ref - jv[i]));
    }
    CHECKF(worst <= 1e-12 * scale, "%s: J v off by %.3g (scale %.3g)", eq, worst, scale);
    /* the preconditioner inverts I - gamma (diagonal + superdiagonal) exactly */
    double gamma = 0.01;
    CHECK(kin_rhs_psolve(r, v, z, gamma) == KIN_REGULAR);
    worst = 0;
    for (size_t n = 3; n <= d; n++) {
        size_t i = n - 1;
        double Pz =
            z[i] - gamma * J[i * d + i] * z[i] - (n < d ? gamma * J[i * d + i + 1] * z[i + 1] : 0);
        worst = fmax(worst, fabs(Pz - v[i]));
    }
    CHECKF(worst <= 1e-12, "%s: preconditioner residual %.3g", eq, worst);
    kin_rhs_free(r);
    free(y), free(f), free(J), free(v), free(jv), free(z);
    model_free(m);
}

/* The creation term's convolution at the model's own states (hex start, cvode, rtol 1e-10,
 * atol 1e-16) against the O(n^2) sum in long double, n_max 1024 and 2048, at t = 0.6 (the tail
 * spans 40 orders of magnitude and is still growing: where noise would seed it) and 0.9: every
 * output within its per-entry bound (conv_floor_at, plus 16 eps of the output for the tilt's
 * rounding), and that bound within 1e-5 of the output for outputs down to 1e-12 of the largest
 * (4 orders below the default atol), where the plain transform's floor (~1e-15 of the largest)
 * is 1e-3 of the output. The bound is 8 eps log2(L) sum b^2 / (b*b)_k for the tilted b:
 * measured 7e-7 at most (n_max 2048, t = 0.6). Further down the solver's own noise in the far
 * tail (below atol, ~1e-28 at n_max there) limits the one tilt; test_conv checks smooth tails. */
static void check_conv_state(int64_t nmax, double t)
{
    model *m = mk(&(spec){.stepper = "cvode", .nmax = nmax, .rtol = 1e-10, .atol = 1e-16});
    if (!m) return;
    CHECK(go(m, t) == MODEL_STOP_TIME);
    size_t ne = (size_t)nmax - 2, nout = ne + 1;
    double *w = malloc(ne * sizeof *w), *f = malloc(nout * sizeof *f);
    long double *ref = malloc(nout * sizeof *ref);
    for (size_t i = 0; i < ne; i++) /* the transform is for nonnegative inputs */
        w[i] = fmax(0, (double)(i + 3) * kin_u(m, (int64_t)i + 3));
    for (size_t k = 0; k < nout; k++) {
        long double sum = 0;
        for (size_t i = k >= ne ? k - ne + 1 : 0; i <= k && i < ne; i++)
            sum += (long double)w[i] * w[k - i];
        ref[k] = sum;
    }
    conv *cv = conv_alloc(ne, nout, CONV_FFT);
    CHECK(cv && conv_self(cv, w, f) == 0);
    double worst_b = 0, worst_rb = 0, top = (double)ref[0];
    size_t tilted = 0;
    for (size_t k = 1; k < nout; k++)
        top = fmax(top, (double)ref[k]);
    for (size_t k = 0; k < nout; k++) {
        double r = (double)ref[k], e = fabs(f[k] - r), bk = conv_floor_at(cv, k);
        worst_b = fmax(worst_b, e / (bk + 16 * DBL_EPSILON * r + DBL_MIN));
        if (r > 1e-12 * top) worst_rb = fmax(worst_rb, bk / r);
        if (bk < conv_floor(cv)) tilted++;
    }
    CHECKF(worst_b <= 1, "n_max %lld t %g: error %.3g of the bound", (long long)nmax, t, worst_b);
    CHECKF(worst_rb <= 1e-5, "n_max %lld t %g: relative bound %.3g", (long long)nmax, t, worst_rb);
    CHECK(tilted > ne / 2);
    conv_free(cv);
    free(w), free(f), free(ref);
    model_free(m);
}

/* The gel at the default tolerances (rtol 1e-8, atol 1e-12), n_max 2048, against cvode at
 * rtol 1e-12, atol 1e-16: within 1e-8 (issue 13's accuracy goal) at t = 0.8 and 0.9, where it
 * was 6e-7 off at t = 0.9 while atol was the same for every u_n and the tail's errors, weighted
 * by n^2 in m2, reached G (measured now: 2e-9 and 2e-10). */
static void check_gel_accuracy(void)
{
    model *a = mk(&(spec){.stepper = "cvode", .nmax = 2048, .rtol = 1e-8, .atol = 1e-12});
    model *r = mk(&(spec){.stepper = "cvode", .nmax = 2048, .rtol = 1e-12, .atol = 1e-16});
    if (!a || !r) return;
    const double ts[] = {0.8, 0.9};
    for (int i = 0; i < 2; i++) {
        CHECK(go(a, ts[i]) == MODEL_STOP_TIME && go(r, ts[i]) == MODEL_STOP_TIME);
        double e = fabs(dg(a, "gel") - dg(r, "gel"));
        CHECKF(e <= 1e-8, "t = %g: gel %.12g against %.12g (%.3g)", ts[i], dg(a, "gel"),
               dg(r, "gel"), e);
    }
    CHECK(dg(a, "gel_fraction") > 0.3);
    model_free(a);
    model_free(r);
}

/* cvode against rk8pd at n_max 512, tight tolerance, before and after gelation. */
static void check_agree(void)
{
    model *a = mk(&(spec){.stepper = "cvode", .nmax = 512, .rtol = 1e-10, .atol = 1e-14});
    model *b = mk(&(spec){.stepper = "rk8pd", .nmax = 512, .rtol = 1e-10, .atol = 1e-14});
    if (!a || !b) return;
    const double ts[] = {0.5, 0.75, 0.85};
    for (int i = 0; i < 3; i++) {
        CHECK(go(a, ts[i]) == MODEL_STOP_TIME && go(b, ts[i]) == MODEL_STOP_TIME);
        double worst = 0;
        for (int n = 3; n <= 40; n++)
            worst = fmax(worst, fabs(kin_u(a, n) - kin_u(b, n)));
        worst = fmax(worst, fabs(dg(a, "gel") - dg(b, "gel")));
        /* both at rtol 1e-10: their global errors stay within a few hundred times that */
        CHECKF(worst < 1e-7, "t = %g: cvode and rk8pd differ by %.3g", ts[i], worst);
        CHECK(fabs(dg(a, "side_defect")) < 1e-9);
        check_sane(a);
    }
    CHECK(dg(a, "gel_fraction") > 0.2); /* past gelation indeed */
    CHECK(strcmp(ds(a, "stepper"), "cvode") == 0 && dg(a, "jac_evals") > 0);
    model_free(a);
    model_free(b);
}

/* Every stop has a status and every number is finite; the side mass balance holds to defect
 * (which follows the tolerance). */
static void check_ends(model *m, double t, const char *what, double defect)
{
    model_stop st = go(m, t);
    const char *status = ds(m, "status");
    CHECKF(st == MODEL_STOP_TIME || (st == MODEL_STOP_NUMERIC &&
                                     (strstr(status, "singular") || strstr(status, "underflow") ||
                                      strstr(status, "stalled"))),
           "%s: stop %d status '%s' reason '%s'", what, st, status, ds(m, "stop_reason"));
    CHECKF(fabs(dg(m, "side_defect")) < defect, "%s: side defect %.3g", what, dg(m, "side_defect"));
    check_sane(m);
}

static void check_stiff(void)
{
    /* the hex start runs into the singular state near t = 0.933 and says so */
    model *m = mk(&(spec){.stepper = "cvode", .nmax = 256, .rtol = 1e-8, .atol = 1e-12});
    if (m) {
        CHECK(go(m, 0.99) == MODEL_STOP_NUMERIC);
        CHECKF(strstr(ds(m, "status"), "singular") != NULL, "status %s", ds(m, "status"));
        CHECKF(dg(m, "t") > 0.92 && dg(m, "t") < 0.94, "stopped at t = %.6f", dg(m, "t"));
        check_sane(m);
        model_free(m);
    }
    /* almost all 3-gons */
    model_hist_entry h3[2] = {{3, 1}, {4, 1e-6}};
    m = mk(&(spec){.stepper = "cvode", .preset = "custom", .h = h3, .nh = 2, .nmax = 16});
    if (m) {
        CHECK(go(m, 0.5) == MODEL_STOP_NUMERIC);
        check_sane(m);
        model_free(m);
    }
    /* one huge cell among hexagons (automatic n_max) */
    model_hist_entry hb[2] = {{6, 1}, {1000, 1e-3}};
    m = mk(&(spec){.stepper = "cvode", .preset = "custom", .h = hb, .nh = 2});
    if (m) {
        check_ends(m, 0.3, "huge cell", 1e-7);
        CHECK(dg(m, "t") == 0.3);
        model_free(m);
    }
    /* tolerances at both bounds of the option table */
    m = mk(&(spec){.stepper = "cvode", .nmax = 64, .rtol = 1e-14, .atol = 1e-16});
    if (m) {
        check_ends(m, 0.05, "rtol 1e-14", 1e-12);
        model_free(m);
    }
    m = mk(&(spec){.stepper = "cvode", .nmax = 64, .rtol = 0.1, .atol = 1});
    if (m) {
        check_ends(m, 0.9, "rtol 0.1", 6); /* S0 = 6: any answer */
        model_free(m);
    }
    /* n_max at the smallest the hex start allows, and large (16384: a short step; the option's
     * bound 2^20 would need about 1 GB) */
    m = mk(&(spec){.stepper = "cvode", .nmax = 6});
    if (m) {
        check_ends(m, 0.9, "n_max 6", 1e-7);
        model_free(m);
    }
    m = mk(&(spec){.stepper = "cvode", .nmax = 16384, .rtol = 1e-8, .atol = 1e-12});
    if (m) {
        check_ends(m, 0.02, "n_max 16384", 1e-7);
        CHECK(dg(m, "t") == 0.02 && dg(m, "n_max") == 16384 && dg(m, "n_active") < 16384);
        model_free(m);
    }
}

/* tests/fuzz/findings/kinetic-step-past-all-cells.json: a 40-cell hex session stepped by 50
 * ruptures (past all cells: t = 1.25 > 1) ran into the singular state near t = 0.933 and took
 * 15 s (cvode) to 120 s (rk8pd) before stopping "stalled" after 1000 stalled steps. It must stop
 * promptly with a clear status: here by work count, the steps from t = 0.925 to the stop (the
 * old rule took 1973 (cvode) and 1949 (rk8pd) there at n_max_cap 1024, the approach itself
 * about 950 and 540). Default tolerances, automatic n_max up to 1024. */
static void check_past_all_cells(const char *stepper, double max_steps)
{
    model_option_value o[2] = {
        {.name = "stepper", .type = MODEL_OPT_STRING, .u.s = stepper},
        {.name = "n_max_cap", .type = MODEL_OPT_INT, .u.i = 1024},
    };
    model_params p = {.preset = "hex", .cells = 40, .opts = o, .nopts = 2};
    model *m = NULL;
    model_error e = {0};
    CHECKF(model_create(&kinetic_class, &p, &m, &e) == MODEL_OK, "create: %s", e.msg);
    if (!m) return;
    model_step_req rq = {.ruptures = 37, .until_time = -1};
    model_step_result r;
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_DONE);
    CHECK(dg(m, "t") == 0.925);
    double s0 = dg(m, "steps");
    rq.ruptures = 13; /* the rest of the finding's 50 */
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_NUMERIC);
    double used = dg(m, "steps") - s0;
    CHECKF(used < max_steps, "%s: %.0f steps from t = 0.925 to the stop", stepper, used);
    CHECKF(strstr(ds(m, "status"), "singular at t = 0.93") != NULL, "%s: status %s", stepper,
           ds(m, "status"));
    CHECK(strcmp(ds(m, "stop_reason"), ds(m, "status")) == 0);
    CHECK(dg(m, "t") > 0.93 && dg(m, "t") < 0.934 && r.performed == 0);
    check_sane(m);
    /* dead: a further step says why at once, without work */
    double w = dg(m, "rhs_evals");
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_NUMERIC);
    CHECK(dg(m, "rhs_evals") == w && strstr(ds(m, "stop_reason"), "no step: singular"));
    model_free(m);
}

/* A set flag stops at once; stepping on afterwards agrees with an uncancelled run. */
static void check_cancel(void)
{
    spec sp = {.stepper = "cvode", .nmax = 128, .rtol = 1e-9, .atol = 1e-13};
    model *a = mk(&sp), *b = mk(&sp);
    if (!a || !b) return;
    atomic_bool flag = true;
    model_step_req rq = {.ruptures = UINT64_MAX, .until_time = 0.8, .cancel = &flag};
    model_step_result r;
    CHECK(model_step(a, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_CANCELLED);
    CHECK(r.performed == 0 && dg(a, "steps") == 0 && dg(a, "rhs_evals") == 0);
    atomic_store(&flag, false);
    CHECK(model_step(a, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_TIME);
    CHECK(go(b, 0.8) == MODEL_STOP_TIME);
    CHECK(same_state(a, b));
    model_free(a);
    model_free(b);
}

/* cvode at a fixed n_max integrates a window n <= n_active (window_follow): it covers every
 * density the error test sees, it answers what the whole n_max answers to the tolerance, and a
 * window that halves keeps m0 and m1 + G conserved. */
static void check_window(void)
{
    const size_t N = 1024;
    model *a = mk(&(spec){.stepper = "cvode", .nmax = N, .rtol = 1e-8, .atol = 1e-12});
    model *b =
        mk(&(spec){.stepper = "cvode", .nmax = N, .rtol = 1e-8, .atol = 1e-12, .full = true});
    if (!a || !b) goto done;
    CHECK(dg(a, "n_max") == (double)N && dg(a, "n_active") == 32 && dg(b, "n_active") == N);
    static const double ts[] = {0.3, 0.6, 0.8, 0.9};
    double prev = 0;
    for (size_t k = 0; k < sizeof ts / sizeof ts[0]; k++) {
        CHECK(go(a, ts[k]) == MODEL_STOP_TIME && go(b, ts[k]) == MODEL_STOP_TIME);
        double na = dg(a, "n_active");
        CHECKF(na >= prev && na <= (double)N && dg(b, "n_active") == (double)N,
               "t = %g: n_active %g after %g", ts[k], na, prev);
        prev = na;
        /* what the window leaves out is below the atol the whole system is held to */
        const double *yb = kin_state(b);
        double out = 0;
        for (size_t n = (size_t)na + 1; n <= N; n++)
            out = fmax(out, fabs(yb[n - 1]) * (double)n / 3e-12);
        CHECKF(out <= 1, "t = %g: a density above n_active %g at %g of its atol", ts[k], na, out);
        double d = fabs(dg(a, "gel") - dg(b, "gel"));
        for (int n = 3; n <= 20; n++)
            d = fmax(d, fabs(kin_u(a, n) - kin_u(b, n)));
        double dd = fmax(fabs(dg(a, "m0_defect") - dg(b, "m0_defect")),
                         fabs(dg(a, "side_defect") - dg(b, "side_defect")));
        CHECKF(d <= 1e-8 && dd <= 1e-8,
               "t = %g: window and whole n_max differ by %.3g, their defects by %.3g", ts[k], d,
               dd); /* the window within 8.3e-10 of the tight reference (docs/benchmarks.md: the gel
                       table) */
    }
    CHECK(prev > 32);
done:
    model_free(a);
    model_free(b);
    /* a loose atol: after gelation the gel eats the tail and the window halves; against a
     * tight reference (whole n_max) it errs no more than the whole n_max at the same atol */
    model *c = mk(&(spec){.stepper = "cvode", .nmax = 4096, .rtol = 1e-6, .atol = 1e-6});
    model *e =
        mk(&(spec){.stepper = "cvode", .nmax = 4096, .rtol = 1e-6, .atol = 1e-6, .full = true});
    model *r =
        mk(&(spec){.stepper = "cvode", .nmax = 4096, .rtol = 1e-10, .atol = 1e-14, .full = true});
    if (c && e && r) {
        double top = 0, low = 1e9;
        for (int k = 1; k <= 18; k++) {
            double t = 0.05 * k;
            CHECK(go(c, t) == MODEL_STOP_TIME && go(e, t) == MODEL_STOP_TIME &&
                  go(r, t) == MODEL_STOP_TIME);
            double na = dg(c, "n_active");
            top = fmax(top, na);
            if (na < top) low = fmin(low, na);
            double ec = fabs(dg(c, "gel") - dg(r, "gel")), ee = fabs(dg(e, "gel") - dg(r, "gel"));
            for (int n = 3; n <= 20; n++) {
                ec = fmax(ec, fabs(kin_u(c, n) - kin_u(r, n)));
                ee = fmax(ee, fabs(kin_u(e, n) - kin_u(r, n)));
            }
            /* both err by a few atol before gelation; after it the window by up to 2.1e-3 and
             * the whole n_max by up to 7.6e-3 (measured, t = 0.8) */
            CHECKF(ec <= 3 * ee + 3e-6, "t = %g: window %.3g off, whole n_max %.3g", t, ec, ee);
            check_sane(c);
        }
        CHECKF(low < top, "the window never halved (largest %g)", top);
    }
    model_free(c);
    model_free(e);
    model_free(r);
}

/* kin_truncate on a hand-built state: the densities above n2 become 0, their cells go to
 * y[1] and their sides to y[0], so m0 + y[1] and m1 + y[0] keep their values. */
static void check_truncate(void)
{
    enum { N = 40, N2 = 20 };
    double y[N], m0 = 0, m1 = 0;
    y[0] = 0.25;
    y[1] = 0.125;
    for (size_t n = 3; n <= N; n++) {
        y[n - 1] = 1.0 / (double)(n * n * n);
        m0 += y[n - 1];
        m1 += (double)n * y[n - 1];
    }
    double in0 = m0 + y[1], in1 = m1 + y[0];
    kin_truncate(y, N, N2);
    double a0 = y[1], a1 = y[0];
    for (size_t n = 3; n <= N; n++) {
        a0 += y[n - 1];
        a1 += (double)n * y[n - 1];
        if (n > N2) CHECK(y[n - 1] == 0);
    }
    CHECK(y[N2 - 1] == 1.0 / (double)(N2 * N2 * N2));
    CHECKF(fabs(a0 - in0) <= 4 * DBL_EPSILON * in0 && fabs(a1 - in1) <= 4 * DBL_EPSILON * in1,
           "cells %.17g -> %.17g, sides %.17g -> %.17g", in0, a0, in1, a1);
    /* the cells and sides moved are those of n = 21..40, each to its own place */
    double c = 0, d = 0;
    for (size_t n = N2 + 1; n <= N; n++) {
        c += 1.0 / (double)(n * n * n);
        d += 1.0 / (double)(n * n);
    }
    CHECK(fabs(y[1] - 0.125 - c) <= 4 * DBL_EPSILON && fabs(y[0] - 0.25 - d) <= 4 * DBL_EPSILON);
}

/* Where the window halves (a loose atol, after gelation), stepping in 45 requests ends bit for
 * bit where one request does. */
static void check_window_chunks(void)
{
    spec sp = {.stepper = "cvode", .nmax = 4096, .rtol = 1e-6, .atol = 1e-6};
    model *a = mk(&sp), *b = mk(&sp);
    if (!a || !b) goto done;
    double top = 0, low = 1e9;
    for (int i = 1; i <= 45; i++) {
        CHECK(go(a, 0.02 * i) == MODEL_STOP_TIME);
        double na = dg(a, "n_active");
        top = fmax(top, na);
        if (na < top) low = fmin(low, na);
    }
    CHECKF(low < top, "the window never halved (largest %g)", top);
    CHECK(go(b, 0.02 * 45) == MODEL_STOP_TIME);
    CHECK(same_state(a, b) && dg(a, "steps") == dg(b, "steps"));
done:
    model_free(a);
    model_free(b);
}

/* cvode reads a request's end off the trajectory's last step (its dense output): a session
 * stepped in 40 small requests takes exactly the trajectory steps of one request to the same
 * end, no end leg, and ends in the same state bit for bit (the dense output of the same step). */
static void check_dense_ends(void)
{
    model *a = mk(&(spec){.stepper = "cvode", .nmax = 1024, .rtol = 1e-8, .atol = 1e-12});
    model *b = mk(&(spec){.stepper = "cvode", .nmax = 1024, .rtol = 1e-8, .atol = 1e-12});
    if (!a || !b) goto done;
    for (int i = 1; i <= 40; i++)
        CHECK(go(a, 0.02 * i) == MODEL_STOP_TIME);
    CHECK(go(b, 0.8) == MODEL_STOP_TIME);
    CHECK(same_state(a, b));
    CHECKF(dg(a, "steps") == dg(b, "steps") && dg(a, "rhs_evals") == dg(b, "rhs_evals"),
           "40 requests: %g steps, %g evaluations; one: %g, %g", dg(a, "steps"), dg(a, "rhs_evals"),
           dg(b, "steps"), dg(b, "rhs_evals"));
    CHECK(dg(a, "end_legs") == 0 && dg(a, "end_dense") == 40 && dg(b, "end_dense") == 1);
    /* requests of uneven sizes (1 to 40000 ruptures, many ending inside the step the trajectory
     * already took, with window resizes due at their ends) end there too */
    model *c = mk(&(spec){.stepper = "cvode", .nmax = 1024, .rtol = 1e-8, .atol = 1e-12});
    if (c) {
        uint64_t left = 800000, x = 7;
        model_step_result rr;
        while (left > 0) {
            x = x * 6364136223846793005ULL + 1442695040888963407ULL;
            uint64_t k = 1 + (x >> 33) % ((x >> 60) < 8 ? 40 : 40000);
            model_step_req q = {.ruptures = k < left ? k : left, .until_time = -1};
            CHECK(model_step(c, &q, &rr, NULL) == MODEL_OK && rr.stop == MODEL_STOP_DONE);
            left -= q.ruptures;
        }
        CHECK(same_state(c, b) && dg(c, "steps") == dg(b, "steps") && dg(c, "end_legs") == 0);
        model_free(c);
    }
    /* without the window the automatic n_max grows the same way (after the step's requests) */
    model *d = mk(&(spec){.stepper = "cvode", .rtol = 1e-8, .atol = 1e-12, .full = true});
    for (int i = 0; d && i < 90; i++) {
        model_step_req q = {.ruptures = 10000, .until_time = -1};
        model_step_result rr;
        CHECKF(model_step(d, &q, &rr, NULL) == MODEL_OK && rr.stop == MODEL_STOP_DONE,
               "automatic n_max, request %d: %s", i, ds(d, "stop_reason"));
    }
    if (d) CHECK(dg(d, "end_dense") == 90 && dg(d, "n_max") > 256 && dg(d, "t") == 0.9);
    model_free(d);
    /* a request ending inside the step the trajectory already took costs no step at all */
    double steps = dg(a, "steps");
    model_step_req rq = {.ruptures = 1, .until_time = -1};
    model_step_result r;
    CHECK(model_step(a, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_DONE);
    CHECK(dg(a, "t") > 0.8 && dg(a, "steps") == steps && dg(a, "end_dense") == 41);
done:
    model_free(a);
    model_free(b);
}

int main(void)
{
    gsl_set_error_handler_off();
    check_jv(KIN_SYS_GEL, "gel", 0.85);
    check_jv(KIN_SYS_PAPER, "paper", 0.6);
    check_window();
    check_truncate();
    check_window_chunks();
    check_dense_ends();
    check_agree();
    check_gel_accuracy();
    check_conv_state(1024, 0.6);
    check_conv_state(1024, 0.9);
    check_conv_state(2048, 0.6);
    check_conv_state(2048, 0.9);
    check_stiff();
    check_cancel();
    check_past_all_cells("cvode", 1300);
    check_past_all_cells("rk8pd", 1300);
    return TEST_DONE();
}

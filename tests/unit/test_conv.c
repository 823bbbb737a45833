/* test_conv.c -- the self-convolution: direct sum against a naive double loop, FFT against the
 * direct sum within its stated floor and per-entry bound, relative accuracy of the FFT in
 * decaying tails (the tilted transform), no negative FFT outputs, the cross convolutions against a
 * naive sum and their reuse of the last input's spectrum, and plan validation. */
#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "conv.h"
#include "test.h"

/* Reproducible nonnegative inputs with a wide dynamic range (like densities). */
static void fill(double *a, size_t n, uint64_t seed, double decay)
{
    uint64_t x = seed * 0x9e3779b97f4a7c15ULL + 1;
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        a[i] = (double)(x >> 11) * 0x1p-53 * exp(-decay * (double)i);
    }
}

static void naive(const double *a, size_t n, size_t m, double *out)
{
    for (size_t k = 0; k < m; k++) {
        long double s = 0;
        for (size_t i = 0; i < n; i++)
            if (k >= i && k - i < n) s += (long double)a[i] * a[k - i];
        out[k] = (double)s;
    }
}

static void check_sizes(size_t n, size_t m, double decay)
{
    double *a = malloc(n * sizeof *a), *ref = malloc(m * sizeof *ref);
    double *d = malloc(m * sizeof *d), *f = malloc(m * sizeof *f);
    fill(a, n, n + m, decay);
    naive(a, n, m, ref);
    conv *cd = conv_alloc(n, m, CONV_DIRECT), *cf = conv_alloc(n, m, CONV_FFT);
    CHECK(cd && cf);
    CHECK(conv_self(cd, a, d) == 0);
    CHECK(conv_self(cf, a, f) == 0);
    CHECK(conv_used(cd) == CONV_DIRECT && conv_used(cf) == CONV_FFT);
    CHECK(conv_floor(cd) == 0);
    double fl = conv_floor(cf), ss = 0, worst = 0, worst_d = 0;
    for (size_t i = 0; i < n; i++)
        ss += a[i] * a[i];
    CHECK(fl > 0 && fl <= 8 * DBL_EPSILON * 64 * ss);
    bool neg = false;
    double worst_b = 0, worst_rel = 0;
    for (size_t k = 0; k < m; k++) {
        /* direct: each output is a sum of <= n products: rounding <= n eps |ref| */
        double e = fabs(d[k] - ref[k]);
        worst_d = fmax(worst_d, e / (ref[k] * (double)n * DBL_EPSILON + DBL_MIN));
        worst = fmax(worst, fabs(f[k] - ref[k]));
        if (f[k] < 0) neg = true;
        /* per entry: the transform's bound, plus the tilt's rounding (the factors e^{+-rho k}
         * to 3 eps, each product 1 eps: under 16 eps of the output for nonnegative inputs) */
        double fk = fabs(f[k] - ref[k]), bk = conv_floor_at(cf, k);
        CHECK(bk > 0 && bk <= fl); /* every table entry the bound reads was filled */
        worst_b = fmax(worst_b, fk / (bk + 16 * DBL_EPSILON * ref[k] + DBL_MIN));
        if (ref[k] > 1e-280) worst_rel = fmax(worst_rel, fk / ref[k]);
    }
    CHECKF(worst_d <= 1, "direct n=%zu m=%zu: error %.3g of its rounding bound", n, m, worst_d);
    CHECKF(worst <= fl, "fft n=%zu m=%zu: error %.3g above floor %.3g", n, m, worst, fl);
    CHECKF(worst_b <= 1, "fft n=%zu m=%zu: error %.3g of its per-entry bound", n, m, worst_b);
    /* a geometric tail: the tilted transform's relative bound is about 8 eps log2(L) sum b^2 /
     * (b*b)_k with b flat (sum b^2 ~ n/3, (b*b)_k ~ k/4), at most ~1e-10 here; the plain
     * transform's absolute floor (~1e-13) is above the outputs from k ~ 600 on */
    if (decay > 0 && n >= 64)
        CHECKF(worst_rel <= 1e-9, "fft n=%zu m=%zu decay %g: relative error %.3g", n, m, decay,
               worst_rel);
    CHECK(!neg);
    /* the floor is a bound, not a gross overestimate: the error uses a visible share of it */
    if (n >= 64) CHECKF(worst >= 1e-4 * fl, "floor %.3g vs error %.3g", fl, worst);
    conv_free(cd);
    conv_free(cf);
    free(a);
    free(ref);
    free(d);
    free(f);
}

/* A kinetic-like input (the hex start past t ~ 0.6): a head of a few O(1) entries falling
 * steeply, then an exponential tail with a power-law prefactor whose decay rate drifts (0.05 +-
 * 0.02, so one tilt flattens it only to within e^{+-3}); n = 1022 and 2046 inputs (n_max 1024 and
 * 2048). Every output lies within its per-entry bound, and the bound is within 1e-6 of the output
 * down to 1e-280 (about 8 eps log2(L) sum b^2 / (b*b)_k, the tail's dips below the tilt costing
 * up to e^6: measured 4e-7 at most), where the plain transform's floor (~1e-14) exceeds the
 * outputs by up to 35 orders of magnitude. */
static void check_kinetic_like(size_t n)
{
    size_t m = n + 1;
    double *a = malloc(n * sizeof *a), *ref = malloc(m * sizeof *ref), *f = malloc(m * sizeof *f);
    for (size_t i = 0; i < n; i++) {
        double x = (double)i, head = exp(-x * 0.5) * (i == 3 ? 4 : 1);
        a[i] = head + 1e-3 * pow(x + 1, -1.5) * exp(-0.05 * x + 3 * sin(x / 150));
    }
    naive(a, n, m, ref);
    conv *cf = conv_alloc(n, m, CONV_FFT);
    CHECK(cf && conv_self(cf, a, f) == 0);
    double worst_b = 0, worst_rb = 0;
    for (size_t k = 0; k < m; k++) {
        double e = fabs(f[k] - ref[k]), bk = conv_floor_at(cf, k);
        worst_b = fmax(worst_b, e / (bk + 16 * DBL_EPSILON * ref[k] + DBL_MIN));
        if (ref[k] > 1e-280) worst_rb = fmax(worst_rb, bk / ref[k]);
    }
    CHECKF(worst_b <= 1, "kinetic-like n=%zu: error %.3g of its per-entry bound", n, worst_b);
    CHECKF(worst_rb <= 1e-6, "kinetic-like n=%zu: relative bound %.3g", n, worst_rb);
    conv_free(cf);
    free(a), free(ref), free(f);
}

static void naive_cross(const double *a, const double *b, size_t n, size_t m, double *out)
{
    for (size_t k = 0; k < m; k++) {
        long double s = 0;
        for (size_t i = 0; i < n; i++)
            if (k >= i && k - i < n) s += (long double)a[i] * b[k - i];
        out[k] = (double)s;
    }
}

/* The cross convolutions (the in-place transforms share three buffers): conv_cross and
 * conv_cross_last of signed inputs against the long-double sum, within the transform's error
 * eps log2(L) |a| |b| (times 8, as the self-convolution's floor); conv_cross_last refused before
 * any conv_self; and conv_cross leaving what conv_cross_last reuses: the same bits with or
 * without a conv_cross of other inputs in between. */
static void check_cross(size_t n, size_t m)
{
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *p = malloc(n * sizeof *p);
    double *ref = malloc(m * sizeof *ref), *f = malloc(m * sizeof *f), *g = malloc(m * sizeof *g);
    double *self = malloc(m * sizeof *self);
    fill(a, n, 3 * n + 1, 0.01);
    fill(b, n, 5 * n + 2, 0);
    fill(p, n, 7 * n + 3, 0);
    for (size_t i = 0; i < n; i++)
        b[i] -= 0.5; /* signed: nothing may be clipped */
    double na = 0, nb = 0;
    for (size_t i = 0; i < n; i++)
        na += a[i] * a[i], nb += b[i] * b[i];
    conv *c = conv_alloc(n, m, CONV_FFT);
    CHECK(c);
    CHECK(conv_cross_last(c, a, b, f) == -1);
    size_t L = 2;
    while (L < 2 * (n < m ? n : m) - 1 || L < m)
        L *= 2;
    const double bound = 8 * DBL_EPSILON * log2((double)L) * sqrt(na * nb);
    naive_cross(a, b, n, m, ref);
    CHECK(conv_cross(c, a, b, f) == 0);
    double worst = 0;
    for (size_t k = 0; k < m; k++)
        worst = fmax(worst, fabs(f[k] - ref[k]));
    CHECKF(worst <= bound, "cross n=%zu: error %.3g above %.3g", n, worst, bound);
    CHECK(conv_self(c, a, self) == 0);
    CHECK(conv_cross_last(c, a, b, f) == 0);
    worst = 0;
    for (size_t k = 0; k < m; k++)
        worst = fmax(worst, fabs(f[k] - ref[k]));
    CHECKF(worst <= bound, "cross_last n=%zu: error %.3g above %.3g", n, worst, bound);
    CHECK(conv_cross(c, p, b, g) == 0);
    CHECK(conv_cross_last(c, a, b, g) == 0);
    CHECK(memcmp(f, g, m * sizeof *f) == 0);
    conv_free(c);
    /* the direct sum's halves (no conv_self needed): within n eps of the absolute sum */
    c = conv_alloc(n, m, CONV_DIRECT);
    CHECK(c);
    memcpy(conv_cross_last_operand(c), b, n * sizeof *b);
    double scale = 0;
    const double *raw = conv_cross_last_run(c, a, &scale);
    CHECK(raw && scale == 1);
    worst = 0;
    for (size_t k = 0; raw && k < m; k++) {
        double abs_sum = 0;
        for (size_t i = 0; i < n; i++)
            if (k >= i && k - i < n) abs_sum += fabs(a[i] * b[k - i]);
        worst = fmax(worst, fabs(raw[k] - ref[k]) / ((double)n * DBL_EPSILON * abs_sum + DBL_MIN));
    }
    CHECKF(worst <= 1, "direct cross_last n=%zu: error %.3g of its rounding bound", n, worst);
    conv_free(c);
    free(a), free(b), free(p), free(ref), free(f), free(g), free(self);
}

int main(void)
{
    gsl_set_error_handler_off();
    size_t sizes[][2] = {{1, 1},    {2, 3},    {3, 2},     {5, 9},      {17, 16},
                         {64, 127}, {100, 99}, {257, 256}, {1000, 999}, {4096, 4095}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        check_sizes(sizes[i][0], sizes[i][1], 0);
        check_sizes(sizes[i][0], sizes[i][1], 0.05); /* decaying: many outputs tiny */
    }
    check_kinetic_like(1022);
    check_kinetic_like(2046);
    check_cross(5, 9);
    check_cross(1000, 10); /* fewer outputs than inputs: an operand longer than the transform */
    check_cross(257, 256);
    check_cross(1000, 999);
    check_cross(4096, 4095);
    /* exact small case: (1 + x)^2 */
    double a[2] = {1, 1}, out[3];
    conv *c = conv_alloc(2, 3, CONV_AUTO);
    CHECK(c && conv_used(c) == CONV_DIRECT);
    CHECK(conv_self(c, a, out) == 0);
    CHECK(out[0] == 1 && out[1] == 2 && out[2] == 1);
    conv_free(c);
    c = conv_alloc(CONV_CROSSOVER, CONV_CROSSOVER, CONV_AUTO);
    CHECK(c && conv_used(c) == CONV_FFT);
    conv_free(c);
    /* invalid plans */
    CHECK(conv_alloc(0, 1, CONV_AUTO) == NULL);
    CHECK(conv_alloc(4, 8, CONV_AUTO) == NULL);
    CHECK(conv_alloc(4, 0, CONV_DIRECT) == NULL);
    conv_free(NULL);
    return TEST_DONE();
}

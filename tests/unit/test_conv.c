/* test_conv.c -- the self-convolution: direct sum against a naive double loop, FFT against the
 * direct sum within its stated floor, no negative FFT outputs, and plan validation. */
#include <float.h>
#include <stdbool.h>
#include <stdint.h>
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
    for (size_t k = 0; k < m; k++) {
        /* direct: each output is a sum of <= n products: rounding <= n eps |ref| */
        double e = fabs(d[k] - ref[k]);
        worst_d = fmax(worst_d, e / (ref[k] * (double)n * DBL_EPSILON + DBL_MIN));
        worst = fmax(worst, fabs(f[k] - ref[k]));
        if (f[k] < 0) neg = true;
    }
    CHECKF(worst_d <= 1, "direct n=%zu m=%zu: error %.3g of its rounding bound", n, m, worst_d);
    CHECKF(worst <= fl, "fft n=%zu m=%zu: error %.3g above floor %.3g", n, m, worst, fl);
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

int main(void)
{
    gsl_set_error_handler_off();
    size_t sizes[][2] = {{1, 1},    {2, 3},    {3, 2},     {5, 9},      {17, 16},
                         {64, 127}, {100, 99}, {257, 256}, {1000, 999}, {4096, 4095}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        check_sizes(sizes[i][0], sizes[i][1], 0);
        check_sizes(sizes[i][0], sizes[i][1], 0.05); /* decaying: many outputs tiny */
    }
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

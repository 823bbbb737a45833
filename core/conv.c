/* conv.c -- self-convolution by the direct sum or a zero-padded radix-2 real FFT (GSL). */
#include "conv.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>

struct conv {
    size_t n, m;
    conv_method method;
    size_t ne;    /* inputs used: a_i with i >= m cannot reach an output below m */
    size_t L;     /* FFT length: a power of two >= 2 ne - 1 and >= m, so no output is aliased */
    double *buf;  /* FFT work: L entries */
    double *buf2; /* the second operand of conv_cross: L entries, allocated by its first call */
    double floor;
};

conv *conv_alloc(size_t n, size_t m, conv_method method)
{
    if (n < 1 || m < 1 || m > 2 * n - 1) return NULL;
    conv *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->n = n;
    c->m = m;
    c->ne = n < m ? n : m;
    if (method == CONV_AUTO) method = n < CONV_CROSSOVER ? CONV_DIRECT : CONV_FFT;
    c->method = method;
    if (method == CONV_FFT) {
        c->L = 2;
        while (c->L < 2 * c->ne - 1 || c->L < m)
            c->L *= 2;
        c->buf = malloc(c->L * sizeof *c->buf);
        if (!c->buf) {
            free(c);
            return NULL;
        }
    }
    return c;
}

void conv_free(conv *c)
{
    if (!c) return;
    free(c->buf);
    free(c->buf2);
    free(c);
}

double conv_floor(const conv *c)
{
    return c->floor;
}
conv_method conv_used(const conv *c)
{
    return c->method;
}

static void direct(const conv *c, const double *a, double *out)
{
    for (size_t k = 0; k < c->m; k++) {
        /* pairs (i, k - i) with both indices < n; symmetric, so sum i < k - i twice */
        size_t lo = k >= c->ne ? k - (c->ne - 1) : 0;
        double s = 0;
        size_t i = lo;
        for (; 2 * i < k; i++)
            s += a[i] * a[k - i];
        s *= 2;
        if (2 * i == k) s += a[i] * a[i];
        out[k] = s;
    }
}

static int fft(conv *c, const double *a, double *out)
{
    double *b = c->buf, ss = 0;
    for (size_t i = 0; i < c->ne; i++) {
        b[i] = a[i];
        ss += a[i] * a[i];
    }
    for (size_t i = c->ne; i < c->L; i++)
        b[i] = 0;
    if (gsl_fft_real_radix2_transform(b, 1, c->L) != GSL_SUCCESS) return -1;
    /* square in halfcomplex layout: b[0] and b[L/2] real, (b[k], b[L-k]) = re, im */
    size_t h = c->L / 2;
    b[0] *= b[0];
    b[h] *= b[h];
    for (size_t k = 1; k < h; k++) {
        double re = b[k], im = b[c->L - k];
        b[k] = re * re - im * im;
        b[c->L - k] = 2 * re * im;
    }
    if (gsl_fft_halfcomplex_radix2_inverse(b, 1, c->L) != GSL_SUCCESS) return -1;
    c->floor = 8 * DBL_EPSILON * log2((double)c->L) * ss;
    for (size_t k = 0; k < c->m; k++)
        out[k] = b[k] <= c->floor ? 0 : b[k];
    return 0;
}

/* b = a zero-padded to L, transformed (halfcomplex). */
static int forward(const conv *c, const double *a, double *b)
{
    for (size_t i = 0; i < c->ne; i++)
        b[i] = a[i];
    for (size_t i = c->ne; i < c->L; i++)
        b[i] = 0;
    return gsl_fft_real_radix2_transform(b, 1, c->L) == GSL_SUCCESS ? 0 : -1;
}

int conv_reserve_cross(conv *c)
{
    if (c->method == CONV_DIRECT || c->buf2) return 0;
    c->buf2 = malloc(c->L * sizeof *c->buf2);
    return c->buf2 ? 0 : -1;
}

int conv_cross(conv *c, const double *a, const double *b, double *out)
{
    if (c->method == CONV_DIRECT) {
        for (size_t k = 0; k < c->m; k++) {
            size_t lo = k >= c->ne ? k - (c->ne - 1) : 0;
            double s = 0;
            for (size_t i = lo; i <= k && i < c->ne; i++)
                s += a[i] * b[k - i];
            out[k] = s;
        }
        return 0;
    }
    if (conv_reserve_cross(c)) return -1;
    double *x = c->buf, *y = c->buf2;
    if (forward(c, a, x) || forward(c, b, y)) return -1;
    size_t h = c->L / 2;
    x[0] *= y[0];
    x[h] *= y[h];
    for (size_t k = 1; k < h; k++) {
        double ar = x[k], ai = x[c->L - k], br = y[k], bi = y[c->L - k];
        x[k] = ar * br - ai * bi;
        x[c->L - k] = ar * bi + ai * br;
    }
    if (gsl_fft_halfcomplex_radix2_inverse(x, 1, c->L) != GSL_SUCCESS) return -1;
    for (size_t k = 0; k < c->m; k++)
        out[k] = x[k];
    return 0;
}

int conv_self(conv *c, const double *a, double *out)
{
    if (c->method == CONV_DIRECT) {
        c->floor = 0;
        direct(c, a, out);
        return 0;
    }
    assert(c->method == CONV_FFT);
    return fft(c, a, out);
}

/* conv.c -- self- and cross-convolution by the direct sum or a zero-padded real FFT (FFTW).
 *
 * FFTW replaced GSL's radix-2 FFT here: a self-convolution of n = 4096 inputs takes 39 us
 * against GSL's 287 us, 10x less at 16384 and 65536 (bench_kinetic conv). Plans are made with
 * FFTW_ESTIMATE, which picks the algorithm from the size alone (never by timing), so a plan
 * computes the same bits every time and in every instance: the kinetic model's chunk
 * invariance rests on that. FFTW's planner is not thread-safe (its execute is), so plan
 * creation and destruction hold plan_lock. */
#include "conv.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <fftw3.h>

static pthread_mutex_t plan_lock = PTHREAD_MUTEX_INITIALIZER;

struct conv {
    size_t n, m;
    conv_method method;
    size_t ne;        /* inputs used: a_i with i >= m cannot reach an output below m */
    size_t L;         /* FFT length: a power of two >= 2 ne - 1 and >= m, so no output is aliased */
    size_t h;         /* complex spectrum entries: L/2 + 1 */
    double *buf;      /* real signal: L entries */
    fftw_complex *za; /* spectrum of the last conv_self input (kept for conv_cross_last) */
    fftw_complex *zb; /* spectrum of a cross operand */
    fftw_complex *zp; /* the product spectrum (the inverse transform destroys it) */
    fftw_plan fa, fb; /* buf -> za, buf -> zb */
    fftw_plan inv;    /* zp -> buf (unnormalised: L times the convolution) */
    bool have_a;      /* za holds the spectrum of the last conv_self input */
    double floor;
};

/* The FFT buffers and plans (all or nothing). */
static int fft_alloc(conv *c)
{
    c->h = c->L / 2 + 1;
    c->buf = fftw_malloc(c->L * sizeof *c->buf);
    c->za = fftw_malloc(c->h * sizeof *c->za);
    c->zb = fftw_malloc(c->h * sizeof *c->zb);
    c->zp = fftw_malloc(c->h * sizeof *c->zp);
    if (!c->buf || !c->za || !c->zb || !c->zp) return -1;
    int L = (int)c->L;
    pthread_mutex_lock(&plan_lock);
    c->fa = fftw_plan_dft_r2c_1d(L, c->buf, c->za, FFTW_ESTIMATE);
    c->fb = fftw_plan_dft_r2c_1d(L, c->buf, c->zb, FFTW_ESTIMATE);
    c->inv = fftw_plan_dft_c2r_1d(L, c->zp, c->buf, FFTW_ESTIMATE);
    pthread_mutex_unlock(&plan_lock);
    return c->fa && c->fb && c->inv ? 0 : -1;
}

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
        if (c->L > (size_t)INT32_MAX || fft_alloc(c)) {
            conv_free(c);
            return NULL;
        }
    }
    return c;
}

void conv_free(conv *c)
{
    if (!c) return;
    pthread_mutex_lock(&plan_lock);
    if (c->fa) fftw_destroy_plan(c->fa);
    if (c->fb) fftw_destroy_plan(c->fb);
    if (c->inv) fftw_destroy_plan(c->inv);
    pthread_mutex_unlock(&plan_lock);
    fftw_free(c->buf);
    fftw_free(c->za);
    fftw_free(c->zb);
    fftw_free(c->zp);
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

/* ---- direct sums ---- */

static void direct_self(const conv *c, const double *a, double *out)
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

static void direct_cross(const conv *c, const double *a, const double *b, double *out)
{
    for (size_t k = 0; k < c->m; k++) {
        size_t lo = k >= c->ne ? k - (c->ne - 1) : 0;
        double s = 0;
        for (size_t i = lo; i <= k && i < c->ne; i++)
            s += a[i] * b[k - i];
        out[k] = s;
    }
}

/* ---- FFT ---- */

/* buf = a zero-padded to L; returns sum a_i^2 over the inputs used. */
static double load(conv *c, const double *a)
{
    double ss = 0;
    for (size_t i = 0; i < c->ne; i++) {
        c->buf[i] = a[i];
        ss += a[i] * a[i];
    }
    memset(c->buf + c->ne, 0, (c->L - c->ne) * sizeof *c->buf);
    return ss;
}

/* zp = x y (complex, entrywise). */
static void product(conv *c, fftw_complex *x, fftw_complex *y)
{
    for (size_t k = 0; k < c->h; k++) {
        double ar = x[k][0], ai = x[k][1], br = y[k][0], bi = y[k][1];
        c->zp[k][0] = ar * br - ai * bi;
        c->zp[k][1] = ar * bi + ai * br;
    }
}

int conv_self(conv *c, const double *a, double *out)
{
    if (c->method == CONV_DIRECT) {
        c->floor = 0;
        direct_self(c, a, out);
        return 0;
    }
    assert(c->method == CONV_FFT);
    double ss = load(c, a);
    fftw_execute(c->fa);
    c->have_a = true;
    product(c, c->za, c->za);
    fftw_execute(c->inv);
    const double scale = 1 / (double)c->L;
    c->floor = 8 * DBL_EPSILON * log2((double)c->L) * ss;
    for (size_t k = 0; k < c->m; k++) {
        double v = c->buf[k] * scale;
        out[k] = v <= c->floor ? 0 : v;
    }
    return 0;
}

/* out = the inverse of zp, normalised, unclipped. */
static void unload(conv *c, double *out)
{
    fftw_execute(c->inv);
    const double scale = 1 / (double)c->L;
    for (size_t k = 0; k < c->m; k++)
        out[k] = c->buf[k] * scale;
}

int conv_cross(conv *c, const double *a, const double *b, double *out)
{
    if (c->method == CONV_DIRECT) {
        direct_cross(c, a, b, out);
        return 0;
    }
    /* za is the cached spectrum: keep it, use zp for a and zb for b */
    load(c, a);
    fftw_execute(c->fb);
    memcpy(c->zp, c->zb, c->h * sizeof *c->zp);
    load(c, b);
    fftw_execute(c->fb);
    for (size_t k = 0; k < c->h; k++) {
        double ar = c->zp[k][0], ai = c->zp[k][1], br = c->zb[k][0], bi = c->zb[k][1];
        c->zp[k][0] = ar * br - ai * bi;
        c->zp[k][1] = ar * bi + ai * br;
    }
    unload(c, out);
    return 0;
}

int conv_cross_last(conv *c, const double *a, const double *b, double *out)
{
    if (c->method == CONV_DIRECT) {
        direct_cross(c, a, b, out);
        return 0;
    }
    if (!c->have_a) return -1;
    load(c, b);
    fftw_execute(c->fb);
    product(c, c->zb, c->za);
    unload(c, out);
    return 0;
}

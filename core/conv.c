/* conv.c -- self- and cross-convolution by the direct sum or a zero-padded real FFT (FFTW);
 * the FFT self-convolution adds an exponentially tilted transform for decaying tails.
 *
 * FFTW replaced GSL's radix-2 FFT here: a self-convolution of n = 4096 inputs takes 39 us
 * against GSL's 287 us, 10x less at 16384 and 65536 (bench_kinetic conv). Plans are made with
 * FFTW_ESTIMATE, which picks the algorithm from the size alone (never by timing), so a plan
 * computes the same bits every time and in every instance: the kinetic model's chunk
 * invariance rests on that. The transforms are in place (a spectrum overwrites its signal in one
 * padded buffer of L + 2 doubles): from L = 2^17 on FFTW_ESTIMATE plans an in-place real
 * transform faster than its out-of-place one (2^17: forward 236 against 342 us, inverse 252
 * against 314; below, within 10% either way: bench_kinetic fftw), and three buffers of L + 2
 * doubles replace one of L and three spectra. One plan per direction serves every buffer (FFTW's
 * new-array execute). FFTW's planner is not thread-safe (its execute is), so plan creation and
 * destruction hold plan_lock. */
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
    size_t ne; /* inputs used: a_i with i >= m cannot reach an output below m */
    size_t L;  /* FFT length: a power of two >= 2 ne - 1 and >= m, so no output is aliased */
    size_t h;  /* complex spectrum entries: L/2 + 1 */
    /* transform buffers of 2 h doubles, each a real signal (L entries) or its spectrum: */
    double *ra;    /* the last conv_self input, then its spectrum (kept for conv_cross_last) */
    double *rb;    /* a cross operand or the tilted input, then its product spectrum (at least n
                    * doubles: conv_cross_last_operand) */
    double *rp;    /* the product spectrum of conv_self (conv_cross: the first operand) */
    fftw_plan fwd; /* in place, signal -> spectrum */
    fftw_plan inv; /* in place, spectrum -> signal (unnormalised: L times the convolution) */
    bool have_a;   /* ra holds the spectrum of the last conv_self input */
    double floor;  /* absolute error bound of the plain transform (every output) */
    /* the tilted transform of the last conv_self (see tilt_choose): outputs k >= k0 come from
     * b_i = a_i e^{rho (i - i0)}, with the bound e^{-rho (k - 2 i0)} tfloor */
    double rho, tfloor;
    size_t i0, k0;
    double lo_p[64], lo_n[64]; /* e^{rho j}, e^{-rho j}, j < 64 */
    double *hi_p, *hi_n;       /* e^{64 rho j}, e^{-64 rho j}, j < nhi */
    size_t nhi;
    double *rcp;       /* rcp[k] = 1/k, k = 1..ne-1 */
    bool no_tilt;      /* conv_set_tilt(c, false): the plain transform alone */
    double *db, *dout; /* the direct sum: conv_cross_last's operand (n) and outputs (m) */
};

/* A transform buffer seen as the spectrum it holds after the forward transform. */
static fftw_complex *spectrum(double *r)
{
    return (fftw_complex *)r;
}

/* The FFT buffers and plans (all or nothing). */
static int fft_alloc(conv *c)
{
    c->h = c->L / 2 + 1;
    c->ra = fftw_malloc(2 * c->h * sizeof *c->ra);
    c->rb = fftw_malloc((2 * c->h > c->n ? 2 * c->h : c->n) * sizeof *c->rb);
    c->rp = fftw_malloc(2 * c->h * sizeof *c->rp);
    c->nhi = 2 * c->L / 64 + 2; /* exponents up to 2 L > every |i - i0| and |k - 2 i0| */
    c->hi_p = malloc(c->nhi * sizeof *c->hi_p);
    c->hi_n = malloc(c->nhi * sizeof *c->hi_n);
    c->rcp = malloc(c->ne * sizeof *c->rcp);
    if (!c->ra || !c->rb || !c->rp || !c->hi_p || !c->hi_n || !c->rcp) return -1;
    for (size_t k = 1; k < c->ne; k++)
        c->rcp[k] = 1 / (double)k;
    int L = (int)c->L;
    pthread_mutex_lock(&plan_lock);
    c->fwd = fftw_plan_dft_r2c_1d(L, c->ra, spectrum(c->ra), FFTW_ESTIMATE);
    c->inv = fftw_plan_dft_c2r_1d(L, spectrum(c->ra), c->ra, FFTW_ESTIMATE);
    pthread_mutex_unlock(&plan_lock);
    return c->fwd && c->inv ? 0 : -1;
}

conv *conv_alloc(size_t n, size_t m, conv_method method)
{
    if (n < 1 || m < 1 || m > 2 * n - 1) return NULL;
    conv *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->n = n;
    c->m = m;
    c->ne = n < m ? n : m;
    c->k0 = m; /* no tilted outputs before the first conv_self */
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
    } else {
        c->db = calloc(n, sizeof *c->db);
        c->dout = calloc(m, sizeof *c->dout);
        if (!c->db || !c->dout) {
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
    if (c->fwd) fftw_destroy_plan(c->fwd);
    if (c->inv) fftw_destroy_plan(c->inv);
    pthread_mutex_unlock(&plan_lock);
    fftw_free(c->ra);
    fftw_free(c->rb);
    fftw_free(c->rp);
    free(c->hi_p);
    free(c->hi_n);
    free(c->rcp);
    free(c->db);
    free(c->dout);
    free(c);
}

double conv_floor(const conv *c)
{
    return c->floor;
}

/* e^{rho k} for |k| < 64 nhi from the tables of the last tilt (rho = 0: 1). */
static double tilt_pow(const conv *c, long k)
{
    size_t j = (size_t)(k < 0 ? -k : k);
    return k < 0 ? c->hi_n[j >> 6] * c->lo_n[j & 63] : c->hi_p[j >> 6] * c->lo_p[j & 63];
}

double conv_floor_at(const conv *c, size_t k)
{
    if (c->method == CONV_DIRECT || k < c->k0) return c->floor;
    return tilt_pow(c, 2 * (long)c->i0 - (long)k) * c->tfloor;
}
void conv_set_tilt(conv *c, bool on)
{
    c->no_tilt = !on;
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

/* The signal r[0..ne) zero-padded to L, then its spectrum, in place. */
static void forward(conv *c, double *r)
{
    memset(r + c->ne, 0, (c->L - c->ne) * sizeof *r);
    fftw_execute_dft_r2c(c->fwd, r, spectrum(r));
}

/* r = a zero-padded to L, then its spectrum; returns sum a_i^2 over the inputs used. */
static double transform(conv *c, double *r, const double *a)
{
    double ss = 0;
    for (size_t i = 0; i < c->ne; i++) {
        r[i] = a[i];
        ss += a[i] * a[i];
    }
    forward(c, r);
    return ss;
}

/* The spectrum in r, transformed back in place: r[k] is then L times output k. */
static void inverse(conv *c, double *r)
{
    fftw_execute_dft_c2r(c->inv, spectrum(r), r);
}

/* The spectrum dst = x y (complex, entrywise; dst may be x or y). */
static void product(const conv *c, double *dst, const double *x, const double *y)
{
    fftw_complex *z = spectrum(dst);
    const fftw_complex *a = (const fftw_complex *)x, *b = (const fftw_complex *)y;
    for (size_t k = 0; k < c->h; k++) {
        double ar = a[k][0], ai = a[k][1], br = b[k][0], bi = b[k][1];
        z[k][0] = ar * br - ai * bi;
        z[k][1] = ar * bi + ai * br;
    }
}

/* ---- exponential tilting ----
 *
 * The transform's error is absolute: about eps log2(L) sum a_i^2 in every output, so outputs far
 * below the largest ones (a decaying tail) carry no correct digit. Since
 * sum_{i+j=k} a_i a_j = e^{-rho (k - 2 i0)} sum_{i+j=k} b_i b_j for b_i = a_i e^{rho (i - i0)},
 * the same transform applied to b has the error e^{-rho (k - 2 i0)} eps log2(L) sum b_i^2 at
 * output k: relative to the output, not to the head, when b does not decay. rho is the largest
 * rate with |b_i| <= 2 max|a| for all i (i0 the index of max|a|): the steepest a tail may be
 * flattened without any b growing past the head, so nothing overflows and sum b^2 stays
 * bounded by 4 ne max|a|^2. It is found from the exponent bits (a bound on log2, not a
 * logarithm per entry), capped at TILT_MAX / (2 ne) so that every factor e^{+-rho k} used is
 * within e^{+-TILT_MAX}. */
#define TILT_MAX 600.0
#define LOG2_SLACK 0.0861 /* max over [1, 2) of log2(x) - (x - 1) is 0.08607 */
#define LN2 0.69314718055994530942

/* A lower bound of log2 x (x > 0, finite), within LOG2_SLACK below it for normal x. */
static double log2_lo(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    int e = (int)(b >> 52 & 0x7ff);
    if (e == 0) return -1074; /* subnormal */
    return (double)(e - 1023) + (double)(b & 0xfffffffffffffULL) * 0x1p-52;
}

/* An upper bound of log2 x (x > 0, finite). */
static double log2_hi(double x)
{
    return x < DBL_MIN ? -1022 : log2_lo(x) + LOG2_SLACK;
}

/* rho and i0 for input a (0: no tilt) and the power tables for it. */
static void tilt_choose(conv *c, const double *a)
{
    size_t i0 = 0;
    double amax = 0;
    bool finite = true;
    for (size_t i = 0; i < c->ne; i++) {
        double v = fabs(a[i]);
        if (!(v <= DBL_MAX)) finite = false;
        if (v > amax) {
            amax = v;
            i0 = i;
        }
    }
    double rate = INFINITY; /* min over i > i0 of log2(2 max|a| / |a_i|) / (i - i0), bounded */
    if (finite && amax > 0x1p-900) {
        double la = log2_lo(amax) + 1;
        for (size_t i = i0 + 1; i < c->ne; i++) {
            double v = fabs(a[i]);
            if (v == 0) continue;
            double r = (la - log2_hi(v)) * c->rcp[i - i0];
            if (r < rate) rate = r;
        }
    }
    double rho = rate < INFINITY ? rate * LN2 : 0;
    if (rho > TILT_MAX / (2 * (double)c->ne)) rho = TILT_MAX / (2 * (double)c->ne);
    c->rho = rho;
    c->i0 = i0;
    for (int j = 0; j < 64; j++) {
        c->lo_p[j] = exp(rho * j);
        c->lo_n[j] = exp(-rho * j);
    }
    /* tilt_pow is taken at i - i0 (i < ne) and at 2 i0 - k (k < m): only those tables */
    size_t up = c->ne - 1 - i0 > 2 * i0 ? c->ne - 1 - i0 : 2 * i0;
    size_t down = c->m - 1 > 3 * i0 ? c->m - 1 - 2 * i0 : i0;
    for (size_t j = 0; j <= up >> 6; j++)
        c->hi_p[j] = exp(rho * 64 * (double)j);
    for (size_t j = 0; j <= down >> 6; j++)
        c->hi_n[j] = exp(-rho * 64 * (double)j);
}

int conv_self(conv *c, const double *a, double *out)
{
    if (c->method == CONV_DIRECT) {
        c->floor = 0;
        direct_self(c, a, out);
        return 0;
    }
    assert(c->method == CONV_FFT);
    double ss = transform(c, c->ra, a);
    c->have_a = true;
    product(c, c->rp, c->ra, c->ra);
    inverse(c, c->rp);
    const double scale = 1 / (double)c->L, lg = 8 * DBL_EPSILON * log2((double)c->L);
    c->floor = lg * ss;
    for (size_t k = 0; k < c->m; k++) {
        double v = c->rp[k] * scale;
        out[k] = v <= c->floor ? 0 : v;
    }
    /* the tilted transform, for the outputs where its bound is the smaller one */
    c->k0 = c->m;
    if (c->no_tilt) return 0;
    tilt_choose(c, a);
    if (c->rho == 0) return 0;
    double sb = 0, *rb = c->rb;
    for (size_t i = 0; i < c->ne; i++) {
        rb[i] = a[i] * tilt_pow(c, (long)i - (long)c->i0);
        sb += rb[i] * rb[i];
    }
    c->tfloor = lg * sb;
    const long i2 = 2 * (long)c->i0;
    size_t k0 = 0;
    while (k0 < c->m && !(tilt_pow(c, i2 - (long)k0) * c->tfloor < c->floor))
        k0++;
    c->k0 = k0;
    if (k0 == c->m) return 0;
    forward(c, rb);
    product(c, rb, rb, rb);
    inverse(c, rb);
    for (size_t k = k0; k < c->m; k++) {
        double v = rb[k] * scale;
        out[k] = v <= c->tfloor ? 0 : v * tilt_pow(c, i2 - (long)k);
    }
    return 0;
}

/* out = the product spectrum in r transformed back, normalised, unclipped. */
static void unload(conv *c, double *r, double *out)
{
    inverse(c, r);
    const double scale = 1 / (double)c->L;
    for (size_t k = 0; k < c->m; k++)
        out[k] = r[k] * scale;
}

int conv_cross(conv *c, const double *a, const double *b, double *out)
{
    if (c->method == CONV_DIRECT) {
        direct_cross(c, a, b, out);
        return 0;
    }
    /* ra holds the cached spectrum: keep it, use rp for a and rb for b */
    transform(c, c->rp, a);
    transform(c, c->rb, b);
    product(c, c->rb, c->rp, c->rb);
    unload(c, c->rb, out);
    return 0;
}

double *conv_cross_last_operand(conv *c)
{
    return c->method == CONV_DIRECT ? c->db : c->rb;
}

const double *conv_cross_last_run(conv *c, const double *a, double *scale)
{
    if (c->method == CONV_DIRECT) {
        direct_cross(c, a, c->db, c->dout);
        *scale = 1;
        return c->dout;
    }
    if (!c->have_a) return NULL;
    /* the caller's promise: ra holds the spectrum of a */
    double *rb = c->rb;
    forward(c, rb);
    product(c, rb, rb, c->ra);
    inverse(c, rb);
    *scale = 1 / (double)c->L;
    return rb;
}

int conv_cross_last(conv *c, const double *a, const double *b, double *out)
{
    memcpy(conv_cross_last_operand(c), b, c->n * sizeof *b);
    double scale;
    const double *raw = conv_cross_last_run(c, a, &scale);
    if (!raw) return -1;
    for (size_t k = 0; k < c->m; k++)
        out[k] = raw[k] * scale;
    return 0;
}

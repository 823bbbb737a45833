/* conv.h -- self-convolution c_k = sum_{i+j=k} a_i a_j of a real sequence, and the cross
 * convolution of two, direct or by FFT (FFTW; deterministic plans, see conv.c). */
#ifndef FOAM_CONV_H
#define FOAM_CONV_H

#include <stdbool.h>
#include <stddef.h>

typedef enum { CONV_AUTO, CONV_DIRECT, CONV_FFT } conv_method;

/* AUTO uses the direct sum for inputs shorter than this and the FFT from here on (measured
 * by bench_kinetic's convolution table: the FFT's O(L log L) wins from about this length). */
#define CONV_CROSSOVER 128

typedef struct conv conv;

/* A plan for inputs of length n >= 1 and the outputs c_0..c_{m-1}, 1 <= m <= 2n - 1.
 * Returns NULL on allocation failure or invalid sizes. */
conv *conv_alloc(size_t n, size_t m, conv_method method);
void conv_free(conv *c); /* NULL is a no-op */

/* out[k] = sum_{i+j=k} a_i a_j for k < m (a has n entries, out m). The direct sum is exact up
 * to rounding for any input. The FFT path is for nonnegative inputs: output k has the error
 * bound conv_floor_at(c, k), and outputs below it (noise, or negative) are set to 0, so it
 * never reports a negative value. A plain transform has one absolute bound for every output;
 * where the input decays (a tail), the outputs there come from a second, exponentially tilted
 * transform whose bound falls with k as the tail does, so they keep relative accuracy (conv.c).
 * Four transforms, two when the input does not decay. Returns 0 (the FFT cannot fail once
 * planned). */
int conv_self(conv *c, const double *a, double *out);

/* Whether conv_self adds the tilted transform (the default) or uses the plain one alone, whose
 * outputs below its floor are 0 (what the kinetic model's explicit steppers need: conv.c).
 * This function can't fail. */
void conv_set_tilt(conv *c, bool on);

/* out[k] = sum_{i+j=k} a_i b_j for k < m (a, b of n entries each), any signs: nothing is
 * clipped (the FFT's error is about eps log2(L) |a| |b|). Three transforms. Returns 0. Does
 * not change conv_floor, nor what conv_cross_last reuses. */
int conv_cross(conv *c, const double *a, const double *b, double *out);
/* The same for a = the input of the last conv_self on c, unchanged since (the caller's
 * promise): the FFT reuses that input's spectrum, so this costs two transforms. Returns 0, or
 * -1 when no conv_self was made on c yet. */
int conv_cross_last(conv *c, const double *a, const double *b, double *out);
/* conv_cross_last in two halves, for a caller that fills b and reads the outputs in passes of
 * its own: conv_cross_last_operand is where to write b's n entries (the buffer is c's, valid until
 * the next call on c); conv_cross_last_run then returns the m outputs, each to be multiplied by
 * *scale (the transform's unnormalised sums; 1 for the direct sum), in c's buffer until the next
 * call on c, or NULL when the FFT has no conv_self to reuse yet. Neither can fail otherwise. */
double *conv_cross_last_operand(conv *c);
const double *conv_cross_last_run(conv *c, const double *a, double *scale);

/* Absolute error bound of the last conv_self's plain transform: 0 for the direct sum (rounding
 * only), else 8 eps log2(L) sum a_i^2 for the FFT of length L; the largest conv_floor_at. This
 * function can't fail. */
double conv_floor(const conv *c);
/* Absolute error bound of output k of the last conv_self, beyond rounding of the output itself
 * (a few eps relative): conv_floor, or below it where the tilted transform gave output k.
 * k < m. This function can't fail. */
double conv_floor_at(const conv *c, size_t k);
/* The method the plan uses (DIRECT or FFT, never AUTO). This function can't fail. */
conv_method conv_used(const conv *c);

#endif

/* rng.h -- a session's random stream: GSL taus2 (L'Ecuyer's maximally equidistributed
 * combined Tausworthe generator, period 2^88) seeded from the session seed alone, with exact
 * (unbiased) uniform integer draws and a serialisable 24-byte state. taus2 rather than
 * mt19937: 1.4x faster mean-field steps (the chain is draw-bound), cheap seeding, tiny state. */
#ifndef FOAM_RNG_H
#define FOAM_RNG_H

#include <gsl/gsl_rng.h>
#include <stddef.h>
#include <stdint.h>

/* Fields are private to rng.c; the struct is visible only so the hot draws inline. */
typedef struct rng {
    gsl_rng *g;
} rng;

__extension__ typedef unsigned __int128 rng_u128;

/* Seeds are 0..RNG_SEED_MAX; seed s is GSL seed s + 1 (GSL treats 0 as 1). GSL's taus2
 * seeding nudges tiny intermediate states, so a few dozen of the 2^32 - 1 seeds share a
 * stream with another seed; all others give distinct streams. */
#define RNG_SEED_MAX 4294967294ULL

/* New stream for seed (must be <= RNG_SEED_MAX). Returns NULL on allocation failure or a
 * seed out of range. Free with rng_free. */
rng *rng_alloc(uint64_t seed);
void rng_free(rng *r); /* NULL is a no-op */

/* 32 uniform random bits. This function can't fail. */
static inline uint32_t rng_u32(rng *r)
{
    return (uint32_t)r->g->type->get(r->g->state); /* taus2 spans exactly 2^32 */
}

/* Out-of-line parts of rng_below (Lemire's method): the rare rejection test on the first
 * product m, and ranges above 2^32. */
uint64_t rng_below_reject(rng *r, uint64_t n, uint64_t m);
uint64_t rng_below_wide(rng *r, uint64_t n);

/* Uniform on [0, n) exactly, n >= 1 (n = 0 returns 0). This function can't fail. */
static inline uint64_t rng_below(rng *r, uint64_t n)
{
    if (n - 1 >= UINT32_MAX) return n ? rng_below_wide(r, n) : 0;
    uint64_t m = (uint64_t)rng_u32(r) * n;
    if ((uint32_t)m >= (uint32_t)n) return m >> 32; /* low part >= n >= 2^32 mod n: accept */
    return rng_below_reject(r, n, m);
}

/* Uniform on [0, n) exactly for 128-bit n >= 1. This function can't fail. */
rng_u128 rng_below128(rng *r, rng_u128 n);
/* Uniform real in [0, 1) with 53 random bits. This function can't fail. */
double rng_uniform(rng *r);

/* Serialisation: the state is a byte string of rng_state_size() bytes. rng_save copies it
 * out; rng_load replaces the state of r with it (returns 0, or -1 if len is wrong or the
 * bytes are no state the generator can be in). */
size_t rng_state_size(const rng *r);
void rng_save(const rng *r, void *buf);
int rng_load(rng *r, const void *buf, size_t len);

#endif

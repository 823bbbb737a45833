/* rng.c -- exact uniform draws on top of a per-session GSL taus2 stream. */
#include "rng.h"

#include <gsl/gsl_rng.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

rng *rng_alloc(uint64_t seed)
{
    if (seed > RNG_SEED_MAX) return NULL;
    rng *r = malloc(sizeof *r);
    if (!r) return NULL;
    r->g = gsl_rng_alloc(gsl_rng_taus2);
    if (!r->g) {
        free(r);
        return NULL;
    }
    gsl_rng_set(r->g, (unsigned long)(seed + 1)); /* GSL maps seed 0 to 1: shift by one */
    return r;
}

void rng_free(rng *r)
{
    if (!r) return;
    gsl_rng_free(r->g);
    free(r);
}

static uint64_t u64(rng *r)
{
    return ((uint64_t)rng_u32(r) << 32) | rng_u32(r);
}

uint64_t rng_below_reject(rng *r, uint64_t n, uint64_t m)
{
    uint32_t t = (uint32_t)(-(uint32_t)n) % (uint32_t)n; /* 2^32 mod n */
    while ((uint32_t)m < t)
        m = (uint64_t)rng_u32(r) * n;
    return m >> 32;
}

uint64_t rng_below_wide(rng *r, uint64_t n)
{
    rng_u128 m = (rng_u128)u64(r) * n;
    uint64_t l = (uint64_t)m;
    if (l < n) {
        uint64_t t = (-n) % n;
        while (l < t) {
            m = (rng_u128)u64(r) * n;
            l = (uint64_t)m;
        }
    }
    return (uint64_t)(m >> 64);
}

rng_u128 rng_below128(rng *r, rng_u128 n)
{
    if (n <= 1) return 0;
    if (n <= UINT64_MAX) return rng_below(r, (uint64_t)n);
    int bits = 128;
    while (bits > 64 && !((n - 1) >> (bits - 1)))
        bits--;
    rng_u128 mask = bits == 128 ? ~(rng_u128)0 : (((rng_u128)1 << bits) - 1);
    for (;;) { /* masked rejection: accepts with probability > 1/2 */
        rng_u128 x = (((rng_u128)u64(r) << 64) | u64(r)) & mask;
        if (x < n) return x;
    }
}

double rng_uniform(rng *r)
{
    return (double)(u64(r) >> 11) * 0x1.0p-53;
}

size_t rng_state_size(const rng *r)
{
    return gsl_rng_size(r->g);
}

void rng_save(const rng *r, void *buf)
{
    memcpy(buf, gsl_rng_state(r->g), gsl_rng_size(r->g));
}

/* taus2's state is three 32-bit components (in unsigned longs, GSL's taus_state_t), each a
 * shift register on its top 31, 29, 28 bits: those are never all zero once seeded, and stay
 * so (gsl_rng_set makes s1 > 1, s2 > 7, s3 > 15). A state outside that is none the stream
 * can be in, and the all-zero one draws 0 forever (rng_below_reject would never return). */
static bool taus2_state_ok(const void *buf, size_t len)
{
    unsigned long v[3];
    if (len != sizeof v) return false;
    memcpy(v, buf, sizeof v);
    return v[0] > 1 && v[1] > 7 && v[2] > 15 && v[0] <= 0xffffffffUL && v[1] <= 0xffffffffUL &&
           v[2] <= 0xffffffffUL;
}

int rng_load(rng *r, const void *buf, size_t len)
{
    if (len != gsl_rng_size(r->g) || !taus2_state_ok(buf, len)) return -1;
    memcpy(gsl_rng_state(r->g), buf, len);
    return 0;
}

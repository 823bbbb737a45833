/* hilbert.c -- Hilbert-curve keys and an LSD radix sort of points along the curve. */
#include "hilbert.h"

#include <stdlib.h>
#include <string.h>

#include "bigmem.h"

uint32_t hil_index(uint32_t x, uint32_t y, int order)
{
    /* The curve as a 4-state machine (the state is the rotation/reflection accumulated by
     * the coarser levels), indexed by state and quadrant (x bit, y bit): branch-free, so
     * random points do not mispredict. Derived from the classic rotate-and-swap loop. */
    static const uint8_t digit[4][4] = {{0, 1, 3, 2}, {0, 3, 1, 2}, {2, 1, 3, 0}, {2, 3, 1, 0}};
    static const uint8_t nexts[4][4] = {{1, 0, 2, 0}, {0, 3, 1, 1}, {2, 2, 0, 3}, {3, 1, 3, 2}};
    uint32_t d = 0, st = 0;
    for (int l = order - 1; l >= 0; l--) {
        uint32_t q = ((x >> l) & 1) << 1 | ((y >> l) & 1);
        d = d << 2 | digit[st][q];
        st = nexts[st][q];
    }
    return d;
}

int hil_sort(const int32_t *x, const int32_t *y, uint32_t n, int64_t lo, int64_t hi, uint32_t *perm,
             uint32_t *keys)
{
    uint64_t *a = big_alloc((size_t)(n ? n : 1) * sizeof *a);
    uint64_t *b = big_alloc((size_t)(n ? n : 1) * sizeof *b);
    if (!a || !b) {
        free(a);
        free(b);
        return -1;
    }
    int order = 2; /* 4^order >= 16 n: a few cells per point keeps the order local */
    while (order < 16 && (uint64_t)1 << (2 * order) < 16 * (uint64_t)n)
        order++;
    int64_t side = (int64_t)1 << order;
    double scale = (double)side / (double)(hi - lo);
    for (uint32_t i = 0; i < n; i++) {
        int64_t gx = (int64_t)(((double)x[i] - (double)lo) * scale);
        int64_t gy = (int64_t)(((double)y[i] - (double)lo) * scale);
        gx = gx < 0 ? 0 : gx >= side ? side - 1 : gx;
        gy = gy < 0 ? 0 : gy >= side ? side - 1 : gy;
        a[i] = (uint64_t)hil_index((uint32_t)gx, (uint32_t)gy, order) << 32 | i;
    }
    /* stable 11-bit passes over the 2*order key bits */
    for (int sh = 32; sh < 32 + 2 * order; sh += 11) {
        size_t cnt[2048];
        memset(cnt, 0, sizeof cnt);
        for (uint32_t i = 0; i < n; i++)
            cnt[(a[i] >> sh) & 2047]++;
        size_t sum = 0;
        for (int k = 0; k < 2048; k++) {
            size_t c = cnt[k];
            cnt[k] = sum;
            sum += c;
        }
        for (uint32_t i = 0; i < n; i++)
            b[cnt[(a[i] >> sh) & 2047]++] = a[i];
        uint64_t *t = a;
        a = b;
        b = t;
    }
    for (uint32_t i = 0; i < n; i++) {
        perm[i] = (uint32_t)a[i];
        if (keys) keys[i] = (uint32_t)(a[i] >> 32);
    }
    free(a);
    free(b);
    return 0;
}

/* sumtree.c -- the weight tree (see sumtree.h), 8-ary so that a node's children share one
 * 64-byte line: level 0 holds the leaves, level j + 1 the sums of groups of 8 at level j,
 * up to a top level of one node (the total). A draw or an update touches one line per level,
 * log8(n) levels (8 at 4x10^6 edges, against 22 for a binary tree). Levels are padded with
 * zeros to a multiple of 8. */
#include "sumtree.h"

#include <stdlib.h>

#define FAN 8
#define LEVELS_MAX 12 /* 8^11 > 2^32 leaves */

struct sumtree {
    uint32_t n, depth;        /* leaves, levels above the leaves (the top holds the total) */
    uint32_t len[LEVELS_MAX]; /* entries per level, padded to a multiple of FAN (top: 1) */
    double *lv[LEVELS_MAX];   /* lv[0] leaves ... lv[depth][0] the total */
    double store[];
};

/* Level sizes for n leaves; returns the number of doubles. */
static size_t layout(uint32_t n, uint32_t *len, uint32_t *depth)
{
    size_t total = 0;
    uint32_t j = 0, m = n;
    for (;;) {
        uint32_t padded = m <= 1 && j > 0 ? 1 : (m + FAN - 1) / FAN * FAN;
        len[j] = padded;
        total += padded;
        if (padded == 1) break;
        m = padded / FAN;
        j++;
    }
    *depth = j;
    return total;
}

size_t sumtree_bytes(uint32_t n)
{
    uint32_t len[LEVELS_MAX], depth;
    return sizeof(sumtree) + layout(n ? n : 1, len, &depth) * sizeof(double);
}

sumtree *sumtree_new(uint32_t n)
{
    if (n == 0 || n > (1u << 31)) return NULL;
    uint32_t len[LEVELS_MAX], depth;
    size_t cnt = layout(n, len, &depth);
    sumtree *t = calloc(1, sizeof *t + cnt * sizeof(double));
    if (!t) return NULL;
    t->n = n;
    t->depth = depth;
    double *p = t->store;
    for (uint32_t j = 0; j <= depth; j++) {
        t->len[j] = len[j];
        t->lv[j] = p;
        p += len[j];
    }
    return t;
}

void sumtree_free(sumtree *t)
{
    free(t);
}

static double group_sum(const double *g)
{
    /* a fixed order of additions: the sums are a function of the leaves alone */
    return ((g[0] + g[1]) + (g[2] + g[3])) + ((g[4] + g[5]) + (g[6] + g[7]));
}

void sumtree_set(sumtree *t, uint32_t i, double w)
{
    t->lv[0][i] = w;
    for (uint32_t j = 1; j <= t->depth; j++) {
        i /= FAN;
        t->lv[j][i] = group_sum(t->lv[j - 1] + (size_t)i * FAN);
    }
}

void sumtree_put(sumtree *t, uint32_t i, double w)
{
    t->lv[0][i] = w;
}

void sumtree_rebuild(sumtree *t)
{
    for (uint32_t j = 1; j <= t->depth; j++)
        for (uint32_t i = 0; i < t->len[j]; i++)
            t->lv[j][i] =
                (size_t)i * FAN < t->len[j - 1] ? group_sum(t->lv[j - 1] + (size_t)i * FAN) : 0;
}

double sumtree_get(const sumtree *t, uint32_t i)
{
    return t->lv[0][i];
}

double sumtree_total(const sumtree *t)
{
    return t->lv[t->depth][0];
}

uint32_t sumtree_draw(const sumtree *t, double u)
{
    double x = u * sumtree_total(t);
    uint32_t i = 0;
    for (uint32_t j = t->depth; j-- > 0;) {
        const double *g = t->lv[j] + (size_t)i * FAN;
        uint32_t c = 0;
        while (c < FAN - 1 && x >= g[c]) { /* then x < g[c] at the child taken, so g[c] > 0 */
            x -= g[c];
            c++;
        }
        while (g[c] <= 0) /* rounding ran past the last positive child: take it */
            c--;
        i = i * FAN + c;
    }
    return i;
}

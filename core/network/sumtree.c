/* sumtree.c -- the weight tree (see sumtree.h), 8-ary so that a node's children share one
 * 64-byte line: level 0 holds the leaves, level j + 1 the sums of groups of 8 at level j,
 * up to a top level of one node (the total). A draw or an update touches one line per level,
 * log8(n) levels (8 at 4x10^6 edges, against 22 for a binary tree). Levels are padded with
 * zeros to a multiple of 8. */
#include "sumtree.h"

#include <stdlib.h>
#include <string.h>

#define FAN 8
#define LEVELS_MAX SUMTREE_LEVELS_MAX
#define LINE 64 /* bytes in a cache line: FAN doubles */

struct sumtree {
    uint32_t n, depth;        /* leaves, levels above the leaves (the top holds the total) */
    uint32_t len[LEVELS_MAX]; /* entries per level, padded to a multiple of FAN (top: 1) */
    double *lv[LEVELS_MAX];   /* lv[0] leaves ... lv[depth][0] the total */
    /* the levels follow, from the first line boundary after the struct */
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
    return (sizeof(sumtree) + LINE - 1) / LINE * LINE +
           layout(n ? n : 1, len, &depth) * sizeof(double);
}

sumtree *sumtree_new(uint32_t n)
{
    if (n == 0 || n > (1u << 31)) return NULL;
    uint32_t len[LEVELS_MAX], depth;
    size_t cnt = layout(n, len, &depth);
    /* 64-byte aligned, with the levels at multiples of 8 doubles from the store: a group
     * of 8 children is exactly one cache line */
    size_t head = (sizeof(sumtree) + LINE - 1) / LINE * LINE, bytes = head + cnt * sizeof(double);
    sumtree *t = aligned_alloc(LINE, (bytes + LINE - 1) / LINE * LINE);
    if (!t) return NULL;
    memset(t, 0, bytes);
    t->n = n;
    t->depth = depth;
    double *p = (double *)((char *)t + head);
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

void sumtree_fix(sumtree *t, uint32_t *leaves, uint32_t n)
{
    for (uint32_t j = 1; j <= t->depth; j++) {
        uint32_t m = 0; /* the distinct parents at level j, in place */
        for (uint32_t k = 0; k < n; k++) {
            uint32_t p = leaves[k] / FAN, q = 0;
            while (q < m && leaves[q] != p)
                q++;
            if (q == m) leaves[m++] = p;
        }
        n = m;
        for (uint32_t k = 0; k < n; k++)
            t->lv[j][leaves[k]] = group_sum(t->lv[j - 1] + (size_t)leaves[k] * FAN);
    }
}

void sumtree_rebuild(sumtree *t)
{
    for (uint32_t j = 1; j <= t->depth; j++)
        for (uint32_t i = 0; i < t->len[j]; i++)
            t->lv[j][i] =
                (size_t)i * FAN < t->len[j - 1] ? group_sum(t->lv[j - 1] + (size_t)i * FAN) : 0;
}

void sumtree_prefetch(const sumtree *t, uint32_t i)
{
    __builtin_prefetch(&t->lv[0][i]);
    __builtin_prefetch(&t->lv[1][i / FAN]);
}

const double *sumtree_leaves(const sumtree *t)
{
    return t->lv[0];
}

double sumtree_get(const sumtree *t, uint32_t i)
{
    return t->lv[0][i];
}

double sumtree_total(const sumtree *t)
{
    return t->lv[t->depth][0];
}

uint32_t sumtree_depth(const sumtree *t)
{
    return t->depth;
}

uint32_t sumtree_descend(const sumtree *t, uint32_t level, uint32_t node, double u)
{
    const double *g = t->lv[level - 1] + (size_t)node * FAN;
    double x = u * t->lv[level][node]; /* the node's sum is its group's, bit for bit */
    /* c = how many running sums g_0 + .. + g_k (k < 7) are <= x: counted without branches,
     * since which child a draw takes is unpredictable */
    double p = 0;
    uint32_t c = 0;
    for (uint32_t k = 0; k < FAN - 1; k++) {
        p += g[k];
        c += x >= p;
    }
    /* x < p_c, so g[c] > 0 unless rounding ran past the last positive child (x >= p_6 =
     * the sum, g[7] = 0): take that; a node of sum 0 gives its first child */
    while (c > 0 && g[c] <= 0)
        c--;
    return node * FAN + c;
}

uint32_t sumtree_draw(const sumtree *t, const double *u)
{
    uint32_t i = 0;
    for (uint32_t j = t->depth; j > 0; j--)
        i = sumtree_descend(t, j, i, *u++);
    return i;
}

void sumtree_prefetch_children(const sumtree *t, uint32_t level, uint32_t node)
{
    __builtin_prefetch(t->lv[level - 1] + (size_t)node * FAN);
}

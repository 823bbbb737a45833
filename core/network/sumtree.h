/* sumtree.h -- a tree of nonnegative weights for exact weighted draws (length-weighted rupture).
 *
 * Leaves hold the weights, every inner node the sum of its children, recomputed from them in
 * a fixed order on every update (never adjusted by differences), so the tree is a function
 * of the leaves alone: no rounding drift, and the same leaves give the same draws bit for
 * bit whatever order the updates came in. 8-ary (sumtree.c): update and draw are
 * O(log n) with one cache line per level; about 9.2 bytes per leaf. */
#ifndef FOAM_SUMTREE_H
#define FOAM_SUMTREE_H

#include <stddef.h>
#include <stdint.h>

typedef struct sumtree sumtree;

/* A tree of n >= 1 leaves, all zero; NULL on allocation failure. Free with sumtree_free. */
sumtree *sumtree_new(uint32_t n);
void sumtree_free(sumtree *t); /* NULL is a no-op */
/* Set leaf i < n to w >= 0 (finite). These functions can't fail. */
void sumtree_set(sumtree *t, uint32_t i, double w);
double sumtree_get(const sumtree *t, uint32_t i);
/* Bulk fill: put leaves without updating the sums, then rebuild every sum in O(n). */
void sumtree_put(sumtree *t, uint32_t i, double w);
void sumtree_rebuild(sumtree *t);
/* Sum of all leaves. */
double sumtree_total(const sumtree *t);
/* The leaf i with prefix(i) <= u x total < prefix(i) + w_i for u in [0, 1): a draw with
 * probability w_i / total. Always a leaf of positive weight when the total is positive
 * (rounding past the end goes to the last positive leaf); O(log n). */
uint32_t sumtree_draw(const sumtree *t, double u);
/* Bytes held by a tree of n leaves. This function can't fail. */
size_t sumtree_bytes(uint32_t n);

#endif

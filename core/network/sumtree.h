/* sumtree.h -- a tree of nonnegative weights for exact weighted draws (length-weighted rupture).
 *
 * Leaves hold the weights, every inner node the sum of its children, recomputed from them in
 * a fixed order on every update (never adjusted by differences), so the tree is a function
 * of the leaves alone: no rounding drift, and the same leaves give the same draws bit for
 * bit whatever order the updates came in. 8-ary (sumtree.c): update and draw are
 * O(log n) with one cache line per level; about 9.2 bytes per leaf.
 *
 * A draw descends from the top, picking a child with probability (child's sum) / (node's
 * sum) by a uniform of its own at each level, so leaf i comes out with probability w_i /
 * total: the product of the ratios along its path telescopes. Round-off: each level's sum
 * and comparison carry a relative error of a few units of 2^-53, so a probability is exact
 * to about 4 x depth x 2^-53 relative (depth <= 8 below 1.6 x 10^7 leaves: < 4 x 10^-15).
 * One uniform per level rather than one for the whole path keeps a draw stable: made a few
 * updates ahead of use, it names the same leaf unless an update fell in the subtree where a
 * uniform sits on a boundary (the chain prefetches around the leaf it will most likely
 * rupture; with a single uniform every update below the leaf shifts its prefix). */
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
/* Start fetching what reading or setting leaf i touches first (its leaf and parent lines). */
void sumtree_prefetch(const sumtree *t, uint32_t i);
/* The leaves, n of them (for a caller's own prefetches; valid while t lives). */
const double *sumtree_leaves(const sumtree *t);
/* Bulk fill: put leaves without updating the sums, then rebuild every sum in O(n). */
void sumtree_put(sumtree *t, uint32_t i, double w);
void sumtree_rebuild(sumtree *t);
/* After sumtree_put on the n leaves listed (repeats allowed), recompute the sums above them:
 * the tree sumtree_set would give, with each shared ancestor computed once per call, in
 * O(n^2 + n log n) for the short lists of a rupture. leaves is overwritten. */
void sumtree_fix(sumtree *t, uint32_t *leaves, uint32_t n);
/* Sum of all leaves. */
double sumtree_total(const sumtree *t);
#define SUMTREE_LEVELS_MAX 12 /* levels above the leaves a tree may have (8^11 > 2^32) */
/* Levels above the leaves: the uniforms a draw takes (>= 1). */
uint32_t sumtree_depth(const sumtree *t);
/* The leaf a draw with uniforms u[0 .. depth) in [0, 1) gives, u[0] for the top level: at a
 * node of sum S with children sums g_0 .. g_7, child c with g_0 + .. + g_{c-1} <= u_j S <
 * g_0 + .. + g_c. Probability w_i / total; always a leaf of positive weight when the total
 * is positive (rounding past a node's last positive child takes it); O(log n). */
uint32_t sumtree_draw(const sumtree *t, const double *u);
/* One level of a draw, for a draw spread over several steps (the chain's look-ahead): the
 * child at level - 1 that uniform u picks under node at level (1 <= level <= depth; the top
 * is node 0 at level depth, the leaves are level 0). sumtree_draw(t, u) descends with
 * u[depth - level] at each level. A node of sum 0 (in a tree changed since the draw
 * began) gives its first child. */
uint32_t sumtree_descend(const sumtree *t, uint32_t level, uint32_t node, double u);
/* Start fetching the children of node at level (the line the next sumtree_descend reads). */
void sumtree_prefetch_children(const sumtree *t, uint32_t level, uint32_t node);
/* Bytes held by a tree of n leaves. This function can't fail. */
size_t sumtree_bytes(uint32_t n);

#endif

/* chain.h -- the edge-rupture Markov chain on a dcel: rupturable set, rupture, uniform steps.
 *
 * A chain borrows a valid dcel and keeps, exactly and incrementally, the set R(G) of
 * rupturable edges (docs/models.md §1: typical and rupturable edges as the paper defines them, plus
 * the doubled-edge rule) in an indexable array with a position index, so a uniform draw is one
 * rng_below. After a rupture only these edges can change status, and exactly these are recomputed:
 *  - edges at u1, u2, v1, v2 (their rotations changed), and at common neighbours of u1
 *    and u2 (resp. v1, v2), whose doubled-edge test reads the new adjacency;
 *  - edges on or at a vertex of the smaller of f3, f4, whose identity disappears into the
 *    larger (the relabelling walk visits them anyway);
 *  - edges around a cell that dropped from 4 to 3 sides (a walk of length 3).
 * The cost of a step is O(1) plus O(min(|f3|, |f4|)); the mean of min(|f3|,|f4|) over the
 * edges of a planar map is bounded by a constant (Chiba-Nishizeki arboricity bound on the
 * dual), and is reported as relabel_halves / ruptures. */
#ifndef FOAM_CHAIN_H
#define FOAM_CHAIN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dcel.h"
#include "rng.h"

typedef struct chain chain;

/* Status of one edge. */
typedef enum {
    CHAIN_NOT = 0,    /* deleted, wall, atypical, or a neighbour too small */
    CHAIN_RUPTURABLE, /* in R(G) */
    CHAIN_DOUBLED,    /* rupturable by the paper's rule, excluded only by the doubled-edge rule */
} chain_status;

/* Which edges may rupture.
 *  - CHAIN_TYPICAL (the paper's Def. of a rupturable edge): typical, every vertex neighbour
 *    that exists has >= 4 sides, max(|f3|, |f4|) >= 4, and the doubled-edge rule.
 *  - CHAIN_RELAXED (the paper's appendix, atypical reactions allowed): any edge that is not a
 *    wall such that every cell the rupture leaves has >= 3 sides, and the doubled-edge rule.
 *    With f3, f4 the edge neighbours, f1, f2 the vertex neighbours (absent at a wall), F the
 *    merged cell (f3 = f4 when the edge is an isthmus), the rupture takes 4 sides from F (the
 *    edge's two half-edges and one at each smoothed endpoint) and one from f1 and one from f2
 *    wherever they are: |F'| = |f3| + |f4| - 4 (|f3| - 4 for an isthmus, which counted twice)
 *    minus one for each of f1, f2 that is f3 or f4; |f1'| = |f1| - 1, or |f1| - 2 when
 *    f1 = f2 (a halo). Rupturable iff each of these is >= 3. On the torus an edge with the
 *    same cell on both sides may be non-separating (its rupture would leave an annular
 *    cell, and which it is cannot be told in O(1)), so there such edges never rupture.
 *  For a typical edge the two rules agree. Rupturing an isthmus leaves its smaller side as
 *  an island: the cell around it gets a second boundary loop (a hole, dcel.h). */
typedef enum { CHAIN_TYPICAL = 0, CHAIN_RELAXED = 1 } chain_rules;

/* Reaction types: the typical ones (the paper's lemma of reaction types) by the walls at the edge,
 * then the atypical ones (relaxed rules; the paper's appendix), named by the coincidence of cells
 * that makes the edge atypical, the first that applies in this order:
 *  - ISTHMUS(_WALL): f3 = f4, the edge is an isthmus (one endpoint on a wall); F keeps its
 *    id, loses 4 sides (more if f1 or f2 is F too) and gets the island as a hole;
 *  - ISTHMUS_NEIGHBOURS: both vertex neighbours are edge neighbours (an incident edge at
 *    each end is an isthmus): F' = |f3| + |f4| - 6, the paper's C_i + C_j -> C_(i+j-6);
 *  - ISTHMUS_NEIGHBOUR(_WALL): one vertex neighbour is an edge neighbour: F' = ... - 5, the
 *    other vertex neighbour (if not a wall) loses one;
 *  - HALO: f1 = f2 is one cell distinct from f3, f4: F' = |f3| + |f4| - 4, f1 loses two. */
typedef enum {
    CHAIN_INTERIOR = 0,
    CHAIN_ONE_WALL = 1,
    CHAIN_TWO_WALL = 2,
    CHAIN_HALO = 3,
    CHAIN_ISTHMUS_NEIGHBOUR = 4,
    CHAIN_ISTHMUS_NEIGHBOUR_WALL = 5,
    CHAIN_ISTHMUS_NEIGHBOURS = 6,
    CHAIN_ISTHMUS = 7,
    CHAIN_ISTHMUS_WALL = 8,
} chain_type;
#define CHAIN_KINDS 9

/* Error codes (negative). */
enum { CHAIN_ENOTRUP = -1, CHAIN_ENOMEM = -2, CHAIN_ENOGEOM = -3 };

/* What one rupture did. Faces absent at a wall are DCEL_OUTER with sides 0. */
typedef struct chain_reaction {
    chain_type type;
    uint32_t edge;           /* the ruptured edge */
    uint32_t f3, f4;         /* edge neighbours (face(2e), face(2e+1)) before */
    uint32_t f1, f2;         /* vertex neighbours at origin(2e), origin(2e+1) before */
    uint32_t s1, s2, s3, s4; /* their side counts before */
    uint32_t merged;         /* id of the merged cell (the larger of f3, f4; f3 on ties) */
    uint32_t merged_sides;   /* its side count after */
} chain_reaction;

typedef struct chain_stats {
    uint64_t ruptures;
    uint64_t by_type[CHAIN_KINDS]; /* indexed by chain_type */
    uint32_t rupturable;           /* |R(G)| now */
    uint32_t doubled_now;          /* edges excluded only by the doubled-edge rule now */
    uint32_t doubled_peak;         /* max of doubled_now seen after any step */
    uint64_t doubled_events;       /* times an edge entered the doubled-excluded state */
    uint64_t relabel_halves;       /* half-edges relabelled by merges, summed */
    uint64_t total_sides;          /* sum of |f| over cells */
    uint32_t max_sides;            /* largest |f| present (0 without cells) */
} chain_stats;

/* Status of edge e of d under typical (resp. relaxed) rules computed from scratch in O(1)
 * (e < nh/2). These functions can't fail. */
chain_status chain_edge_status(const dcel *d, uint32_t e);
chain_status chain_edge_status_relaxed(const dcel *d, uint32_t e);

/* New chain over d (borrowed, must be valid and outlive the chain; the chain mutates it)
 * under typical rules. O(E). Returns NULL on allocation failure. Free with chain_free.
 * chain_new_rules: under the given rules; relaxed rules on a square enable d's holes
 * (dcel_holes_enable). */
chain *chain_new(dcel *d);
chain *chain_new_rules(dcel *d, chain_rules rules);
chain_rules chain_get_rules(const chain *c); /* can't fail */
void chain_free(chain *c);                   /* NULL is a no-op */

/* Rupture edge e (docs/models.md §1, a rupture) and update everything. Returns 0, CHAIN_ENOTRUP if
 * e is not in R(G), CHAIN_ENOMEM if the side histogram could not grow (nothing changed). rx may be
 * NULL. */
int chain_rupture(chain *c, uint32_t e, chain_reaction *rx);

/* Up to k ruptures, each drawn uniformly from R(G) with r. *performed (may be NULL) gets
 * the number done: fewer than k only when R(G) became empty or on error. Returns 0 or
 * CHAIN_ENOMEM (the state is consistent, with *performed ruptures done).
 * Each step's index is drawn six steps earlier (so its neighbourhood can be prefetched
 * ring by ring) as j ~ U[0, M), M = |R| + 256 at the draw, kept if M >= |R| and j < |R|
 * at use, else redrawn from U[0, |R|): exactly uniform either way. The draws made ahead are chain
 * state, so the result does not depend on how steps are split into calls (use one r throughout);
 * chain_rupture voids them. */
int chain_step(chain *c, rng *r, uint64_t k, uint64_t *performed);

/* Length-weighted selection (Chae and Tabor; Forel et al.): each step ruptures edge e of
 * R(G) with probability len(e) / (sum of the lengths over R(G)), exactly, by a sum tree over
 * the edges (sumtree.h) that the chain keeps up to date wherever a status or a length
 * changes: O(log E) per draw and per changed edge, one rng_uniform per level of the tree
 * per step (sumtree.h: that keeps a draw made ahead on the same edge). As with chain_step,
 * each step's uniforms are drawn six steps ahead (the tree's two bottom levels are descended
 * one per step, then the edge's neighbourhood is prefetched), the edge is picked from the
 * tree as it is at use, and the draws made ahead are chain state: the result does not depend
 * on how steps are split into calls. A rupture's weight changes are summed into the tree
 * once at its end. Lengths come from the coordinates (geom.h). Memory: about 9.2 bytes per
 * edge slot more.
 *
 * chain_use_lengths: build the tree (O(E)); CHAIN_ENOGEOM if d has no geometry,
 * CHAIN_ENOMEM. chain_lengths_changed: after vertices moved (relaxation), O(E).
 * chain_step_length: as chain_step with the length-weighted law (use one law per chain); it also
 * stops early when every rupturable edge has length 0 (none can be drawn), and
 * returns CHAIN_ENOTRUP if the tree ever gave an edge outside R(G) (a broken invariant;
 * nothing is ruptured then). chain_length_total: the
 * sum of the weights (0 without the tree). chain_length_draw: an edge drawn by the length-weighted
 * law with one rng_uniform per level of the tree, as a step draws it (the tree must exist and
 * its total be > 0); it leaves the draws chain_step_length made ahead alone. */
int chain_use_lengths(chain *c);
void chain_lengths_changed(chain *c);
int chain_step_length(chain *c, rng *r, uint64_t k, uint64_t *performed);
double chain_length_total(const chain *c);
uint32_t chain_length_draw(const chain *c, rng *r);

/* |R(G)|, and whether e is in it (maintained). These functions can't fail. */
uint32_t chain_count(const chain *c);
bool chain_is_rupturable(const chain *c, uint32_t e);
/* The i-th rupturable edge in the set's internal order, i < chain_count. */
uint32_t chain_edge_at(const chain *c, uint32_t i);

/* Number of cells with n sides (maintained). This function can't fail. */
uint32_t chain_sides_count(const chain *c, uint32_t n);
void chain_get_stats(const chain *c, chain_stats *out);
/* Bytes held by the chain (not the dcel). This function can't fail. */
size_t chain_bytes(const chain *c);

/* Full recomputation check: every edge's maintained status, the set and its index, the
 * length weights if kept (bit for bit), the side histogram, the totals. O(E + F). Returns 0, or -1
 * with a description in msg. */
int chain_check(const chain *c, char *msg, size_t msglen);

/* ---- checkpoints (netsave.c writes the bytes) ----
 * What a chain holds beyond what its dcel determines: the order of the rupturable set (a
 * uniform draw indexes it), the counters, the draws made ahead with their prefetch frontiers,
 * the histogram's capacity and whether it keeps the length tree. Everything else (positions,
 * statuses, the doubled count, the histogram, the totals, the tree's sums, which are a
 * function of its leaves) is recomputed from the dcel by chain_import. */
#define CHAIN_AHEAD 6            /* steps drawn ahead */
#define CHAIN_LOOK_MAX 16        /* frontier half-edges of a draw made ahead */
#define CHAIN_TREE_LEVELS_MAX 12 /* a length-law draw's uniforms, one per tree level */

/* A step drawn ahead: the uniform law's index j ~ U[0, m) (the length law's uniforms are
 * chain_saved.lu); and the prefetch ring it reached (level) with its frontier h[0..n). */
typedef struct chain_look {
    uint64_t j, m;          /* uniform law: the index and its range; length law: unused */
    uint32_t tlevel, tnode; /* length law: the prefetch's descent of the tree so far */
    uint32_t level, n;
    uint32_t h[CHAIN_LOOK_MAX];
} chain_look;

typedef struct chain_saved {
    const uint32_t *set; /* the rupturable edges in the set's order (borrowed), nset of them */
    uint32_t nset;
    uint32_t hcap; /* histogram capacity (memory reported), > the largest side count */
    uint32_t doubled_peak;
    uint64_t doubled_events, ruptures, by_type[3], relabel;
    chain_look look[CHAIN_AHEAD]; /* a ring: the live draws are look[(lhead + i) % AHEAD] */
    double lu[CHAIN_AHEAD][CHAIN_TREE_LEVELS_MAX]; /* length law: each draw's uniforms */
    uint32_t lhead, nlook;                         /* for i < nlook */
    bool lengths; /* length-weighted selection (the tree is rebuilt) */
    chain_rules rules;
    uint64_t atypical[CHAIN_KINDS - CHAIN_HALO]; /* relaxed rules: reactions by atypical kind */
} chain_saved;

/* The state of c to save (out->set borrows c's array). This function can't fail. */
void chain_export(const chain *c, chain_saved *out);
/* A chain over d (valid by dcel_validate, borrowed as chain_new does) holding s: every field
 * is checked against what d implies (the set must be exactly R(G) under s's rules, each
 * counter within what the others allow, each draw ahead within its law and the frontier
 * inside d). Under relaxed rules on a square, d carries its hole lists already (loaded with
 * it), and they are kept. Returns 0 with
 * *out, CHAIN_ENOTRUP with the first field that does not validate in msg, CHAIN_ENOMEM,
 * CHAIN_ENOGEOM (lengths without geometry). */
int chain_import(dcel *d, const chain_saved *s, chain **out, char *msg, size_t msglen);

#endif

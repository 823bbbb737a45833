/* chain.c -- rupturable-set maintenance and edge rupture (the paper's definitions of a
 * typical and a rupturable edge, and of rupture), under typical or relaxed rules (chain.h).
 * The relaxed rules have their own status test and rupture (the section "relaxed rules"),
 * so the typical path is the paper's, untouched. */
#include "chain.h"

#include "bigmem.h"
#include "geom.h"
#include "sumtree.h"

#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NOPOS UINT32_MAX         /* pos[e] of an edge not rupturable */
#define DOUBLED (UINT32_MAX - 1) /* pos[e] of an edge excluded by the doubled-edge rule only */
#define HIST0 64                 /* initial side-histogram capacity */
#define LOOK_LEVELS 5            /* neighbourhood rings prefetched before an edge is ruptured */
#define AHEAD (LOOK_LEVELS + 1)  /* steps drawn ahead: one prefetch level per step */
/* Below this many edge slots the foam stays in cache and the rings cost more than they
 * save (measured: 15-25% slower at 10^4..5x10^4 cells, 1.7x faster at 10^5) */
#define LOOK_MIN_EDGES (1u << 17)
#define LOOK_MAX (1u << (LOOK_LEVELS - 1)) /* frontier half-edges of the last ring */
#define UNFIXED_MAX 64 /* weights changed in a rupture before the tree's sums are redone */
#define SLACK 256      /* a uniform draw ahead ranges over |R| + SLACK (see chain_step) */

/* The hot path (a uniform step: its prefetch, the typical rupture, the status updates) is
 * written once and compiled twice. Each of its functions takes `plain`: true in the copy that
 * serves a plain chain -- typical rules and no length tree, what nearly every session runs --
 * where it is a constant, so every test of an option and the code behind it drop out at
 * compile time and that chain pays nothing for the options it does not use; false in the
 * general copy, which reads the options from the chain. Both copies do the same to a plain
 * chain, bit for bit (test_chain's test_plain_path steps a plain chain and one that keeps the
 * tree, so goes the general way, and compares them). */
#define HOT static inline __attribute__((always_inline))

/* A step drawn ahead (chain_look in chain.h): uniform law, its index j ~ U[0, m) into the
 * set; length law, its uniforms are c->lu[k] (they pick the edge at use) and tlevel, tnode
 * the descent of the tree made so far to prefetch it; and the prefetch frontier of that edge
 * (half-edges pointing away from it whose blocks were prefetched last). */
typedef chain_look look;
_Static_assert(AHEAD == CHAIN_AHEAD && LOOK_MAX == CHAIN_LOOK_MAX, "chain.h's look sizes");
_Static_assert(SUMTREE_LEVELS_MAX == CHAIN_TREE_LEVELS_MAX, "chain.h's tree levels");

struct chain {
    dcel *d;
    uint32_t ne;   /* edge slots (nh / 2) */
    uint32_t *set; /* rupturable edges, set[0..nset) */
    uint32_t *pos; /* edge -> index in set, or NOPOS / DOUBLED: the status in one array */
    uint32_t nset;
    uint32_t *hist; /* cells by side count, hist[0..hcap) */
    uint32_t hcap;
    uint32_t max_sides;
    uint64_t total_sides;
    uint32_t doubled_now, doubled_peak;
    uint64_t doubled_events, ruptures, by_type[3], relabel; /* typical kinds */
    /* draws made ahead for the next steps (see chain_step), oldest at look[lhead] */
    look look[AHEAD];
    uint32_t lhead, nlook;
    /* length law: the uniforms of look[k], which pick its edge at use (kept apart so that a
     * uniform step's look stays two cache lines) */
    double lu[AHEAD][SUMTREE_LEVELS_MAX];
    /* length-weighted selection only (chain_use_lengths): leaf e = length of e if e is
     * rupturable, else 0; updated wherever a status or a length changes */
    sumtree *len;
    /* leaves put during the current rupture whose sums are not yet recomputed (weights_fix) */
    uint32_t unfixed[UNFIXED_MAX];
    uint32_t nunfixed;
    /* relaxed rules (chain.h), fixed at chain_new_rules, and the atypical reactions by kind
     * (chain_type - CHAIN_HALO); last, so that the typical chain's fields keep their lines */
    bool relaxed;
    uint64_t atypical[CHAIN_KINDS - CHAIN_HALO];
};

/* ---- edge status ---- */

/* The doubled-edge rule, for the edge with loop neighbours a = prev(h), b = next(h),
 * c = prev(t), dd = next(t): the new edges {u1,u2}, {v1,v2} must not exist already nor
 * coincide. u1's other neighbours are the vertex before it on f3 and the one after it on
 * the far side of a (likewise for v1), so no rotation loop is needed. (They coincide as
 * u1 = v1, u2 = v2 only when both of the edge's loops are triangles, which typical rules
 * exclude by sides; a cell with holes can have a triangle loop and more sides.) */
HOT bool doubles_edge(const dcel *d, uint32_t a, uint32_t b, uint32_t c, uint32_t dd, bool plain)
{
    uint32_t u1 = d->he[a].origin, u2 = dcel_dest(d, dd), v1 = dcel_dest(d, b),
             v2 = d->he[c].origin;
    if (u1 == v2 && u2 == v1) return true;
    if (!plain && u1 == v1 && u2 == v2) return true; /* both loops triangles: not typical */
    if (d->he[d->he[a].prev].origin == u2 || dcel_dest(d, d->he[dcel_twin(a)].next) == u2)
        return true;
    if (dcel_dest(d, d->he[b].next) == v2 || d->he[d->he[dcel_twin(b)].prev].origin == v2)
        return true;
    return false;
}

/* The typical status (chain_edge_status); plain: of a chain's edge under typical rules, whose
 * cells have one loop each (no holes), so a triangle loop is a triangle cell. */
HOT chain_status typical_status(const dcel *d, uint32_t e, bool plain)
{
    uint32_t h = 2 * e, t = h + 1;
    if (d->he[h].origin == DCEL_NONE) return CHAIN_NOT;
    uint32_t f3 = d->he[h].face, f4 = d->he[t].face;
    if (f3 == DCEL_OUTER || f4 == DCEL_OUTER || f3 == f4) return CHAIN_NOT; /* wall, isthmus */
    uint32_t a = d->he[h].prev, b = d->he[h].next, c = d->he[t].prev, dd = d->he[t].next;
    /* e is not a wall edge, so an endpoint lies on a wall exactly when its third face
     * (the vertex neighbour) is the outer face: no vwall read is needed. */
    uint32_t f1 = d->he[dcel_twin(a)].face, f2 = d->he[dcel_twin(b)].face;
    if (f1 != DCEL_OUTER && (f1 == f3 || f1 == f4 || d->sides[f1] < 4)) return CHAIN_NOT;
    if (f2 != DCEL_OUTER && (f2 == f3 || f2 == f4 || f2 == f1 || d->sides[f2] < 4))
        return CHAIN_NOT;
    if (d->sides[f3] < 4 && d->sides[f4] < 4) return CHAIN_NOT;
    return doubles_edge(d, a, b, c, dd, plain) ? CHAIN_DOUBLED : CHAIN_RUPTURABLE;
}

chain_status chain_edge_status(const dcel *d, uint32_t e)
{
    return typical_status(d, e, false);
}

/* Whether the hot path must keep the length tree (never in the plain copy). */
HOT bool keeps_tree(const chain *c, bool plain)
{
    return !plain && c->len;
}

static int clamp8(int v)
{
    return v > 127 ? 127 : v < -127 ? -127 : v;
}

/* ---- set maintenance ---- */

static chain_status status_of(const chain *c, uint32_t e)
{
    uint32_t p = c->pos[e];
    return p == NOPOS ? CHAIN_NOT : p == DOUBLED ? CHAIN_DOUBLED : CHAIN_RUPTURABLE;
}

static void set_del(chain *c, uint32_t e)
{
    uint32_t i = c->pos[e], last = c->set[--c->nset];
    assert(i < DOUBLED);
    c->set[i] = last;
    c->pos[last] = i;
}

/* Give e the status s (the set, the index and the doubled counters follow). */
static void set_status(chain *c, uint32_t e, chain_status s)
{
    chain_status old = status_of(c, e);
    if (s == old) return;
    if (old == CHAIN_RUPTURABLE) set_del(c, e);
    if (old == CHAIN_DOUBLED) c->doubled_now--;
    if (s == CHAIN_RUPTURABLE) {
        c->pos[e] = c->nset;
        c->set[c->nset++] = e;
    } else if (s == CHAIN_DOUBLED) {
        c->pos[e] = DOUBLED;
        c->doubled_now++;
        c->doubled_events++;
    } else {
        c->pos[e] = NOPOS;
    }
}

/* e's weight for length-weighted selection. */
static double weight_of(const chain *c, uint32_t e)
{
    return c->pos[e] < DOUBLED ? geom_edge_length(c->d, e) : 0.0;
}

/* Recompute the tree's sums above the leaves changed since the last call: once per
 * rupture, so that the ancestors its changes share are summed once. */
static void weights_fix(chain *c)
{
    sumtree_fix(c->len, c->unfixed, c->nunfixed);
    c->nunfixed = 0;
}

/* Give e the weight w (its sums follow at weights_fix). Out of line: the uniform law's
 * callers stay small enough to inline. */
__attribute__((noinline)) static void weight_put(chain *c, uint32_t e, double w)
{
    if (w == sumtree_get(c->len, e)) return;
    if (c->nunfixed == UNFIXED_MAX) weights_fix(c);
    sumtree_put(c->len, e, w);
    c->unfixed[c->nunfixed++] = e;
}

/* Give e its current weight (after its status or its length changed). */
static void reweigh(chain *c, uint32_t e)
{
    weight_put(c, e, weight_of(c, e));
}

/* e's status under the chain's rules, from scratch: the one place the rules are chosen. */
HOT chain_status edge_status_of(const chain *c, uint32_t e, bool plain)
{
    if (plain) return typical_status(c->d, e, true);
    return c->relaxed ? chain_edge_status_relaxed(c->d, e) : chain_edge_status(c->d, e);
}

static chain_status edge_status(const chain *c, uint32_t e)
{
    return edge_status_of(c, e, false);
}

/* Recompute e's status (and its weight if that changed it). */
HOT void recheck_p(chain *c, uint32_t e, bool plain)
{
    chain_status old = status_of(c, e), s = edge_status_of(c, e, plain);
    set_status(c, e, s);
    if (keeps_tree(c, plain) && s != old) reweigh(c, e);
}

static void recheck(chain *c, uint32_t e)
{
    recheck_p(c, e, false);
}

/* A deleted edge leaves the set without recomputation. */
HOT void drop(chain *c, uint32_t e, bool plain)
{
    set_status(c, e, CHAIN_NOT);
    if (keeps_tree(c, plain)) weight_put(c, e, 0);
}

/* The distinct edges to recheck near a rupture (each status is computed once). */
typedef struct pending {
    uint32_t n;
    uint32_t e[64];
} pending;

static bool pending_has(const pending *p, uint32_t e)
{
    for (uint32_t i = 0; i < p->n; i++)
        if (p->e[i] == e) return true;
    return false;
}

static void pending_add(pending *p, uint32_t e)
{
    if (!pending_has(p, e)) {
        assert(p->n < 64);
        p->e[p->n++] = e;
    }
}

/* Queue the edges at vertex v. */
static void pending_vertex(pending *p, const dcel *d, uint32_t v)
{
    uint32_t h0 = d->vhalf[v], h = h0;
    do {
        pending_add(p, h / 2);
        h = d->he[dcel_twin(h)].next;
    } while (h != h0);
}

/* Queue the edges at both endpoints of the new edge of half-edge n (n: p -> q), and at
 * every common neighbour of p and q, whose doubled-edge test reads the adjacency of p and q
 * (which just changed). The rotations are read off n's loops directly, no vhalf lookup:
 * the edges at p are n, prev(n) and next(twin(n)), those at q are n, next(n) and
 * prev(twin(n)) (at a corner of degree 2 the last two coincide and are queued once). */
static void pending_new_edge(pending *pd, const dcel *d, uint32_t n)
{
    uint32_t in_p = d->he[n].prev, out_p = d->he[dcel_twin(n)].next;
    uint32_t out_q = d->he[n].next, in_q = d->he[dcel_twin(n)].prev;
    pending_add(pd, n / 2);
    pending_add(pd, in_p / 2);
    pending_add(pd, out_p / 2);
    pending_add(pd, out_q / 2);
    pending_add(pd, in_q / 2);
    uint32_t x1 = d->he[in_p].origin, x2 = dcel_dest(d, out_p); /* p's other neighbours */
    uint32_t y1 = dcel_dest(d, out_q), y2 = d->he[in_q].origin; /* q's other neighbours */
    if (x1 == y1 || x1 == y2) pending_vertex(pd, d, x1);
    if (x2 != x1 && (x2 == y1 || x2 == y2)) pending_vertex(pd, d, x2);
}

/* Recheck every edge whose neighbourhood contains the loop from h0 up to (excluding)
 * stop: the loop's edges and the third edge at each loop vertex; skip those in done.
 * (The rechecked edges' neighbourhoods are not prefetched: a batched prefetch_status that
 * stood here from 93f40f9 on never ran, as GCC took the function, loads and prefetches only,
 * for pure and deleted its calls; kept alive it cost 600 instructions a rupture, +15%, for
 * no gain measured at 10^5 or 10^6 cells.) */
HOT void recheck_loop_p(chain *c, const pending *done, uint32_t h0, uint32_t stop, bool plain)
{
    const dcel *d = c->d;
    for (uint32_t g = h0; g != stop; g = d->he[g].next) {
        uint32_t e1 = g / 2, e2 = d->he[dcel_twin(g)].next / 2;
        if (!pending_has(done, e1)) recheck_p(c, e1, plain);
        if (!pending_has(done, e2)) recheck_p(c, e2, plain);
    }
}

static void recheck_loop(chain *c, const pending *done, uint32_t h0, uint32_t stop)
{
    recheck_loop_p(c, done, h0, stop, false);
}

static void recheck_loop_plain(chain *c, const pending *done, uint32_t h0, uint32_t stop)
{
    recheck_loop_p(c, done, h0, stop, true);
}

HOT void recheck_loop_of(chain *c, const pending *done, uint32_t h0, uint32_t stop, bool plain)
{
    if (plain)
        recheck_loop_plain(c, done, h0, stop);
    else
        recheck_loop(c, done, h0, stop);
}

static void hist_move(chain *c, uint32_t from, uint32_t to)
{
    assert(from < c->hcap && to < c->hcap && c->hist[from] > 0);
    c->hist[from]--;
    c->hist[to]++;
}

static int hist_reserve(chain *c, uint32_t n)
{
    if (n < c->hcap) return 0;
    uint64_t cap = (uint64_t)c->hcap * 2;
    if (cap <= n) cap = (uint64_t)n + 1;
    if (cap > UINT32_MAX) cap = UINT32_MAX;
    uint32_t *h = realloc(c->hist, cap * sizeof *h);
    if (!h) return CHAIN_ENOMEM;
    memset(h + c->hcap, 0, (cap - c->hcap) * sizeof *h);
    c->hist = h;
    c->hcap = (uint32_t)cap;
    return 0;
}

/* ---- public ---- */

chain *chain_new(dcel *d)
{
    return chain_new_rules(d, CHAIN_TYPICAL);
}

chain_rules chain_get_rules(const chain *c)
{
    return c->relaxed ? CHAIN_RELAXED : CHAIN_TYPICAL;
}

chain *chain_new_rules(dcel *d, chain_rules rules)
{
    if (rules == CHAIN_RELAXED && d->domain == DCEL_SQUARE && dcel_holes_enable(d)) return NULL;
    chain *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->d = d;
    c->relaxed = rules == CHAIN_RELAXED;
    c->ne = d->nh / 2;
    size_t n = c->ne ? c->ne : 1;
    uint32_t maxs = 0;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->sides[f] > maxs) maxs = d->sides[f];
    c->hcap = maxs + 1 > HIST0 ? maxs + 1 : HIST0;
    c->set = big_alloc(n * sizeof *c->set); /* huge pages when big (bigmem.h) */
    c->pos = big_alloc(n * sizeof *c->pos);
    c->hist = calloc(c->hcap, sizeof *c->hist);
    if (!c->set || !c->pos || !c->hist) {
        chain_free(c);
        return NULL;
    }
    for (uint32_t f = 0; f < d->nf; f++) {
        if (!d->sides[f]) continue;
        c->hist[d->sides[f]]++;
        c->total_sides += d->sides[f];
    }
    c->max_sides = maxs;
    for (uint32_t e = 0; e < c->ne; e++) {
        c->pos[e] = NOPOS;
        recheck(c, e);
    }
    c->doubled_events = c->doubled_now; /* count the initial exclusions once */
    c->doubled_peak = c->doubled_now;
    return c;
}

void chain_free(chain *c)
{
    if (!c) return;
    sumtree_free(c->len);
    free(c->set);
    free(c->pos);
    free(c->hist);
    free(c);
}

/* Advance the prefetch of a step drawn ahead by one level. Level 0 fetches the set slot,
 * level 1 the edge's block, and each further level the blocks one vertex further out:
 * the children of an outgoing half-edge g (p -> q) are the two half-edges leaving q,
 * next(g) and twin(prev(twin(g))), both read off g's block. Each level reads only what
 * the previous one fetched a step earlier, so no read here waits on memory for long.
 * The edge may change before it is used: then the prefetch is wasted, never wrong. */
static void look_descend(const chain *c, look *s);

HOT void look_advance(const chain *c, look *s, bool plain)
{
    const dcel *d = c->d;
    if (!plain && s->tlevel) { /* (a plain chain draws no length-law steps) */
        look_descend(c, s);
        return;
    }
    if (s->level == 0) {
        if (s->j < c->nset) __builtin_prefetch(&c->set[s->j]);
    } else if (s->level == 1) {
        s->n = 0;
        if (s->j < c->nset) {
            uint32_t e = c->set[s->j];
            __builtin_prefetch(&d->he[2 * e]);
            __builtin_prefetch(&c->pos[e]);
            s->h[0] = 2 * e, s->h[1] = 2 * e + 1, s->n = 2;
        }
    } else if (s->level <= LOOK_LEVELS && c->ne >= LOOK_MIN_EDGES) {
        uint32_t m = 0, out[LOOK_MAX];
        bool last = s->level == LOOK_LEVELS;
        for (uint32_t i = 0; i < s->n; i++) {
            const dcel_half *g = &d->he[s->h[i]], *tg = &d->he[dcel_twin(s->h[i])];
            uint32_t x = g->next, y = dcel_twin(tg->prev);
            if (x >= d->nh || y >= d->nh) continue;
            __builtin_prefetch(&d->he[x]);
            __builtin_prefetch(&d->he[y]);
            /* length law: the films the rupture joins end at the destinations of the
             * second ring, whose coordinates give the new lengths */
            if (keeps_tree(c, plain) && s->level == 3) {
                uint32_t v = tg->origin;
                __builtin_prefetch(&d->x[v]);
                __builtin_prefetch(&d->y[v]);
            }
            if (last) continue; /* the outermost ring is read for its links only */
            if (g->face < d->nf) __builtin_prefetch(&d->sides[g->face]);
            __builtin_prefetch(&c->pos[x / 2]);
            __builtin_prefetch(&c->pos[y / 2]);
            /* length law: the edges whose weights the rupture resets */
            if (keeps_tree(c, plain) && s->level == 2) {
                sumtree_prefetch(c->len, x / 2);
                sumtree_prefetch(c->len, y / 2);
            }
            out[m++] = x, out[m++] = y;
        }
        memcpy(s->h, out, m * sizeof *out);
        s->n = m;
    }
    s->level++;
}

static int rupture(chain *c, uint32_t e, chain_reaction *rx);
static int rupture_relaxed(chain *c, uint32_t e, chain_reaction *rx);
HOT int rupture_typical(chain *c, uint32_t e, chain_reaction *rx, bool plain);

int chain_rupture(chain *c, uint32_t e, chain_reaction *rx)
{
    if (e >= c->ne || status_of(c, e) != CHAIN_RUPTURABLE) return CHAIN_ENOTRUP;
    c->nlook = 0; /* a rupture outside the chain's law voids the draws made ahead */
    return rupture(c, e, rx);
}

/* Rupture e. */
static int rupture(chain *c, uint32_t e, chain_reaction *rx)
{
    if (c->relaxed) return rupture_relaxed(c, e, rx);
    return rupture_typical(c, e, rx, false);
}

/* Rupture e under typical rules. */
HOT int rupture_typical(chain *c, uint32_t e, chain_reaction *rx, bool plain)
{
    dcel *d = c->d;
    uint32_t h = 2 * e, t = h + 1;
    uint32_t a = d->he[h].prev, b = d->he[h].next, cc = d->he[t].prev, dd = d->he[t].next;
    uint32_t ta = dcel_twin(a), tb = dcel_twin(b), tc = dcel_twin(cc), td = dcel_twin(dd);
    uint32_t u0 = d->he[h].origin, v0 = d->he[t].origin;
    uint32_t u1 = d->he[a].origin, u2 = d->he[td].origin, v1 = d->he[tb].origin,
             v2 = d->he[cc].origin;
    uint32_t f3 = d->he[h].face, f4 = d->he[t].face, f1 = d->he[ta].face, f2 = d->he[tb].face;
    uint32_t s3 = d->sides[f3], s4 = d->sides[f4], snew = s3 + s4 - 4;
    uint32_t s1 = f1 == DCEL_OUTER ? 0 : d->sides[f1], s2 = f2 == DCEL_OUTER ? 0 : d->sides[f2];
    if (hist_reserve(c, snew)) return CHAIN_ENOMEM;

    /* The new edge {u1,u2} reuses a's pair (U = a: u1->u2 on the merged side, Up = ta:
     * u2->u1 on f1 or the outer face) and {v1,v2} reuses c's pair (V = c: v2->v1,
     * Vp = tc: v1->v2). A triangle f3 or f4 makes U and V consecutive. */
    uint32_t U = a, Up = ta, V = cc, Vp = tc;
    uint32_t pa = d->he[a].prev, nb = d->he[b].next, pc = d->he[cc].prev, nd = d->he[dd].next;
    uint32_t p1 = d->he[td].prev, n1 = d->he[ta].next, p2 = d->he[tb].prev, n2 = d->he[tc].next;
    uint32_t Uprev = pa == b ? V : pa, Unext = nd == cc ? V : nd;
    uint32_t Vprev = pc == dd ? U : pc, Vnext = nb == a ? U : nb;
    /* f1 == f2 only when both are the outer face (two wall endpoints) */
    uint32_t Upprev = p1 == tc ? Vp : p1, Upnext = n1 == tb ? Vp : n1;
    uint32_t Vpprev = p2 == ta ? Up : p2, Vpnext = n2 == td ? Up : n2;
    if (d->shift_x) {
        /* the new edge's shift is the path's; saturate (pictures only) rather than wrap */
        int sx = clamp8(d->shift_x[a] + d->shift_x[dd]),
            sy = clamp8(d->shift_y[a] + d->shift_y[dd]);
        int tx = clamp8(d->shift_x[cc] + d->shift_x[b]),
            ty = clamp8(d->shift_y[cc] + d->shift_y[b]);
        d->shift_x[U] = (int8_t)sx, d->shift_y[U] = (int8_t)sy;
        d->shift_x[Up] = (int8_t)-sx, d->shift_y[Up] = (int8_t)-sy;
        d->shift_x[V] = (int8_t)tx, d->shift_y[V] = (int8_t)ty;
        d->shift_x[Vp] = (int8_t)-tx, d->shift_y[Vp] = (int8_t)-ty;
    }
    d->he[U].next = Unext, d->he[U].prev = Uprev, d->he[Uprev].next = U, d->he[Unext].prev = U;
    d->he[V].next = Vnext, d->he[V].prev = Vprev, d->he[Vprev].next = V, d->he[Vnext].prev = V;
    d->he[Up].next = Upnext, d->he[Up].prev = Upprev, d->he[Upprev].next = Up,
    d->he[Upnext].prev = Up;
    d->he[Vp].next = Vpnext, d->he[Vp].prev = Vpprev, d->he[Vpprev].next = Vp,
    d->he[Vpnext].prev = Vp;
    d->he[Up].origin = u2;
    d->he[Vp].origin = v1;
    d->he[h].origin = d->he[t].origin = DCEL_NONE;
    d->he[b].origin = d->he[tb].origin = d->he[dd].origin = d->he[td].origin = DCEL_NONE;
    d->vhalf[u0] = d->vhalf[v0] = DCEL_NONE;
    /* only a wall endpoint (vertex neighbour = outer face) has its flag set */
    if (f1 == DCEL_OUTER) d->vwall[u0] = 0;
    if (f2 == DCEL_OUTER) d->vwall[v0] = 0;
    d->vhalf[u1] = U, d->vhalf[u2] = Up, d->vhalf[v1] = Vp, d->vhalf[v2] = V;

    /* faces: the larger of f3, f4 keeps its id, the smaller's loop part is relabelled */
    uint32_t keep = s3 >= s4 ? f3 : f4, gone = keep == f3 ? f4 : f3;
    /* gone's surviving half-edges run from after U to V (f4) or after V to U (f3) */
    uint32_t g0 = gone == f4 ? Unext : Vnext, gstop = gone == f4 ? V : U;
    d->he[U].face = d->he[V].face = keep;
    uint64_t nrel = 0;
    for (uint32_t g = g0; g != gstop; g = d->he[g].next) {
        d->he[g].face = keep;
        nrel++;
    }
    d->sides[keep] = snew;
    d->fhalf[keep] = U;
    d->sides[gone] = 0;
    d->fhalf[gone] = DCEL_NONE;
    hist_move(c, s3, snew);
    c->hist[s4]--;
    if (f1 != DCEL_OUTER) {
        d->sides[f1] = s1 - 1;
        d->fhalf[f1] = Up;
        hist_move(c, s1, s1 - 1);
    }
    if (f2 != DCEL_OUTER) {
        d->sides[f2] = s2 - 1;
        d->fhalf[f2] = Vp;
        hist_move(c, s2, s2 - 1);
    }
    d->live_v -= 2;
    d->live_e -= 3;
    d->live_f -= 1;
    int type = (f1 == DCEL_OUTER) + (f2 == DCEL_OUTER);
    c->total_sides -= 6u - (unsigned)type;
    if (snew > c->max_sides) c->max_sides = snew;
    /* the max drops by at most one per rupture, so this scan is O(1) */
    while (c->max_sides > 0 && c->hist[c->max_sides] == 0)
        c->max_sides--;

    /* statuses: deleted edges, the local neighbourhood, then the far edges */
    drop(c, e, plain);
    drop(c, b / 2, plain);
    drop(c, dd / 2, plain);
    pending p;
    p.n = 0;
    pending_new_edge(&p, d, U); /* u1, u2 and their common neighbours */
    pending_new_edge(&p, d, V); /* v2, v1 and theirs */
    for (uint32_t i = 0; i < p.n; i++)
        recheck_p(c, p.e[i], plain);
    recheck_loop_of(c, &p, g0, gstop, plain);
    /* a cell that dropped to 3 sides: every edge around it (U, Up, V, Vp and their
     * endpoints' edges are queued already) */
    if (snew == 3) recheck_loop_of(c, &p, d->he[U].next, U, plain);
    if (f1 != DCEL_OUTER && s1 == 4) recheck_loop_of(c, &p, d->he[Up].next, Up, plain);
    if (f2 != DCEL_OUTER && s2 == 4) recheck_loop_of(c, &p, d->he[Vp].next, Vp, plain);
    if (keeps_tree(c, plain)) { /* the two joined films have new lengths */
        reweigh(c, U / 2);
        reweigh(c, V / 2);
        weights_fix(c);
    }

    c->ruptures++;
    c->by_type[type]++;
    c->relabel += nrel;
    if (c->doubled_now > c->doubled_peak) c->doubled_peak = c->doubled_now;
    if (rx) {
        rx->type = (chain_type)type;
        rx->edge = e;
        rx->f1 = f1, rx->f2 = f2, rx->f3 = f3, rx->f4 = f4;
        rx->s1 = s1, rx->s2 = s2, rx->s3 = s3, rx->s4 = s4;
        rx->merged = keep;
        rx->merged_sides = snew;
    }
    return 0;
}

/* ---- relaxed rules ---- */

/* A cell of at least this many sides never keeps an edge from rupturing under relaxed
 * rules (at most 4 + 2 sides come off one cell, and 3 must remain): a side count matters
 * to statuses only below it. */
#define RELAXED_SIDES_FREE 9

/* Who an edge's rupture touches and the side counts it leaves (chain.h): n34 of the
 * merged cell F, n1 and n2 of the vertex neighbours that are cells outside F (3 where
 * there is none, or where f2 = f1 and n1 counts both). */
typedef struct relaxed_nbhd {
    uint32_t f1, f2, f3, f4;
    uint32_t s1, s2, s3, s4; /* before; 0 for the outer face */
    int64_t n34, n1, n2;
    bool bridge, in1, in2; /* f3 = f4; f1 (f2) is f3 or f4 */
} relaxed_nbhd;

static void relaxed_after(const dcel *d, uint32_t h, relaxed_nbhd *x)
{
    uint32_t t = dcel_twin(h);
    x->f3 = d->he[h].face, x->f4 = d->he[t].face;
    x->f1 = d->he[dcel_twin(d->he[h].prev)].face, x->f2 = d->he[dcel_twin(d->he[h].next)].face;
    x->s3 = d->sides[x->f3], x->s4 = d->sides[x->f4];
    x->s1 = x->f1 == DCEL_OUTER ? 0 : d->sides[x->f1];
    x->s2 = x->f2 == DCEL_OUTER ? 0 : d->sides[x->f2];
    x->bridge = x->f3 == x->f4;
    x->in1 = x->f1 == x->f3 || x->f1 == x->f4;
    x->in2 = x->f2 == x->f3 || x->f2 == x->f4;
    x->n34 = (int64_t)x->s3 + (x->bridge ? 0 : x->s4) - 4 - x->in1 - x->in2;
    x->n1 = x->f1 != DCEL_OUTER && !x->in1 ? (int64_t)x->s1 - 1 - (x->f2 == x->f1) : 3;
    x->n2 = x->f2 != DCEL_OUTER && !x->in2 && x->f2 != x->f1 ? (int64_t)x->s2 - 1 : 3;
}

chain_status chain_edge_status_relaxed(const dcel *d, uint32_t e)
{
    uint32_t h = 2 * e, t = h + 1;
    if (d->he[h].origin == DCEL_NONE) return CHAIN_NOT;
    uint32_t f3 = d->he[h].face, f4 = d->he[t].face;
    if (f3 == DCEL_OUTER || f4 == DCEL_OUTER) return CHAIN_NOT; /* wall */
    if (f3 == f4 && d->domain == DCEL_TORUS) return CHAIN_NOT;  /* maybe non-separating */
    relaxed_nbhd x;
    relaxed_after(d, h, &x);
    if (x.n34 < 3 || x.n1 < 3 || x.n2 < 3) return CHAIN_NOT;
    return doubles_edge(d, d->he[h].prev, d->he[h].next, d->he[t].prev, d->he[t].next, false)
               ? CHAIN_DOUBLED
               : CHAIN_RUPTURABLE;
}

static chain_type relaxed_kind(const relaxed_nbhd *x)
{
    int walls = (x->f1 == DCEL_OUTER) + (x->f2 == DCEL_OUTER);
    if (x->bridge) return walls ? CHAIN_ISTHMUS_WALL : CHAIN_ISTHMUS;
    if (x->in1 && x->in2) return CHAIN_ISTHMUS_NEIGHBOURS;
    if (x->in1 || x->in2) return walls ? CHAIN_ISTHMUS_NEIGHBOUR_WALL : CHAIN_ISTHMUS_NEIGHBOUR;
    if (x->f1 == x->f2 && x->f1 != DCEL_OUTER) return CHAIN_HALO;
    return (chain_type)walls;
}

/* A loop named by half-edge x (fhalf or a hole record), which the rupture deletes, is named
 * by the survivor `to` on the same loop from now on. */
static void rename_loop(dcel *d, uint32_t x, uint32_t to)
{
    uint32_t f = d->he[x].face;
    if (f != DCEL_OUTER && d->fhalf[f] == x) d->fhalf[f] = to;
    if (d->fhole && d->hhole[x] != DCEL_NONE) {
        uint32_t r = d->hhole[x];
        d->hhole[x] = DCEL_NONE;
        d->hole[r].half = to;
        d->hhole[to] = r;
    }
}

/* Give the whole loop through x the face f; returns its length. */
static uint64_t relabel_loop(dcel *d, uint32_t x, uint32_t f)
{
    uint64_t n = 0;
    uint32_t g = x;
    do {
        d->he[g].face = f;
        n++;
        g = d->he[g].next;
    } while (g != x);
    return n;
}

/* f3 != f4 merged into keep: gone's part of the joined loop (from .. last) takes keep's id
 * and gone's name for that loop goes; every other loop of gone becomes a hole of keep (its
 * records are put first in keep's list, *moved of them). Returns the half-edges relabelled:
 * all of gone's, O(|gone|). */
static uint64_t merge_faces(dcel *d, uint32_t keep, uint32_t gone, uint32_t from, uint32_t last,
                            uint32_t *moved)
{
    uint64_t n = 0;
    bool primary_joined = false;
    for (uint32_t g = from;; g = d->he[g].next) {
        d->he[g].face = keep;
        n++;
        if (d->fhalf[gone] == g) primary_joined = true;
        if (d->fhole && d->hhole[g] != DCEL_NONE) dcel_hole_del(d, d->hhole[g]);
        if (g == last) break;
    }
    *moved = 0;
    if (!primary_joined) { /* only with holes: the joined loop was a hole of gone */
        n += relabel_loop(d, d->fhalf[gone], keep);
        dcel_hole_add(d, keep, d->fhalf[gone]);
        ++*moved;
    }
    while (d->fhole && d->fhole[gone] != DCEL_NONE) {
        uint32_t r = d->fhole[gone], x = d->hole[r].half;
        dcel_hole_del(d, r);
        n += relabel_loop(d, x, keep);
        dcel_hole_add(d, keep, x);
        ++*moved;
    }
    d->fhalf[gone] = DCEL_NONE;
    return n;
}

static bool names_loop(const dcel *d, uint32_t f, uint32_t g)
{
    return d->fhalf[f] == g || d->hhole[g] != DCEL_NONE;
}

/* An isthmus of f ruptured: f's loop split into the loops through x and through y, one of
 * which carries f's name for the old loop; the other becomes a new hole of f. Which is found
 * by walking both in step until the shorter closes: O(the island's boundary). Returns the
 * half-edges walked. */
static uint64_t split_loop(dcel *d, uint32_t f, uint32_t x, uint32_t y)
{
    uint32_t gx = x, gy = y, shorter;
    bool named_x = false, named_y = false, named;
    uint64_t n = 0;
    for (;; n++) {
        named_x = named_x || names_loop(d, f, gx);
        gx = d->he[gx].next;
        if (gx == x) {
            shorter = x, named = named_x;
            break;
        }
        named_y = named_y || names_loop(d, f, gy);
        gy = d->he[gy].next;
        if (gy == y) {
            shorter = y, named = named_y;
            break;
        }
    }
    assert(d->hole_free != DCEL_NONE); /* islands <= cells / 3 (dcel.h) */
    dcel_hole_add(d, f, named ? (shorter == x ? y : x) : shorter);
    return n;
}

/* Recheck every edge on the loop through x or at one of its vertices (skip those in done). */
static void recheck_whole_loop(chain *c, const pending *done, uint32_t x)
{
    const dcel *d = c->d;
    recheck_loop(c, done, d->he[x].next, x);
    if (!pending_has(done, x / 2)) recheck(c, x / 2);
    uint32_t o = d->he[dcel_twin(x)].next / 2;
    if (!pending_has(done, o)) recheck(c, o);
}

/* Recheck every edge on a loop of cell f or at one of its vertices (skip those in done). */
static void recheck_cell(chain *c, const pending *done, uint32_t f)
{
    const dcel *d = c->d;
    recheck_whole_loop(c, done, d->fhalf[f]);
    for (uint32_t r = d->fhole ? d->fhole[f] : DCEL_NONE; r != DCEL_NONE; r = d->hole[r].next)
        recheck_whole_loop(c, done, d->hole[r].half);
}

/* Side counts: cell f goes from `from` to `to` sides (the histogram follows). */
static void set_sides(chain *c, uint32_t f, uint32_t from, uint32_t to)
{
    c->d->sides[f] = to;
    hist_move(c, from, to);
}

/* Rupture e under relaxed rules: the same edge removal and vertex smoothing as the typical
 * rupture, written as three general splices (remove e; at u0, a absorbs dd; at v0, cc absorbs
 * b), so that any coincidence of the cells around e is handled; then the faces (merge, or
 * split of the loop of an isthmus into an island) and the statuses: the typical ones, and
 * every edge around a cell whose side count changed below RELAXED_SIDES_FREE. */
static int rupture_relaxed(chain *c, uint32_t e, chain_reaction *rx)
{
    dcel *d = c->d;
    uint32_t h = 2 * e, t = h + 1;
    uint32_t a = d->he[h].prev, b = d->he[h].next, cc = d->he[t].prev, dd = d->he[t].next;
    uint32_t ta = dcel_twin(a), tb = dcel_twin(b), tc = dcel_twin(cc), td = dcel_twin(dd);
    uint32_t u0 = d->he[h].origin, v0 = d->he[t].origin;
    uint32_t u1 = d->he[a].origin, u2 = d->he[td].origin, v1 = d->he[tb].origin,
             v2 = d->he[cc].origin;
    relaxed_nbhd x;
    relaxed_after(d, h, &x);
    chain_type kind = relaxed_kind(&x);
    if (hist_reserve(c, (uint32_t)x.n34)) return CHAIN_ENOMEM;

    /* names of loops on half-edges about to go move to survivors on the same loops */
    rename_loop(d, h, a), rename_loop(d, b, a), rename_loop(d, t, cc), rename_loop(d, dd, cc);
    rename_loop(d, td, ta), rename_loop(d, tb, tc);
    /* remove e */
    d->he[a].next = dd, d->he[dd].prev = a;
    d->he[cc].next = b, d->he[b].prev = cc;
    /* smooth u0: a (u1->u0) absorbs dd (u0->u2), ta absorbs td */
    uint32_t n = d->he[dd].next, p = d->he[td].prev;
    d->he[a].next = n, d->he[n].prev = a;
    d->he[ta].prev = p, d->he[p].next = ta, d->he[ta].origin = u2;
    /* smooth v0: cc (v2->v0) absorbs b (v0->v1), tc absorbs tb */
    n = d->he[b].next, p = d->he[tb].prev;
    d->he[cc].next = n, d->he[n].prev = cc;
    d->he[tc].prev = p, d->he[p].next = tc, d->he[tc].origin = v1;
    d->he[h].origin = d->he[t].origin = DCEL_NONE;
    d->he[b].origin = d->he[tb].origin = d->he[dd].origin = d->he[td].origin = DCEL_NONE;
    d->vhalf[u0] = d->vhalf[v0] = DCEL_NONE;
    if (x.f1 == DCEL_OUTER) d->vwall[u0] = 0;
    if (x.f2 == DCEL_OUTER) d->vwall[v0] = 0;
    d->vhalf[u1] = a, d->vhalf[u2] = ta, d->vhalf[v1] = tc, d->vhalf[v2] = cc;

    /* faces */
    uint32_t F = x.f3, gone = DCEL_NONE, from = 0, last = 0, moved = 0;
    uint64_t walked = 0;
    if (x.bridge) {
        walked = split_loop(d, F, a, cc);
    } else {
        F = x.s3 >= x.s4 ? x.f3 : x.f4, gone = F == x.f3 ? x.f4 : x.f3;
        /* the joined loop runs a, f4's part, cc, f3's part */
        from = gone == x.f4 ? d->he[a].next : d->he[cc].next;
        last = gone == x.f4 ? cc : a;
        walked = merge_faces(d, F, gone, from, last, &moved);
        c->hist[d->sides[gone]]--;
        d->sides[gone] = 0;
        d->live_f--;
    }
    uint32_t oldF = d->sides[F];
    set_sides(c, F, oldF, (uint32_t)x.n34);
    bool cell1 = x.f1 != DCEL_OUTER && !x.in1, cell2 = x.f2 != DCEL_OUTER && !x.in2 && x.f2 != x.f1;
    if (cell1) set_sides(c, x.f1, x.s1, (uint32_t)x.n1);
    if (cell2) set_sides(c, x.f2, x.s2, (uint32_t)x.n2);
    d->live_v -= 2;
    d->live_e -= 3;
    int walls = (x.f1 == DCEL_OUTER) + (x.f2 == DCEL_OUTER);
    c->total_sides -= 6u - (unsigned)walls;
    if (x.n34 > c->max_sides) c->max_sides = (uint32_t)x.n34;
    while (c->max_sides > 0 && c->hist[c->max_sides] == 0) /* at most 6 down: O(1) */
        c->max_sides--;

    /* statuses */
    drop(c, e, false);
    drop(c, b / 2, false);
    drop(c, dd / 2, false);
    pending pd;
    pd.n = 0;
    pending_new_edge(&pd, d, a);
    pending_new_edge(&pd, d, cc);
    for (uint32_t i = 0; i < pd.n; i++)
        recheck(c, pd.e[i]);
    if (gone != DCEL_NONE) { /* gone's identity became F's: its part of the joined loop and
                              * the loops moved (first in F's hole list) */
        recheck_loop(c, &pd, from, d->he[last].next);
        uint32_t r = d->fhole ? d->fhole[F] : DCEL_NONE;
        for (uint32_t i = 0; i < moved; i++, r = d->hole[r].next)
            recheck_whole_loop(c, &pd, d->hole[r].half);
    }
    /* (gone's edges were just rechecked; F's own matter if its count was or is small) */
    if (oldF < RELAXED_SIDES_FREE || x.n34 < RELAXED_SIDES_FREE) recheck_cell(c, &pd, F);
    if (cell1 && x.n1 < RELAXED_SIDES_FREE) recheck_cell(c, &pd, x.f1);
    if (cell2 && x.n2 < RELAXED_SIDES_FREE) recheck_cell(c, &pd, x.f2);
    if (c->len) { /* (relaxed rules refuse geometry today: kept so the tree stays exact) */
        reweigh(c, a / 2);
        reweigh(c, cc / 2);
        weights_fix(c);
    }

    c->ruptures++;
    if (kind < CHAIN_HALO)
        c->by_type[kind]++;
    else
        c->atypical[kind - CHAIN_HALO]++;
    c->relabel += walked;
    if (c->doubled_now > c->doubled_peak) c->doubled_peak = c->doubled_now;
    if (rx) {
        rx->type = kind;
        rx->edge = e;
        rx->f1 = x.f1, rx->f2 = x.f2, rx->f3 = x.f3, rx->f4 = x.f4;
        rx->s1 = x.s1, rx->s2 = x.s2, rx->s3 = x.s3, rx->s4 = x.s4;
        rx->merged = F;
        rx->merged_sides = (uint32_t)x.n34;
    }
    return 0;
}

/* One step's common end, whatever the draw law: every draw made ahead moves its prefetch one
 * ring on, then e ruptures. A failed rupture voids the draws made ahead (they assumed it). */
HOT int advance_and_rupture(chain *c, uint32_t e, bool plain)
{
    for (uint32_t i = 0; i < c->nlook; i++)
        look_advance(c, &c->look[(c->lhead + i) % AHEAD], plain);
    int rc = plain ? rupture_typical(c, e, NULL, true) : rupture(c, e, NULL);
    if (rc) c->nlook = 0;
    return rc;
}

HOT int step_uniform(chain *c, rng *r, uint64_t k, uint64_t *performed, bool plain)
{
    /* Each step's index is drawn AHEAD steps ahead (so its neighbourhood can be prefetched
     * level by level) as j ~ U[0, M) with M = |R| + slack at that time. At use, j is kept
     * if M >= |R| and j < |R|, and otherwise redrawn from U[0, |R|). j is independent of
     * everything the state depends on, so given the state the result is exactly uniform
     * on R. The draws made ahead live in the chain: the stream does not depend on how the
     * steps are split into calls. */
    uint64_t done = 0;
    int rc = 0;
    while (done < k && c->nset > 0) {
        uint64_t j = UINT64_MAX, m = 0;
        if (c->nlook) {
            j = c->look[c->lhead].j, m = c->look[c->lhead].m;
            c->lhead = (c->lhead + 1) % AHEAD;
            c->nlook--;
        }
        if (m < c->nset || j >= c->nset) j = rng_below(r, c->nset);
        uint32_t e = c->set[j];
        for (; c->nlook < AHEAD; c->nlook++) {
            look *s = &c->look[(c->lhead + c->nlook) % AHEAD];
            s->m = (uint64_t)c->nset + SLACK; /* many ruptures' worth of additions */
            s->j = rng_below(r, s->m);
            s->level = s->n = s->tlevel = 0;
        }
        rc = advance_and_rupture(c, e, plain);
        if (rc) break;
        done++;
    }
    if (performed) *performed = done;
    return rc;
}

static int step_uniform_plain(chain *c, rng *r, uint64_t k, uint64_t *performed)
{
    return step_uniform(c, r, k, performed, true);
}

static int step_uniform_general(chain *c, rng *r, uint64_t k, uint64_t *performed)
{
    return step_uniform(c, r, k, performed, false);
}

int chain_step(chain *c, rng *r, uint64_t k, uint64_t *performed)
{
    if (!c->relaxed && !c->len) return step_uniform_plain(c, r, k, performed);
    return step_uniform_general(c, r, k, performed);
}

/* ---- length-weighted selection ---- */

int chain_use_lengths(chain *c)
{
    if (!geom_present(c->d)) return CHAIN_ENOGEOM;
    if (!c->len) {
        c->len = sumtree_new(c->ne ? c->ne : 1);
        if (!c->len) return CHAIN_ENOMEM;
    }
    chain_lengths_changed(c);
    return 0;
}

void chain_lengths_changed(chain *c)
{
    if (!c->len) return;
    for (uint32_t e = 0; e < c->ne; e++)
        sumtree_put(c->len, e, weight_of(c, e));
    sumtree_rebuild(c->len);
}

double chain_length_total(const chain *c)
{
    return c->len ? sumtree_total(c->len) : 0.0;
}

/* The uniforms of one length-law draw, one per level of the tree, top first. */
static void draw_uniforms(const chain *c, rng *r, double *u)
{
    for (uint32_t j = 0, n = sumtree_depth(c->len); j < n; j++)
        u[j] = rng_uniform(r);
}

uint32_t chain_length_draw(const chain *c, rng *r)
{
    double u[SUMTREE_LEVELS_MAX];
    draw_uniforms(c, r, u);
    return sumtree_draw(c->len, u);
}

/* Tree levels a length-law draw made ahead descends one per step, the line each next one
 * reads prefetched by the step before: the bottom levels, too large to stay cached (the
 * leaves are 8 bytes per edge slot). The steps drawn ahead have two steps to spare beyond the
 * rings (look_advance prefetches LOOK_LEVELS - 2 rings from level 2 in AHEAD steps). */
#define LOOK_TREE_LEVELS 2

/* A length-law step drawn ahead: its uniforms now, and the edge they would pick in the tree
 * as it is now, found over the next steps (look_descend) and then prefetched like a uniform
 * step's from level 2. The tree's per-level draw makes that edge the one used in most
 * steps. */
static void look_length(chain *c, look *s, rng *r)
{
    uint32_t depth = sumtree_depth(c->len),
             stop = depth < LOOK_TREE_LEVELS ? depth : LOOK_TREE_LEVELS;
    const double *u = c->lu[s - c->look];
    draw_uniforms(c, r, c->lu[s - c->look]);
    uint32_t node = 0;
    for (uint32_t j = depth; j > stop; j--) /* the small top levels, cached */
        node = sumtree_descend(c->len, j, node, u[depth - j]);
    sumtree_prefetch_children(c->len, stop, node);
    s->tlevel = stop, s->tnode = node;
    s->level = s->n = 0;
}

/* One more level of a length-law draw made ahead; at the leaf, the edge's block. */
static void look_descend(const chain *c, look *s)
{
    uint32_t depth = sumtree_depth(c->len);
    const double *u = c->lu[s - c->look];
    s->tnode = sumtree_descend(c->len, s->tlevel, s->tnode, u[depth - s->tlevel]);
    if (--s->tlevel) {
        sumtree_prefetch_children(c->len, s->tlevel, s->tnode);
        return;
    }
    uint32_t e = s->tnode;
    __builtin_prefetch(&c->d->he[2 * e]);
    __builtin_prefetch(&c->pos[e]);
    s->h[0] = 2 * e, s->h[1] = 2 * e + 1, s->n = 2;
    s->level = 2;
}

int chain_step_length(chain *c, rng *r, uint64_t k, uint64_t *performed)
{
    /* As chain_step: each step's uniforms are drawn AHEAD steps ahead and its edge's
     * neighbourhood prefetched, but the edge is picked at use, from the tree as it is then
     * (the uniforms are independent of everything the state depends on, so the law is
     * exact; a prefetch of an edge the intermediate ruptures moved is wasted, never wrong). */
    uint64_t done = 0;
    int rc = 0;
    while (done < k && c->nset > 0 && sumtree_total(c->len) > 0) {
        double u[SUMTREE_LEVELS_MAX];
        if (c->nlook) {
            memcpy(u, c->lu[c->lhead], sizeof u);
            c->lhead = (c->lhead + 1) % AHEAD;
            c->nlook--;
        } else {
            draw_uniforms(c, r, u);
        }
        uint32_t e = sumtree_draw(c->len, u);
        if (c->pos[e] >= DOUBLED) { /* impossible while the weights are kept (chain_check) */
            rc = CHAIN_ENOTRUP;
            c->nlook = 0;
            break;
        }
        for (; c->nlook < AHEAD; c->nlook++)
            look_length(c, &c->look[(c->lhead + c->nlook) % AHEAD], r);
        rc = advance_and_rupture(c, e, false);
        if (rc) break;
        done++;
    }
    if (performed) *performed = done;
    return rc;
}

uint32_t chain_count(const chain *c)
{
    return c->nset;
}

bool chain_is_rupturable(const chain *c, uint32_t e)
{
    return e < c->ne && status_of(c, e) == CHAIN_RUPTURABLE;
}

uint32_t chain_edge_at(const chain *c, uint32_t i)
{
    return i < c->nset ? c->set[i] : DCEL_NONE;
}

uint32_t chain_sides_count(const chain *c, uint32_t n)
{
    return n < c->hcap ? c->hist[n] : 0;
}

void chain_get_stats(const chain *c, chain_stats *out)
{
    out->ruptures = c->ruptures;
    memcpy(out->by_type, c->by_type, sizeof c->by_type);
    memcpy(out->by_type + CHAIN_HALO, c->atypical, sizeof c->atypical);
    out->rupturable = c->nset;
    out->doubled_now = c->doubled_now;
    out->doubled_peak = c->doubled_peak;
    out->doubled_events = c->doubled_events;
    out->relabel_halves = c->relabel;
    out->total_sides = c->total_sides;
    out->max_sides = c->max_sides;
}

size_t chain_bytes(const chain *c)
{
    return sizeof *c + (size_t)c->ne * 2 * sizeof(uint32_t) + (size_t)c->hcap * 4 +
           (c->len ? sumtree_bytes(c->ne ? c->ne : 1) : 0);
}

int chain_check(const chain *c, char *msg, size_t msglen)
{
    const dcel *d = c->d;
    uint32_t ndoubled = 0, nrup = 0;
    for (uint32_t e = 0; e < c->ne; e++) {
        chain_status s = edge_status(c, e);
        if (s != status_of(c, e)) {
            snprintf(msg, msglen, "edge %u: maintained status %d, recomputed %d", e,
                     (int)status_of(c, e), (int)s);
            return -1;
        }
        if (s == CHAIN_DOUBLED) ndoubled++;
        if (s == CHAIN_RUPTURABLE) {
            nrup++;
            if (c->pos[e] >= c->nset || c->set[c->pos[e]] != e) {
                snprintf(msg, msglen, "edge %u: rupturable but not indexed", e);
                return -1;
            }
        }
    }
    for (uint32_t e = 0; c->len && e < c->ne; e++)
        if (sumtree_get(c->len, e) != weight_of(c, e)) {
            snprintf(msg, msglen, "edge %u: weight %.17g, length-weighted selection wants %.17g", e,
                     sumtree_get(c->len, e), weight_of(c, e));
            return -1;
        }
    if (nrup != c->nset || ndoubled != c->doubled_now) {
        snprintf(msg, msglen, "set size %u / doubled %u, recomputed %u / %u", c->nset,
                 c->doubled_now, nrup, ndoubled);
        return -1;
    }
    uint64_t total = 0;
    uint32_t maxs = 0;
    uint32_t *cnt = calloc(c->hcap, sizeof *cnt);
    if (!cnt) {
        snprintf(msg, msglen, "out of memory while checking");
        return -1;
    }
    int rc = 0;
    for (uint32_t f = 0; f < d->nf && !rc; f++) {
        uint32_t s = d->sides[f];
        if (!s) continue;
        if (s >= c->hcap) {
            snprintf(msg, msglen, "cell %u has %u sides, beyond the histogram", f, s);
            rc = -1;
            break;
        }
        cnt[s]++;
        total += s;
        if (s > maxs) maxs = s;
    }
    for (uint32_t n = 0; n < c->hcap && !rc; n++)
        if (cnt[n] != c->hist[n]) {
            snprintf(msg, msglen, "%u cells with %u sides, histogram says %u", cnt[n], n,
                     c->hist[n]);
            rc = -1;
        }
    free(cnt);
    if (!rc && (total != c->total_sides || maxs != c->max_sides)) {
        snprintf(msg, msglen, "total sides %llu / max %u, recomputed %llu / %u",
                 (unsigned long long)c->total_sides, c->max_sides, (unsigned long long)total, maxs);
        rc = -1;
    }
    return rc;
}

/* ---- checkpoints ---- */

void chain_export(const chain *c, chain_saved *out)
{
    memset(out, 0, sizeof *out);
    out->set = c->set;
    out->nset = c->nset;
    out->hcap = c->hcap;
    out->doubled_peak = c->doubled_peak;
    out->doubled_events = c->doubled_events;
    out->ruptures = c->ruptures;
    memcpy(out->by_type, c->by_type, sizeof out->by_type);
    out->relabel = c->relabel;
    memcpy(out->look, c->look, sizeof out->look);
    memcpy(out->lu, c->lu, sizeof out->lu);
    out->lhead = c->lhead;
    out->nlook = c->nlook;
    out->lengths = c->len != NULL;
    out->rules = chain_get_rules(c);
    memcpy(out->atypical, c->atypical, sizeof out->atypical);
}

/* Put the saved order of the set in place: it must be a permutation of the recomputed set.
 * The high bit of pos marks an edge already placed (positions are below 2^31). */
static int import_set(chain *c, const chain_saved *s, char *msg, size_t msglen)
{
    const uint32_t placed = 1u << 31;
    if (s->nset != c->nset)
        return snprintf(msg, msglen, "rupturable set of %u edges, the foam has %u", s->nset,
                        c->nset),
               -1;
    for (uint32_t i = 0; i < s->nset; i++) {
        uint32_t e = s->set[i];
        if (e >= c->ne || c->pos[e] >= DOUBLED || (c->pos[e] & placed)) {
            for (uint32_t k = 0; k < i; k++) /* undo the marks */
                c->pos[s->set[k]] &= ~placed;
            return snprintf(msg, msglen, "rupturable set entry %u: edge %u is %s", i, e,
                            e >= c->ne             ? "out of range"
                            : c->pos[e] >= DOUBLED ? "not rupturable"
                                                   : "listed twice"),
                   -1;
        }
        c->pos[e] |= placed;
    }
    for (uint32_t i = 0; i < s->nset; i++) {
        c->set[i] = s->set[i];
        c->pos[s->set[i]] = i;
    }
    return 0;
}

/* Counters: each within what the state and the others allow. */
static int import_counters(chain *c, const chain_saved *s, char *msg, size_t msglen)
{
    uint64_t types = 0, atypical = 0;
    bool over = false;
    for (int k = 0; k < 3; k++)
        over |= s->by_type[k] > s->ruptures - types, types += s->by_type[k];
    for (int k = 0; k < CHAIN_KINDS - CHAIN_HALO; k++)
        over |= s->atypical[k] > s->ruptures - types - atypical, atypical += s->atypical[k];
    if (over || types + atypical != s->ruptures || (atypical && !c->relaxed))
        return snprintf(msg, msglen,
                        "reactions by type %llu + %llu + %llu typical, %llu atypical (%s rules), "
                        "ruptures %llu",
                        (unsigned long long)s->by_type[0], (unsigned long long)s->by_type[1],
                        (unsigned long long)s->by_type[2], (unsigned long long)atypical,
                        c->relaxed ? "relaxed" : "typical", (unsigned long long)s->ruptures),
               -1;
    if (s->doubled_peak < c->doubled_now || s->doubled_events < c->doubled_now)
        return snprintf(msg, msglen,
                        "doubled-edge peak %u / exclusions %llu below the %u excluded now",
                        s->doubled_peak, (unsigned long long)s->doubled_events, c->doubled_now),
               -1;
    /* cells only grow by relabelling: a rupture relabels fewer than the half-edges there are */
    if (s->ruptures && s->relabel / s->ruptures > c->d->nh)
        return snprintf(msg, msglen, "%llu half-edges relabelled in %llu ruptures",
                        (unsigned long long)s->relabel, (unsigned long long)s->ruptures),
               -1;
    uint64_t hmax = (uint64_t)c->d->nh + 1 > HIST0 ? (uint64_t)c->d->nh + 1 : HIST0;
    if (s->hcap < c->hcap || s->hcap > hmax)
        return snprintf(msg, msglen, "histogram capacity %u (the foam needs %u, at most %llu)",
                        s->hcap, c->hcap, (unsigned long long)hmax),
               -1;
    if (s->hcap > c->hcap) {
        uint32_t *h = realloc(c->hist, (size_t)s->hcap * sizeof *h);
        if (!h) return CHAIN_ENOMEM;
        memset(h + c->hcap, 0, (size_t)(s->hcap - c->hcap) * sizeof *h);
        c->hist = h;
        c->hcap = s->hcap;
    }
    c->doubled_peak = s->doubled_peak;
    c->doubled_events = s->doubled_events;
    c->ruptures = s->ruptures;
    memcpy(c->by_type, s->by_type, sizeof c->by_type);
    memcpy(c->atypical, s->atypical, sizeof c->atypical);
    c->relabel = s->relabel;
    return 0;
}

/* The draws made ahead: the live ones within their law, every frontier inside the foam and
 * no longer than its ring allows (look_advance reads and widens it). */
static int import_looks(chain *c, const chain_saved *s, char *msg, size_t msglen)
{
    if (s->lhead >= AHEAD || s->nlook > AHEAD)
        return snprintf(msg, msglen, "draws ahead: head %u, count %u (at most %u)", s->lhead,
                        s->nlook, AHEAD),
               -1;
    for (uint32_t i = 0; i < AHEAD; i++) {
        const look *l = &s->look[i];
        uint32_t cap = l->level <= 1             ? 0
                       : l->level <= LOOK_LEVELS ? 1u << (l->level - 1)
                                                 : LOOK_MAX;
        if (l->level > LOOK_LEVELS + AHEAD || l->n > cap)
            return snprintf(msg, msglen, "draw ahead %u: ring %u with %u frontier half-edges", i,
                            l->level, l->n),
                   -1;
        for (uint32_t k = 0; k < l->n; k++)
            if (l->h[k] >= c->d->nh)
                return snprintf(msg, msglen, "draw ahead %u: frontier half-edge %u out of range", i,
                                l->h[k]),
                       -1;
        bool live = (i + AHEAD - s->lhead) % AHEAD < s->nlook;
        if (!live) continue;
        if (s->lengths) {
            for (uint32_t k = 0; k < SUMTREE_LEVELS_MAX; k++)
                if (!(s->lu[i][k] >= 0 && s->lu[i][k] < 1))
                    return snprintf(msg, msglen, "draw ahead %u: uniform %u is %.17g", i, k,
                                    s->lu[i][k]),
                           -1;
        } else if (!(l->m >= SLACK && l->m <= (uint64_t)c->ne + SLACK && l->j < l->m)) {
            return snprintf(msg, msglen, "draw ahead %u: index %llu of %llu", i,
                            (unsigned long long)l->j, (unsigned long long)l->m),
                   -1;
        }
    }
    memcpy(c->look, s->look, sizeof c->look);
    memcpy(c->lu, s->lu, sizeof c->lu);
    for (uint32_t i = 0; i < AHEAD; i++) { /* what lies past a frontier is never read: zero */
        memset(c->look[i].h + c->look[i].n, 0, (LOOK_MAX - c->look[i].n) * sizeof(uint32_t));
    }
    c->lhead = s->lhead;
    c->nlook = s->nlook;
    return 0;
}

/* The length law's prefetch descents (look_length, look_descend), against the tree rebuilt:
 * a descent stands at one of the bottom LOOK_TREE_LEVELS levels, at a node that exists. */
static int import_descents(chain *c, char *msg, size_t msglen)
{
    for (uint32_t i = 0; i < AHEAD; i++) {
        const look *l = &c->look[i];
        if (l->tlevel && (l->tlevel > LOOK_TREE_LEVELS || l->tlevel > sumtree_depth(c->len) ||
                          l->tnode >= sumtree_level_nodes(c->len, l->tlevel)))
            return snprintf(msg, msglen, "draw ahead %u: tree descent at level %u node %u", i,
                            l->tlevel, l->tnode),
                   CHAIN_ENOTRUP;
    }
    return 0;
}

int chain_import(dcel *d, const chain_saved *s, chain **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (s->rules != CHAIN_TYPICAL && s->rules != CHAIN_RELAXED)
        return snprintf(msg, msglen, "unknown rules %d", (int)s->rules), CHAIN_ENOTRUP;
    bool holes = s->rules == CHAIN_RELAXED && d->domain == DCEL_SQUARE;
    if (holes != (d->fhole != NULL))
        return snprintf(msg, msglen, "hole lists %s, the rules (%s, %s) %s them",
                        d->fhole ? "present" : "absent",
                        s->rules == CHAIN_RELAXED ? "relaxed" : "typical",
                        d->domain == DCEL_SQUARE ? "square" : "torus",
                        holes ? "need" : "have none of"),
               CHAIN_ENOTRUP;
    chain *c = chain_new_rules(d, s->rules);
    if (!c) return snprintf(msg, msglen, "out of memory for the chain"), CHAIN_ENOMEM;
    int rc = import_set(c, s, msg, msglen);
    if (!rc) rc = import_counters(c, s, msg, msglen);
    if (rc == CHAIN_ENOMEM) snprintf(msg, msglen, "out of memory for the histogram");
    if (!rc) rc = import_looks(c, s, msg, msglen);
    if (rc == -1) rc = CHAIN_ENOTRUP;
    if (!rc && s->lengths) {
        rc = chain_use_lengths(c);
        if (rc == CHAIN_ENOGEOM) snprintf(msg, msglen, "length selection without geometry");
        if (rc == CHAIN_ENOMEM) snprintf(msg, msglen, "out of memory for the length tree");
        if (!rc) rc = import_descents(c, msg, msglen);
    } else {
        for (uint32_t i = 0; i < AHEAD && !rc; i++)
            if (c->look[i].tlevel) {
                snprintf(msg, msglen, "draw ahead %u: a tree descent without the tree", i);
                rc = CHAIN_ENOTRUP;
            }
    }
    if (rc) {
        chain_free(c);
        return rc;
    }
    *out = c;
    return 0;
}

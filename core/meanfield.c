/* meanfield.c -- the mean-field Markov chain on n-gon counts (paper Sec. 3, docs/models.md §2).
 *
 * State: L3 kept apart; side counts 4..67 (nearly all cells) in a fixed dense store of
 * weights n*L_n with block sums (a draw scans at most 8 blocks and 8 entries, an update is
 * two additions); every larger side count present has a slot holding (n, L_n) in a Fenwick
 * tree of weights, so a draw costs O(log slots) there. A draw from Q~ picks dense or sparse
 * by total weight; a draw from Q is "3 with weight 3*L3, else Q~". Slots are recycled when
 * L_n drops to zero, so memory follows the number of distinct side counts present, not N
 * or 6N.
 * The face-merge pair is drawn from its exact conditional law given (s1,s2) != (3,3), so a
 * step costs the same when almost every cell is a 3-gon. */
#include "meanfield.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dcel.h"
#include "rng.h"
#include "voronoi.h"

#define MF_SLOT_DIRECT 256 /* side counts below this are indexed directly, above by hash */
#define MF_SLOTS0 64       /* initial slot capacity (power of two) */
#define MF_NO_SLOT UINT32_MAX
#define MF_DENSE_SIDES 64 /* side counts 4 .. 4+MF_DENSE_SIDES-1 live in the dense store */
#define MF_DMAX (4 + MF_DENSE_SIDES) /* first side count of the sparse (slot) store */
#define MF_DBLK 8                    /* dense entries per block sum */

struct meanfield {
    model base;
    rng *r;
    uint64_t N;        /* initial cells */
    uint64_t ruptures; /* done */
    uint64_t cells;    /* sum L_n */
    uint64_t c4;       /* sum_{n>=4} L_n */
    uint64_t L3;
    uint64_t sides; /* sum n L_n */
    uint64_t wt;    /* sum_{n>=4} n L_n = wd + ws */
    uint64_t wd;    /* dense store's total weight */
    uint64_t ws;    /* sparse store's (the Fenwick tree's) total weight */
    /* dense store: index i holds side count 4 + i */
    uint64_t dcnt[MF_DENSE_SIDES];
    uint64_t dw[MF_DENSE_SIDES];             /* weights (4 + i) * dcnt[i] */
    uint64_t dblk[MF_DENSE_SIDES / MF_DBLK]; /* block sums of dw */
    uint32_t dlive;                          /* dense entries with a nonzero count */
    /* slots */
    uint32_t cap, used; /* capacity (power of two), high-water mark */
    uint64_t *side;     /* slot -> n (0 when free) */
    uint64_t *count;    /* slot -> L_n */
    uint64_t *fen;      /* Fenwick tree, 1-based, cap entries */
    uint32_t *freel;    /* free slots below used */
    uint32_t nfree;
    uint32_t nlive; /* slots with L_n > 0 */
    /* index side -> slot */
    uint32_t dense[MF_SLOT_DIRECT];
    uint64_t *hkey; /* open addressing, key 0 = empty */
    uint32_t *hval;
    uint32_t hcap, hn;
    uint64_t max_side; /* cached max{n: L_n > 0}; valid when max_ok */
    bool max_ok;
    bool absorbed;
};

static const char *const mf_presets[] = {"hex", "voronoi", "custom", NULL};

static const model_option_spec mf_options[] = {
    {"histogram", MODEL_OPT_HISTOGRAM, 3, (double)MF_SIDES_MAX, NULL, NULL,
     "preset custom: initial counts, side number -> integer count"},
};

/* ---- slot index ---- */

static uint64_t hash64(uint64_t x)
{
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return x;
}

static uint32_t index_get(const meanfield *s, uint64_t n)
{
    if (n < MF_SLOT_DIRECT) return s->dense[n];
    if (!s->hcap) return MF_NO_SLOT;
    for (uint32_t i = (uint32_t)hash64(n) & (s->hcap - 1);; i = (i + 1) & (s->hcap - 1)) {
        if (s->hkey[i] == n) return s->hval[i];
        if (s->hkey[i] == 0) return MF_NO_SLOT;
    }
}

static int hash_grow(meanfield *s)
{
    uint32_t ncap = s->hcap ? 2 * s->hcap : 64;
    uint64_t *k = calloc(ncap, sizeof *k);
    uint32_t *v = malloc(ncap * sizeof *v);
    if (!k || !v) {
        free(k);
        free(v);
        return MODEL_ENOMEM;
    }
    for (uint32_t j = 0; j < s->hcap; j++) {
        if (!s->hkey[j]) continue;
        uint32_t i = (uint32_t)hash64(s->hkey[j]) & (ncap - 1);
        while (k[i])
            i = (i + 1) & (ncap - 1);
        k[i] = s->hkey[j];
        v[i] = s->hval[j];
    }
    free(s->hkey);
    free(s->hval);
    s->hkey = k;
    s->hval = v;
    s->hcap = ncap;
    return MODEL_OK;
}

static int index_put(meanfield *s, uint64_t n, uint32_t slot)
{
    if (n < MF_SLOT_DIRECT) {
        s->dense[n] = slot;
        return MODEL_OK;
    }
    if (2 * (s->hn + 1) > s->hcap && hash_grow(s)) return MODEL_ENOMEM; /* load <= 1/2 */
    uint32_t i = (uint32_t)hash64(n) & (s->hcap - 1);
    while (s->hkey[i])
        i = (i + 1) & (s->hcap - 1);
    s->hkey[i] = n;
    s->hval[i] = slot;
    s->hn++;
    return MODEL_OK;
}

static void index_del(meanfield *s, uint64_t n)
{
    if (n < MF_SLOT_DIRECT) {
        s->dense[n] = MF_NO_SLOT;
        return;
    }
    uint32_t mask = s->hcap - 1, i = (uint32_t)hash64(n) & mask;
    while (s->hkey[i] != n)
        i = (i + 1) & mask;
    /* backward-shift deletion keeps probe chains intact without tombstones */
    for (uint32_t j = (i + 1) & mask; s->hkey[j]; j = (j + 1) & mask) {
        uint32_t home = (uint32_t)hash64(s->hkey[j]) & mask;
        if (((j - home) & mask) >= ((j - i) & mask)) {
            s->hkey[i] = s->hkey[j];
            s->hval[i] = s->hval[j];
            i = j;
        }
    }
    s->hkey[i] = 0;
    s->hn--;
}

/* ---- Fenwick tree over slot weights ---- */

static void fen_add(meanfield *s, uint32_t slot, int64_t dw)
{
    for (uint32_t i = slot + 1; i <= s->cap; i += i & (0u - i))
        s->fen[i - 1] += (uint64_t)dw;
}

/* The slot whose cumulative weight interval contains u, for u < s->ws. */
static uint32_t fen_find(const meanfield *s, uint64_t u)
{
    assert(u < s->ws);
    uint32_t pos = 0; /* cap is a power of two, so pos + step < cap: no bounds test */
    for (uint32_t step = s->cap >> 1; step; step >>= 1) {
        uint64_t w = s->fen[pos + step - 1];
        bool right = w <= u; /* data-dependent: keep it branch-free (cmov) */
        pos = right ? pos + step : pos;
        u = right ? u - w : u;
    }
    assert(pos < s->used && s->count[pos] > 0);
    return pos;
}

static void fen_rebuild(meanfield *s)
{
    memset(s->fen, 0, s->cap * sizeof *s->fen);
    for (uint32_t i = 0; i < s->used; i++)
        s->fen[i] = s->side[i] * s->count[i];
    for (uint32_t i = 1; i <= s->cap; i++) {
        uint32_t j = i + (i & (0u - i));
        if (j <= s->cap) s->fen[j - 1] += s->fen[i - 1];
    }
}

/* The largest slot capacity a chain with `used` slots can hold: the capacity doubles only once
 * used is within 2 of it (a new slot, or a step's 3, with under 3 free), so it never passes
 * 2 (used + 2). A checkpoint claiming more is refused (it would size the arrays, not its data). */
static uint64_t slots_cap_max(uint64_t used)
{
    return 2 * (used + 2) > MF_SLOTS0 ? 2 * (used + 2) : MF_SLOTS0;
}

static int slots_grow(meanfield *s)
{
    if (s->cap >= (1u << 30)) return MODEL_ENOMEM;
    uint32_t ncap = s->cap ? 2 * s->cap : MF_SLOTS0;
    uint64_t *side = realloc(s->side, ncap * sizeof *side);
    if (side) s->side = side;
    uint64_t *count = realloc(s->count, ncap * sizeof *count);
    if (count) s->count = count;
    uint64_t *fen = realloc(s->fen, ncap * sizeof *fen);
    if (fen) s->fen = fen;
    uint32_t *freel = realloc(s->freel, ncap * sizeof *freel);
    if (freel) s->freel = freel;
    if (!side || !count || !fen || !freel) return MODEL_ENOMEM; /* old arrays still valid */
    s->cap = ncap;
    fen_rebuild(s);
    return MODEL_OK;
}

/* ---- counts ---- */

/* Add k cells of n sides. Fails only on allocation (state unchanged). */
static int mf_add(meanfield *s, uint64_t n, uint64_t k)
{
    assert(n >= 3);
    if (n == 3) {
        s->L3 += k;
    } else if (n < MF_DMAX) {
        uint32_t i = (uint32_t)(n - 4);
        s->dlive += s->dcnt[i] == 0;
        s->dcnt[i] += k;
        s->dw[i] += n * k;
        s->dblk[i / MF_DBLK] += n * k;
        s->wd += n * k;
    } else {
        uint32_t slot = index_get(s, n);
        if (slot == MF_NO_SLOT) {
            if (s->nfree) {
                slot = s->freel[--s->nfree];
            } else {
                if (s->used == s->cap && slots_grow(s)) return MODEL_ENOMEM;
                slot = s->used++;
            }
            if (index_put(s, n, slot)) {
                if (slot == s->used - 1)
                    s->used--;
                else
                    s->freel[s->nfree++] = slot;
                return MODEL_ENOMEM;
            }
            s->side[slot] = n;
            s->count[slot] = 0;
            s->nlive++;
        }
        s->count[slot] += k;
        fen_add(s, slot, (int64_t)(n * k));
        s->ws += n * k;
    }
    if (n > 3) {
        s->wt += n * k;
        s->c4 += k;
    }
    s->cells += k;
    s->sides += n * k;
    if (s->max_ok && n > s->max_side) s->max_side = n;
    return MODEL_OK;
}

/* Remove one cell of n >= 4 sides (one must exist). Can't fail. */
static uint64_t mf_remove(meanfield *s, uint64_t n)
{
    assert(n >= 4);
    bool gone;
    if (n < MF_DMAX) {
        uint32_t i = (uint32_t)(n - 4);
        assert(s->dcnt[i] > 0);
        s->dcnt[i]--;
        s->dw[i] -= n;
        s->dblk[i / MF_DBLK] -= n;
        s->wd -= n;
        gone = s->dcnt[i] == 0;
        s->dlive -= gone;
    } else {
        uint32_t slot = index_get(s, n);
        assert(slot != MF_NO_SLOT && s->count[slot] > 0);
        s->count[slot]--;
        fen_add(s, slot, -(int64_t)n);
        s->ws -= n;
        gone = s->count[slot] == 0;
        if (gone) { /* recycle the slot: memory follows distinct sides */
            index_del(s, n);
            s->side[slot] = 0;
            s->freel[s->nfree++] = slot;
            s->nlive--;
        }
    }
    s->wt -= n;
    s->c4--;
    s->cells--;
    s->sides -= n;
    if (gone && n == s->max_side) s->max_ok = false;
    return n;
}

static void mf_remove3(meanfield *s)
{
    assert(s->L3 > 0);
    s->L3--;
    s->cells--;
    s->sides -= 3;
    if (s->L3 == 0 && s->max_side == 3) s->max_ok = false;
}

/* The side count n >= 4 whose cumulative weight interval contains u < s->wt. */
static uint64_t draw4(const meanfield *s, uint64_t u)
{
    assert(u < s->wt);
    if (u >= s->wd) return s->side[fen_find(s, u - s->wd)];
    uint32_t b = 0; /* block sums, then entries: at most 8 + 8 steps */
    while (u >= s->dblk[b])
        u -= s->dblk[b++];
    uint32_t i = b * MF_DBLK;
    while (u >= s->dw[i])
        u -= s->dw[i++];
    assert(i < MF_DENSE_SIDES && s->dcnt[i] > 0);
    return 4 + i;
}

/* Draw a side count from Q~ (n >= 4, weight n L_n) and remove that cell. Requires wt > 0. */
static uint64_t draw_remove_tree(meanfield *s)
{
    return mf_remove(s, draw4(s, rng_below(s->r, s->wt)));
}

static bool mf_is_absorbing(const meanfield *s)
{
    return s->c4 < 3 || s->cells < 4;
}

/* Draw s2 from Q on the current pool (3 with weight 3 L3, else the tree) and remove it. */
static uint64_t draw_remove_q(meanfield *s)
{
    uint64_t u = rng_below(s->r, 3 * s->L3 + s->wt);
    if (u < 3 * s->L3) {
        mf_remove3(s);
        return 3;
    }
    return mf_remove(s, draw4(s, u - 3 * s->L3));
}

/* One rupture (docs/models.md §2); the reactants go to trace[0..3] = (nu1, nu2, s1, s2) if trace is
 * not NULL. The face pair comes from the paper's rejection loop while 3-gons hold under half
 * the sides (at most 4/3 rounds expected, two 32-bit draws a round), else from the exact
 * conditional law (one wide draw, bounded as p3 -> 1); literal forces the loop (the tests'
 * reference). Same law either way. Fails only on allocation, before any change is made. */
static int mf_rupture(meanfield *s, uint64_t *trace, bool literal)
{
    /* products can need up to three new slots: make room first so no step half-applies */
    if (s->used + 3 > s->cap && s->nfree < 3 && slots_grow(s)) return MODEL_ENOMEM;
    while (2 * (s->hn + 3) > s->hcap)
        if (hash_grow(s)) return MODEL_ENOMEM;

    uint64_t nu1 = draw_remove_tree(s); /* steps 1-2: edge-merge cells from Q~ */
    uint64_t nu2 = draw_remove_tree(s);
    uint64_t s1, s2;
    if (literal || 6 * s->L3 < 3 * s->L3 + s->wt) { /* p3 < 1/2 */
        for (;;) { /* steps 3-4 as written: on (3,3) put s1 back and redraw both */
            s1 = draw_remove_q(s);
            uint64_t u = rng_below(s->r, 3 * s->L3 + s->wt);
            bool three = u < 3 * s->L3;
            if (s1 == 3 && three) {
                int rc = mf_add(s, 3, 1); /* 3-gons need no slot: cannot fail */
                assert(rc == MODEL_OK);
                (void)rc;
                continue;
            }
            if (three) {
                mf_remove3(s);
                s2 = 3;
            } else {
                s2 = mf_remove(s, draw4(s, u - 3 * s->L3));
            }
            break;
        }
    } else {
        /* (s1, s2) from Q then Q, conditioned on (s1, s2) != (3,3):
         * P(s1 = 3, ok) ~ 3 L3 (W - 3 - 3 (L3 - 1)),  P(s1 = i >= 4, ok) ~ i L_i (W - 3). */
        uint64_t W = 3 * s->L3 + s->wt;
        rng_u128 a = s->L3 ? (rng_u128)(3 * s->L3) * (W - 3 - 3 * (s->L3 - 1)) : 0;
        rng_u128 b = (rng_u128)s->wt * (W - 3);
        if (rng_below128(s->r, a + b) < a) {
            s1 = 3;
            mf_remove3(s);
            s2 = draw_remove_tree(s); /* s2 != 3 given s1 = 3 */
        } else {
            s1 = draw_remove_tree(s);
            s2 = draw_remove_q(s);
        }
    }
    /* step 5: room was reserved above, so these cannot fail */
    int rc = mf_add(s, s1 + s2 - 4, 1);
    rc |= mf_add(s, nu1 - 1, 1);
    rc |= mf_add(s, nu2 - 1, 1);
    assert(rc == MODEL_OK);
    (void)rc;
    s->ruptures++;
    if (trace) {
        trace[0] = nu1;
        trace[1] = nu2;
        trace[2] = s1;
        trace[3] = s2;
    }
    return MODEL_OK;
}

int mf_rupture_traced(model *m, uint64_t trace[4], bool literal)
{
    meanfield *s = (meanfield *)m;
    if (mf_is_absorbing(s)) return MODEL_EINVAL;
    return mf_rupture(s, trace, literal);
}

/* ---- model methods ---- */

size_t mf_mem_estimate(const model_params *p)
{
    /* independent of N: the slot store starts small and follows distinct sides; the
     * voronoi preset builds (and frees) a diagram first, VOR_PEAK_BYTES_PER_SITE */
    size_t base =
        sizeof(meanfield) + MF_SLOTS0 * (3 * sizeof(uint64_t) + sizeof(uint32_t)) + 64 * 12;
    if (strcmp(p->preset, "voronoi") == 0) base += (size_t)p->cells * VOR_PEAK_BYTES_PER_SITE;
    return base;
}

/* Initial counts from the clipped Voronoi diagram of N uniform sites, drawn from s->r (the
 * chain then continues on the same stream). The diagram is freed before returning. */
static int add_voronoi(meanfield *s, uint64_t N, model_error *err)
{
    dcel *d = NULL;
    char msg[200];
    int rc = vor_generate_rng((uint32_t)N, s->r, DCEL_SQUARE, false, &d, msg, sizeof msg);
    if (rc) return model_error_set(err, rc, "voronoi: %s", msg);
    for (uint32_t f = 0; f < d->nf && !rc; f++)
        if (d->sides[f]) rc = mf_add(s, d->sides[f], 1);
    dcel_free(d);
    return rc ? model_error_set(err, MODEL_ENOMEM, "out of memory") : MODEL_OK;
}

/* The checks of params create makes before it allocates (a request gets 422 for them), and
 * the cells N they give. */
static int mf_size(const model_params *p, uint64_t *cells, model_error *err)
{
    const char *preset = p->preset;
    const model_option_value *hist = model_params_get(p, "histogram");
    if (strcmp(preset, "custom") == 0 && !hist)
        return model_error_set(err, MODEL_EINVAL, "preset 'custom' needs a 'histogram'");
    if (strcmp(preset, "custom") != 0 && hist)
        return model_error_set(err, MODEL_EINVAL, "'histogram' is only for preset 'custom'");
    if (p->seed > RNG_SEED_MAX)
        return model_error_set(err, MODEL_EINVAL, "seed must be in [0, %llu]", RNG_SEED_MAX);

    uint64_t N = p->cells;
    if (hist) {
        uint64_t total = 0, sides = 0;
        for (size_t i = 0; i < hist->u.h.n; i++) {
            double c = hist->u.h.v[i].count;
            if (c != floor(c) || c > (double)MF_CELLS_MAX)
                return model_error_set(err, MODEL_EINVAL,
                                       "histogram counts must be integers <= %llu",
                                       (unsigned long long)MF_CELLS_MAX);
            total += (uint64_t)c;
            sides += (uint64_t)c * (uint64_t)hist->u.h.v[i].sides;
            if (total > MF_CELLS_MAX || sides > MF_SIDES_MAX)
                return model_error_set(
                    err, MODEL_ELIMIT, "histogram exceeds %llu cells or %llu sides",
                    (unsigned long long)MF_CELLS_MAX, (unsigned long long)MF_SIDES_MAX);
        }
        if (N && N != total)
            return model_error_set(err, MODEL_EINVAL, "cells = %llu but the histogram holds %llu",
                                   (unsigned long long)N, (unsigned long long)total);
        N = total;
    }
    if (N < 1 || N > MF_CELLS_MAX)
        return model_error_set(err, MODEL_EINVAL, "cells must be in [1, %llu]",
                               (unsigned long long)MF_CELLS_MAX);
    if (strcmp(preset, "voronoi") == 0 && N > VOR_CELLS_MAX)
        return model_error_set(err, MODEL_ELIMIT, "preset 'voronoi' takes at most %u cells",
                               VOR_CELLS_MAX);
    *cells = N;
    return MODEL_OK;
}

static int mf_check(const model_params *p, model_error *err)
{
    uint64_t N;
    return mf_size(p, &N, err);
}

static int mf_create(const model_params *p, model **out, model_error *err)
{
    const model_option_value *hist = model_params_get(p, "histogram");
    bool voronoi = strcmp(p->preset, "voronoi") == 0;
    uint64_t N;
    int src = mf_size(p, &N, err);
    if (src) return src;

    meanfield *s = calloc(1, sizeof *s);
    if (!s) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    s->base.cls = &meanfield_class;
    for (int i = 0; i < MF_SLOT_DIRECT; i++)
        s->dense[i] = MF_NO_SLOT;
    s->max_ok = true;
    s->N = N;
    s->r = rng_alloc(p->seed);
    int rc = s->r ? slots_grow(s) : MODEL_ENOMEM;
    if (!rc && hist) {
        for (size_t i = 0; i < hist->u.h.n && !rc; i++)
            if (hist->u.h.v[i].count > 0)
                rc = mf_add(s, (uint64_t)hist->u.h.v[i].sides, (uint64_t)hist->u.h.v[i].count);
    } else if (!rc && voronoi) {
        rc = add_voronoi(s, N, err);
        if (rc) {
            mf_free(&s->base);
            return rc;
        }
    } else if (!rc) {
        rc = mf_add(s, 6, N); /* hex: the ordered start, all 6-gons */
    }
    if (rc) {
        mf_free(&s->base);
        return model_error_set(err, MODEL_ENOMEM, "out of memory");
    }
    s->absorbed = mf_is_absorbing(s);
    *out = &s->base;
    return MODEL_OK;
}

void mf_free(model *m)
{
    meanfield *s = (meanfield *)m;
    if (!s) return;
    rng_free(s->r);
    free(s->side);
    free(s->count);
    free(s->fen);
    free(s->freel);
    free(s->hkey);
    free(s->hval);
    free(s);
}

#define MF_CANCEL_EVERY 4096 /* ruptures between two polls of req->cancel */

int mf_step(model *m, const model_step_req *req, model_step_result *res, model_error *err)
{
    meanfield *s = (meanfield *)m;
    uint64_t k = req->ruptures;
    res->stop = MODEL_STOP_DONE;
    if (req->until_time >= 0) {
        uint64_t kt = model_ruptures_until(s->N, s->ruptures, req->until_time);
        if (kt <= k) {
            k = kt;
            res->stop = MODEL_STOP_TIME;
        }
    }
    for (uint64_t i = 0; i < k; i++) {
        /* a rupture costs well under a microsecond: polling every MF_CANCEL_EVERY of them
         * stays far inside MODEL_CANCEL_POLL_MS */
        if (i % MF_CANCEL_EVERY == 0 && req->cancel && atomic_load(req->cancel)) {
            res->stop = MODEL_STOP_CANCELLED;
            return MODEL_OK;
        }
        if (mf_is_absorbing(s)) {
            s->absorbed = true;
            res->stop = MODEL_STOP_ABSORBED;
            return MODEL_OK;
        }
        if (mf_rupture(s, NULL, false))
            return model_error_set(err, MODEL_ENOMEM, "out of memory after %llu ruptures",
                                   (unsigned long long)res->performed);
        res->performed++;
    }
    s->absorbed = mf_is_absorbing(s);
    if (s->absorbed && res->stop == MODEL_STOP_DONE && res->performed < req->ruptures)
        res->stop = MODEL_STOP_ABSORBED;
    return MODEL_OK;
}

uint64_t mf_max_sides(const model *m)
{
    meanfield *s = (meanfield *)m; /* the cache is refreshed lazily: O(slots) once per miss */
    if (!s->max_ok) {
        uint64_t mx = s->L3 ? 3 : 0;
        for (uint32_t i = 0; i < MF_DENSE_SIDES; i++)
            if (s->dcnt[i]) mx = 4 + i;
        for (uint32_t i = 0; i < s->used; i++)
            if (s->count[i] && s->side[i] > mx) mx = s->side[i];
        s->max_side = mx;
        s->max_ok = true;
    }
    return s->max_side;
}

static void mf_summary(const model *m, model_summary *o)
{
    const meanfield *s = (const meanfield *)m;
    o->initial_cells = s->N;
    o->cells = (double)s->cells;
    o->ruptures = s->ruptures;
    o->time = (double)s->ruptures / (double)s->N;
    o->absorbed = mf_is_absorbing(s);
    o->total_sides = (double)s->sides;
    o->max_sides = (double)mf_max_sides(m);
    o->gel_fraction = s->sides ? o->max_sides / (double)s->sides : 0;
    o->integral = true;
}

static int cmp_entry(const void *a, const void *b)
{
    const model_hist_entry *x = a, *y = b;
    return (x->sides > y->sides) - (x->sides < y->sides);
}

static int mf_histogram(const model *m, model_hist *h, model_error *err)
{
    const meanfield *s = (const meanfield *)m;
    int rc = s->L3 ? model_hist_push(h, 3, (double)s->L3) : MODEL_OK;
    for (uint32_t i = 0; i < MF_DENSE_SIDES && !rc; i++)
        if (s->dcnt[i]) rc = model_hist_push(h, 4 + i, (double)s->dcnt[i]);
    for (uint32_t i = 0; i < s->used && !rc; i++)
        if (s->count[i]) rc = model_hist_push(h, (int64_t)s->side[i], (double)s->count[i]);
    if (rc) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    qsort(h->v, h->n, sizeof *h->v, cmp_entry);
    return MODEL_OK;
}

uint64_t mf_count(const model *m, uint64_t n)
{
    const meanfield *s = (const meanfield *)m;
    if (n == 3) return s->L3;
    if (n < 3) return 0;
    if (n < MF_DMAX) return s->dcnt[n - 4];
    uint32_t slot = index_get(s, n);
    return slot == MF_NO_SLOT ? 0 : s->count[slot];
}

static size_t mf_diagnostics(const model *m, model_field *out, size_t cap)
{
    const meanfield *s = (const meanfield *)m;
    model_field f[] = {
        {.name = "distinct_sides",
         .type = MODEL_FIELD_INT,
         .u.i = s->nlive + s->dlive + (s->L3 > 0)},
        {.name = "cells_4plus", .type = MODEL_FIELD_INT, .u.i = (int64_t)s->c4},
    };
    size_t n = sizeof f / sizeof f[0];
    for (size_t i = 0; i < n && i < cap; i++)
        out[i] = f[i];
    return n;
}

size_t mf_mem_usage(const model *m)
{
    const meanfield *s = (const meanfield *)m;
    return sizeof *s + rng_state_size(s->r) +
           (size_t)s->cap * (3 * sizeof(uint64_t) + sizeof(uint32_t)) +
           (size_t)s->hcap * (sizeof(uint64_t) + sizeof(uint32_t));
}

/* ---- checkpoints ----
 * Payload v1: u64 version, N, m, L3, the 64 dense counts, cap, used, then side and count of
 * every slot below used, nfree and the free list, then the RNG state (u64 length, bytes).
 * The slot order and the free list are saved as they are, not rebuilt from the histogram:
 * a draw walks the slots in index order, so only the same layout steps bit for bit. Every
 * derived sum (weights, block sums, Fenwick tree, index) is recomputed on load. */

#define MF_CKPT_VERSION 1

static int mf_save(const model *m, model_buf *b, model_error *err)
{
    (void)err;
    const meanfield *s = (const meanfield *)m;
    uint64_t head[] = {MF_CKPT_VERSION, s->N, s->ruptures, s->L3};
    int rc = MODEL_OK;
    for (size_t i = 0; i < sizeof head / sizeof head[0] && !rc; i++)
        rc = model_buf_put_u64(b, head[i]);
    for (uint32_t i = 0; i < MF_DENSE_SIDES && !rc; i++)
        rc = model_buf_put_u64(b, s->dcnt[i]);
    rc = rc ? rc : model_buf_put_u64(b, s->cap);
    rc = rc ? rc : model_buf_put_u64(b, s->used);
    for (uint32_t i = 0; i < s->used && !rc; i++) {
        rc = model_buf_put_u64(b, s->side[i]);
        rc = rc ? rc : model_buf_put_u64(b, s->count[i]);
    }
    rc = rc ? rc : model_buf_put_u64(b, s->nfree);
    for (uint32_t i = 0; i < s->nfree && !rc; i++)
        rc = model_buf_put_u64(b, s->freel[i]);
    size_t rlen = rng_state_size(s->r);
    unsigned char st[256];
    if (!rc && rlen > sizeof st) return MODEL_ENOTSUP;
    rng_save(s->r, st);
    rc = rc ? rc : model_buf_put_u64(b, rlen);
    rc = rc ? rc : model_buf_append(b, (const char *)st, rlen);
    return rc;
}

/* Read u64 fields into v[0..n); a message naming field on truncation. */
static int mf_get(model_reader *r, uint64_t *v, size_t n, const char *field, model_error *err)
{
    for (size_t i = 0; i < n; i++)
        if (model_get_u64(r, &v[i]))
            return model_error_set(err, MODEL_EINVAL, "truncated in %s", field);
    return MODEL_OK;
}

/* The slots of a checkpoint: sizes, each slot's side and count, the free list. */
static int mf_load_slots(meanfield *s, model_reader *r, uint64_t *cells, model_error *err)
{
    uint64_t cu[2], nfree;
    if (mf_get(r, cu, 2, "slot sizes", err)) return MODEL_EINVAL;
    if (cu[0] < MF_SLOTS0 || cu[0] > (1u << 30) || (cu[0] & (cu[0] - 1)) || cu[1] > cu[0] ||
        cu[0] > slots_cap_max(cu[1]) || cu[1] > r->left / 16)
        return model_error_set(err, MODEL_EINVAL,
                               "slot capacity %llu / used %llu (capacity a power of two in "
                               "[%u, 2^30] and at most 2 (used + 2); used at most that, each "
                               "slot 16 bytes of the %zu left)",
                               (unsigned long long)cu[0], (unsigned long long)cu[1], MF_SLOTS0,
                               r->left);
    while (s->cap < cu[0])
        if (slots_grow(s)) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    s->used = (uint32_t)cu[1];
    for (uint32_t i = 0; i < s->used; i++) {
        uint64_t sc[2];
        if (mf_get(r, sc, 2, "slots", err)) return MODEL_EINVAL;
        s->side[i] = sc[0];
        s->count[i] = sc[1];
        if (sc[0] == 0 && sc[1] == 0) continue; /* a free slot */
        if (sc[0] < MF_DMAX || sc[0] > MF_SIDES_MAX || sc[1] == 0 || sc[1] > MF_CELLS_MAX ||
            sc[1] > (MF_SIDES_MAX - s->ws) / sc[0] || index_get(s, sc[0]) != MF_NO_SLOT)
            return model_error_set(err, MODEL_EINVAL,
                                   "slot %u holds %llu cells of %llu sides (sides in [%u, %llu], "
                                   "distinct, counts in [1, %llu], sides in all)",
                                   i, (unsigned long long)sc[1], (unsigned long long)sc[0], MF_DMAX,
                                   (unsigned long long)MF_SIDES_MAX,
                                   (unsigned long long)MF_CELLS_MAX);
        if (sc[0] >= MF_SLOT_DIRECT && 2 * (s->hn + 1) > s->hcap && hash_grow(s))
            return model_error_set(err, MODEL_ENOMEM, "out of memory");
        index_put(s, sc[0], i);
        s->nlive++;
        *cells += sc[1];
        s->ws += sc[0] * sc[1];
        if (*cells > MF_CELLS_MAX)
            return model_error_set(err, MODEL_EINVAL, "slot %u: over %llu cells", i,
                                   (unsigned long long)MF_CELLS_MAX);
    }
    if (mf_get(r, &nfree, 1, "free list", err)) return MODEL_EINVAL;
    if (nfree != s->used - s->nlive)
        return model_error_set(err, MODEL_EINVAL, "free list of %llu slots, %u slots are free",
                               (unsigned long long)nfree, s->used - s->nlive);
    for (uint32_t i = 0; i < nfree; i++) {
        uint64_t f;
        if (mf_get(r, &f, 1, "free list", err)) return MODEL_EINVAL;
        bool listed = false;
        for (uint32_t k = 0; k < s->nfree && !listed; k++)
            listed = s->freel[k] == f;
        if (f >= s->used || s->side[f] != 0 || listed)
            return model_error_set(err, MODEL_EINVAL,
                                   "free list entry %u names slot %llu (not a free slot, or twice)",
                                   i, (unsigned long long)f);
        s->freel[s->nfree++] = (uint32_t)f;
    }
    fen_rebuild(s);
    return MODEL_OK;
}

static int mf_load_state(meanfield *s, model_reader *r, model_error *err)
{
    uint64_t head[4];
    if (mf_get(r, head, 4, "header", err)) return MODEL_EINVAL;
    if (head[0] != MF_CKPT_VERSION)
        return model_error_set(err, MODEL_EINVAL, "payload version %llu unknown (reads %d)",
                               (unsigned long long)head[0], MF_CKPT_VERSION);
    s->N = head[1];
    s->ruptures = head[2];
    s->L3 = head[3];
    if (s->N < 1 || s->N > MF_CELLS_MAX || s->ruptures > s->N || s->L3 > MF_CELLS_MAX)
        return model_error_set(err, MODEL_EINVAL,
                               "N = %llu, ruptures = %llu, L3 = %llu (N in [1, %llu], "
                               "ruptures <= N)",
                               (unsigned long long)s->N, (unsigned long long)s->ruptures,
                               (unsigned long long)s->L3, (unsigned long long)MF_CELLS_MAX);
    uint64_t cells = s->L3;
    if (mf_get(r, s->dcnt, MF_DENSE_SIDES, "dense counts", err)) return MODEL_EINVAL;
    for (uint32_t i = 0; i < MF_DENSE_SIDES; i++) {
        uint64_t c = s->dcnt[i], n = 4 + i;
        if (c > MF_CELLS_MAX)
            return model_error_set(err, MODEL_EINVAL, "count of %llu-gons is %llu (over %llu)",
                                   (unsigned long long)n, (unsigned long long)c,
                                   (unsigned long long)MF_CELLS_MAX);
        cells += c;
        s->dlive += c > 0;
        s->dw[i] = n * c;
        s->dblk[i / MF_DBLK] += n * c;
        s->wd += n * c;
        s->c4 += c;
    }
    int rc = mf_load_slots(s, r, &cells, err);
    if (rc) return rc;
    for (uint32_t i = 0; i < s->used; i++)
        s->c4 += s->count[i];
    s->wt = s->wd + s->ws;
    s->cells = cells;
    s->sides = 3 * s->L3 + s->wt;
    if (cells + s->ruptures != s->N)
        return model_error_set(err, MODEL_EINVAL,
                               "%llu cells after %llu ruptures of N = %llu (a rupture removes "
                               "one cell)",
                               (unsigned long long)cells, (unsigned long long)s->ruptures,
                               (unsigned long long)s->N);
    uint64_t rlen;
    unsigned char st[256];
    if (mf_get(r, &rlen, 1, "rng", err)) return MODEL_EINVAL;
    if (rlen != rng_state_size(s->r) || model_get_bytes(r, st, rlen))
        return model_error_set(err, MODEL_EINVAL, "rng state of %llu bytes (expected %zu)",
                               (unsigned long long)rlen, rng_state_size(s->r));
    if (rng_load(s->r, st, rlen))
        return model_error_set(err, MODEL_EINVAL, "rng state is none the generator reaches");
    if (r->left)
        return model_error_set(err, MODEL_EINVAL, "%zu bytes after the rng state", r->left);
    s->max_ok = false;
    s->absorbed = mf_is_absorbing(s);
    return MODEL_OK;
}

static int mf_load(const void *data, size_t len, model **out, model_error *err)
{
    meanfield *s = calloc(1, sizeof *s);
    if (!s) return model_error_set(err, MODEL_ENOMEM, "out of memory");
    s->base.cls = &meanfield_class;
    for (int i = 0; i < MF_SLOT_DIRECT; i++)
        s->dense[i] = MF_NO_SLOT;
    s->r = rng_alloc(0);
    model_reader r = {data, len};
    int rc = s->r ? mf_load_state(s, &r, err) : model_error_set(err, MODEL_ENOMEM, "out of memory");
    if (rc) {
        mf_free(&s->base);
        return rc;
    }
    *out = &s->base;
    return MODEL_OK;
}

const model_class meanfield_class = {
    .name = "meanfield",
    .presets = mf_presets,
    .options = mf_options,
    .noptions = sizeof mf_options / sizeof mf_options[0],
    .max_cells_default = 10000000000ULL,
    .max_cells_ceiling = 1000000000000ULL,
    .mem_estimate = mf_mem_estimate,
    .check = mf_check,
    .create = mf_create,
    .free = mf_free,
    .step = mf_step,
    .summary = mf_summary,
    .histogram = mf_histogram,
    .diagnostics = mf_diagnostics,
    .mem_usage = mf_mem_usage,
    .svg = NULL,
    .save = mf_save,
    .load = mf_load,
};

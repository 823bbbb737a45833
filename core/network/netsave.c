/* netsave.c -- the network model's checkpoint payload: the whole state of an instance as
 * tagged sections, so that a field added later is one more section (or one more field of a
 * section, with NET_CKPT_VERSION bumped) and a loader names the section that does not
 * validate.
 *
 * Payload: u64 NET_CKPT_VERSION, then the sections in this order, each a 4-byte tag, a u64
 * length and that many bytes (integers little-endian, reals as their IEEE-754 bits):
 *   OPTS  N, relax_every, relax_sweeps, relaxations, by_length, the title (u64 length, bytes)
 *   DCEL  domain, nv, nh, nf, live_v, live_e, live_f, geometry, shifts, holes (u64 each;
 *         holes from version 3), then the arrays as they are, deleted slots included: he
 *         (origin, next, prev, face: 4 u32 per half-edge), sides, fhalf (u32 per face), vhalf
 *         (u32 per vertex), vwall (a byte each)
 *   GEOM  the domain's width and height, then x, y (f64 per vertex); only with geometry
 *   SHFT  shift_x, shift_y (a byte per half-edge); only with torus shifts
 *   HOLE  hole_cap, hole_free, live_holes (u64), then fhole (u32 per face), hhole (u32 per
 *         half-edge), the records (half, face, next, prev: 4 u32 each); only with holes
 *         (relaxed rules on a square)
 *   CHAN  the chain_saved of chain.h: counters, histogram capacity, (from version 3) the
 *         rules and the atypical reactions by kind, the rupturable set in its order, the
 *         draws made ahead (each j, m, level, n, tree level and node of its length-law
 *         descent, its n frontier half-edges, then with length selection its
 *         CHAIN_TREE_LEVELS_MAX uniforms)
 *   RNG   the stream's state (u64 length, bytes)
 * The foam is validated (with its geometry and holes) before CHAN builds the chain. Version 2
 * payloads (typical rules only, no holes field) are still read.
 * The arrays are saved as they are rather than rebuilt: a uniform draw indexes the set, and
 * a rupture reuses the slots it frees, so only the same layout steps bit for bit. What the
 * state determines is recomputed on load and never trusted from the bytes: positions and
 * statuses, the histogram and totals (chain_import), the length tree's sums (a function of
 * its leaves, sumtree.h), the doubled-edge count. Loading validates the foam (dcel_validate),
 * the set against R(G) recomputed, every counter and option against the limits. */
#include "netsave.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geom.h"
#include "import.h"
#include "network.h"

/* 2: the extent in GEOM, the length law's uniforms per level; 3: relaxed rules (HOLE, the
 * rules and atypical counters in CHAN) */
#define NET_CKPT_VERSION 3
#define NET_CKPT_OLDEST 2 /* the oldest payload version still read */
#define TAG_LEN 4
#define GEOM_MARGIN 1e-6 /* coordinates lie in the domain up to this */

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define HOST_LE 1
#else
#define HOST_LE 0
#endif

/* ---- writing ---- */

/* Room for extra more bytes in b (one reallocation for a whole array). */
static int reserve(model_buf *b, size_t extra)
{
    if (b->len + extra + 1 <= b->cap) return MODEL_OK;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + extra + 1)
        cap *= 2;
    char *d = realloc(b->data, cap);
    if (!d) return MODEL_ENOMEM;
    b->data = d;
    b->cap = cap;
    return MODEL_OK;
}

/* n 32-bit words from p (any alignment), little-endian. */
static int put_u32s(model_buf *b, const void *p, size_t n)
{
    if (reserve(b, 4 * n)) return MODEL_ENOMEM;
    unsigned char *o = (unsigned char *)b->data + b->len;
    if (HOST_LE) {
        memcpy(o, p, 4 * n);
    } else {
        for (size_t i = 0; i < n; i++) {
            uint32_t v;
            memcpy(&v, (const unsigned char *)p + 4 * i, 4);
            for (int k = 0; k < 4; k++)
                o[4 * i + k] = (unsigned char)(v >> (8 * k));
        }
    }
    b->len += 4 * n;
    return MODEL_OK;
}

static int put_f64s(model_buf *b, const double *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t v;
        memcpy(&v, &p[i], sizeof v);
        if (model_buf_put_u64(b, v)) return MODEL_ENOMEM;
    }
    return MODEL_OK;
}

static int put_u64s(model_buf *b, const uint64_t *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (model_buf_put_u64(b, v[i])) return MODEL_ENOMEM;
    return MODEL_OK;
}

/* ---- reading: a cursor over one section, failing with the field it was reading ---- */

typedef struct rd {
    model_reader r;
    const char *section;
    model_error *err;
} rd;

static int truncated(rd *x, const char *field)
{
    return model_error_set(x->err, MODEL_EINVAL, "section %s truncated in %s", x->section, field);
}

static int get_u64s(rd *x, uint64_t *v, size_t n, const char *field)
{
    for (size_t i = 0; i < n; i++)
        if (model_get_u64(&x->r, &v[i])) return truncated(x, field);
    return MODEL_OK;
}

static int get_u32s(rd *x, void *p, size_t n, const char *field)
{
    if (x->r.left / 4 < n) return truncated(x, field);
    if (HOST_LE) {
        memcpy(p, x->r.p, 4 * n);
    } else {
        for (size_t i = 0; i < n; i++) {
            const unsigned char *q = x->r.p + 4 * i;
            uint32_t v =
                (uint32_t)q[0] | (uint32_t)q[1] << 8 | (uint32_t)q[2] << 16 | (uint32_t)q[3] << 24;
            memcpy((unsigned char *)p + 4 * i, &v, 4);
        }
    }
    x->r.p += 4 * n;
    x->r.left -= 4 * n;
    return MODEL_OK;
}

static int get_f64s(rd *x, double *p, size_t n, const char *field)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t v;
        if (model_get_u64(&x->r, &v)) return truncated(x, field);
        memcpy(&p[i], &v, sizeof v);
    }
    return MODEL_OK;
}

static int bad(rd *x, const char *fmt, const char *detail)
{
    return model_error_set(x->err, MODEL_EINVAL, "section %s: %s%s", x->section, fmt, detail);
}

/* ---- the load in progress ---- */

typedef struct loading {
    net_state *s;
    uint64_t version; /* the payload's */
    bool geometry, shifts, holes;
    uint64_t ruptures; /* the chain's, for the checks across sections */
    uint64_t isthmus;  /* of those, the isthmus ruptures (relaxed rules): they keep the cells */
} loading;

/* ---- OPTS ---- */

static int put_opts(const net_state *s, model_buf *b)
{
    uint64_t v[] = {s->N, s->relax_every, s->relax_sweeps, s->relaxations, s->by_length};
    size_t tl = strnlen(s->title, NET_TITLE_MAX - 1);
    int rc = put_u64s(b, v, sizeof v / sizeof v[0]);
    rc = rc ? rc : model_buf_put_u64(b, tl);
    return rc ? rc : model_buf_append(b, s->title, tl);
}

static int get_opts(rd *x, loading *l)
{
    uint64_t v[6];
    if (get_u64s(x, v, 6, "options")) return MODEL_EINVAL;
    char msg[200];
    if (v[0] < 1 || v[0] > NET_CELLS_MAX || v[1] > NET_RELAX_EVERY_MAX || v[2] < 1 ||
        v[2] > NET_RELAX_SWEEPS_MAX || v[4] > 1 || v[5] >= NET_TITLE_MAX) {
        snprintf(msg, sizeof msg,
                 "N %llu, relax_every %llu, relax_sweeps %llu, by_length %llu, title of %llu "
                 "bytes (N in [1, %u], relax_every <= %lld, sweeps in [1, %d], title < %d)",
                 (unsigned long long)v[0], (unsigned long long)v[1], (unsigned long long)v[2],
                 (unsigned long long)v[4], (unsigned long long)v[5], NET_CELLS_MAX,
                 NET_RELAX_EVERY_MAX, NET_RELAX_SWEEPS_MAX, NET_TITLE_MAX);
        return bad(x, "", msg);
    }
    net_state *s = l->s;
    s->N = v[0];
    s->relax_every = v[1];
    s->relax_sweeps = (uint32_t)v[2];
    s->relaxations = v[3];
    s->by_length = v[4];
    if (model_get_bytes(&x->r, s->title, (size_t)v[5])) return truncated(x, "title");
    s->title[v[5]] = '\0';
    for (size_t i = 0; i < v[5]; i++) /* drawn into an SVG title: plain text only */
        if (s->title[i] < 0x20 || s->title[i] > 0x7e || strchr("<>&", s->title[i]))
            return bad(x, "title holds a byte that is not plain printable text", "");
    return MODEL_OK;
}

/* ---- DCEL ---- */

static int put_dcel(const net_state *s, model_buf *b)
{
    const dcel *d = s->d;
    uint64_t v[] = {d->domain,          d->nv,           d->nh,     d->nf,
                    d->live_v,          d->live_e,       d->live_f, d->x != NULL,
                    d->shift_x != NULL, d->fhole != NULL};
    int rc = put_u64s(b, v, sizeof v / sizeof v[0]);
    rc = rc ? rc : put_u32s(b, d->he, (size_t)4 * d->nh);
    rc = rc ? rc : put_u32s(b, d->sides, d->nf);
    rc = rc ? rc : put_u32s(b, d->fhalf, d->nf);
    rc = rc ? rc : put_u32s(b, d->vhalf, d->nv);
    return rc ? rc : model_buf_append(b, (const char *)d->vwall, d->nv);
}

static int get_dcel(rd *x, loading *l)
{
    uint64_t v[10] = {0};
    size_t nv = l->version >= 3 ? 10 : 9;
    if (get_u64s(x, v, nv, "sizes")) return MODEL_EINVAL;
    char msg[240];
    /* holes only on a square, never with geometry (relaxed rules refuse it) */
    if (v[9] > 1 || (v[9] && (v[0] != DCEL_SQUARE || v[7]))) {
        snprintf(msg, sizeof msg, "holes %llu (0, or 1 on a square foam without geometry)",
                 (unsigned long long)v[9]);
        return bad(x, "", msg);
    }
    l->holes = v[9];
    /* the sizes must match the section's bytes before anything is allocated */
    uint64_t need = 16 * v[2] + 8 * v[3] + 5 * v[1];
    uint64_t emax = 4 * (uint64_t)NET_CELLS_MAX + 64; /* 3N edges and the walls */
    if (v[0] > DCEL_TORUS || v[1] > 2 * emax || v[2] > 2 * emax || (v[2] & 1) ||
        v[3] > NET_CELLS_MAX || v[4] > v[1] || v[5] > v[2] / 2 || v[6] > v[3] || v[7] > 1 ||
        v[8] > 1 || (v[8] && (!v[7] || v[0] != DCEL_TORUS)) ||
        (v[7] && v[0] == DCEL_TORUS && !v[8]) || need != x->r.left) {
        snprintf(msg, sizeof msg,
                 "domain %llu, %llu vertices, %llu half-edges, %llu faces (live %llu, %llu "
                 "edges, %llu), geometry %llu, shifts %llu, in %zu bytes",
                 (unsigned long long)v[0], (unsigned long long)v[1], (unsigned long long)v[2],
                 (unsigned long long)v[3], (unsigned long long)v[4], (unsigned long long)v[5],
                 (unsigned long long)v[6], (unsigned long long)v[7], (unsigned long long)v[8],
                 x->r.left);
        return bad(x, "", msg);
    }
    dcel *d = dcel_alloc((uint32_t)v[1], (uint32_t)(v[2] / 2), (uint32_t)v[3], v[7], v[8]);
    if (!d) return model_error_set(x->err, MODEL_ENOMEM, "out of memory for the foam");
    l->s->d = d;
    d->domain = (dcel_domain)v[0];
    d->live_v = (uint32_t)v[4];
    d->live_e = (uint32_t)v[5];
    d->live_f = (uint32_t)v[6];
    l->geometry = v[7];
    l->shifts = v[8];
    if (get_u32s(x, d->he, (size_t)4 * d->nh, "half-edges") ||
        get_u32s(x, d->sides, d->nf, "sides") || get_u32s(x, d->fhalf, d->nf, "face half-edges") ||
        get_u32s(x, d->vhalf, d->nv, "vertex half-edges") ||
        model_get_bytes(&x->r, d->vwall, d->nv))
        return truncated(x, "arrays");
    return MODEL_OK; /* validated with its geometry, before the chain reads it (get_chan) */
}

/* ---- GEOM, SHFT ---- */

static bool has_geometry(const loading *l)
{
    return l->geometry;
}
static bool has_shifts(const loading *l)
{
    return l->shifts;
}
static bool always(const loading *l)
{
    (void)l;
    return true;
}
static bool saves_geometry(const net_state *s)
{
    return s->d->x != NULL;
}
static bool saves_shifts(const net_state *s)
{
    return s->d->shift_x != NULL;
}
static bool saves_always(const net_state *s)
{
    (void)s;
    return true;
}

static int put_geom(const net_state *s, model_buf *b)
{
    double extent[2] = {s->d->width, s->d->height};
    int rc = put_f64s(b, extent, 2);
    rc = rc ? rc : put_f64s(b, s->d->x, s->d->nv);
    return rc ? rc : put_f64s(b, s->d->y, s->d->nv);
}

/* The domain's extent: 1 x 1, or an imported rectangle of area 1 and aspect at most
 * IMPORT_ASPECT_MAX (all import makes); the torus is
 * always 1 x 1. */
static int get_extent(rd *x, dcel *d)
{
    double e[2] = {0, 0};
    if (get_f64s(x, e, 2, "extent")) return MODEL_EINVAL;
    bool unit = e[0] == 1 && e[1] == 1;
    bool rect = e[0] > 0 && e[1] > 0 && e[0] / e[1] <= IMPORT_ASPECT_MAX &&
                e[1] / e[0] <= IMPORT_ASPECT_MAX && fabs(e[0] * e[1] - 1) <= 1e-12;
    if (!unit && !(rect && d->domain == DCEL_SQUARE)) {
        char msg[120];
        snprintf(msg, sizeof msg,
                 "domain %g x %g (1 x 1, or a square domain's rectangle of area 1)", e[0], e[1]);
        return bad(x, "", msg);
    }
    d->width = e[0], d->height = e[1];
    return MODEL_OK;
}

static int get_geom(rd *x, loading *l)
{
    dcel *d = l->s->d;
    if (get_extent(x, d)) return MODEL_EINVAL;
    if (get_f64s(x, d->x, d->nv, "x") || get_f64s(x, d->y, d->nv, "y")) return MODEL_EINVAL;
    /* every foam lives in its domain (the torus's period is 1 x 1): a margin for rounding,
     * and lengths (the length tree's weights) stay small and finite */
    double w = d->width, h = d->height;
    for (uint32_t v = 0; v < d->nv; v++)
        if (!(d->x[v] >= -GEOM_MARGIN && d->x[v] <= w + GEOM_MARGIN && d->y[v] >= -GEOM_MARGIN &&
              d->y[v] <= h + GEOM_MARGIN)) {
            char msg[140];
            snprintf(msg, sizeof msg, "vertex %u at (%g, %g), outside the %g x %g domain", v,
                     d->x[v], d->y[v], w, h);
            return bad(x, "", msg);
        }
    return MODEL_OK;
}

static int put_shft(const net_state *s, model_buf *b)
{
    int rc = model_buf_append(b, (const char *)s->d->shift_x, s->d->nh);
    return rc ? rc : model_buf_append(b, (const char *)s->d->shift_y, s->d->nh);
}

static int get_shft(rd *x, loading *l)
{
    dcel *d = l->s->d;
    if (model_get_bytes(&x->r, d->shift_x, d->nh) || model_get_bytes(&x->r, d->shift_y, d->nh))
        return truncated(x, "shifts");
    for (uint32_t h = 0; h < d->nh; h++) /* a rupture saturates a shift at +-127 */
        if (d->shift_x[h] < -127 || d->shift_y[h] < -127)
            return bad(x, "a shift of -128 (shifts lie in [-127, 127])", "");
    return MODEL_OK;
}

/* ---- HOLE ---- */

static bool has_holes(const loading *l)
{
    return l->holes;
}
static bool saves_holes(const net_state *s)
{
    return s->d->fhole != NULL;
}

static int put_hole(const net_state *s, model_buf *b)
{
    const dcel *d = s->d;
    uint64_t v[] = {d->hole_cap, d->hole_free, d->live_holes};
    int rc = put_u64s(b, v, 3);
    rc = rc ? rc : put_u32s(b, d->fhole, d->nf);
    rc = rc ? rc : put_u32s(b, d->hhole, d->nh);
    return rc ? rc : put_u32s(b, d->hole, (size_t)4 * d->hole_cap);
}

/* The lists as saved; their meaning (every loop named once, the free chain, the counts) is
 * checked by dcel_validate with the rest of the foam. Here only what indexing needs: every
 * record id in range, so that the validator never reads past the records. */
static int get_hole(rd *x, loading *l)
{
    dcel *d = l->s->d;
    uint64_t v[3];
    if (get_u64s(x, v, 3, "sizes")) return MODEL_EINVAL;
    char msg[200];
    /* the capacity is the one dcel_holes_enable gives for these faces (a rupture never grows
     * it): the lists are allocated by it, then checked against the saved sizes */
    if (dcel_holes_enable(d)) return model_error_set(x->err, MODEL_ENOMEM, "out of memory");
    uint64_t cap = d->hole_cap;
    if (v[0] != cap || (v[1] >= v[0] && v[1] != DCEL_NONE) || v[2] > v[0] ||
        x->r.left != 4 * ((uint64_t)d->nf + d->nh + 4 * v[0])) {
        snprintf(msg, sizeof msg,
                 "capacity %llu (want %llu), first free %llu, %llu in use, in %zu bytes",
                 (unsigned long long)v[0], (unsigned long long)cap, (unsigned long long)v[1],
                 (unsigned long long)v[2], x->r.left);
        return bad(x, "", msg);
    }
    d->hole_free = (uint32_t)v[1];
    d->live_holes = (uint32_t)v[2];
    if (get_u32s(x, d->fhole, d->nf, "face holes") || get_u32s(x, d->hhole, d->nh, "loops") ||
        get_u32s(x, d->hole, (size_t)4 * d->hole_cap, "records"))
        return MODEL_EINVAL;
    uint32_t n = d->hole_cap;
    for (uint32_t f = 0; f < d->nf; f++)
        if (d->fhole[f] != DCEL_NONE && d->fhole[f] >= n)
            return bad(x, "a face's first hole out of range", "");
    for (uint32_t h = 0; h < d->nh; h++)
        if (d->hhole[h] != DCEL_NONE && d->hhole[h] >= n)
            return bad(x, "a half-edge's hole out of range", "");
    for (uint32_t r = 0; r < n; r++) {
        const dcel_hole *k = &d->hole[r];
        if ((k->next != DCEL_NONE && k->next >= n) || (k->prev != DCEL_NONE && k->prev >= n))
            return bad(x, "a hole record linked out of range", "");
    }
    return MODEL_OK;
}

/* ---- CHAN ---- */

static int put_chan(const net_state *s, model_buf *b)
{
    chain_saved cs;
    chain_export(s->c, &cs);
    uint64_t v[] = {cs.nset,     cs.hcap,       cs.doubled_peak, cs.doubled_events,
                    cs.ruptures, cs.by_type[0], cs.by_type[1],   cs.by_type[2],
                    cs.relabel,  cs.lhead,      cs.nlook,        cs.lengths};
    int rc = put_u64s(b, v, sizeof v / sizeof v[0]);
    rc = rc ? rc : model_buf_put_u64(b, (uint64_t)cs.rules);
    rc = rc ? rc : put_u64s(b, cs.atypical, CHAIN_KINDS - CHAIN_HALO);
    rc = rc ? rc : put_u32s(b, cs.set, cs.nset);
    for (int i = 0; i < CHAIN_AHEAD && !rc; i++) {
        const chain_look *k = &cs.look[i];
        uint64_t w[] = {k->j, k->m, k->level, k->n, k->tlevel, k->tnode};
        rc = put_u64s(b, w, sizeof w / sizeof w[0]);
        rc = rc ? rc : put_u32s(b, k->h, k->n);
        for (int q = 0; q < CHAIN_TREE_LEVELS_MAX && !rc && cs.lengths; q++) {
            uint64_t bits;
            memcpy(&bits, &cs.lu[i][q], sizeof bits);
            rc = model_buf_put_u64(b, bits);
        }
    }
    return rc;
}

static int get_chan(rd *x, loading *l)
{
    net_state *s = l->s;
    char msg[240];
    if (dcel_validate(s->d, msg, sizeof msg))
        return model_error_set(x->err, MODEL_EINVAL,
                               "invalid foam (sections DCEL, GEOM, SHFT, HOLE): %s", msg);
    uint64_t v[12];
    if (get_u64s(x, v, 12, "counters")) return MODEL_EINVAL;
    if (v[0] > s->d->nh / 2 || v[1] > UINT32_MAX || v[2] > UINT32_MAX || v[9] > UINT32_MAX ||
        v[10] > UINT32_MAX || v[11] > 1)
        return bad(x, "set size, histogram capacity, peak or ring out of range", "");
    chain_saved cs = {.nset = (uint32_t)v[0],
                      .hcap = (uint32_t)v[1],
                      .doubled_peak = (uint32_t)v[2],
                      .doubled_events = v[3],
                      .ruptures = v[4],
                      .by_type = {v[5], v[6], v[7]},
                      .relabel = v[8],
                      .lhead = (uint32_t)v[9],
                      .nlook = (uint32_t)v[10],
                      .lengths = v[11]};
    if (cs.lengths != s->by_length)
        return bad(x, "the length tree does not match the selection option", "");
    if (l->version >= 3) { /* version 2 held typical rules only */
        uint64_t rules;
        if (get_u64s(x, &rules, 1, "rules") ||
            get_u64s(x, cs.atypical, CHAIN_KINDS - CHAIN_HALO, "atypical reactions"))
            return MODEL_EINVAL;
        if (rules > CHAIN_RELAXED) return bad(x, "unknown rules", "");
        cs.rules = (chain_rules)rules;
    }
    uint32_t *set = malloc(((size_t)cs.nset + 1) * sizeof *set);
    if (!set) return model_error_set(x->err, MODEL_ENOMEM, "out of memory for the set");
    int rc = get_u32s(x, set, cs.nset, "set");
    for (int i = 0; i < CHAIN_AHEAD && !rc; i++) {
        chain_look *k = &cs.look[i];
        uint64_t w[6];
        rc = get_u64s(x, w, 6, "draws ahead");
        if (rc) break;
        if (w[2] > UINT32_MAX || w[3] > CHAIN_LOOK_MAX || w[4] > UINT32_MAX || w[5] > UINT32_MAX) {
            rc = bad(x, "a draw ahead with too long a frontier", "");
            break;
        }
        k->j = w[0];
        k->m = w[1];
        k->level = (uint32_t)w[2];
        k->n = (uint32_t)w[3];
        k->tlevel = (uint32_t)w[4];
        k->tnode = (uint32_t)w[5];
        rc = get_u32s(x, k->h, k->n, "draws ahead");
        if (!rc && cs.lengths) {
            uint64_t bits[CHAIN_TREE_LEVELS_MAX];
            rc = get_u64s(x, bits, CHAIN_TREE_LEVELS_MAX, "draws ahead");
            if (!rc) memcpy(cs.lu[i], bits, sizeof cs.lu[i]);
        }
    }
    cs.set = set;
    if (!rc) {
        int crc = chain_import(s->d, &cs, &s->c, msg, sizeof msg);
        rc = crc == CHAIN_ENOMEM ? model_error_set(x->err, MODEL_ENOMEM, "%s", msg)
             : crc               ? bad(x, "", msg)
                                 : MODEL_OK;
    }
    free(set);
    l->ruptures = cs.ruptures;
    l->isthmus =
        cs.atypical[CHAIN_ISTHMUS - CHAIN_HALO] + cs.atypical[CHAIN_ISTHMUS_WALL - CHAIN_HALO];
    return rc;
}

/* ---- RNG ---- */

static int put_rng(const net_state *s, model_buf *b)
{
    unsigned char st[256];
    size_t n = rng_state_size(s->r);
    if (n > sizeof st) return MODEL_ENOMEM;
    rng_save(s->r, st);
    int rc = model_buf_put_u64(b, n);
    return rc ? rc : model_buf_append(b, (const char *)st, n);
}

static int get_rng(rd *x, loading *l)
{
    net_state *s = l->s;
    s->r = rng_alloc(0);
    if (!s->r) return model_error_set(x->err, MODEL_ENOMEM, "out of memory for the rng");
    uint64_t n;
    unsigned char st[256];
    if (get_u64s(x, &n, 1, "length")) return MODEL_EINVAL;
    if (n != rng_state_size(s->r) || model_get_bytes(&x->r, st, (size_t)n))
        return bad(x, "state of the wrong length", "");
    if (rng_load(s->r, st, (size_t)n)) return bad(x, "rng state is none the generator reaches", "");
    return MODEL_OK;
}

/* ---- the sections ---- */

typedef struct section {
    const char tag[TAG_LEN + 1];
    bool (*saved)(const net_state *s);  /* whether save writes it */
    bool (*expected)(const loading *l); /* whether load wants it (from the sections before) */
    int (*put)(const net_state *s, model_buf *b);
    int (*get)(rd *x, loading *l);
} section;

static const section sections[] = {
    {"OPTS", saves_always, always, put_opts, get_opts},
    {"DCEL", saves_always, always, put_dcel, get_dcel},
    {"GEOM", saves_geometry, has_geometry, put_geom, get_geom},
    {"SHFT", saves_shifts, has_shifts, put_shft, get_shft},
    {"HOLE", saves_holes, has_holes, put_hole, get_hole},
    {"CHAN", saves_always, always, put_chan, get_chan},
    {"RNG ", saves_always, always, put_rng, get_rng},
};
#define NSECTIONS (sizeof sections / sizeof sections[0])

int netsave_put(const net_state *s, model_buf *out, model_error *err)
{
    int rc = model_buf_put_u64(out, NET_CKPT_VERSION);
    for (size_t i = 0; i < NSECTIONS && !rc; i++) {
        if (!sections[i].saved(s)) continue;
        rc = model_buf_append(out, sections[i].tag, TAG_LEN);
        size_t lenpos = out->len;
        rc = rc ? rc : model_buf_put_u64(out, 0); /* its length, filled in below */
        size_t start = out->len;
        rc = rc ? rc : sections[i].put(s, out);
        uint64_t n = out->len - start;
        for (int k = 0; k < 8 && !rc; k++)
            out->data[lenpos + k] = (char)(n >> (8 * k));
    }
    return rc ? model_error_set(err, rc, "out of memory") : MODEL_OK;
}

/* The checks across sections, once all are read. */
static int check_whole(const loading *l, model_error *err)
{
    const net_state *s = l->s;
    if (s->d->live_f + l->ruptures - l->isthmus != s->N) /* isthmus <= ruptures: chain_import */
        return model_error_set(err, MODEL_EINVAL,
                               "%u cells after %llu ruptures (%llu of them isthmus ones) of N = "
                               "%llu (a rupture removes one, an isthmus rupture none)",
                               s->d->live_f, (unsigned long long)l->ruptures,
                               (unsigned long long)l->isthmus, (unsigned long long)s->N);
    if ((s->relax_every || s->by_length) && !geom_present(s->d))
        return model_error_set(err, MODEL_EINVAL,
                               "relaxation or length selection without "
                               "geometry");
    uint64_t due = s->relax_every ? l->ruptures / s->relax_every : 0;
    if (s->relaxations != due)
        return model_error_set(err, MODEL_EINVAL,
                               "%llu relaxations after %llu ruptures (relax_every %llu: %llu)",
                               (unsigned long long)s->relaxations, (unsigned long long)l->ruptures,
                               (unsigned long long)s->relax_every, (unsigned long long)due);
    return MODEL_OK;
}

static int read_sections(model_reader *r, loading *l, model_error *err)
{
    uint64_t version;
    if (model_get_u64(r, &version))
        return model_error_set(err, MODEL_EINVAL, "truncated in the payload version");
    if (version < NET_CKPT_OLDEST || version > NET_CKPT_VERSION)
        return model_error_set(err, MODEL_EINVAL, "payload version %llu unknown (reads %d to %d)",
                               (unsigned long long)version, NET_CKPT_OLDEST, NET_CKPT_VERSION);
    l->version = version;
    for (size_t i = 0; i < NSECTIONS; i++) {
        const section *sc = &sections[i];
        if (!sc->expected(l)) continue;
        char tag[TAG_LEN + 1] = "";
        uint64_t n;
        if (model_get_bytes(r, tag, TAG_LEN) || model_get_u64(r, &n) || n > r->left)
            return model_error_set(err, MODEL_EINVAL, "truncated before section %s", sc->tag);
        if (memcmp(tag, sc->tag, TAG_LEN))
            return model_error_set(err, MODEL_EINVAL, "section %s expected, found another",
                                   sc->tag);
        rd x = {{r->p, (size_t)n}, sc->tag, err};
        int rc = sc->get(&x, l);
        if (rc) return rc;
        if (x.r.left)
            return model_error_set(err, MODEL_EINVAL, "section %s has %zu bytes past its fields",
                                   sc->tag, x.r.left);
        r->p += n;
        r->left -= (size_t)n;
    }
    if (r->left)
        return model_error_set(err, MODEL_EINVAL, "%zu bytes after the last section", r->left);
    return check_whole(l, err);
}

int netsave_get(const void *data, size_t len, net_state *s, model_error *err)
{
    memset(s, 0, sizeof *s);
    loading l = {.s = s};
    model_reader r = {data, len};
    int rc = read_sections(&r, &l, err);
    if (rc) {
        chain_free(s->c);
        dcel_free(s->d);
        rng_free(s->r);
        memset(s, 0, sizeof *s);
    }
    return rc;
}

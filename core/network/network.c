/* network.c -- the network model class: generated foam (Voronoi or hexagonal) + rupture chain,
 * with geometry optionally kept through ruptures and relaxed every so many (geom.h).
 *
 * Memory per cell (no geometry): the dcel holds ~6 half-edges x 16 B, 1 face x 8 B and
 * ~2 vertices x 5 B (~114 B), the chain 3 edges x 8 B (24 B): ~138 B. Geometry adds 16 B
 * per vertex (32 B per cell), plus 2 B per half-edge on the torus. */
#include "network.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geom.h"
#include "import.h"
#include "lloyd.h"
#include "netsave.h"
#include "netstats.h"
#include "rng.h"
#include "sumtree.h"
#include "svg.h"
#include "tiling.h"
#include "lattice.h"
#include "voronoi.h"

typedef struct network {
    model base;
    dcel *d;
    chain *c;
    rng *r;
    uint64_t N;
    uint64_t relax_every;  /* relax after every this many ruptures (0: never) */
    uint32_t relax_sweeps; /* sweeps per relaxation */
    uint64_t relaxations;  /* relaxations done */
    bool by_length;        /* selection "length": rupture probability proportional to length */
    char title[NET_TITLE_MAX];
} network;

static const char *const net_presets[] = {"voronoi", "hex",    "4.8.8", "4.6.12",
                                          "3.12.12", "import", NULL};
static const char *const net_domains[] = {"square", "torus", NULL};
static const char *const net_selections[] = {"uniform", "length", NULL};
static const char *const net_rules[] = {"typical", "relaxed", NULL};

static const model_option_spec net_options[] = {
    {"domain", MODEL_OPT_STRING, 0, 0, net_domains, "square",
     "square (walls never rupture) or torus (periodic)"},
    {"geometry", MODEL_OPT_BOOL, 0, 0, NULL, "false",
     "keep vertex coordinates through ruptures (snapshot.svg, lengths, areas)"},
    {"lloyd", MODEL_OPT_INT, 0, LLOYD_ITERS_MAX, NULL, "0",
     "voronoi preset: Lloyd iterations (sites to their cells' centroids; mu2 falls from 1.78 "
     "toward 0), each costing one more diagram"},
    {"selection", MODEL_OPT_STRING, 0, 0, net_selections, "uniform",
     "which rupturable edge breaks: uniform, or length (probability proportional to the "
     "edge's current length; needs geometry)"},
    {"rules", MODEL_OPT_STRING, 0, 0, net_rules, "typical",
     "which edges may rupture: typical (the paper's rupturable edges) or relaxed (also the "
     "atypical reactions of its appendix: isthmus, halo, isthmus neighbours, at walls too; "
     "islands stay inside their cell; without geometry)"},
    {"relax_every", MODEL_OPT_INT, 0, NET_RELAX_EVERY_MAX, NULL, "0",
     "with geometry: relax the vertex positions after every this many ruptures (0: never)"},
    {"relax_sweeps", MODEL_OPT_INT, 1, NET_RELAX_SWEEPS_MAX, NULL, "3",
     "with relax_every: spring (Tutte) sweeps per relaxation, O(cells) each"},
    {"foam", MODEL_OPT_FOAM, 1, IMPORT_CELLS_MAX, NULL, NULL,
     "import preset (square domain): a measured foam, {\"vertices\": [[x, y], ...], \"cells\": "
     "[[i, j, k, ...], ...], \"walls\": [i, ...] (optional)}; the vertices' bounding box (a "
     "square or a rectangle) is the domain, its sides the walls (the listed vertices, or those "
     "on the box)"},
};

/* Relaxed rules on a square keep hole lists (dcel.h): 4 B per face, 4 B per half-edge (~6
 * per cell), a 16-byte record per 3 faces. */
#define NET_HOLE_BYTES_PER_CELL (4 + 6 * 4 + 16 / 3 + 1)

static bool relaxed_rules(const model_params *p)
{
    return strcmp(model_params_string(p, "rules", "typical"), "relaxed") == 0;
}

/* Bytes per cell of the steady state, and of the generation peak (Voronoi triangulation
 * plus the dcel, as documented in voronoi.h). */
static size_t per_cell(bool geometry, bool torus)
{
    size_t b = 6 * 16 + 8 + 2 * 5 + 3 * 8;
    if (geometry) b += 2 * 16 + (torus ? 6 * 2 : 0);
    return b;
}

/* The cells of an imported foam, else the request's. */
static uint64_t requested_cells(const model_params *p)
{
    const model_option_value *f = model_params_get(p, "foam");
    return strcmp(p->preset, "import") == 0 && f ? f->u.f.ncells : p->cells;
}

static size_t net_mem_estimate(const model_params *p)
{
    uint64_t cells = requested_cells(p);
    if (cells == 0 || cells > NET_CELLS_MAX) return 0;
    bool geometry = model_params_bool(p, "geometry", false);
    bool torus = strcmp(model_params_string(p, "domain", "square"), "torus") == 0;
    /* Lloyd iterations build with geometry (centroids) and hold the sites (8 B) */
    bool lloyd = model_params_int(p, "lloyd", 0) > 0;
    size_t steady = per_cell(geometry, torus),
           peak = VOR_PEAK_BYTES_PER_SITE + (geometry || lloyd ? 32 : 0) + (lloyd ? 8 : 0);
    if (strchr(p->preset, '.')) /* an Archimedean tiling */
        peak = torus ? TILING_PEAK_BYTES_PER_CELL : TILING_SQUARE_PEAK_BYTES_PER_CELL;
    if (strcmp(p->preset, "import") == 0) peak = steady + IMPORT_PEAK_BYTES_PER_CELL;
    size_t b = sizeof(network) + 4096 + (size_t)cells * (steady > peak ? steady : peak);
    if (strcmp(model_params_string(p, "selection", "uniform"), "length") == 0)
        b += sumtree_bytes((uint32_t)(4 * cells)); /* over 3N + walls edge slots */
    if (relaxed_rules(p)) b += (size_t)cells * NET_HOLE_BYTES_PER_CELL;
    return b;
}

static void net_free(model *m)
{
    network *s = (network *)m;
    if (!s) return;
    chain_free(s->c);
    dcel_free(s->d);
    rng_free(s->r);
    free(s);
}

/* Wrap d (owned) and r (owned) into an instance under the given rules; frees both on
 * failure. */
static int wrap(dcel *d, rng *r, chain_rules rules, const char *title, model **out,
                model_error *err)
{
    network *s = calloc(1, sizeof *s);
    chain *c = s ? chain_new_rules(d, rules) : NULL;
    if (!s || !c) {
        free(s);
        dcel_free(d);
        rng_free(r);
        return model_error_set(err, MODEL_ENOMEM, "out of memory for the chain");
    }
    s->base.cls = &network_class;
    s->d = d;
    s->c = c;
    s->r = r;
    s->N = d->live_f;
    snprintf(s->title, sizeof s->title, "%s", title);
    *out = &s->base;
    return MODEL_OK;
}

/* The options that need geometry (relaxation, length selection), checked against it. */
static int geometry_options(const model_params *p, bool geometry, uint64_t *every, uint32_t *sweeps,
                            model_error *err)
{
    *every = (uint64_t)model_params_int(p, "relax_every", 0);
    *sweeps = (uint32_t)model_params_int(p, "relax_sweeps", 3);
    if (*every && !geometry)
        return model_error_set(err, MODEL_EINVAL, "relax_every needs \"geometry\": true");
    if (!*every && model_params_get(p, "relax_sweeps"))
        return model_error_set(err, MODEL_EINVAL, "relax_sweeps needs relax_every >= 1");
    if (strcmp(model_params_string(p, "selection", "uniform"), "length") == 0 && !geometry)
        return model_error_set(err, MODEL_EINVAL,
                               "selection \"length\" needs \"geometry\": true (lengths come "
                               "from the coordinates)");
    if (relaxed_rules(p) && geometry)
        return model_error_set(err, MODEL_EINVAL,
                               "rules \"relaxed\" cannot be combined with \"geometry\": true "
                               "(a cell holding an island has no single boundary polygon for "
                               "areas, pictures and relaxation)");
    return MODEL_OK;
}

/* What the preset and its options must agree on before anything is built (the checks a
 * request gets 422 for): 0, or rc with msg. */
static int start_check(const model_params *p, dcel_domain dom, char *msg, size_t msglen)
{
    const model_option_value *foam = model_params_get(p, "foam");
    bool import = strcmp(p->preset, "import") == 0;
    if (!import && foam)
        return snprintf(msg, msglen, "'foam' applies to the import preset only"), MODEL_EINVAL;
    if (strcmp(p->preset, "voronoi") && model_params_get(p, "lloyd"))
        return snprintf(msg, msglen, "'lloyd' applies to the voronoi preset only"), MODEL_EINVAL;
    if (import) {
        if (!foam)
            return snprintf(msg, msglen, "the import preset needs 'foam' (vertices and cells)"),
                   MODEL_EINVAL;
        if (dom != DCEL_SQUARE)
            return snprintf(msg, msglen,
                            "an imported foam lives in its bounding square: "
                            "domain must be square"),
                   MODEL_EINVAL;
        if (p->cells && p->cells != foam->u.f.ncells)
            return snprintf(msg, msglen, "'cells' = %llu but the foam has %zu cells",
                            (unsigned long long)p->cells, foam->u.f.ncells),
                   MODEL_EINVAL;
        return MODEL_OK;
    }
    if (p->cells == 0) return snprintf(msg, msglen, "'cells' is required (>= 1)"), MODEL_EINVAL;
    if (p->cells > NET_CELLS_MAX)
        return snprintf(msg, msglen, "network: at most %u cells", NET_CELLS_MAX), MODEL_ELIMIT;
    return MODEL_OK;
}

/* The start the preset names, into *d (rc and msg as the builders give them). */
static int build_start(const model_params *p, rng *r, dcel_domain dom, bool geometry, dcel **d,
                       char *msg, size_t msglen)
{
    int rc = start_check(p, dom, msg, msglen);
    if (rc) return rc;
    uint32_t lloyd = (uint32_t)model_params_int(p, "lloyd", 0);
    if (strcmp(p->preset, "import") == 0)
        return import_build(&model_params_get(p, "foam")->u.f, geometry, d, msg, msglen);
    /* voronoi: one stream, the sites are drawn first, then the ruptures */
    if (strcmp(p->preset, "voronoi") == 0)
        return lloyd_generate_cancel((uint32_t)p->cells, r, dom, lloyd, geometry, p->cancel, d, msg,
                                     msglen);
    if (strchr(p->preset, '.'))
        return tiling_build(p->preset, (uint32_t)p->cells, dom, geometry, d, msg, msglen);
    return lat_hex((uint32_t)p->cells, dom, geometry, d, msg, msglen);
}

static dcel_domain domain_of(const model_params *p)
{
    return strcmp(model_params_string(p, "domain", "square"), "torus") == 0 ? DCEL_TORUS
                                                                            : DCEL_SQUARE;
}

/* model_class.check: the start's checks and the geometry options', nothing built. */
static int net_check(const model_params *p, model_error *err)
{
    char msg[256] = "";
    int rc = start_check(p, domain_of(p), msg, sizeof msg);
    if (rc) return model_error_set(err, rc, "%s", msg);
    uint64_t relax_every;
    uint32_t relax_sweeps;
    return geometry_options(p, model_params_bool(p, "geometry", false), &relax_every, &relax_sweeps,
                            err);
}

static int net_create(const model_params *p, model **out, model_error *err)
{
    *out = NULL;
    if (p->seed > RNG_SEED_MAX)
        return model_error_set(err, MODEL_EINVAL, "seed must be in [0, %llu]", RNG_SEED_MAX);
    bool geometry = model_params_bool(p, "geometry", false);
    uint64_t relax_every;
    uint32_t relax_sweeps;
    int rc = geometry_options(p, geometry, &relax_every, &relax_sweeps, err);
    if (rc) return rc;
    const char *dom_s = model_params_string(p, "domain", "square");
    dcel_domain dom = domain_of(p);
    rng *r = rng_alloc(p->seed);
    if (!r) return model_error_set(err, MODEL_ENOMEM, "out of memory for the rng");
    dcel *d = NULL;
    char msg[256] = "";
    rc = build_start(p, r, dom, geometry, &d, msg, sizeof msg);
    if (rc) {
        rng_free(r);
        return model_error_set(err, rc, "%s", msg);
    }
    char title[96];
    snprintf(title, sizeof title, "network %s, %s, %llu cells, seed %llu", p->preset, dom_s,
             (unsigned long long)d->live_f, (unsigned long long)p->seed);
    rc = wrap(d, r, relaxed_rules(p) ? CHAIN_RELAXED : CHAIN_TYPICAL, title, out, err);
    if (rc) return rc;
    network *s = (network *)*out;
    s->relax_every = relax_every;
    s->relax_sweeps = relax_sweeps;
    if (strcmp(model_params_string(p, "selection", "uniform"), "length") == 0) {
        s->by_length = true;
        if (chain_use_lengths(s->c)) {
            net_free(*out);
            *out = NULL;
            return model_error_set(err, MODEL_ENOMEM, "out of memory for the length tree");
        }
    }
    return MODEL_OK;
}

int net_create_from(dcel *d, uint64_t seed, model **out, model_error *err)
{
    *out = NULL;
    char msg[200];
    if (dcel_validate(d, msg, sizeof msg)) {
        dcel_free(d);
        return model_error_set(err, MODEL_EINVAL, "invalid foam: %s", msg);
    }
    rng *r = rng_alloc(seed);
    if (!r) {
        dcel_free(d);
        return model_error_set(err, MODEL_ENOMEM, "out of memory for the rng");
    }
    return wrap(d, r, CHAIN_TYPICAL, "network", out, err);
}

#define NET_CANCEL_EVERY 1024 /* ruptures between two polls of req->cancel */

static bool cancel_set(const atomic_bool *cancel)
{
    return cancel && atomic_load(cancel);
}

/* Up to k ruptures as chain_step does, relaxing the geometry each time the rupture count
 * reaches a multiple of relax_every: the relaxations fall at the same counts however the
 * steps are split into calls. cancel is polled after every relaxation (each costs
 * relax_sweeps passes over the vertices, so a foam relaxed at every rupture would otherwise
 * run NET_CANCEL_EVERY of them between two polls); *cancelled says it stopped there. */
static int advance(network *s, uint64_t k, const atomic_bool *cancel, uint64_t *performed,
                   bool *cancelled)
{
    uint64_t done = 0;
    int rc = 0;
    *cancelled = false;
    while (done < k) {
        chain_stats st;
        chain_get_stats(s->c, &st);
        uint64_t seg = k - done,
                 left = s->relax_every ? s->relax_every - st.ruptures % s->relax_every : 0;
        if (left && left < seg) seg = left;
        uint64_t got = 0;
        rc = s->by_length ? chain_step_length(s->c, s->r, seg, &got)
                          : chain_step(s->c, s->r, seg, &got);
        done += got;
        if (rc || got < seg) break;
        if (left == seg) {
            geom_relax(s->d, s->relax_sweeps);
            chain_lengths_changed(s->c);
            s->relaxations++;
            if (done < k && cancel_set(cancel)) {
                *cancelled = true;
                break;
            }
        }
    }
    *performed = done;
    return rc;
}

static int net_step(model *m, const model_step_req *req, model_step_result *res, model_error *err)
{
    network *s = (network *)m;
    uint64_t k = req->ruptures;
    res->stop = MODEL_STOP_DONE;
    if (req->until_time >= 0) {
        chain_stats st;
        chain_get_stats(s->c, &st);
        uint64_t kt = model_ruptures_until(s->N, st.ruptures, req->until_time);
        if (kt <= k) {
            k = kt;
            res->stop = MODEL_STOP_TIME;
        }
    }
    /* the chain runs in pieces of NET_CANCEL_EVERY ruptures with req->cancel polled between
     * them and after every relaxation (the chain's stream does not depend on how its steps
     * are split, and a relaxation is never cut) */
    uint64_t done = 0;
    int rc = 0;
    while (done < k) {
        bool cancelled = cancel_set(req->cancel);
        if (!cancelled) {
            uint64_t want = k - done < NET_CANCEL_EVERY ? k - done : NET_CANCEL_EVERY, piece = 0;
            rc = advance(s, want, req->cancel, &piece, &cancelled);
            done += piece;
            if (!cancelled && (rc || piece < want)) break;
        }
        if (cancelled) {
            res->performed = done;
            res->stop = MODEL_STOP_CANCELLED;
            return MODEL_OK;
        }
    }
    res->performed = done;
    if (rc == CHAIN_ENOTRUP)
        return model_error_set(err, MODEL_ENUMERIC,
                               "length selection drew an edge that is not rupturable after %llu "
                               "ruptures",
                               (unsigned long long)done);
    if (rc)
        return model_error_set(err, MODEL_ENOMEM, "out of memory after %llu ruptures",
                               (unsigned long long)done);
    if (done < k) res->stop = MODEL_STOP_ABSORBED;
    return MODEL_OK;
}

static void net_summary(const model *m, model_summary *o)
{
    const network *s = (const network *)m;
    chain_stats st;
    chain_get_stats(s->c, &st);
    o->initial_cells = s->N;
    o->cells = s->d->live_f;
    o->ruptures = st.ruptures;
    o->time = s->N ? (double)st.ruptures / (double)s->N : 0;
    o->absorbed = st.rupturable == 0;
    o->total_sides = (double)st.total_sides;
    o->max_sides = st.max_sides;
    o->gel_fraction = st.total_sides ? (double)st.max_sides / (double)st.total_sides : 0;
    o->integral = true;
}

static int net_histogram(const model *m, model_hist *out, model_error *err)
{
    const network *s = (const network *)m;
    chain_stats st;
    chain_get_stats(s->c, &st);
    for (uint32_t n = 3; n <= st.max_sides; n++) {
        uint32_t k = chain_sides_count(s->c, n);
        if (k && model_hist_push(out, n, k))
            return model_error_set(err, MODEL_ENOMEM, "out of memory for the histogram");
    }
    return MODEL_OK;
}

static size_t net_diagnostics(const model *m, model_field *out, size_t cap)
{
    const network *s = (const network *)m;
    chain_stats st;
    chain_get_stats(s->c, &st);
    double relabel = st.ruptures ? (double)st.relabel_halves / (double)st.ruptures : 0;
    model_field f[] = {
        {.name = "domain",
         .type = MODEL_FIELD_STR,
         .u.s = s->d->domain == DCEL_TORUS ? "torus" : "square"},
        {.name = "geometry", .type = MODEL_FIELD_BOOL, .u.b = s->d->x != NULL},
        {.name = "rupturable_edges", .type = MODEL_FIELD_INT, .u.i = st.rupturable},
        {.name = "doubled_edge_excluded", .type = MODEL_FIELD_INT, .u.i = st.doubled_now},
        {.name = "doubled_edge_excluded_peak", .type = MODEL_FIELD_INT, .u.i = st.doubled_peak},
        {.name = "doubled_edge_exclusions",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.doubled_events},
        {.name = "reactions_interior",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_INTERIOR]},
        {.name = "reactions_one_wall",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_ONE_WALL]},
        {.name = "reactions_two_wall",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_TWO_WALL]},
        {.name = "vertices", .type = MODEL_FIELD_INT, .u.i = s->d->live_v},
        {.name = "edges", .type = MODEL_FIELD_INT, .u.i = s->d->live_e},
        {.name = "relabel_per_rupture", .type = MODEL_FIELD_REAL, .u.r = relabel},
        {.name = "selection", .type = MODEL_FIELD_STR, .u.s = s->by_length ? "length" : "uniform"},
        {.name = "rupturable_length", .type = MODEL_FIELD_REAL, .u.r = chain_length_total(s->c)},
        {.name = "relaxations", .type = MODEL_FIELD_INT, .u.i = (int64_t)s->relaxations},
        {.name = "rules",
         .type = MODEL_FIELD_STR,
         .u.s = chain_get_rules(s->c) == CHAIN_RELAXED ? "relaxed" : "typical"},
        {.name = "reactions_halo", .type = MODEL_FIELD_INT, .u.i = (int64_t)st.by_type[CHAIN_HALO]},
        {.name = "reactions_isthmus_neighbour",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_ISTHMUS_NEIGHBOUR]},
        {.name = "reactions_isthmus_neighbour_wall",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_ISTHMUS_NEIGHBOUR_WALL]},
        {.name = "reactions_isthmus_neighbours",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_ISTHMUS_NEIGHBOURS]},
        {.name = "reactions_isthmus",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_ISTHMUS]},
        {.name = "reactions_isthmus_wall",
         .type = MODEL_FIELD_INT,
         .u.i = (int64_t)st.by_type[CHAIN_ISTHMUS_WALL]},
        {.name = "islands", .type = MODEL_FIELD_INT, .u.i = s->d->live_holes},
    };
    size_t n = sizeof f / sizeof f[0];
    for (size_t i = 0; i < n && i < cap; i++)
        out[i] = f[i];
    return n;
}

static size_t net_mem_usage(const model *m)
{
    const network *s = (const network *)m;
    return sizeof *s + dcel_bytes(s->d) + chain_bytes(s->c) + rng_state_size(s->r);
}

static int net_svg(const model *m, model_buf *out, model_error *err)
{
    const network *s = (const network *)m;
    chain_stats st;
    chain_get_stats(s->c, &st);
    char title[200];
    snprintf(title, sizeof title, "%s; %llu ruptures, t = %.4g, %u cells", s->title,
             (unsigned long long)st.ruptures, s->N ? (double)st.ruptures / (double)s->N : 0.0,
             s->d->live_f);
    int rc = svg_draw(s->d, title, out);
    if (rc == MODEL_ENOTSUP)
        return model_error_set(err, rc, "session was created without geometry");
    if (rc) return model_error_set(err, rc, "out of memory for the picture");
    return MODEL_OK;
}

static int net_statistics(const model *m, model_stats *out, model_error *err)
{
    return netstats_add(((const network *)m)->d, out, err);
}

/* Checkpoints: the payload is netsave.c's; every field a step reads is in net_state. */
static int net_save(const model *m, model_buf *out, model_error *err)
{
    const network *s = (const network *)m;
    net_state st = {.d = s->d,
                    .c = s->c,
                    .r = s->r,
                    .N = s->N,
                    .relax_every = s->relax_every,
                    .relax_sweeps = s->relax_sweeps,
                    .relaxations = s->relaxations,
                    .by_length = s->by_length};
    memcpy(st.title, s->title, sizeof st.title);
    return netsave_put(&st, out, err);
}

static int net_load(const void *data, size_t len, model **out, model_error *err)
{
    *out = NULL;
    net_state st;
    int rc = netsave_get(data, len, &st, err);
    if (rc) return rc;
    network *s = calloc(1, sizeof *s);
    if (!s) {
        chain_free(st.c);
        dcel_free(st.d);
        rng_free(st.r);
        return model_error_set(err, MODEL_ENOMEM, "out of memory");
    }
    s->base.cls = &network_class;
    s->d = st.d;
    s->c = st.c;
    s->r = st.r;
    s->N = st.N;
    s->relax_every = st.relax_every;
    s->relax_sweeps = st.relax_sweeps;
    s->relaxations = st.relaxations;
    s->by_length = st.by_length;
    memcpy(s->title, st.title, sizeof s->title);
    *out = &s->base;
    return MODEL_OK;
}

const dcel *net_dcel(const model *m)
{
    return ((const network *)m)->d;
}
const chain *net_chain(const model *m)
{
    return ((const network *)m)->c;
}

const model_class network_class = {
    .name = "network",
    .presets = net_presets,
    .options = net_options,
    .noptions = sizeof net_options / sizeof net_options[0],
    .max_cells_default = 20000000,
    .max_cells_ceiling = 268435456,
    .mem_estimate = net_mem_estimate,
    .check = net_check,
    .create = net_create,
    .free = net_free,
    .step = net_step,
    .summary = net_summary,
    .histogram = net_histogram,
    .diagnostics = net_diagnostics,
    .mem_usage = net_mem_usage,
    .svg = net_svg,
    .statistics = net_statistics,
    .statistic_names = netstats_scalars,
    .save = net_save,
    .load = net_load,
};

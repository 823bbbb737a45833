/* test_save.c -- checkpoints: load(save(m)) steps exactly as m does, for every class that
 * saves and each of its presets; every damaged blob (truncated, any flipped byte, unknown
 * version, fields that do not validate) is refused with a message, never loaded. */
#include <string.h>

#include "import.h"
#include "kinetic.h"
#include "lloyd.h"
#include "meanfield.h"
#include "network.h"
#include "test.h"

/* The presets tried per class (custom needs a histogram: large sides exercise the slots). */
static model *make_with(const model_class *cls, const char *preset, uint64_t seed,
                        const char *stepper)
{
    static const model_hist_entry hist[] = {{3, 40}, {5, 300}, {6, 900}, {7, 300},
                                            {90, 4}, {300, 2}, {1000, 1}};
    model_option_value o[2];
    size_t n = 0;
    bool custom = strcmp(preset, "custom") == 0;
    if (custom)
        o[n++] = (model_option_value){.name = "histogram",
                                      .type = MODEL_OPT_HISTOGRAM,
                                      .u.h = {hist, sizeof hist / sizeof hist[0]}};
    if (stepper)
        o[n++] = (model_option_value){.name = "stepper", .type = MODEL_OPT_STRING, .u.s = stepper};
    model_params p = {
        .preset = preset, .cells = custom ? 0 : 3000, .seed = seed, .opts = o, .nopts = n};
    model *m = NULL;
    model_error err = {0};
    int rc = model_create(cls, &p, &m, &err);
    CHECKF(rc == MODEL_OK, "%s/%s: %s", cls->name, preset, err.msg);
    return m;
}

static model *make(const model_class *cls, const char *preset, uint64_t seed)
{
    return make_with(cls, preset, seed, NULL);
}

static void step(model *m, uint64_t k)
{
    model_step_req q = {.ruptures = k, .until_time = -1};
    model_step_result res = {0};
    model_error err = {0};
    CHECKF(model_step(m, &q, &res, &err) == MODEL_OK, "%s", err.msg);
}

/* m's checkpoint (the whole state); empty on failure. */
static model_buf save(const model *m)
{
    model_buf b = {0};
    model_error err = {0};
    CHECKF(model_save(m, &b, &err) == MODEL_OK, "%s", err.msg);
    return b;
}

static bool same(const model_buf *a, const model_buf *b)
{
    return a->len == b->len && a->len && memcmp(a->data, b->data, a->len) == 0;
}

static bool same_diagnostics(const model *a, const model *b);

/* Step k1, checkpoint, load; then k2 on both: the states are equal byte for byte, and so
 * are their histograms. */
static void check_roundtrip_with(const model_class *cls, const char *preset, const char *stepper,
                                 uint64_t k1, uint64_t k2)
{
    model *a = make_with(cls, preset, 7 + k1, stepper);
    if (!a) return;
    step(a, k1);
    model_buf b0 = save(a);
    model *b = NULL;
    model_error err = {0};
    CHECKF(model_load(b0.data, b0.len, &b, &err) == MODEL_OK, "%s/%s: %s", cls->name, preset,
           err.msg);
    if (b) {
        model_buf b1 = save(b);
        CHECKF(same(&b0, &b1), "%s/%s: save(load(c)) != c", cls->name, preset);
        step(a, k2);
        step(b, k2);
        model_buf sa = save(a), sb = save(b);
        CHECKF(same(&sa, &sb), "%s/%s k1=%llu k2=%llu: loaded state stepped differently", cls->name,
               preset, (unsigned long long)k1, (unsigned long long)k2);
        model_hist ha = {0}, hb = {0};
        CHECK(model_get_histogram(a, &ha, NULL) == MODEL_OK);
        CHECK(model_get_histogram(b, &hb, NULL) == MODEL_OK);
        CHECK(ha.n == hb.n && ha.n > 0 && memcmp(ha.v, hb.v, ha.n * sizeof *ha.v) == 0);
        model_summary xa, xb;
        model_get_summary(a, &xa);
        model_get_summary(b, &xb);
        CHECK(xa.ruptures == xb.ruptures && xa.cells == xb.cells);
        CHECK(xa.absorbed || xa.ruptures == k1 + k2);
        CHECKF(same_diagnostics(a, b), "%s/%s: diagnostics differ", cls->name, preset);
        model_hist_free(&ha);
        model_hist_free(&hb);
        model_buf_free(&b1);
        model_buf_free(&sa);
        model_buf_free(&sb);
        model_free(b);
    }
    model_buf_free(&b0);
    model_free(a);
}

static void check_roundtrip(const model_class *cls, const char *preset, uint64_t k1, uint64_t k2)
{
    check_roundtrip_with(cls, preset, NULL, k1, k2);
}

/* The kinetic model saves with the one-step steppers, for every preset, at the start,
 * mid-trajectory and after one rupture; the steppers whose solver
 * history cannot be carried refuse (their sessions are replayed). */
static void check_kinetic(void)
{
    static const char *const one_step[] = {"rk8pd", "rkf45", "rkck"};
    static const char *const history[] = {"cvode", "msadams", "msbdf", "bsimp"};
    for (size_t p = 0; kinetic_class.presets[p]; p++)
        for (size_t i = 0; i < 3; i++) {
            const char *preset = kinetic_class.presets[p];
            check_roundtrip_with(&kinetic_class, preset, one_step[i], 0, 300);
            check_roundtrip_with(&kinetic_class, preset, one_step[i], 1, 1);
            check_roundtrip_with(&kinetic_class, preset, one_step[i], 700, 300);
        }
    for (size_t i = 0; i < 4; i++) {
        model *m = make_with(&kinetic_class, "hex", 1, history[i]);
        if (!m) continue;
        step(m, 100);
        model_buf b = {0};
        model_error err = {0};
        CHECKF(model_save(m, &b, &err) == MODEL_ENOTSUP && strstr(err.msg, history[i]), "%s: '%s'",
               history[i], err.msg);
        model_buf_free(&b);
        model_free(m);
    }
}

/* Write the checksum of b[0..len-8) into its last 8 bytes (a blob damaged "consistently"). */
static void reseal(model_buf *b)
{
    uint64_t h = model_checksum(b->data, b->len - 8);
    for (int i = 0; i < 8; i++)
        b->data[b->len - 8 + i] = (char)(h >> (8 * i));
}

static void put64(char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (char)(v >> (8 * i));
}

/* Expect load to refuse b with a message containing what. */
static void refused(const model_buf *b, const char *what, const char *label)
{
    model *m = NULL;
    model_error err = {0};
    int rc = model_load(b->data, b->len, &m, &err);
    CHECKF(rc == MODEL_EINVAL && !m && strstr(err.msg, what), "%s: rc %d, '%s' (want '%s')", label,
           rc, err.msg, what);
    model_free(m);
}

/* The checksum: every change of one aligned 8-byte word, at every offset of buffers of
 * every length mod 32 (whole lanes, the lane remainder and the byte tail), and every change
 * of length, gives a different sum (guaranteed by its construction, model_save.c). */
static void check_checksum(void)
{
    unsigned char buf[300];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (unsigned char)(i * 37 + 11);
    size_t same = 0, tried = 0;
    for (size_t n = 200; n < 233; n++) {
        uint64_t h = model_checksum(buf, n);
        same += model_checksum(buf, n + 1) == h || model_checksum(buf, n - 1) == h;
        for (size_t w = 0; w + 8 <= n; w += 8)
            for (int k = 0; k < 8; k++) { /* one byte, then the whole word */
                unsigned char save[8];
                memcpy(save, buf + w, 8);
                buf[w + (size_t)k] ^= (unsigned char)(1u << k);
                if (k == 7)
                    for (int j = 0; j < 8; j++)
                        buf[w + (size_t)j] ^= 0xA5;
                same += model_checksum(buf, n) == h;
                tried++;
                memcpy(buf + w, save, 8);
            }
        for (size_t t = n & ~(size_t)7; t < n; t++) { /* the tail bytes */
            buf[t] ^= 0x80;
            same += model_checksum(buf, n) == h;
            tried++;
            buf[t] ^= 0x80;
        }
    }
    CHECKF(same == 0 && tried > 7000, "%zu of %zu changes kept the checksum", same, tried);
}

static void check_damage(void)
{
    model *a = make(&meanfield_class, "custom", 3);
    step(a, 500);
    model_buf b = save(a);
    model_free(a);
    /* every truncation, every flipped byte */
    size_t bad_trunc = 0, bad_flip = 0;
    for (size_t n = 0; n < b.len; n++) {
        model *m = NULL;
        if (model_load(b.data, n, &m, NULL) != MODEL_EINVAL || m) bad_trunc++;
        model_free(m);
    }
    for (size_t i = 0; i < b.len; i++) {
        b.data[i] ^= 0x10;
        model *m = NULL;
        if (model_load(b.data, b.len, &m, NULL) != MODEL_EINVAL || m) bad_flip++;
        model_free(m);
        b.data[i] ^= 0x10;
    }
    CHECKF(bad_trunc == 0, "%zu truncations loaded", bad_trunc);
    CHECKF(bad_flip == 0, "%zu flipped bytes loaded", bad_flip);
    b.data[b.len / 2] ^= 1;
    refused(&b, "checksum mismatch", "flip");
    b.data[b.len / 2] ^= 1;
    model_buf c = {0};
    model_buf_append(&c, b.data, b.len - 3);
    refused(&c, "truncated", "truncated");
    model_buf_free(&c);

    /* layout: magic 8, version 4, name length 4, "meanfield" 9, payload length 8 */
    const size_t payload = 8 + 4 + 4 + 9 + 8;
    model_buf d = {0};
    model_buf_append(&d, b.data, b.len);
    d.data[8] = 3;
    reseal(&d);
    refused(&d, "format version 3 is unknown", "version");
    /* version 1, sealed with FNV-1a 64 (written here from its definition), still loads to
     * the same state; sealed with today's checksum it does not */
    memcpy(d.data, b.data, b.len);
    d.data[8] = 1;
    reseal(&d);
    refused(&d, "checksum mismatch", "version 1, new checksum");
    uint64_t fnv = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i + 8 < d.len; i++)
        fnv = (fnv ^ (unsigned char)d.data[i]) * 0x100000001b3ULL;
    put64(d.data + d.len - 8, fnv);
    model *v1 = NULL;
    CHECK(model_load(d.data, d.len, &v1, NULL) == MODEL_OK && v1);
    model_buf again = save(v1);
    CHECK(again.len == b.len && memcmp(again.data, b.data, b.len) == 0); /* saved as version 2 */
    model_buf_free(&again);
    model_free(v1);
    memcpy(d.data, b.data, b.len);
    memcpy(d.data + 16, "meanfielx", 9);
    reseal(&d);
    refused(&d, "unknown model 'meanfielx'", "class");
    memcpy(d.data, b.data, b.len);
    put64(d.data + payload + 16, 499); /* ruptures: no longer N - cells */
    reseal(&d);
    refused(&d, "cells after 499 ruptures", "ruptures");
    memcpy(d.data, b.data, b.len);
    put64(d.data + payload, 9); /* the payload's own version */
    reseal(&d);
    refused(&d, "payload version 9", "payload version");
    memcpy(d.data, b.data, b.len);
    put64(d.data + payload + 32 + 8 * 64, 100); /* slot capacity not a power of two */
    reseal(&d);
    refused(&d, "slot capacity 100", "capacity");
    /* a capacity of 2^30 slots (20 GB of arrays) for a chain of a few: refused before any
     * array is sized, so a small blob cannot make the loader allocate more than its size says
     * (the fuzzer's out-of-memory input); so is a used count the blob cannot hold */
    memcpy(d.data, b.data, b.len);
    put64(d.data + payload + 32 + 8 * 64, 1u << 30);
    reseal(&d);
    refused(&d, "slot capacity 1073741824", "capacity for the data");
    memcpy(d.data, b.data, b.len);
    put64(d.data + payload + 32 + 8 * 64, 1u << 20);
    put64(d.data + payload + 32 + 8 * 65, 1u << 19);
    reseal(&d);
    refused(&d, "slot capacity 1048576 / used 524288", "used slots beyond the data");
    model_buf_free(&d);
    model_buf_free(&b);
}

/* ---- network: every preset, domain, selection, geometry and relaxation ---- */

typedef struct net_variant {
    const char *preset, *domain, *selection;
    uint64_t cells, relax_every, lloyd;
    bool geometry;
    bool rect;    /* import only: the foam stretched into a 2 x 1 box (an extent of area 1) */
    bool relaxed; /* rules "relaxed" (islands as holes on a square) */
} net_variant;

static const net_variant net_variants[] = {
    {"hex", "square", "uniform", 1500, 0, 0, false, false, false},
    {"hex", "torus", "uniform", 1500, 0, 0, false, false, false},
    {"voronoi", "square", "uniform", 1500, 0, 0, false, false, false},
    {"voronoi", "torus", "uniform", 1500, 0, 0, true, false, false},
    {"voronoi", "square", "length", 1500, 0, 0, true, false, false},
    {"voronoi", "torus", "length", 1500, 100, 0, true, false, false},
    {"voronoi", "square", "uniform", 1500, 0, 2, true, false, false},
    {"4.8.8", "square", "uniform", 1500, 0, 0, false, false, false},
    {"4.6.12", "torus", "length", 1500, 0, 0, true, false, false},
    {"3.12.12", "square", "uniform", 1500, 50, 0, true, false, false},
    {"3.12.12", "torus", "uniform", 1500, 0, 0, false, false, false},
    {"import", "square", "uniform", 0, 0, 0, false, false, false},
    {"import", "square", "length", 0, 30, 0, true, false, false},
    {"import", "square", "length", 0, 0, 0, true, true, false},
    /* over the chain's threshold for prefetching every ring of the draws ahead */
    {"hex", "torus", "uniform", 50000, 0, 0, false, false, false},
    {"voronoi", "square", "length", 50000, 0, 0, true, false, false},
    /* relaxed rules (no geometry with them): holes on the square */
    {"hex", "square", "uniform", 1500, 0, 0, false, false, true},
    {"voronoi", "square", "uniform", 1500, 0, 0, false, false, true},
    {"voronoi", "torus", "uniform", 1500, 0, 0, false, false, true},
    {"import", "square", "uniform", 0, 0, 0, false, false, true},
};

static size_t holes_seen; /* loaded relaxed states that held islands */

/* The foam the import variants read: a Lloyd-relaxed Voronoi foam's polygons, and the same
 * stretched to twice its width. */
static model_foam import_foam, rect_foam;

static model *make_net(const net_variant *v, uint64_t seed)
{
    model_option_value o[7];
    size_t n = 0;
    if (v->relaxed)
        o[n++] = (model_option_value){.name = "rules", .type = MODEL_OPT_STRING, .u.s = "relaxed"};
    o[n++] = (model_option_value){.name = "domain", .type = MODEL_OPT_STRING, .u.s = v->domain};
    o[n++] =
        (model_option_value){.name = "selection", .type = MODEL_OPT_STRING, .u.s = v->selection};
    o[n++] = (model_option_value){.name = "geometry", .type = MODEL_OPT_BOOL, .u.b = v->geometry};
    if (v->relax_every)
        o[n++] = (model_option_value){
            .name = "relax_every", .type = MODEL_OPT_INT, .u.i = (int64_t)v->relax_every};
    if (v->lloyd)
        o[n++] =
            (model_option_value){.name = "lloyd", .type = MODEL_OPT_INT, .u.i = (int64_t)v->lloyd};
    if (strcmp(v->preset, "import") == 0)
        o[n++] = (model_option_value){
            .name = "foam", .type = MODEL_OPT_FOAM, .u.f = v->rect ? rect_foam : import_foam};
    model_params p = {.preset = v->preset, .cells = v->cells, .seed = seed, .opts = o, .nopts = n};
    model *m = NULL;
    model_error err = {0};
    CHECKF(model_create(&network_class, &p, &m, &err) == MODEL_OK, "%s/%s/%s: %s", v->preset,
           v->domain, v->selection, err.msg);
    return m;
}

/* Diagnostics equal field by field, reals bit for bit. */
static bool same_diagnostics(const model *a, const model *b)
{
    model_field fa[64], fb[64];
    size_t na = model_get_diagnostics(a, fa, 64), nb = model_get_diagnostics(b, fb, 64);
    if (na != nb || na > 64) return false;
    for (size_t i = 0; i < na; i++) {
        if (strcmp(fa[i].name, fb[i].name) || fa[i].type != fb[i].type) return false;
        bool eq = fa[i].type == MODEL_FIELD_STR    ? strcmp(fa[i].u.s, fb[i].u.s) == 0
                  : fa[i].type == MODEL_FIELD_REAL ? memcmp(&fa[i].u.r, &fb[i].u.r, 8) == 0
                  : fa[i].type == MODEL_FIELD_INT  ? fa[i].u.i == fb[i].u.i
                                                   : fa[i].u.b == fb[i].u.b;
        if (!eq) return false;
    }
    return true;
}

/* The loaded instance's derived structures equal a recomputation (set index, statuses,
 * length weights bit for bit, histogram), and its foam validates. */
static void check_consistent(const model *m, const char *label)
{
    char msg[256];
    CHECKF(dcel_validate(net_dcel(m), msg, sizeof msg) == 0, "%s: %s", label, msg);
    CHECKF(chain_check(net_chain(m), msg, sizeof msg) == 0, "%s: %s", label, msg);
}

/* Step k1, checkpoint, load; then k2 in two calls on the original and one on the copy: the
 * whole states (their checkpoints) are equal byte for byte, and so are the histograms, the
 * diagnostics and the length totals. */
static void net_roundtrip(const net_variant *v, uint64_t k1, uint64_t k2)
{
    char label[128];
    snprintf(label, sizeof label, "network %s/%s/%s geometry %d relax %llu%s k1 %llu", v->preset,
             v->domain, v->selection, v->geometry, (unsigned long long)v->relax_every,
             v->relaxed ? " relaxed" : "", (unsigned long long)k1);
    model *a = make_net(v, 5 + k1);
    if (!a) return;
    step(a, k1);
    model_buf b0 = save(a);
    model *b = NULL;
    model_error err = {0};
    CHECKF(model_load(b0.data, b0.len, &b, &err) == MODEL_OK, "%s: %s", label, err.msg);
    if (b) {
        check_consistent(b, label);
        holes_seen += net_dcel(b)->live_holes > 0;
        model_buf b1 = save(b);
        CHECKF(same(&b0, &b1), "%s: save(load(c)) != c", label);
        CHECKF(same_diagnostics(a, b), "%s: diagnostics differ after load", label);
        step(a, k2 / 3);
        step(a, k2 - k2 / 3);
        step(b, k2);
        model_buf sa = save(a), sb = save(b);
        CHECKF(same(&sa, &sb), "%s k2 %llu: loaded state stepped differently", label,
               (unsigned long long)k2);
        CHECKF(same_diagnostics(a, b), "%s: diagnostics differ after stepping", label);
        model_hist ha = {0}, hb = {0};
        CHECK(model_get_histogram(a, &ha, NULL) == MODEL_OK);
        CHECK(model_get_histogram(b, &hb, NULL) == MODEL_OK);
        CHECK(ha.n == hb.n && ha.n > 0 && memcmp(ha.v, hb.v, ha.n * sizeof *ha.v) == 0);
        model_summary xa;
        model_get_summary(a, &xa);
        CHECKF(xa.ruptures == k1 + k2 || (xa.absorbed && xa.ruptures < k1 + k2),
               "%s: %llu ruptures", label, (unsigned long long)xa.ruptures);
        check_consistent(b, label);
        model_hist_free(&ha);
        model_hist_free(&hb);
        model_buf_free(&b1);
        model_buf_free(&sa);
        model_buf_free(&sb);
        model_free(b);
    }
    model_buf_free(&b0);
    model_free(a);
}

/* Where the payload of a network checkpoint starts (after "network"'s header). */
#define NET_PAYLOAD (8 + 4 + 4 + 7 + 8)

/* Every byte of a small network's payload flipped and the checkpoint resealed (so only the
 * loader's own checks stand in the way): each is refused, or it loads a state whose foam and
 * chain validate and which steps. Then refusals that name the field. */
/* Every payload byte of net's checkpoint flipped (three bits each) and resealed: counts of
 * refusals, loads, and loads into an invalid state or that did not step. */
static void flip_all(const model_buf *net, size_t *refusedn, size_t *loadedn, size_t *crashed)
{
    model_buf b = {0};
    model_buf_append(&b, net->data, net->len);
    for (size_t i = NET_PAYLOAD; i + 8 < b.len; i++) {
        for (int bit = 0; bit < 8; bit += 3) {
            b.data[i] ^= (char)(1 << bit);
            reseal(&b);
            model *m = NULL;
            model_error err = {0};
            int rc = model_load(b.data, b.len, &m, &err);
            if (rc == MODEL_EINVAL && !m && err.msg[0]) {
                ++*refusedn;
            } else if (rc == MODEL_OK && m) {
                ++*loadedn;
                char msg[256];
                if (dcel_validate(net_dcel(m), msg, sizeof msg) ||
                    chain_check(net_chain(m), msg, sizeof msg))
                    ++*crashed;
                model_step_req q = {.ruptures = 20, .until_time = -1};
                model_step_result res;
                model_step(m, &q, &res, &err);
                if (dcel_validate(net_dcel(m), msg, sizeof msg)) ++*crashed;
            } else {
                ++*crashed;
            }
            model_free(m);
            b.data[i] ^= (char)(1 << bit);
        }
    }
    model_buf_free(&b);
}

/* A relaxed 120-cell square foam stepped until it holds an island (NULL: none formed). */
static model *relaxed_island(void)
{
    net_variant v = {"voronoi", "square", "uniform", 120, 0, 0, false, false, true};
    model *a = NULL;
    for (uint64_t seed = 1; seed < 40 && !a; seed++) {
        a = make_net(&v, seed);
        while (a && net_dcel(a)->live_holes == 0) {
            model_summary sum;
            model_get_summary(a, &sum);
            if (sum.absorbed) break;
            step(a, 1);
        }
        if (a && net_dcel(a)->live_holes == 0) {
            model_free(a);
            a = NULL;
        }
    }
    CHECKF(a != NULL, "no 120-cell relaxed foam formed an island in 39 seeds");
    return a;
}

static void set32(char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (char)(v >> (8 * i));
}

/* A free hole record made to name a live half-edge that names no loop (the record's half and
 * that half-edge's hhole pointing at each other), resealed: two consistent changes no single
 * flip makes. A rupture through that half-edge would take the free record for a cell's
 * (dcel_hole_del of a record without a face: a write far out of fhole), so the load refuses
 * it. */
static void net_damage_free_hole(void)
{
    model *a = relaxed_island();
    if (!a) return;
    const dcel *d = net_dcel(a);
    uint32_t r = d->hole_free, h = DCEL_NONE;
    for (uint32_t f = 0; f < d->nf && h == DCEL_NONE; f++)
        if (d->sides[f] && d->hhole[d->fhalf[f]] == DCEL_NONE) h = d->fhalf[f];
    CHECK(r != DCEL_NONE && h != DCEL_NONE);
    model_buf b = save(a);
    const char *tag = NULL;
    for (size_t i = NET_PAYLOAD; i + 4 <= b.len && !tag; i++)
        if (memcmp(b.data + i, "HOLE", 4) == 0) tag = b.data + i;
    CHECK(tag != NULL);
    if (tag && r != DCEL_NONE && h != DCEL_NONE) {
        size_t hhole = (size_t)(tag - b.data) + 4 + 8 + 3 * 8 + 4 * (size_t)d->nf;
        size_t rec = hhole + 4 * (size_t)d->nh;
        set32(b.data + hhole + 4 * (size_t)h, r);
        set32(b.data + rec + 16 * (size_t)r, h); /* its half */
        reseal(&b);
        refused(&b, "hole record", "a free hole record claimed by a half-edge");
    }
    model_buf_free(&b);
    model_free(a);
}

/* flip_all over net's checkpoint: no damaged payload loads into an invalid state, and both
 * outcomes happen (a flip in a coordinate's low bits, a deleted slot or a stale draw ahead
 * is a state that validates; one in the structure is refused). */
static void check_flips(const model_buf *net, const char *label)
{
    size_t refusedn = 0, loadedn = 0, crashed = 0;
    flip_all(net, &refusedn, &loadedn, &crashed);
    CHECKF(crashed == 0, "%s: %zu damaged payloads loaded into an invalid state", label, crashed);
    CHECKF(refusedn > 0 && loadedn > 0, "%s: %zu refused, %zu loaded", label, refusedn, loadedn);
}

/* A relaxed square foam stepped until it holds an island: its checkpoint's every byte
 * flipped is refused or loads a valid state that steps (the HOLE section included). */
static void net_damage_relaxed(void)
{
    model *a = relaxed_island();
    if (!a) return;
    model_buf b = save(a);
    model_free(a);
    check_flips(&b, "relaxed");
    model_buf_free(&b);
}

static void net_damage(void)
{
    net_variant v = {"voronoi", "torus", "length", 40, 7, 0, true, false, false};
    model *a = make_net(&v, 3);
    if (!a) return;
    step(a, 10);
    model_buf b = save(a);
    model_free(a);
    check_flips(&b, "voronoi torus");

    model_buf d = {0};
    model_buf_append(&d, b.data, b.len);
    put64(d.data + NET_PAYLOAD, 9);
    reseal(&d);
    refused(&d, "payload version 9", "network payload version");
    memcpy(d.data, b.data, b.len);
    put64(d.data + NET_PAYLOAD + 8 + 12, 41); /* OPTS: N */
    reseal(&d);
    refused(&d, "of N = 41", "network N");
    memcpy(d.data, b.data, b.len);
    memcpy(d.data + NET_PAYLOAD + 8, "OPTZ", 4);
    reseal(&d);
    refused(&d, "section OPTS expected", "network section tag");
    model_buf_free(&d);
    model_buf_free(&b);
}

/* A checkpoint's generator state (the last bytes of the meanfield and network payloads)
 * zeroed, resealed: taus2 never reaches that state (each component keeps its significant
 * bits nonzero), and from it every draw is 0, so a step's rejection loop (rng_below) would
 * never end, uncancellable. The load refuses it. */
static void check_rng_state(void)
{
    model *mf = make(&meanfield_class, meanfield_class.presets[0], 5);
    net_variant v = {"voronoi", "torus", "uniform", 300, 0, 0, false, false, false};
    model *net = make_net(&v, 5);
    model *ms[] = {mf, net};
    for (size_t i = 0; i < 2; i++) {
        if (!ms[i]) continue;
        step(ms[i], 50);
        model_buf b = save(ms[i]);
        CHECK(b.len > 8 + 24);
        if (b.len > 8 + 24) {
            memset(b.data + b.len - 8 - 24, 0, 24);
            reseal(&b);
            refused(&b, "rng", ms[i]->cls->name);
        }
        model_buf_free(&b);
        model_free(ms[i]);
    }
}

/* tests/data/network-v2.ckpt: a checkpoint written before relaxed rules were saved (frame
 * version 1 with FNV-1a, network payload version 2) of a 300-cell Voronoi square, seed 3,
 * after 150 ruptures. It loads, and it is exactly the state this build reaches from the
 * same start: both save to the same bytes, and step alike. */
static void check_network_v2(void)
{
    FILE *f = fopen(FOAM_SOURCE_DIR "/tests/data/network-v2.ckpt", "rb");
    CHECK(f != NULL);
    if (!f) return;
    static char data[1 << 16];
    size_t n = fread(data, 1, sizeof data, f);
    fclose(f);
    CHECK(n > NET_PAYLOAD + 8 && n < sizeof data && data[8] == 1 && data[NET_PAYLOAD] == 2);
    model *old = NULL;
    model_error err = {0};
    CHECKF(model_load(data, n, &old, &err) == MODEL_OK, "version 2: %s", err.msg);
    if (!old) return;
    check_consistent(old, "version 2");
    model_params p = {.preset = "voronoi", .cells = 300, .seed = 3};
    model *now = NULL;
    CHECK(model_create(&network_class, &p, &now, &err) == MODEL_OK);
    if (now) {
        step(now, 150);
        model_buf a = save(old), b = save(now);
        CHECK(same(&a, &b));
        step(old, 100);
        step(now, 100);
        model_buf_free(&a);
        model_buf_free(&b);
        a = save(old), b = save(now);
        CHECK(same(&a, &b));
        model_buf_free(&a);
        model_buf_free(&b);
    }
    model_free(now);
    model_free(old);
}

static void check_network(void)
{
    rng *r = rng_alloc(11);
    dcel *g = NULL;
    char msg[256];
    CHECK(lloyd_generate(300, r, DCEL_SQUARE, 2, true, &g, msg, sizeof msg) == MODEL_OK);
    rng_free(r);
    if (!g || import_export(g, &import_foam) != MODEL_OK) {
        CHECK(0);
        dcel_free(g);
        return;
    }
    dcel_free(g);
    double *wide = malloc(import_foam.nv * sizeof *wide);
    CHECK(wide != NULL);
    if (!wide) return;
    for (size_t i = 0; i < import_foam.nv; i++)
        wide[i] = 2 * import_foam.x[i];
    rect_foam = import_foam;
    rect_foam.x = wide;
    for (size_t i = 0; i < sizeof net_variants / sizeof net_variants[0]; i++) {
        const net_variant *v = &net_variants[i];
        bool big = v->cells > 10000;
        net_roundtrip(v, 0, 900);
        net_roundtrip(v, 1, 1);
        net_roundtrip(v, big ? 20000 : 700, big ? 5000 : 250);
        if (!big) net_roundtrip(v, 333, 1000); /* down to a small foam: 1500 -> 167 cells */
    }
    free(wide);
    import_export_free(&import_foam);
    CHECKF(holes_seen > 0, "no relaxed checkpoint held an island");
    net_damage();
    net_damage_relaxed();
    net_damage_free_hole();
    check_rng_state();
    check_network_v2();
}

int main(void)
{
    const model_class *const *v = model_classes();
    int classes = 0;
    for (size_t i = 0; v[i]; i++) {
        if (!v[i]->save) continue;
        classes++;
        /* their options: check_network, check_kinetic */
        if (v[i] == &network_class || v[i] == &kinetic_class) continue;
        for (size_t p = 0; v[i]->presets[p]; p++) {
            check_roundtrip(v[i], v[i]->presets[p], 0, 1000);
            check_roundtrip(v[i], v[i]->presets[p], 1, 1);
            check_roundtrip(v[i], v[i]->presets[p], 1700, 900);
        }
    }
    CHECK(classes >= 1); /* meanfield at least */
    check_checksum();
    check_damage();
    check_network();
    check_kinetic();
    return TEST_DONE();
}

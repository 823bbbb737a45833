/* test_save.c -- checkpoints: load(save(m)) steps exactly as m does, for every class that
 * saves and each of its presets; every damaged blob (truncated, any flipped byte, unknown
 * version, fields that do not validate) is refused with a message, never loaded. */
#include <string.h>

#include "meanfield.h"
#include "test.h"

/* The presets tried per class (custom needs a histogram: large sides exercise the slots). */
static model *make(const model_class *cls, const char *preset, uint64_t seed)
{
    static const model_hist_entry hist[] = {{3, 40}, {5, 300}, {6, 900}, {7, 300},
                                            {90, 4}, {300, 2}, {1000, 1}};
    model_option_value o = {.name = "histogram",
                            .type = MODEL_OPT_HISTOGRAM,
                            .u.h = {hist, sizeof hist / sizeof hist[0]}};
    bool custom = strcmp(preset, "custom") == 0;
    model_params p = {.preset = preset,
                      .cells = custom ? 0 : 3000,
                      .seed = seed,
                      .opts = custom ? &o : NULL,
                      .nopts = custom ? 1 : 0};
    model *m = NULL;
    model_error err = {0};
    int rc = model_create(cls, &p, &m, &err);
    CHECKF(rc == MODEL_OK, "%s/%s: %s", cls->name, preset, err.msg);
    return m;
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

/* Step k1, checkpoint, load; then k2 on both: the states are equal byte for byte, and so
 * are their histograms. */
static void check_roundtrip(const model_class *cls, const char *preset, uint64_t k1, uint64_t k2)
{
    model *a = make(cls, preset, 7 + k1);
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
    d.data[8] = 2;
    reseal(&d);
    refused(&d, "format version 2 is unknown", "version");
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
    model_buf_free(&d);
    model_buf_free(&b);
}

int main(void)
{
    const model_class *const *v = model_classes();
    int classes = 0;
    for (size_t i = 0; v[i]; i++) {
        if (!v[i]->save) continue;
        classes++;
        for (size_t p = 0; v[i]->presets[p]; p++) {
            check_roundtrip(v[i], v[i]->presets[p], 0, 1000);
            check_roundtrip(v[i], v[i]->presets[p], 1, 1);
            check_roundtrip(v[i], v[i]->presets[p], 1700, 900);
        }
    }
    CHECK(classes >= 1); /* meanfield at least */
    check_damage();
    return TEST_DONE();
}

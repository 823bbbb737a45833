/* jsonmodel.c -- JSON <-> core conversions: create requests into model_params (driven by
 * each class's option table), a class's description, and the compact JSON text of every
 * answer. Nothing here reads a session (jsonsession.c renders those), so foam-ensemble links
 * this file without the session table. */
#include "jsonmodel.h"

#include <ctype.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rng.h"

int jm_get_uint(json_t *v, uint64_t max, uint64_t *out)
{
    if (json_is_integer(v)) {
        json_int_t i = json_integer_value(v);
        if (i < 0 || (uint64_t)i > max) return -1;
        *out = (uint64_t)i;
        return 0;
    }
    if (json_is_real(v)) { /* 1e5 is a fine way to write 100000; 2.5 is not */
        double d = json_real_value(v);
        if (!(d >= 0) || d != floor(d) || d > (double)max || d >= 9.2e18) return -1;
        *out = (uint64_t)d;
        return 0;
    }
    return -2;
}

static const char *opt_type_name(model_opt_type t)
{
    switch (t) {
    case MODEL_OPT_INT:
        return "integer";
    case MODEL_OPT_REAL:
        return "number";
    case MODEL_OPT_BOOL:
        return "boolean";
    case MODEL_OPT_STRING:
        return "string";
    case MODEL_OPT_HISTOGRAM:
        return "histogram";
    case MODEL_OPT_FOAM:
        return "foam";
    }
    return "?";
}

static int cmp_sides(const void *a, const void *b)
{
    const model_hist_entry *x = a, *y = b;
    return (x->sides > y->sides) - (x->sides < y->sides);
}

/* Parse a histogram object {"6": 80, ...} into a sorted array. */
static int parse_hist(json_t *obj, const char *name, model_hist_entry **out, size_t *n, char *err,
                      size_t errlen)
{
    size_t cap = json_object_size(obj);
    if (cap == 0) {
        snprintf(err, errlen, "'%s' must hold at least one side number", name);
        return -1;
    }
    model_hist_entry *v = malloc(cap * sizeof *v);
    if (!v) {
        snprintf(err, errlen, "out of memory");
        return JM_ENOMEM;
    }
    size_t k = 0;
    const char *key;
    json_t *val;
    json_object_foreach(obj, key, val)
    {
        size_t len = strlen(key);
        bool digits = len > 0 && len <= 18 && key[0] != '0';
        for (size_t i = 0; i < len; i++)
            digits = digits && isdigit((unsigned char)key[i]);
        if (!digits) {
            snprintf(err, errlen, "'%s': key '%s' is not a side number", name, key);
            free(v);
            return -1;
        }
        if (!json_is_number(val)) {
            snprintf(err, errlen, "'%s': the value for '%s' must be a number", name, key);
            free(v);
            return -1;
        }
        v[k].sides = strtoll(key, NULL, 10);
        v[k].count = json_number_value(val);
        k++;
    }
    /* O(n log n) whatever the order sent; keys are distinct (no leading zeros, duplicates
     * refused by the parser), so sides are too */
    qsort(v, k, sizeof *v, cmp_sides);
    *out = v;
    *n = k;
    return 0;
}

/* The vertices [[x, y], ...] of a foam object into x and y (n entries). */
static int parse_vertices(json_t *arr, const char *name, double *x, double *y, char *err,
                          size_t errlen)
{
    size_t i;
    json_t *p;
    json_array_foreach(arr, i, p)
    {
        json_t *a = json_array_get(p, 0), *b = json_array_get(p, 1);
        if (!json_is_array(p) || json_array_size(p) != 2 || !json_is_number(a) ||
            !json_is_number(b)) {
            snprintf(err, errlen, "'%s': vertex %zu must be a pair of numbers [x, y]", name, i);
            return -1;
        }
        x[i] = json_number_value(a);
        y[i] = json_number_value(b);
    }
    return 0;
}

/* The cells [[i, j, k, ...], ...] of a foam object into loops and start (ncells + 1). The
 * loop lengths were bounded by the caller; indices are checked against the vertices by the
 * model, which names the cell. */
static int parse_loops(json_t *arr, const char *name, uint32_t *loops, size_t *start, char *err,
                       size_t errlen)
{
    size_t c, k = 0;
    json_t *cell;
    json_array_foreach(arr, c, cell)
    {
        start[c] = k;
        size_t j;
        json_t *iv;
        json_array_foreach(cell, j, iv)
        {
            json_int_t v = json_is_integer(iv) ? json_integer_value(iv) : -1;
            if (v < 0 || v > (json_int_t)UINT32_MAX - 2) {
                snprintf(err, errlen, "'%s': cell %zu: entry %zu is not a vertex index", name, c,
                         j);
                return -1;
            }
            loops[k++] = (uint32_t)v;
        }
    }
    start[json_array_size(arr)] = k;
    return 0;
}

/* A foam object {"vertices": [[x, y], ...], "cells": [[i, j, k, ...], ...], optionally
 * "walls": [i, ...]} into f, its arrays appended to b->arrays (the walls after the loops). The
 * counts are held to the spec's bounds (model.h) before anything is allocated, so the arrays are
 * bounded whatever the request holds. */
static int parse_foam(json_t *obj, const model_option_spec *s, jm_params_buf *b, model_foam *f,
                      char *err, size_t errlen)
{
    const char *key;
    json_t *val, *jv = json_object_get(obj, "vertices"), *jc = json_object_get(obj, "cells"),
                 *jw = json_object_get(obj, "walls");
    json_object_foreach(obj, key, val)
    {
        if (strcmp(key, "vertices") == 0 || strcmp(key, "cells") == 0 || strcmp(key, "walls") == 0)
            continue;
        snprintf(err, errlen, "'%s': unknown field '%s' (a foam has vertices, cells and walls)",
                 s->name, key);
        return -1;
    }
    if (jw && (!json_is_array(jw) || json_array_size(jw) > json_array_size(jv))) {
        snprintf(err, errlen, "'%s': 'walls' must be a list of at most one index per vertex",
                 s->name);
        return -1;
    }
    if (!json_is_array(jv) || !json_is_array(jc)) {
        snprintf(err, errlen,
                 "'%s' needs arrays 'vertices' ([x, y] pairs) and 'cells' (vertex "
                 "loops)",
                 s->name);
        return -1;
    }
    size_t nv = json_array_size(jv), nc = json_array_size(jc), total = 0;
    if ((double)nc < s->min || (double)nc > s->max) {
        snprintf(err, errlen, "'%s': %zu cells is outside [%.17g, %.17g]", s->name, nc, s->min,
                 s->max);
        return -1;
    }
    if ((double)nv > s->max * MODEL_FOAM_VERTICES_PER_CELL) {
        snprintf(err, errlen, "'%s': %zu vertices is more than %.17g (%d per cell)", s->name, nv,
                 s->max * MODEL_FOAM_VERTICES_PER_CELL, MODEL_FOAM_VERTICES_PER_CELL);
        return -1;
    }
    size_t c;
    json_t *cell;
    json_array_foreach(jc, c, cell)
    {
        if (!json_is_array(cell) || json_array_size(cell) > MODEL_FOAM_LOOP_MAX) {
            snprintf(err, errlen, "'%s': cell %zu must be an array of at most %d vertex indices",
                     s->name, c, MODEL_FOAM_LOOP_MAX);
            return -1;
        }
        total += json_array_size(cell);
    }
    size_t nw = jw ? json_array_size(jw) : 0;
    double *x = malloc((nv ? 2 * nv : 1) * sizeof *x);
    uint32_t *loops = malloc((total + nw ? total + nw : 1) * sizeof *loops);
    size_t *start = malloc((nc + 1) * sizeof *start);
    b->arrays[b->narrays++] = x;
    b->arrays[b->narrays++] = loops;
    b->arrays[b->narrays++] = start;
    if (!x || !loops || !start) {
        snprintf(err, errlen, "out of memory");
        return JM_ENOMEM;
    }
    if (parse_vertices(jv, s->name, x, x + nv, err, errlen) ||
        parse_loops(jc, s->name, loops, start, err, errlen))
        return -1;
    size_t i;
    json_t *iv;
    json_array_foreach(jw, i, iv)
    {
        json_int_t v = json_is_integer(iv) ? json_integer_value(iv) : -1;
        if (v < 0 || v > (json_int_t)UINT32_MAX - 2) {
            snprintf(err, errlen, "'%s': walls entry %zu is not a vertex index", s->name, i);
            return -1;
        }
        loops[total + i] = (uint32_t)v;
    }
    *f = (model_foam){.x = x,
                      .y = x + nv,
                      .nv = nv,
                      .loops = loops,
                      .start = start,
                      .ncells = nc,
                      .walls_marked = jw != NULL,
                      .walls = loops + total,
                      .nwalls = nw};
    return 0;
}

const char *const jm_create_common[] = {"model", "preset", "cells", "seed", "record", NULL};

__attribute__((format(printf, 4, 5))) static int refuse(jm_problem *pr, int status,
                                                        const char *slug, const char *fmt, ...)
{
    pr->status = status;
    pr->slug = slug;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(pr->detail, sizeof pr->detail, fmt, ap);
    va_end(ap);
    return -1;
}

/* The model and its preset. */
static int create_class(json_t *body, jm_create *c, jm_problem *pr)
{
    json_t *jm = json_object_get(body, "model"), *jp = json_object_get(body, "preset");
    if (!json_is_string(jm))
        return refuse(pr, 422, "invalid-field",
                      "'model' is required and must be a string (one of /v1/models)");
    c->cls = model_find(json_string_value(jm));
    if (!c->cls)
        return refuse(pr, 422, "unknown-model", "unknown model '%s'", json_string_value(jm));
    if (!json_is_string(jp))
        return refuse(pr, 422, "invalid-field", "'preset' is required and must be a string");
    if (!model_has_preset(c->cls, json_string_value(jp)))
        return refuse(pr, 422, "unknown-preset", "model '%s' has no preset '%s'", c->cls->name,
                      json_string_value(jp));
    return 0;
}

/* cells (within the limit) and seed. */
static int create_sizes(json_t *body, uint64_t limit, jm_create *c, uint64_t *cells_out,
                        uint64_t *seed_out, jm_problem *pr)
{
    json_t *jc = json_object_get(body, "cells"), *js = json_object_get(body, "seed");
    uint64_t cells = 0, seed = 0;
    if (jc) {
        int rc = jm_get_uint(jc, UINT64_MAX >> 1, &cells);
        if (rc == -2) return refuse(pr, 422, "invalid-field", "'cells' must be an integer");
        if (rc || cells < 1)
            return refuse(pr, 422, "out-of-range", "'cells' must be an integer >= 1");
        if (cells > limit)
            return refuse(pr, 422, "limit-exceeded",
                          "cells = %llu exceeds the limit max-cells-%s = %llu",
                          (unsigned long long)cells, c->cls->name, (unsigned long long)limit);
    }
    if (js) {
        int rc = jm_get_uint(js, RNG_SEED_MAX, &seed);
        if (rc == -2) return refuse(pr, 422, "invalid-field", "'seed' must be an integer");
        if (rc)
            return refuse(pr, 422, "out-of-range", "'seed' must be an integer in [0, %llu]",
                          (unsigned long long)RNG_SEED_MAX);
    }
    c->seeded = js != NULL;
    *cells_out = cells;
    *seed_out = seed;
    return 0;
}

int jm_create_parse(json_t *body, uint64_t (*max_cells)(const model_class *cls, const void *ctx),
                    const void *ctx, jm_create *c, jm_problem *pr)
{
    memset(c, 0, sizeof *c);
    uint64_t cells = 0, seed = 0;
    if (create_class(body, c, pr) ||
        create_sizes(body, max_cells ? max_cells(c->cls, ctx) : UINT64_MAX >> 1, c, &cells, &seed,
                     pr))
        return -1;
    char err[256];
    int prc = jm_params(c->cls, body, jm_create_common, &c->pb, err, sizeof err);
    if (prc)
        return prc == JM_ENOMEM ? refuse(pr, 503, "out-of-memory", "%s", err)
                                : refuse(pr, 422, "invalid-field", "%s", err);
    c->pb.p.preset = json_string_value(json_object_get(body, "preset"));
    c->pb.p.cells = cells;
    c->pb.p.seed = seed;
    model_error me = {0};
    if (model_params_check(c->cls, &c->pb.p, &me))
        return refuse(pr, 422, "invalid-field", "%s", me.msg);
    return 0;
}

void jm_create_free(jm_create *c)
{
    jm_params_free(&c->pb);
}

int jm_params(const model_class *cls, json_t *body, const char *const *common, jm_params_buf *b,
              char *err, size_t errlen)
{
    memset(b, 0, sizeof *b);
    size_t n = json_object_size(body);
    b->opts = calloc(n ? n : 1, sizeof *b->opts);
    b->hists = calloc(n ? n : 1, sizeof *b->hists);
    b->arrays = calloc(n ? 3 * n : 1, sizeof *b->arrays);
    if (!b->opts || !b->hists || !b->arrays) {
        snprintf(err, errlen, "out of memory");
        return JM_ENOMEM;
    }
    const char *key;
    json_t *val;
    json_object_foreach(body, key, val)
    {
        bool is_common = false;
        for (size_t i = 0; common[i]; i++)
            is_common = is_common || strcmp(common[i], key) == 0;
        if (is_common) continue;
        const model_option_spec *s = model_option_find(cls, key);
        if (!s) {
            snprintf(err, errlen, "unknown field '%s' for model '%s'", key, cls->name);
            return -1;
        }
        model_option_value *o = &b->opts[b->p.nopts];
        o->name = s->name;
        o->type = s->type;
        bool ok = true;
        switch (s->type) {
        case MODEL_OPT_INT: {
            if (json_is_integer(val)) {
                o->u.i = json_integer_value(val);
            } else if (json_is_real(val) && json_real_value(val) == floor(json_real_value(val)) &&
                       fabs(json_real_value(val)) < 9e18) {
                o->u.i = (int64_t)json_real_value(val);
            } else {
                ok = false;
            }
            break;
        }
        case MODEL_OPT_REAL:
            ok = json_is_number(val);
            o->u.r = json_number_value(val);
            break;
        case MODEL_OPT_BOOL:
            ok = json_is_boolean(val);
            o->u.b = json_is_true(val);
            break;
        case MODEL_OPT_STRING:
            ok = json_is_string(val);
            o->u.s = json_string_value(val);
            break;
        case MODEL_OPT_HISTOGRAM:
            ok = json_is_object(val);
            if (ok) {
                model_hist_entry *v;
                size_t k;
                int rc = parse_hist(val, key, &v, &k, err, errlen);
                if (rc) return rc;
                b->hists[b->nhists++] = v;
                o->u.h.v = v;
                o->u.h.n = k;
            }
            break;
        case MODEL_OPT_FOAM:
            ok = json_is_object(val);
            int rc = ok ? parse_foam(val, s, b, &o->u.f, err, errlen) : 0;
            if (rc) return rc;
            break;
        }
        if (!ok && s->type == MODEL_OPT_FOAM) {
            snprintf(err, errlen,
                     "'%s' must be an object {\"vertices\": [[x, y], ...], "
                     "\"cells\": [[i, j, k, ...], ...]}",
                     key);
            return -1;
        }
        if (!ok) {
            snprintf(err, errlen, "'%s' must be a %s", key, opt_type_name(s->type));
            return -1;
        }
        b->p.nopts++;
    }
    b->p.opts = b->opts;
    return 0;
}

void jm_params_free(jm_params_buf *b)
{
    for (size_t i = 0; i < b->nhists; i++)
        free(b->hists[i]);
    free(b->hists);
    for (size_t i = 0; i < b->narrays; i++)
        free(b->arrays[i]);
    free(b->arrays);
    free(b->opts);
    memset(b, 0, sizeof *b);
}

int jm_real(double x, char *out, size_t cap)
{
    /* %g drops trailing zeros, so if some form of at most 15 digits reads back as x, %.15g
     * is that form (a double carries more than 15 significant digits); else 16 or 17 */
    int n = 0;
    for (int prec = 15; prec <= 17; prec++) {
        n = snprintf(out, cap, "%.*g", prec, x);
        if (strtod(out, NULL) == x) break;
    }
    return n;
}

/* jm_real's form kept a JSON real (a '.' or an exponent). Returns the length. */
static int shortest_real(double x, char *out, size_t cap)
{
    int n = jm_real(x, out, cap);
    if (!strpbrk(out, ".eEn") && (size_t)n + 2 < cap) { /* 1.0 stays a real: "1.0" */
        memcpy(out + n, ".0", 3);
        n += 2;
    }
    return n;
}

/* Copy text (jansson's compact output), rewriting every real number outside strings in its
 * shortest round-trip form. Integers and strings are copied as they are. */
static char *shorten_reals(const char *text, size_t *len)
{
    size_t n = strlen(text);
    model_buf b = {0};
    int rc = model_buf_append(&b, "", 0);
    for (size_t i = 0; i < n && !rc;) {
        if (text[i] == '"') { /* a string: up to its closing quote, escapes skipped */
            size_t j = i + 1;
            while (j < n && text[j] != '"')
                j += text[j] == '\\' ? 2 : 1;
            j = j < n ? j + 1 : n;
            rc = model_buf_append(&b, text + i, j - i);
            i = j;
        } else if (text[i] == '-' || isdigit((unsigned char)text[i])) {
            size_t j = i;
            bool real = false;
            while (j < n && strchr("+-0123456789.eE", text[j])) {
                real = real || text[j] == '.' || text[j] == 'e' || text[j] == 'E';
                j++;
            }
            char num[40];
            if (real && j - i < sizeof num) {
                double x = strtod(text + i, NULL);
                int k = shortest_real(x, num, sizeof num);
                rc = model_buf_append(&b, num, (size_t)k);
            } else {
                rc = model_buf_append(&b, text + i, j - i);
            }
            i = j;
        } else {
            size_t j = i;
            while (j < n && text[j] != '"' && text[j] != '-' && !isdigit((unsigned char)text[j]))
                j++;
            rc = model_buf_append(&b, text + i, j - i);
            i = j;
        }
    }
    if (rc) {
        model_buf_free(&b);
        return NULL;
    }
    *len = b.len;
    return b.data;
}

int jm_buf_real(model_buf *b, double x)
{
    if (!isfinite(x)) return model_buf_append(b, "null", 4);
    char num[40];
    int k = shortest_real(x, num, sizeof num);
    return model_buf_append(b, num, (size_t)k);
}

int jm_buf_int(model_buf *b, long long v)
{
    return model_buf_printf(b, "%lld", v);
}

int jm_buf_str(model_buf *b, const char *s)
{
    json_t *j = json_string(s);
    char *text = j ? json_dumps(j, JSON_ENCODE_ANY | JSON_COMPACT) : NULL;
    json_decref(j);
    int rc = text ? model_buf_append(b, text, strlen(text)) : MODEL_ENOMEM;
    free(text);
    return rc;
}

int jm_buf_json(model_buf *b, const json_t *j)
{
    size_t len = 0;
    char *text = jm_dumps(j, &len);
    int rc = text ? model_buf_append(b, text, len) : MODEL_ENOMEM;
    free(text);
    return rc;
}

char *jm_dumps(const json_t *j, size_t *len)
{
    char *text = j ? json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    if (!text) return NULL;
    char *out = shorten_reals(text, len);
    free(text);
    return out;
}

json_t *jm_class(const model_class *c)
{
    json_t *presets = json_array(), *opts = json_array();
    for (size_t i = 0; c->presets[i]; i++)
        json_array_append_new(presets, json_string(c->presets[i]));
    for (size_t i = 0; i < c->noptions; i++) {
        const model_option_spec *s = &c->options[i];
        json_t *o = json_object();
        json_object_set_new(o, "name", json_string(s->name));
        json_object_set_new(o, "type", json_string(opt_type_name(s->type)));
        if (s->def) json_object_set_new(o, "default", json_string(s->def));
        if (s->type == MODEL_OPT_INT || s->type == MODEL_OPT_REAL ||
            s->type == MODEL_OPT_HISTOGRAM || s->type == MODEL_OPT_FOAM) {
            json_object_set_new(o, "min", json_real(s->min));
            json_object_set_new(o, "max", json_real(s->max));
        }
        if (s->choices) {
            json_t *ch = json_array();
            for (size_t k = 0; s->choices[k]; k++)
                json_array_append_new(ch, json_string(s->choices[k]));
            json_object_set_new(o, "choices", ch);
        }
        json_object_set_new(o, "doc", json_string(s->doc ? s->doc : ""));
        json_array_append_new(opts, o);
    }
    return json_pack("{s:s,s:o,s:o}", "name", c->name, "presets", presets, "options", opts);
}

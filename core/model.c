/* model.c -- model registry, option checking and the dispatch wrappers of model.h. */
#include "model.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

extern const model_class meanfield_class;
extern const model_class kinetic_class;
extern const model_class network_class;

static const model_class *const registry[] = {
    &meanfield_class,
    &kinetic_class,
    &network_class,
    NULL,
};

const model_class *const *model_classes(void)
{
    return registry;
}

const model_class *model_find(const char *name)
{
    if (!name) return NULL;
    for (size_t i = 0; registry[i]; i++)
        if (strcmp(registry[i]->name, name) == 0) return registry[i];
    return NULL;
}

bool model_has_preset(const model_class *cls, const char *preset)
{
    if (!preset) return false;
    for (size_t i = 0; cls->presets[i]; i++)
        if (strcmp(cls->presets[i], preset) == 0) return true;
    return false;
}

const model_option_spec *model_option_find(const model_class *cls, const char *name)
{
    for (size_t i = 0; i < cls->noptions; i++)
        if (strcmp(cls->options[i].name, name) == 0) return &cls->options[i];
    return NULL;
}

static const char *type_name(model_opt_type t)
{
    switch (t) {
    case MODEL_OPT_INT:
        return "an integer";
    case MODEL_OPT_REAL:
        return "a number";
    case MODEL_OPT_BOOL:
        return "a boolean";
    case MODEL_OPT_STRING:
        return "a string";
    case MODEL_OPT_HISTOGRAM:
        return "an object of side counts";
    case MODEL_OPT_FOAM:
        return "a foam (vertices and cells)";
    }
    return "?";
}

/* A FOAM value's shape against its bounds (model.h): counts and loop lengths. */
static int check_foam(const model_option_spec *s, const model_foam *f, model_error *err)
{
    if ((double)f->ncells < s->min || (double)f->ncells > s->max)
        return model_error_set(err, MODEL_EINVAL,
                               "option '%s': %zu cells is outside [%.17g, %.17g]", s->name,
                               f->ncells, s->min, s->max);
    double vmax = s->max * MODEL_FOAM_VERTICES_PER_CELL;
    if ((double)f->nv > vmax)
        return model_error_set(err, MODEL_EINVAL,
                               "option '%s': %zu vertices is more than %.17g (%d per cell)",
                               s->name, f->nv, vmax, MODEL_FOAM_VERTICES_PER_CELL);
    for (size_t c = 0; c < f->ncells; c++) {
        size_t len = f->start[c + 1] - f->start[c];
        if (f->start[c + 1] < f->start[c] || len > MODEL_FOAM_LOOP_MAX)
            return model_error_set(err, MODEL_EINVAL,
                                   "option '%s': cell %zu has more than %d vertices", s->name, c,
                                   MODEL_FOAM_LOOP_MAX);
    }
    return MODEL_OK;
}

/* Check one value against its spec. */
static int check_value(const model_option_spec *s, const model_option_value *v, model_error *err)
{
    if (v->type != s->type)
        return model_error_set(err, MODEL_EINVAL, "option '%s' must be %s", s->name,
                               type_name(s->type));
    switch (s->type) {
    case MODEL_OPT_INT:
        if ((double)v->u.i < s->min || (double)v->u.i > s->max)
            return model_error_set(err, MODEL_EINVAL,
                                   "option '%s' = %lld is outside [%.17g, %.17g]", s->name,
                                   (long long)v->u.i, s->min, s->max);
        break;
    case MODEL_OPT_REAL:
        if (!isfinite(v->u.r) || v->u.r < s->min || v->u.r > s->max)
            return model_error_set(err, MODEL_EINVAL, "option '%s' = %g is outside [%.17g, %.17g]",
                                   s->name, v->u.r, s->min, s->max);
        break;
    case MODEL_OPT_BOOL:
        break;
    case MODEL_OPT_STRING: {
        bool ok = !s->choices;
        for (size_t i = 0; s->choices && s->choices[i]; i++)
            if (strcmp(s->choices[i], v->u.s) == 0) ok = true;
        if (!ok)
            return model_error_set(err, MODEL_EINVAL, "option '%s': unknown value '%s'", s->name,
                                   v->u.s);
        break;
    }
    case MODEL_OPT_HISTOGRAM:
        for (size_t i = 0; i < v->u.h.n; i++) {
            const model_hist_entry *e = &v->u.h.v[i];
            if ((double)e->sides < s->min || (double)e->sides > s->max)
                return model_error_set(err, MODEL_EINVAL,
                                       "option '%s': side number %lld is outside [%.17g, %.17g]",
                                       s->name, (long long)e->sides, s->min, s->max);
            if (!isfinite(e->count) || e->count < 0)
                return model_error_set(err, MODEL_EINVAL,
                                       "option '%s': value for %lld sides must be finite and >= 0",
                                       s->name, (long long)e->sides);
            if (i > 0 && e->sides <= v->u.h.v[i - 1].sides)
                return model_error_set(err, MODEL_EINVAL,
                                       "option '%s': side numbers must be distinct and sorted",
                                       s->name);
        }
        break;
    case MODEL_OPT_FOAM:
        return check_foam(s, &v->u.f, err);
    }
    return MODEL_OK;
}

int model_params_check(const model_class *cls, const model_params *p, model_error *err)
{
    if (!model_has_preset(cls, p->preset))
        return model_error_set(err, MODEL_EINVAL, "model '%s' has no preset '%s'", cls->name,
                               p->preset ? p->preset : "(none)");
    for (size_t i = 0; i < p->nopts; i++) {
        const model_option_spec *s = model_option_find(cls, p->opts[i].name);
        if (!s)
            return model_error_set(err, MODEL_EINVAL, "model '%s' has no option '%s'", cls->name,
                                   p->opts[i].name);
        for (size_t j = 0; j < i; j++)
            if (strcmp(p->opts[j].name, p->opts[i].name) == 0)
                return model_error_set(err, MODEL_EINVAL, "option '%s' given twice",
                                       p->opts[i].name);
        int rc = check_value(s, &p->opts[i], err);
        if (rc) return rc;
    }
    return cls->check ? cls->check(p, err) : MODEL_OK;
}

const model_option_value *model_params_get(const model_params *p, const char *name)
{
    for (size_t i = 0; i < p->nopts; i++)
        if (strcmp(p->opts[i].name, name) == 0) return &p->opts[i];
    return NULL;
}

int64_t model_params_int(const model_params *p, const char *name, int64_t def)
{
    const model_option_value *v = model_params_get(p, name);
    return v && v->type == MODEL_OPT_INT ? v->u.i : def;
}

double model_params_real(const model_params *p, const char *name, double def)
{
    const model_option_value *v = model_params_get(p, name);
    if (v && v->type == MODEL_OPT_REAL) return v->u.r;
    if (v && v->type == MODEL_OPT_INT) return (double)v->u.i;
    return def;
}

bool model_params_bool(const model_params *p, const char *name, bool def)
{
    const model_option_value *v = model_params_get(p, name);
    return v && v->type == MODEL_OPT_BOOL ? v->u.b : def;
}

const char *model_params_string(const model_params *p, const char *name, const char *def)
{
    const model_option_value *v = model_params_get(p, name);
    return v && v->type == MODEL_OPT_STRING ? v->u.s : def;
}

int model_create(const model_class *cls, const model_params *p, model **out, model_error *err)
{
    *out = NULL;
    int rc = model_params_check(cls, p, err);
    if (rc) return rc;
    rc = cls->create(p, out, err);
    if (rc) *out = NULL;
    return rc;
}

void model_free(model *m)
{
    if (m) m->cls->free(m);
}

int model_step(model *m, const model_step_req *req, model_step_result *res, model_error *err)
{
    res->performed = 0;
    res->stop = MODEL_STOP_DONE;
    return m->cls->step(m, req, res, err);
}

void model_get_summary(const model *m, model_summary *out)
{
    memset(out, 0, sizeof *out);
    m->cls->summary(m, out);
}

int model_get_histogram(const model *m, model_hist *out, model_error *err)
{
    model_hist_clear(out);
    return m->cls->histogram(m, out, err);
}

size_t model_get_diagnostics(const model *m, model_field *out, size_t cap)
{
    return m->cls->diagnostics ? m->cls->diagnostics(m, out, cap) : 0;
}

size_t model_fields_copy(const model_field *f, size_t n, model_field *out, size_t cap)
{
    for (size_t i = 0; i < n && i < cap; i++)
        out[i] = f[i];
    return n;
}

size_t model_get_mem_usage(const model *m)
{
    return m->cls->mem_usage(m);
}

size_t model_mem_estimate(const model_class *cls, const model_params *p)
{
    return cls->mem_estimate(p);
}

int model_get_svg(const model *m, model_buf *out, model_error *err)
{
    if (!m->cls->svg)
        return model_error_set(err, MODEL_ENOTSUP, "model '%s' draws no pictures", m->cls->name);
    return m->cls->svg(m, out, err);
}

void model_stats_real(model_stats *s, const char *name, double v)
{
    if (s->nfields < MODEL_STATS_FIELDS)
        s->field[s->nfields++] = (model_field){.name = name, .type = MODEL_FIELD_REAL, .u.r = v};
}

void model_stats_int(model_stats *s, const char *name, int64_t v)
{
    if (s->nfields < MODEL_STATS_FIELDS)
        s->field[s->nfields++] = (model_field){.name = name, .type = MODEL_FIELD_INT, .u.i = v};
}

double *model_stats_table(model_stats *s, const char *name, const char *const *columns,
                          size_t ncols, size_t nrows)
{
    if (s->ntables == MODEL_STATS_TABLES || (ncols && nrows > SIZE_MAX / ncols)) return NULL;
    size_t cnt = nrows * ncols;
    double *v = calloc(cnt ? cnt : 1, sizeof *v);
    if (!v) return NULL;
    s->table[s->ntables++] =
        (model_table){.name = name, .columns = columns, .ncols = ncols, .nrows = nrows, .v = v};
    return v;
}

void model_stats_free(model_stats *s)
{
    for (size_t i = 0; i < s->ntables; i++)
        free(s->table[i].v);
    *s = (model_stats){0};
}

/* The moments of the side distribution every model has. */
static int side_moments(const model *m, model_stats *out, model_error *err)
{
    model_hist h = {0};
    int rc = model_get_histogram(m, &h, err);
    double n0 = 0, n1 = 0;
    for (size_t i = 0; !rc && i < h.n; i++) {
        n0 += h.v[i].count;
        n1 += h.v[i].count * (double)h.v[i].sides;
    }
    double mean = n0 > 0 ? n1 / n0 : 0, var = 0;
    for (size_t i = 0; !rc && i < h.n; i++) {
        double d = (double)h.v[i].sides - mean;
        var += h.v[i].count * d * d;
    }
    model_hist_free(&h);
    if (rc) return rc;
    model_stats_real(out, "cells", n0);
    if (n0 > 0) {
        model_stats_real(out, "mean_sides", mean);
        model_stats_real(out, "mu2", var / n0);
    }
    return MODEL_OK;
}

const char *model_stat_name(const model_class *cls, const char *name)
{
    static const char *const common[] = {"mean_sides", "mu2", NULL};
    for (const char *const *n = common; *n; n++)
        if (strcmp(*n, name) == 0) return *n;
    for (const char *const *n = cls->statistic_names; n && *n; n++)
        if (strcmp(*n, name) == 0) return *n;
    return NULL;
}

double model_stats_value(const model_stats *s, const char *name)
{
    for (size_t i = 0; i < s->nfields; i++) {
        const model_field *f = &s->field[i];
        if (strcmp(f->name, name)) continue;
        if (f->type == MODEL_FIELD_REAL) return f->u.r;
        if (f->type == MODEL_FIELD_INT) return (double)f->u.i;
    }
    return NAN;
}

int model_get_statistics(const model *m, model_stats *out, model_error *err)
{
    *out = (model_stats){0};
    int rc = side_moments(m, out, err);
    if (!rc && m->cls->statistics) rc = m->cls->statistics(m, out, err);
    if (rc) model_stats_free(out);
    return rc;
}

uint64_t model_ruptures_until(uint64_t N, uint64_t m, double until_time)
{
    if (N == 0 || !(until_time > (double)m / (double)N)) return 0;
    double x = until_time * (double)N;
    if (x >= 1.8e19) return UINT64_MAX - m;
    uint64_t t = (uint64_t)x; /* then fix rounding so the test matches the reported time */
    while (t > m && (double)(t - 1) / (double)N >= until_time)
        t--;
    while ((double)t / (double)N < until_time)
        t++;
    return t > m ? t - m : 0;
}

void model_hist_clear(model_hist *h)
{
    h->n = 0;
}

int model_hist_push(model_hist *h, int64_t sides, double count)
{
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 32;
        model_hist_entry *v = realloc(h->v, cap * sizeof *v);
        if (!v) return MODEL_ENOMEM;
        h->v = v;
        h->cap = cap;
    }
    h->v[h->n].sides = sides;
    h->v[h->n].count = count;
    h->n++;
    return MODEL_OK;
}

void model_hist_free(model_hist *h)
{
    free(h->v);
    h->v = NULL;
    h->n = h->cap = 0;
}

int model_buf_append(model_buf *b, const char *s, size_t n)
{
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n + 1)
            cap *= 2;
        char *d = realloc(b->data, cap);
        if (!d) return MODEL_ENOMEM;
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->len, s, n);
    b->len += n;
    b->data[b->len] = '\0';
    return MODEL_OK;
}

int model_buf_printf(model_buf *b, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0) return MODEL_EINVAL;
    if ((size_t)n < sizeof tmp) return model_buf_append(b, tmp, (size_t)n);
    char *big = malloc((size_t)n + 1);
    if (!big) return MODEL_ENOMEM;
    va_start(ap, fmt);
    vsnprintf(big, (size_t)n + 1, fmt, ap);
    va_end(ap);
    int rc = model_buf_append(b, big, (size_t)n);
    free(big);
    return rc;
}

void model_buf_free(model_buf *b)
{
    free(b->data);
    b->data = NULL;
    b->len = b->cap = 0;
}

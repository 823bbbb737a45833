/* kinetic_test.h -- helpers the kinetic model's test programs share: create an instance from
 * a few options, step it to a time, read its diagnostics, check every reported number is sane
 * and compare two states bit for bit. Included by one test program each (static functions). */
#ifndef FOAM_KINETIC_TEST_H
#define FOAM_KINETIC_TEST_H

#include <stdint.h>
#include <string.h>

#include "kinetic.h"
#include "model.h"
#include "test.h"

typedef struct {
    const char *preset, *eq, *stepper;
    int64_t nmax, cap;
    double rtol, atol;
    const model_hist_entry *h;
    size_t nh;
    bool full; /* cvode at a fixed n_max: all of it from the start (option window false) */
} spec;

static inline int make(const spec *sp, model **out, model_error *err)
{
    model_option_value o[8];
    size_t n = 0;
    o[n++] = (model_option_value){
        .name = "equations", .type = MODEL_OPT_STRING, .u.s = sp->eq ? sp->eq : "gel"};
    o[n++] = (model_option_value){
        .name = "stepper", .type = MODEL_OPT_STRING, .u.s = sp->stepper ? sp->stepper : "rk8pd"};
    o[n++] = (model_option_value){.name = "n_max", .type = MODEL_OPT_INT, .u.i = sp->nmax};
    if (sp->cap)
        o[n++] = (model_option_value){.name = "n_max_cap", .type = MODEL_OPT_INT, .u.i = sp->cap};
    o[n++] = (model_option_value){
        .name = "rtol", .type = MODEL_OPT_REAL, .u.r = sp->rtol ? sp->rtol : 1e-10};
    o[n++] = (model_option_value){
        .name = "atol", .type = MODEL_OPT_REAL, .u.r = sp->atol ? sp->atol : 1e-14};
    if (sp->full)
        o[n++] = (model_option_value){.name = "window", .type = MODEL_OPT_BOOL, .u.b = false};
    if (sp->h) {
        o[n].name = "histogram";
        o[n].type = MODEL_OPT_HISTOGRAM;
        o[n].u.h.v = sp->h;
        o[n].u.h.n = sp->nh;
        n++;
    }
    model_params p = {
        .preset = sp->preset ? sp->preset : "hex", .cells = 1000000, .opts = o, .nopts = n};
    return model_create(&kinetic_class, &p, out, err);
}

static inline model *mk(const spec *sp)
{
    model *m = NULL;
    model_error e = {0};
    int rc = make(sp, &m, &e);
    CHECKF(rc == MODEL_OK, "create: %s", e.msg);
    return m;
}

static inline const model_field *field(const model *m, const char *name)
{
    static model_field f[64]; /* test-only scratch */
    size_t n = model_get_diagnostics(m, f, 64);
    for (size_t i = 0; i < n && i < 64; i++)
        if (strcmp(f[i].name, name) == 0) return &f[i];
    return NULL;
}

static inline double dg(const model *m, const char *name)
{
    const model_field *f = field(m, name);
    CHECKF(f != NULL, "no field %s", name);
    return !f ? NAN : f->type == MODEL_FIELD_REAL ? f->u.r : (double)f->u.i;
}

static inline const char *ds(const model *m, const char *name)
{
    const model_field *f = field(m, name);
    return f && f->type == MODEL_FIELD_STR ? f->u.s : "";
}

static inline model_stop go(model *m, double t)
{
    model_step_req rq = {.ruptures = UINT64_MAX, .until_time = t};
    model_step_result r;
    model_error e = {0};
    int rc = model_step(m, &rq, &r, &e);
    CHECKF(rc == MODEL_OK, "step: %s", e.msg);
    return r.stop;
}

/* Every reported number is finite and in range (never NaN, no negative density). */
static inline void check_sane(const model *m)
{
    model_summary s;
    model_get_summary(m, &s);
    CHECK(isfinite(s.cells) && s.cells >= 0 && isfinite(s.time) && isfinite(s.total_sides));
    CHECK(s.gel_fraction >= 0 && s.gel_fraction <= 1 && !s.integral);
    model_field f[64];
    size_t n = model_get_diagnostics(m, f, 64);
    for (size_t i = 0; i < n && i < 64; i++)
        if (f[i].type == MODEL_FIELD_REAL) CHECKF(isfinite(f[i].u.r), "%s not finite", f[i].name);
    model_hist h = {0};
    model_error e;
    CHECK(model_get_histogram(m, &h, &e) == MODEL_OK);
    for (size_t i = 0; i < h.n; i++)
        CHECK(h.v[i].count > 0 && isfinite(h.v[i].count));
    model_hist_free(&h);
}

/* Same state, bit for bit: memcmp of the vectors, and the summary. */
static inline bool same_state(const model *a, const model *b)
{
    model_summary sa, sb;
    model_get_summary(a, &sa);
    model_get_summary(b, &sb);
    return kin_dim(a) == kin_dim(b) &&
           memcmp(kin_state(a), kin_state(b), kin_dim(a) * sizeof(double)) == 0 &&
           sa.time == sb.time && sa.ruptures == sb.ruptures && sa.cells == sb.cells &&
           dg(a, "err_estimate") == dg(b, "err_estimate");
}

#endif

/* model.h -- the one interface every foam model (meanfield, kinetic, network) implements.
 *
 * A model is a class (struct model_class: name, presets, option table, methods) and an
 * instance (struct model, opaque to callers; each model's own struct starts with it).
 * The server has no per-model code: it validates a create request against the class's
 * option table (model_params_check), then calls the methods through the model_* wrappers.
 *
 * Conventions shared by every method:
 *  - integer status codes (MODEL_OK or a MODEL_E* code), details in a caller-owned
 *    model_error; the core never prints, exits or aborts on bad input;
 *  - no hidden shared state: an instance owns its RNG and all its memory, so distinct
 *    instances may be used from distinct threads without locks;
 *  - randomness only from the seed (GSL rng), and stepping k1 then k2 ruptures gives
 *    bit-for-bit the state stepping k1+k2 gives. */
#ifndef FOAM_MODEL_H
#define FOAM_MODEL_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "polygons.h"
#include "status.h"

/* ---- options: a class declares them, the server fills them from JSON ---- */
typedef enum {
    MODEL_OPT_INT,       /* integer in [min, max] */
    MODEL_OPT_REAL,      /* finite real in [min, max] */
    MODEL_OPT_BOOL,      /* true/false */
    MODEL_OPT_STRING,    /* one of choices (NULL-terminated) */
    MODEL_OPT_HISTOGRAM, /* object side number -> nonnegative value */
    MODEL_OPT_FOAM       /* a foam's polygons: vertex coordinates and cells as vertex loops */
} model_opt_type;

typedef struct model_option_spec {
    const char *name;
    model_opt_type type;
    double min, max; /* INT/REAL: inclusive bounds; HISTOGRAM: on sides; FOAM: on cells */
    const char *const *choices; /* STRING: allowed values, NULL-terminated */
    const char *def;            /* default, as text, for documentation */
    const char *doc;            /* one line */
} model_option_spec;

typedef struct model_hist_entry {
    int64_t sides;
    double count;
} model_hist_entry;

typedef struct model_option_value {
    const char *name;
    model_opt_type type;
    union {
        int64_t i;
        double r;
        bool b;
        const char *s;
        struct {
            const model_hist_entry *v; /* sorted by sides, sides distinct */
            size_t n;
        } h;
        model_foam f;
    } u;
} model_option_value;

/* What a create request carries. Strings and arrays are borrowed for the call only. */
typedef struct model_params {
    const char *preset;
    uint64_t cells; /* 0 = implied by the preset (custom histograms) */
    uint64_t seed;
    const model_option_value *opts;
    size_t nopts;
    /* Polled by the long parts of a build (between Lloyd iterations): set, model_create
     * stops with MODEL_ECANCELLED and makes nothing. NULL: never. */
    const atomic_bool *cancel;
} model_params;

/* ---- queries ---- */
typedef struct model_summary {
    uint64_t initial_cells; /* N: the time scale, t = ruptures / N */
    double cells;           /* current number of cells (real for the kinetic model) */
    uint64_t ruptures;      /* ruptures performed so far */
    double time;            /* t */
    bool absorbed;          /* no further step can change the state */
    double total_sides;     /* sum of |f| over cells */
    double max_sides;       /* largest side count present (kinetic: see its diagnostics) */
    double gel_fraction;    /* model's gel measure, in [0, 1] */
    bool integral;          /* counts are integers (stochastic models) */
} model_summary;

typedef struct model_hist {
    model_hist_entry *v; /* ascending sides, nonzero counts only */
    size_t n, cap;
} model_hist;

/* A named scalar a model reports beside the summary (solver status, defects, ...). */
typedef enum {
    MODEL_FIELD_REAL,
    MODEL_FIELD_INT,
    MODEL_FIELD_BOOL,
    MODEL_FIELD_STR
} model_field_type;
typedef struct model_field {
    const char *name;
    model_field_type type;
    union {
        double r;
        int64_t i;
        bool b;
        const char *s; /* points into the instance; valid until its next step/free */
    } u;
} model_field;

/* Statistics of the state (GET .../statistics): named scalars and named tables of reals, in
 * core types; the server renders them without knowing the model. Every model gets the
 * side-distribution moments from its histogram (model_get_statistics); a class adds its own.
 * Names and column names are static strings. A table is nrows x ncols reals, row-major,
 * owned by the model_stats (model_stats_free). A quantity that is undefined in the current
 * state (a fit with fewer than two points) is left out, never NaN. */
#define MODEL_STATS_FIELDS 32
#define MODEL_STATS_TABLES 8
typedef struct model_table {
    const char *name;
    const char *const *columns;
    size_t ncols, nrows;
    double *v;
} model_table;
typedef struct model_stats {
    model_field field[MODEL_STATS_FIELDS];
    size_t nfields;
    model_table table[MODEL_STATS_TABLES];
    size_t ntables;
} model_stats;

/* Growable byte buffer (for pictures). */
typedef struct model_buf {
    char *data;
    size_t len, cap;
} model_buf;

/* ---- stepping ---- */
typedef enum {
    MODEL_STOP_DONE = 0, /* performed all requested ruptures */
    MODEL_STOP_TIME,     /* reached until_time */
    MODEL_STOP_ABSORBED, /* absorbing state: no rupture possible */
    MODEL_STOP_NUMERIC,  /* the model cannot continue (see its diagnostics) */
    MODEL_STOP_CANCELLED /* req->cancel was seen set; the state is consistent */
} model_stop;

/* Wall time within which a step aims to poll req->cancel, whatever the model and its size:
 * the chains every so many ruptures (the network also after every relaxation, which is never
 * cut), the kinetic model at every right-hand side (one of them at the largest n_max costs
 * about this much). */
#define MODEL_CANCEL_POLL_MS 50

typedef struct model_step_req {
    uint64_t ruptures; /* at most this many ruptures (kinetic: t advances by ruptures/N) */
    double until_time; /* stop once t reaches it; < 0 means no time target */
    /* Polled within MODEL_CANCEL_POLL_MS of work; once it reads true the step returns
     * MODEL_OK with MODEL_STOP_CANCELLED at a consistent state (what was done is kept and
     * counted in performed). NULL: never cancelled. */
    const atomic_bool *cancel;
} model_step_req;

typedef struct model_step_result {
    uint64_t performed; /* ruptures done by this call */
    model_stop stop;
} model_step_result;

/* ---- the class ---- */
typedef struct model model;
struct model {
    const struct model_class *cls;
};

typedef struct model_class {
    const char *name;
    const char *const *presets; /* NULL-terminated */
    const model_option_spec *options;
    size_t noptions;
    /* The server's cell limit for this model: default and the largest value its
     * --max-cells-NAME setting accepts (cells = the time scale N for the kinetic model). */
    uint64_t max_cells_default, max_cells_ceiling;
    /* True when the seed plays no part (an instance is a function of its options): an
     * ensemble of such a model has one replica and no error bars. */
    bool deterministic;
    /* Upper bound of the bytes create would allocate; 0 if params are unusable. */
    size_t (*mem_estimate)(const model_params *p);
    /* The checks create makes of params before building anything (what a request is refused
     * for at once, 422): called by model_params_check. May be NULL. */
    int (*check)(const model_params *p, model_error *err);
    /* Create an instance (params already checked by model_params_check). */
    int (*create)(const model_params *p, model **out, model_error *err);
    void (*free)(model *m);
    /* Advance. On error the instance holds a consistent state (possibly advanced). */
    int (*step)(model *m, const model_step_req *req, model_step_result *res, model_error *err);
    void (*summary)(const model *m, model_summary *out);
    int (*histogram)(const model *m, model_hist *out, model_error *err);
    /* Fill up to cap extra fields; returns how many are available. May be NULL. */
    size_t (*diagnostics)(const model *m, model_field *out, size_t cap);
    size_t (*mem_usage)(const model *m);
    /* SVG picture; NULL when the model has none. */
    int (*svg)(const model *m, model_buf *out, model_error *err);
    /* Add the class's own statistics to out, which holds the side-distribution moments
     * already (model_get_statistics). O(cells log cells) at most. May be NULL. */
    int (*statistics)(const model *m, model_stats *out, model_error *err);
    /* The scalar statistics that method may add (NULL-terminated; NULL: none), which a
     * series or an ensemble may record at each time (model_stat_name). */
    const char *const *statistic_names;
    /* Checkpoints (model_save.c frames them): save appends the instance's whole state, RNG
     * included, to out; load rebuilds an instance from those bytes, checking every field
     * (MODEL_EINVAL naming the first that does not validate). Then load(save(m)) steps
     * exactly as m does. NULL when the model has none (sessions are restored by replay). */
    int (*save)(const model *m, model_buf *out, model_error *err);
    int (*load)(const void *data, size_t len, model **out, model_error *err);
} model_class;

/* ---- registry and wrappers (model.c) ---- */

/* The class named name, or NULL. This function can't fail. */
const model_class *model_find(const char *name);
/* The NULL-terminated list of every class. */
const model_class *const *model_classes(void);
/* True if preset is one of cls's presets. */
bool model_has_preset(const model_class *cls, const char *preset);
/* The spec of option name in cls, or NULL. */
const model_option_spec *model_option_find(const model_class *cls, const char *name);

/* Check p against cls: known preset, known option names (no duplicates), types and bounds.
 * Returns MODEL_OK or MODEL_EINVAL with a message naming the offending field. */
int model_params_check(const model_class *cls, const model_params *p, model_error *err);

/* Look up an option value in p; NULL when absent (the caller applies its default). */
const model_option_value *model_params_get(const model_params *p, const char *name);
int64_t model_params_int(const model_params *p, const char *name, int64_t def);
double model_params_real(const model_params *p, const char *name, double def);
bool model_params_bool(const model_params *p, const char *name, bool def);
const char *model_params_string(const model_params *p, const char *name, const char *def);

/* Upper bound of the bytes creating an instance of cls from p would allocate (p already
 * checked); 0 if p is unusable. This function can't fail. */
size_t model_mem_estimate(const model_class *cls, const model_params *p);
/* Check, then create. On failure *out is NULL and err says why. */
int model_create(const model_class *cls, const model_params *p, model **out, model_error *err);
void model_free(model *m); /* NULL is a no-op */
int model_step(model *m, const model_step_req *req, model_step_result *res, model_error *err);
void model_get_summary(const model *m, model_summary *out);
int model_get_histogram(const model *m, model_hist *out, model_error *err);
size_t model_get_diagnostics(const model *m, model_field *out, size_t cap);
/* For a class's diagnostics method: copy the first min(n, cap) fields of f to out; returns n
 * (the diagnostics contract). This function can't fail. */
size_t model_fields_copy(const model_field *f, size_t n, model_field *out, size_t cap);
size_t model_get_mem_usage(const model *m);
int model_get_svg(const model *m, model_buf *out, model_error *err);
/* Statistics: from the histogram, "cells", "mean_sides" and "mu2" (the variance of the side
 * number, sum p_n (n - <n>)^2), then the class's own. On failure out is freed, err says why. */
int model_get_statistics(const model *m, model_stats *out, model_error *err);
/* The recordable scalar statistic of cls called name: "mean_sides", "mu2" (every model) or
 * one of cls->statistic_names; the class's static copy of the name, NULL if there is none
 * ("cells" is not one: series and ensembles record it already). This can't fail. */
const char *model_stat_name(const model_class *cls, const char *name);
/* The value of the scalar statistic name in s (integers as reals), or NaN when s lacks it
 * (undefined in that state, e.g. a fit with one point). This can't fail. */
double model_stats_value(const model_stats *s, const char *name);
/* Helpers for statistics methods: add a field (ignored once MODEL_STATS_FIELDS are
 * there: a class stays well below), add a table of nrows x ncols zeros and return its
 * values (NULL: MODEL_ENOMEM, or MODEL_STATS_TABLES reached). free: NULL-safe, zeroes. */
void model_stats_real(model_stats *s, const char *name, double v);
void model_stats_int(model_stats *s, const char *name, int64_t v);
double *model_stats_table(model_stats *s, const char *name, const char *const *columns,
                          size_t ncols, size_t nrows);
void model_stats_free(model_stats *s);

/* ---- checkpoints (model_save.c) ----
 * A checkpoint is "FOAMCKPT", u32 format version (MODEL_CKPT_VERSION), u32 length of the
 * class name, the name, u64 payload length, the payload (the class's save), then the u64
 * checksum of every byte before it (model_checksum; FNV-1a in version 1, which is still
 * read); integers little-endian. */
#define MODEL_CKPT_VERSION 2
/* True if m's class can save and load checkpoints. This function can't fail. */
bool model_can_save(const model *m);
/* Append m's checkpoint to out. MODEL_ENOTSUP without save, MODEL_ENOMEM. */
int model_save(const model *m, model_buf *out, model_error *err);
/* A new instance from a checkpoint. MODEL_EINVAL with a message naming what is wrong and
 * where (truncated, checksum, version, class, the field that does not validate). */
int model_load(const void *data, size_t len, model **out, model_error *err);
/* The checkpoint checksum of n bytes: any change within one aligned 8-byte word is always
 * detected, other damage with probability 1 - 2^-64 (model_save.c). This function can't
 * fail. */
uint64_t model_checksum(const void *data, size_t n);

/* Little-endian fields for save methods: put appends (MODEL_ENOMEM), get reads from a
 * cursor and returns -1, consuming nothing, when fewer bytes remain. */
int model_buf_put_u64(model_buf *b, uint64_t v);
typedef struct model_reader {
    const unsigned char *p;
    size_t left;
} model_reader;
int model_get_u64(model_reader *r, uint64_t *v);
int model_get_bytes(model_reader *r, void *out, size_t n);

/* For stochastic models: the number of ruptures still to do, from m done out of N initial
 * cells, until t = m/N (computed as a double, as reported) first reaches until_time.
 * Returns 0 if already there. This function can't fail. */
uint64_t model_ruptures_until(uint64_t N, uint64_t m, double until_time);

/* Histogram buffer helpers. push returns MODEL_ENOMEM on allocation failure. */
void model_hist_clear(model_hist *h);
int model_hist_push(model_hist *h, int64_t sides, double count);
void model_hist_free(model_hist *h);

/* Byte buffer helpers; append returns MODEL_ENOMEM on allocation failure. */
int model_buf_append(model_buf *b, const char *s, size_t n);
int model_buf_printf(model_buf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void model_buf_free(model_buf *b);

#endif

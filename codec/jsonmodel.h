/* jsonmodel.h -- JSON <-> core conversions for the handlers. */
#ifndef FOAMD_JSONMODEL_H
#define FOAMD_JSONMODEL_H

#include <jansson.h>

#include "model.h"

/* The largest model time a request may name (a step's until_time or time, an ensemble's or
 * series' recording times): no model's time scale reaches it, so larger is a client error
 * (422), and rupture counts derived from it stay far from UINT64_MAX. */
#define JM_TIME_MAX 1e9
#define JM_STR_(x) #x
#define JM_STR(x) JM_STR_(x)
#define JM_TIME_MAX_TEXT JM_STR(JM_TIME_MAX) /* "1e9", for messages */

/* Storage behind a model_params built from JSON (strings borrow from the JSON body). */
typedef struct jm_params_buf {
    model_params p;
    model_option_value *opts;
    model_hist_entry **hists;
    size_t nhists;
    void **arrays; /* the arrays of FOAM values, three per value */
    size_t narrays;
} jm_params_buf;

/* Fill b->p's options from every field of body not named in common (NULL-terminated), by
 * cls's option table. Returns 0, -1 with a message (unknown field, wrong type), or
 * JM_ENOMEM (an allocation failed: the request may be fine). The caller sets
 * b->p.preset/cells/seed and always calls jm_params_free. */
#define JM_ENOMEM (-2)
/* The fields of a create request that are not model options (NULL-terminated): the create
 * handler and the store's restore read a request the same way. */
extern const char *const jm_create_common[];

int jm_params(const model_class *cls, json_t *body, const char *const *common, jm_params_buf *b,
              char *err, size_t errlen);
void jm_params_free(jm_params_buf *b);

/* A create request read and checked (model, preset, cells, seed, the class's options): the
 * create handler and the store's restore share it, so a stored request is rebuilt exactly as
 * it was accepted. */
typedef struct jm_create {
    const model_class *cls;
    bool seeded;      /* the request named its seed (in pb.p.seed); else the caller sets it */
    jm_params_buf pb; /* pb.p: preset, cells (0: the preset's), seed, options */
} jm_create;
/* Why a request is refused: an HTTP status, a problem slug (problems.c) and the detail. */
typedef struct jm_problem {
    int status;
    const char *slug;
    char detail[1024]; /* the handler cuts it to what a problem holds */
} jm_problem;

/* Read body into c; max_cells(cls, ctx) is the cell limit (NULL: none, as at a restore, which
 * keeps what was accepted). 0, or -1 with *pr. Either way the caller calls jm_create_free. */
int jm_create_parse(json_t *body, uint64_t (*max_cells)(const model_class *cls, const void *ctx),
                    const void *ctx, jm_create *c, jm_problem *pr);
void jm_create_free(jm_create *c);

/* A nonnegative integer (or an integral real) <= max: 0; -1 out of range; -2 not a number. */
int jm_get_uint(json_t *v, uint64_t max, uint64_t *out);

/* x in the fewest significant digits that read back as exactly x (shortest round-trip;
 * 1 is "1"), as JSON and CSV answers print reals; out holds >= 32 bytes. Returns the length.
 * This function can't fail. */
int jm_real(double x, char *out, size_t cap);

/* j as compact JSON text, every real in its shortest round-trip form ("time":0.8):
 * malloc'd, NUL-terminated, *len bytes; NULL on allocation or encoding failure. */
char *jm_dumps(const json_t *j, size_t *len);

/* Streaming JSON, for answers too large to build as a jansson tree first (a tree takes about
 * ten times its text): append to b a real as jm_dumps writes it (shortest round-trip form;
 * null if not finite), an integer, a string (quoted and escaped as jansson does) or j's
 * jm_dumps text. 0, or MODEL_ENOMEM. */
int jm_buf_real(model_buf *b, double x);
int jm_buf_int(model_buf *b, long long v);
int jm_buf_str(model_buf *b, const char *s);
int jm_buf_json(model_buf *b, const json_t *j);

/* A class's description: name, presets, options. */
json_t *jm_class(const model_class *c);

#endif

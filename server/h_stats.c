/* h_stats.c -- GET /v1/sessions/{id}/statistics: the model's statistics (model_stats) as JSON.
 *
 * The rendering is generic: every field becomes a member (integers, reals, booleans,
 * strings), every table an array of row objects keyed by its column names; a real that is
 * a whole number below 2^53 is written as an integer (cells, side numbers), one that is not
 * finite as null. Statistics read the model itself, so they are computed only when no step
 * owns it (409 while one runs), as for the snapshot. */
#include <math.h>

#include "http.h"

static json_t *number(double v)
{
    if (!isfinite(v)) return json_null();
    if (v == floor(v) && fabs(v) < 9007199254740992.0) return json_integer((json_int_t)v);
    return json_real(v);
}

static json_t *field_json(const model_field *f)
{
    switch (f->type) {
    case MODEL_FIELD_REAL:
        return isfinite(f->u.r) ? json_real(f->u.r) : json_null();
    case MODEL_FIELD_INT:
        return json_integer((json_int_t)f->u.i);
    case MODEL_FIELD_BOOL:
        return json_boolean(f->u.b);
    case MODEL_FIELD_STR:
        return json_string(f->u.s);
    }
    return json_null();
}

static json_t *table_json(const model_table *t)
{
    json_t *rows = json_array();
    for (size_t i = 0; rows && i < t->nrows; i++) {
        json_t *row = json_object();
        for (size_t j = 0; row && j < t->ncols; j++)
            json_object_set_new(row, t->columns[j], number(t->v[i * t->ncols + j]));
        if (!row || json_array_append_new(rows, row)) {
            json_decref(rows);
            return NULL;
        }
    }
    return rows;
}

/* The statistics object, or NULL on allocation failure. */
static json_t *stats_json(const char *id, const model_stats *st)
{
    json_t *o = json_object();
    if (!o || json_object_set_new(o, "id", json_string(id))) goto fail;
    for (size_t i = 0; i < st->nfields; i++)
        if (json_object_set_new(o, st->field[i].name, field_json(&st->field[i]))) goto fail;
    for (size_t i = 0; i < st->ntables; i++) {
        json_t *t = table_json(&st->table[i]);
        if (!t || json_object_set_new(o, st->table[i].name, t)) goto fail;
    }
    return o;
fail:
    json_decref(o);
    return NULL;
}

typedef struct stats_ctx {
    model_stats st;
    model_error err;
} stats_ctx;

/* Computed on the model itself, under the session lock while no step owns it. */
static int compute(const model *m, void *ctx)
{
    stats_ctx *c = ctx;
    return model_get_statistics(m, &c->st, &c->err);
}

enum MHD_Result h_session_statistics(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    stats_ctx c = {0};
    int rc = 0;
    sess_status ss = sess_with_model(s, compute, &c, &rc);
    enum MHD_Result res;
    json_t *o = NULL;
    if (ss == SESS_EBUSY)
        res = http_problem(r, 409, "session-busy",
                           "session '%s' is running a step; ask when it is done", sess_id(s));
    else if (rc)
        res = http_problem(r, 503, "out-of-memory", "%s", c.err.msg);
    else if (!(o = stats_json(sess_id(s), &c.st)))
        res = http_problem(r, 503, "out-of-memory", "could not render the statistics");
    else
        res = http_json(r, 200, o);
    model_stats_free(&c.st);
    sess_release(r->server->table, s);
    return res;
}

/* h_stats.c -- GET /v1/sessions/{id}/statistics: the model's statistics (model_stats) as JSON.
 *
 * The rendering is generic: every field becomes a member (integers, reals, booleans,
 * strings), every table an array of row objects keyed by its column names; a real that is
 * a whole number below 2^53 is written as an integer (cells, side numbers), one that is not
 * finite as null. Statistics read the model itself, so they are computed only when no step
 * owns it (409 while one runs), as for the snapshot. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "http.h"
#include "jsonmodel.h"
#include "render.h"

/* Bytes a statistics answer holds at most while it is built: the models' statistics are a
 * few fields and tables of side numbers (rows by sides or pairs of sides, not by cells). */
#define STATS_BOUND ((size_t)4 << 20)

/* A real as written: an integer when it is a whole number below 2^53, null if not finite. */
static int number(model_buf *b, double v)
{
    if (isfinite(v) && v == floor(v) && fabs(v) < 9007199254740992.0)
        return jm_buf_int(b, (long long)v);
    return jm_buf_real(b, v);
}

static int field(model_buf *b, const model_field *f)
{
    switch (f->type) {
    case MODEL_FIELD_REAL:
        return jm_buf_real(b, f->u.r);
    case MODEL_FIELD_INT:
        return jm_buf_int(b, (long long)f->u.i);
    case MODEL_FIELD_BOOL:
        return f->u.b ? model_buf_append(b, "true", 4) : model_buf_append(b, "false", 5);
    case MODEL_FIELD_STR:
        return jm_buf_str(b, f->u.s);
    }
    return model_buf_append(b, "null", 4);
}

static int table(model_buf *b, const model_table *t)
{
    int rc = model_buf_append(b, "[", 1);
    for (size_t i = 0; i < t->nrows && !rc; i++) {
        rc = model_buf_append(b, i ? ",{" : "{", i ? 2 : 1);
        for (size_t j = 0; j < t->ncols && !rc; j++) {
            if (j) rc = model_buf_append(b, ",", 1);
            if (!rc) rc = jm_buf_str(b, t->columns[j]);
            if (!rc) rc = model_buf_append(b, ":", 1);
            if (!rc) rc = number(b, t->v[i * t->ncols + j]);
        }
        if (!rc) rc = model_buf_append(b, "}", 1);
    }
    if (!rc) rc = model_buf_append(b, "]", 1);
    return rc;
}

/* The statistics object written straight into b (a table of a large network's statistics
 * as a jansson tree would take about ten times its text). */
static int stats_json(model_buf *b, const char *id, const model_stats *st)
{
    int rc = model_buf_append(b, "{\"id\":", 6);
    if (!rc) rc = jm_buf_str(b, id);
    for (size_t i = 0; i < st->nfields && !rc; i++) {
        rc = model_buf_append(b, ",", 1);
        if (!rc) rc = jm_buf_str(b, st->field[i].name);
        if (!rc) rc = model_buf_append(b, ":", 1);
        if (!rc) rc = field(b, &st->field[i]);
    }
    for (size_t i = 0; i < st->ntables && !rc; i++) {
        rc = model_buf_append(b, ",", 1);
        if (!rc) rc = jm_buf_str(b, st->table[i].name);
        if (!rc) rc = model_buf_append(b, ":", 1);
        if (!rc) rc = table(b, &st->table[i]);
    }
    if (!rc) rc = model_buf_append(b, "}\n", 2);
    return rc;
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

static int idle(const model *m, void *ctx)
{
    (void)m;
    (void)ctx;
    return 0;
}

/* A statistics answer being built (render.h): the session, as a handle. */
typedef struct stats_job {
    srv *sv;
    session *s;
} stats_job;

static void stats_job_free(void *arg)
{
    stats_job *j = arg;
    sess_release(j->sv->table, j->s);
    free(j);
}

static int render_stats(void *arg, char **text, size_t *len, render_error *err)
{
    stats_job *j = arg;
    stats_ctx c = {0};
    int rc = 0;
    if (sess_with_model(j->s, compute, &c, &rc) == SESS_EBUSY) {
        *err = (render_error){409, "session-busy", ""};
        snprintf(err->msg, sizeof err->msg, "session '%s' is running a step; ask when it is done",
                 sess_id(j->s));
        return -1;
    }
    model_buf b = {0};
    if (rc)
        snprintf(err->msg, sizeof err->msg, "%s", c.err.msg);
    else if ((rc = stats_json(&b, sess_id(j->s), &c.st)))
        snprintf(err->msg, sizeof err->msg, "could not render the statistics");
    model_stats_free(&c.st);
    if (rc) {
        model_buf_free(&b);
        return -1;
    }
    *text = b.data;
    *len = b.len;
    return 0;
}

enum MHD_Result h_session_statistics(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    int rc = 0;
    if (sess_with_model(s, idle, NULL, &rc) == SESS_EBUSY) { /* the usual case, at once */
        enum MHD_Result res =
            http_problem(r, 409, "session-busy",
                         "session '%s' is running a step; ask when it is done", sess_id(s));
        sess_release(r->server->table, s);
        return res;
    }
    stats_job *j = malloc(sizeof *j);
    if (!j) {
        sess_release(r->server->table, s);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    *j = (stats_job){r->server, s};
    render_req q = {.version = sess_version(s),
                    .bound = STATS_BOUND,
                    .ctype = "application/json",
                    .fn = render_stats,
                    .ctx = j,
                    .ctx_free = stats_job_free};
    snprintf(q.key, sizeof q.key, "statistics/%s", sess_id(s));
    return render_answer(r, &q);
}

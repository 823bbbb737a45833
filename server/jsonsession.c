/* jsonsession.c -- a session's state as response objects: the session with its operation,
 * its histogram (rendered once per snapshot and cached in the session) and its gel report.
 * Each reads one consistent copy of the state (sess_view_get), never the session itself. */
#include "jsonsession.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jsonmodel.h"

static json_t *num(double x, bool integral)
{
    if (!isfinite(x)) return json_null();
    if (integral && fabs(x) < 9e15) return json_integer((json_int_t)x);
    return json_real(x);
}

const char *jm_op_state_name(op_state s)
{
    switch (s) {
    case OP_NONE:
        return "none";
    case OP_RUNNING:
        return "running";
    case OP_DONE:
        return "done";
    case OP_CANCELLED:
        return "cancelled";
    case OP_FAILED:
        return "failed";
    }
    return "?";
}

const char *jm_stop_name(const sess_op *op)
{
    if (op->state == OP_CANCELLED) return "cancelled";
    if (op->state == OP_FAILED) return "failed";
    switch (op->stop) {
    case MODEL_STOP_DONE:
        return "done";
    case MODEL_STOP_TIME:
        return "time";
    case MODEL_STOP_ABSORBED:
        return "absorbed";
    case MODEL_STOP_NUMERIC:
        return "numeric";
    case MODEL_STOP_CANCELLED:
        return "cancelled";
    }
    return "?";
}

/* The operation object of a view. */
static json_t *op_json(const sess_view *v)
{
    const sess_op *op = &v->op;
    if (op->state == OP_NONE) return json_null();
    double now = op->state == OP_RUNNING ? sess_now() : op->t_end;
    double elapsed = now - op->t_start;
    json_t *eta = json_null();
    if (op->state == OP_RUNNING) {
        double frac = -1;
        if (op->target != UINT64_MAX && op->target > 0)
            frac = (double)op->done / (double)op->target;
        if (op->until_time >= 0 && op->until_time > op->time_start) {
            double ft = (v->sum.time - op->time_start) / (op->until_time - op->time_start);
            if (ft > frac) frac = ft;
        }
        if (frac > 0) {
            json_decref(eta);
            eta = json_real(elapsed * (1 - frac) / frac);
        }
    }
    json_t *o = json_object();
    json_object_set_new(o, "state", json_string(jm_op_state_name(op->state)));
    json_object_set_new(o, "ruptures_done", json_integer((json_int_t)op->done));
    json_object_set_new(o, "target_ruptures",
                        op->target == UINT64_MAX ? json_null()
                                                 : json_integer((json_int_t)op->target));
    json_object_set_new(o, "until_time",
                        op->until_time >= 0 ? json_real(op->until_time) : json_null());
    json_object_set_new(o, "elapsed_seconds", json_real(elapsed));
    json_object_set_new(o, "eta_seconds", eta);
    if (op->state != OP_RUNNING) json_object_set_new(o, "stop", json_string(jm_stop_name(op)));
    if (op->state == OP_FAILED) json_object_set_new(o, "error", json_string(op->error));
    if (op->state == OP_FAILED && op->problem[0])
        json_object_set_new(o, "problem", json_string(op->problem));
    return o;
}

json_t *jm_session_view(const sess_view *v)
{
    const model_summary *m = &v->sum;
    json_t *o = json_object();
    json_object_set_new(o, "id", json_string(v->id));
    json_object_set_new(o, "model", json_string(v->cls->name));
    json_object_set_new(o, "preset", json_string(v->preset));
    json_object_set_new(o, "seed", json_integer((json_int_t)v->seed));
    json_object_set_new(o, "initial_cells", json_integer((json_int_t)m->initial_cells));
    json_object_set_new(o, "cells", num(m->cells, m->integral));
    json_object_set_new(o, "ruptures", json_integer((json_int_t)m->ruptures));
    json_object_set_new(o, "time", json_real(m->time));
    json_object_set_new(o, "absorbed", json_boolean(m->absorbed));
    json_object_set_new(o, "total_sides", num(m->total_sides, m->integral));
    json_object_set_new(o, "max_sides", num(m->max_sides, true));
    json_object_set_new(o, "gel_fraction", num(m->gel_fraction, false));
    json_object_set_new(o, "memory_bytes", json_integer((json_int_t)v->mem));
    json_object_set_new(o, "busy", json_boolean(v->busy));
    /* copies, not references: a view may be freed by another thread than the answer's (a
     * step's end), and jansson's refcounts are invisible to ThreadSanitizer */
    json_object_set_new(o, "options", json_deep_copy(v->options));
    json_object_set_new(o, "diagnostics", json_deep_copy(v->diag));
    json_object_set_new(o, "operation", op_json(v));
    if (v->provenance) json_object_set_new(o, "provenance", json_deep_copy(v->provenance));
    return o;
}

json_t *jm_session_full(session *s)
{
    sess_view v;
    if (sess_view_get_full(s, &v)) return NULL;
    json_t *o = jm_session_view(&v);
    sess_view_free(&v);
    return o;
}

json_t *jm_session(session *s)
{
    sess_view v;
    if (sess_view_get(s, &v)) return NULL;
    json_t *o = jm_session_view(&v);
    sess_view_free(&v);
    return o;
}

/* Render the histogram answer from a copy of the snapshot (no lock held). */
static char *render_histogram(const model_summary *m, const model_hist *h, size_t *len)
{
    json_t *counts = json_object(), *fr = json_object();
    char key[24];
    for (size_t i = 0; i < h->n; i++) {
        const model_hist_entry *e = &h->v[i];
        snprintf(key, sizeof key, "%lld", (long long)e->sides);
        json_object_set_new(counts, key, num(e->count, m->integral));
        json_object_set_new(fr, key, json_real(m->cells > 0 ? e->count / m->cells : 0));
    }
    json_t *o = json_object();
    json_object_set_new(o, "ruptures", json_integer((json_int_t)m->ruptures));
    json_object_set_new(o, "time", json_real(m->time));
    json_object_set_new(o, "cells", num(m->cells, m->integral));
    json_object_set_new(o, "initial_cells", json_integer((json_int_t)m->initial_cells));
    json_object_set_new(o, "counts", counts);
    json_object_set_new(o, "fractions", fr);
    char *text = jm_dumps(o, len);
    json_decref(o);
    return text;
}

char *jm_histogram_text(session *s, size_t *len)
{
    return sess_render_cached(s, render_histogram, len);
}

json_t *jm_gel(session *s)
{
    sess_view v;
    if (sess_view_get(s, &v)) return NULL;
    const model_summary *m = &v.sum;
    json_t *o = json_object();
    json_object_set_new(o, "ruptures", json_integer((json_int_t)m->ruptures));
    json_object_set_new(o, "time", json_real(m->time));
    json_object_set_new(o, "gel_fraction", num(m->gel_fraction, false));
    json_object_set_new(o, "max_sides", num(m->max_sides, true));
    json_object_set_new(o, "total_sides", num(m->total_sides, m->integral));
    sess_view_free(&v);
    return o;
}

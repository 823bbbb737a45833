/* jsonensemble.c -- ensemble specs from JSON and results into JSON or CSV (jsonensemble.h).
 *
 * JSON reals and CSV fields are both in their shortest round-trip form (jm_dumps, jm_real),
 * so a CSV field is the JSON value's text and parses back to its double; a quantity
 * without a value (the SE of one replica, a point a replica never reached) is null in JSON and an
 * empty CSV field. */
#include "jsonensemble.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "provenance.h"
#include "rng.h"

static const char *const ensj_fields[] = {"model", "preset", "cells", "seed",       "replicas",
                                          "times", "K",      "paths", "statistics", NULL};

static int fail(ensj_error *e, int status, const char *type, const char *fmt, const char *a)
{
    e->status = status;
    e->type = type;
    snprintf(e->msg, sizeof e->msg, fmt, a);
    return -1;
}

/* ---- parsing ---- */

/* A required unsigned field, or a default when absent. */
static int get_uint(json_t *body, const char *name, uint64_t max, uint64_t def, uint64_t *out,
                    ensj_error *e)
{
    json_t *v = json_object_get(body, name);
    if (!v) {
        *out = def;
        return 0;
    }
    int rc = jm_get_uint(v, max, out);
    if (rc == -2) return fail(e, 422, "invalid-field", "'%s' must be an integer", name);
    if (rc) {
        e->status = 422;
        e->type = "out-of-range";
        snprintf(e->msg, sizeof e->msg, "'%s' must be an integer in [0, %llu]", name,
                 (unsigned long long)max);
        return -1;
    }
    return 0;
}

/* times as {"from", "to", "every"}: from, from + every, ... up to to (to itself when the
 * span is a whole number of steps, within 1e-9 of a step). open: "from" defaults to 0 and
 * "to" to the last of max_times times, and fields other than extra (may be NULL) are refused
 * by the caller instead. */
static bool listed(const char *const *names, const char *key)
{
    for (; names && *names; names++)
        if (strcmp(*names, key) == 0) return true;
    return false;
}

/* Grid point i, from + i * every, as the time it stands for: the shortest decimal (fewest
 * significant digits, %.*g) within 4 ulps of the computed value, so {"every": 0.1} gives
 * 0.3 and not 0.30000000000000004, whose rupture count (model_ruptures_until) is one more
 * than 0.3's. A grid too fine for that (every within 16 ulps of the point) is left as
 * computed. Fewer digits are never closer than more, so the count of digits is bisected. */
static double grid_point(double from, double every, size_t i)
{
    double raw = from + (double)i * every, tol = 4 * DBL_EPSILON * raw;
    if (!(tol < every / 4)) return raw;
    char buf[40];
    int lo = 1, hi = 17; /* 17 digits always read back as raw */
    double best = raw;
    while (lo <= hi) {
        int p = (lo + hi) / 2;
        if (snprintf(buf, sizeof buf, "%.*g", p, raw) >= (int)sizeof buf) break; /* never: %g */
        double x = strtod(buf, NULL);
        if (fabs(x - raw) <= tol) {
            best = x;
            hi = p - 1;
        } else {
            lo = p + 1;
        }
    }
    return best;
}

static int times_range(json_t *o, const ensj_limits *lim, bool open, const char *const *extra,
                       double **out, size_t *n, ensj_error *e)
{
    double v[3];
    const char *names[3] = {"from", "to", "every"};
    const char *key;
    json_t *val;
    json_object_foreach(o, key, val)
    {
        if (strcmp(key, "from") && strcmp(key, "to") && strcmp(key, "every") && !listed(extra, key))
            return fail(e, 422, "invalid-field", "'times' has no field '%s' (from, to, every)",
                        key);
    }
    for (int i = 0; i < 3; i++) {
        json_t *x = json_object_get(o, names[i]);
        if (open && !x && i == 0) {
            v[0] = 0;
            continue;
        }
        if (open && !x && i == 1 && json_is_number(json_object_get(o, "every")) &&
            json_number_value(json_object_get(o, "every")) > 0) {
            v[1] = v[0] +
                   json_number_value(json_object_get(o, "every")) * (double)(lim->max_times - 1);
            continue;
        }
        if (!json_is_number(x))
            return fail(e, 422, "invalid-field", "'times.%s' is required and must be a number",
                        names[i]);
        v[i] = json_number_value(x);
    }
    if (open && !json_object_get(o, "to") && v[1] > JM_TIME_MAX && v[0] <= JM_TIME_MAX)
        v[1] = JM_TIME_MAX; /* "every" alone: as many as the limits allow */
    if (!(v[0] >= 0) || !(v[1] >= v[0]) || !(v[1] <= JM_TIME_MAX) || !(v[2] > 0) || !isfinite(v[2]))
        return fail(e, 422, "out-of-range", "'times' needs 0 <= from <= to <= %s and every > 0",
                    JM_TIME_MAX_TEXT);
    double q = (v[1] - v[0]) / v[2];
    if (q + 1 > (double)lim->max_times) {
        e->status = 413;
        e->type = "limit-exceeded";
        /* a count beyond 2^53 is not exact anyway: its magnitude, not 300 digits */
        double count = floor(q + 1e-9) + 1;
        char c[32];
        if (!isfinite(count))
            snprintf(c, sizeof c, "more than 1e308");
        else if (count < 9007199254740992.0)
            snprintf(c, sizeof c, "%.0f", count);
        else
            snprintf(c, sizeof c, "about %.3g", count);
        snprintf(e->msg, sizeof e->msg, "'times' gives %s times; the limit is %llu", c,
                 (unsigned long long)lim->max_times);
        return -1;
    }
    size_t k = (size_t)floor(q + 1e-9);
    double *t = malloc((k + 1) * sizeof *t);
    if (!t) return fail(e, 503, "out-of-memory", "%s", "out of memory");
    for (size_t i = 0; i <= k; i++)
        t[i] = grid_point(v[0], v[2], i);
    if (fabs(q - (double)k) < 1e-9 || t[k] > v[1]) t[k] = v[1];
    *out = t;
    *n = k + 1;
    return 0;
}

static int times_list(json_t *a, const ensj_limits *lim, double **out, size_t *n, ensj_error *e)
{
    size_t k = json_array_size(a);
    if (k > lim->max_times) {
        e->status = 413;
        e->type = "limit-exceeded";
        snprintf(e->msg, sizeof e->msg, "'times' has %zu entries; the limit is %llu", k,
                 (unsigned long long)lim->max_times);
        return -1;
    }
    double *t = malloc((k ? k : 1) * sizeof *t);
    if (!t) return fail(e, 503, "out-of-memory", "%s", "out of memory");
    for (size_t i = 0; i < k; i++) {
        json_t *x = json_array_get(a, i);
        if (!json_is_number(x)) {
            free(t);
            return fail(e, 422, "invalid-field", "%s", "'times' entries must be numbers");
        }
        t[i] = json_number_value(x);
        if (!(t[i] >= 0 && t[i] <= JM_TIME_MAX)) {
            free(t);
            return fail(e, 422, "out-of-range", "'times' entries must be in [0, %s]",
                        JM_TIME_MAX_TEXT);
        }
    }
    *out = t;
    *n = k;
    return 0;
}

/* The model part: class, preset, cells, options (as a session create reads them). */
static int parse_model(json_t *body, ensj_spec *s, ensj_error *e)
{
    json_t *jm = json_object_get(body, "model"), *jp = json_object_get(body, "preset");
    if (!json_is_string(jm))
        return fail(e, 422, "invalid-field", "%s",
                    "'model' is required and must be a string (one of /v1/models)");
    const model_class *cls = model_find(json_string_value(jm));
    if (!cls) return fail(e, 422, "unknown-model", "unknown model '%s'", json_string_value(jm));
    if (!json_is_string(jp))
        return fail(e, 422, "invalid-field", "%s", "'preset' is required and must be a string");
    if (!model_has_preset(cls, json_string_value(jp)))
        return fail(e, 422, "unknown-preset", "no such preset '%s' for this model",
                    json_string_value(jp));
    uint64_t cells;
    if (get_uint(body, "cells", UINT64_MAX >> 1, 0, &cells, e)) return -1;
    if (json_object_get(body, "cells") && cells < 1)
        return fail(e, 422, "out-of-range", "%s", "'cells' must be an integer >= 1");
    int rc = jm_params(cls, body, ensj_fields, &s->pb, e->msg, sizeof e->msg);
    if (rc) {
        e->status = rc == JM_ENOMEM ? 503 : 422;
        e->type = rc == JM_ENOMEM ? "out-of-memory" : "invalid-field";
        return -1;
    }
    s->spec.cls = cls;
    s->spec.params = s->pb.p;
    s->spec.params.preset = json_string_value(jp);
    s->spec.params.cells = cells;
    /* checked as a create checks it, before anything runs */
    model_error me = {0};
    if (model_params_check(cls, &s->spec.params, &me))
        return fail(e, 422, "invalid-field", "%s", me.msg);
    return 0;
}

/* "statistics": a list of distinct names of scalar statistics cls can record
 * (model_stat_name), at most REC_STATS_MAX; absent: none. */
static int parse_stats(json_t *v, const model_class *cls, const char *field, const char **names,
                       size_t *n, ensj_error *e)
{
    *n = 0;
    if (!v) return 0;
    if (!json_is_array(v))
        return fail(e, 422, "invalid-field", "'%s' must be a list of statistic names", field);
    if (json_array_size(v) > REC_STATS_MAX) {
        e->status = 422;
        e->type = "out-of-range";
        snprintf(e->msg, sizeof e->msg, "'%s' lists %zu statistics; at most %d can be recorded",
                 field, json_array_size(v), REC_STATS_MAX);
        return -1;
    }
    size_t i;
    json_t *x;
    json_array_foreach(v, i, x)
    {
        const char *nm = json_is_string(x) ? model_stat_name(cls, json_string_value(x)) : NULL;
        e->status = 422;
        e->type = "invalid-field";
        if (!json_is_string(x)) {
            snprintf(e->msg, sizeof e->msg, "'%s'[%zu] must be a statistic's name", field, i);
            return -1;
        }
        if (!nm) {
            int k = snprintf(e->msg, sizeof e->msg,
                             "'%s'[%zu]: the %s model records no statistic '%.40s' (it has "
                             "mean_sides, mu2",
                             field, i, cls->name, json_string_value(x));
            for (const char *const *c = cls->statistic_names; c && *c && k > 0; c++)
                if ((size_t)k < sizeof e->msg)
                    k += snprintf(e->msg + k, sizeof e->msg - (size_t)k, ", %s", *c);
            if (k > 0 && (size_t)k < sizeof e->msg)
                snprintf(e->msg + k, sizeof e->msg - (size_t)k, ")");
            return -1;
        }
        for (size_t j = 0; j < *n; j++)
            if (names[j] == nm) {
                snprintf(e->msg, sizeof e->msg, "'%s'[%zu]: '%s' is listed twice", field, i, nm);
                return -1;
            }
        names[(*n)++] = nm;
    }
    return 0;
}

/* The ensemble part: replicas, seed, times, K, paths, statistics. */
static int parse_ensemble(json_t *body, const ensj_limits *lim, ensj_spec *s, ensj_error *e)
{
    uint64_t R, seed, K;
    if (get_uint(body, "replicas", UINT64_MAX >> 1, 1, &R, e)) return -1;
    if (R < 1) return fail(e, 422, "out-of-range", "%s", "'replicas' must be >= 1");
    if (R > lim->max_replicas) {
        e->status = 413;
        e->type = "limit-exceeded";
        snprintf(e->msg, sizeof e->msg, "replicas = %llu exceeds the limit %llu",
                 (unsigned long long)R, (unsigned long long)lim->max_replicas);
        return -1;
    }
    s->has_seed = json_object_get(body, "seed") != NULL;
    if (get_uint(body, "seed", RNG_SEED_MAX, 0, &seed, e)) return -1;
    if (get_uint(body, "K", REC_KMAX_MAX, ENSJ_K_DEFAULT, &K, e)) return -1;
    json_t *jpaths = json_object_get(body, "paths");
    if (jpaths && !json_is_boolean(jpaths))
        return fail(e, 422, "invalid-field", "%s", "'paths' must be a boolean");
    json_t *jt = json_object_get(body, "times");
    size_t n = 0;
    if (json_is_array(jt)) {
        if (times_list(jt, lim, &s->times, &n, e)) return -1;
    } else if (json_is_object(jt)) {
        if (times_range(jt, lim, false, NULL, &s->times, &n, e)) return -1;
    } else {
        return fail(e, 422, "invalid-field", "%s",
                    "'times' is required: a list, or {\"from\", \"to\", \"every\"}");
    }
    if ((double)R * (double)n > (double)lim->max_points) {
        e->status = 413;
        e->type = "limit-exceeded";
        snprintf(e->msg, sizeof e->msg,
                 "replicas x times = %.0f exceeds the limit max-ensemble-points = %llu",
                 (double)R * (double)n, (unsigned long long)lim->max_points);
        return -1;
    }
    s->spec.replicas = R;
    s->spec.params.seed = seed;
    s->spec.times = s->times;
    s->spec.ntimes = n;
    s->spec.kmax = (unsigned)K;
    s->spec.threads = 1;
    s->paths = json_is_true(jpaths);
    return parse_stats(json_object_get(body, "statistics"), s->spec.cls, "statistics",
                       s->spec.stats, &s->spec.nstats, e);
}

int ensj_record(json_t *v, const ensj_limits *lim, const model_class *cls, double **times,
                size_t *n, unsigned *kmax, const char **stats, size_t *nstats, ensj_error *e)
{
    static const char *const extra[] = {"K", "statistics", NULL};
    *times = NULL;
    *n = 0;
    *kmax = ENSJ_K_DEFAULT;
    *nstats = 0;
    int rc;
    json_t *list = json_is_object(v) ? json_object_get(v, "times") : NULL;
    if (json_is_object(v) &&
        parse_stats(json_object_get(v, "statistics"), cls, "record.statistics", stats, nstats, e))
        return -1;
    if (json_is_array(v)) {
        rc = times_list(v, lim, times, n, e);
    } else if (list) { /* {"times": [...], "K": k, "statistics": [...]} */
        const char *key;
        json_t *val;
        json_object_foreach(v, key, val)
        {
            if (strcmp(key, "times") && !listed(extra, key))
                return fail(e, 422, "invalid-field", "'record' has no field '%s'", key);
        }
        uint64_t K;
        if (get_uint(v, "K", REC_KMAX_MAX, ENSJ_K_DEFAULT, &K, e)) return -1;
        *kmax = (unsigned)K;
        if (!json_is_array(list))
            return fail(e, 422, "invalid-field", "%s", "'record.times' must be a list");
        rc = times_list(list, lim, times, n, e);
    } else if (json_is_object(v)) {
        uint64_t K;
        if (get_uint(v, "K", REC_KMAX_MAX, ENSJ_K_DEFAULT, &K, e)) return -1;
        *kmax = (unsigned)K;
        rc = times_range(v, lim, true, extra, times, n, e);
    } else {
        return fail(e, 422, "invalid-field", "%s",
                    "'record' must be a list of times or {\"every\", \"from\", \"to\", \"K\", "
                    "\"statistics\"}");
    }
    if (rc) return -1;
    model_error me;
    if (rec_check_times(*times, *n, &me) || *kmax < 3) {
        free(*times);
        *times = NULL;
        e->status = 422;
        e->type = "invalid-field";
        snprintf(e->msg, sizeof e->msg, "'record': %.200s", *kmax < 3 ? "K must be >= 3" : me.msg);
        return -1;
    }
    return 0;
}

int ensj_parse(json_t *body, const ensj_limits *lim, ensj_spec *out, ensj_error *e)
{
    memset(out, 0, sizeof *out);
    if (!json_is_object(body)) {
        fail(e, 422, "invalid-field", "%s", "the spec must be a JSON object");
        return -1;
    }
    out->body = json_incref(body);
    model_error me = {0};
    if (parse_model(body, out, e) || parse_ensemble(body, lim, out, e)) goto bad;
    if (ens_check(&out->spec, &me)) {
        e->status = 422;
        e->type = "invalid-field";
        snprintf(e->msg, sizeof e->msg, "%s", me.msg);
        goto bad;
    }
    return 0;
bad:
    ensj_spec_free(out);
    return -1;
}

void ensj_spec_free(ensj_spec *s)
{
    jm_params_free(&s->pb);
    free(s->times);
    json_decref(s->body);
    memset(s, 0, sizeof *s);
}

/* ---- rendering ---- */

json_t *ensj_provenance(const ensj_spec *s)
{
    json_t *body = json_deep_copy(s->body); /* reads only: the spec may be read elsewhere */
    json_t *p = body ? prov_make(s->spec.cls, body, s->spec.params.seed) : NULL;
    json_decref(body);
    return p;
}

/* The name of quantity q (buf holds at least 16 bytes). */
static const char *q_name(const ens_spec *s, size_t q, char *buf)
{
    static const char *const fixed[] = {"t", "cells", "gel_fraction", "error_estimate"};
    unsigned K = s->kmax;
    if (q < ENS_Q_P3) return fixed[q];
    if (q >= ens_nq(K)) return s->stats[q - ens_nq(K)];
    size_t k = q - ENS_Q_P3;
    snprintf(buf, 16, "%c%zu", k < K - 2 ? 'p' : 'u', 3 + k % (K - 2));
    return buf;
}

/* Quantities shown: the error estimate only for deterministic models (NaN for the chains). */
static bool q_shown(const ensj_spec *s, size_t q)
{
    return q != ENS_Q_ERR || s->spec.cls->deterministic;
}

/* "name":[...],... of v[i * stride + q] over the times (the members of a columns object). */
static int columns(model_buf *b, const ensj_spec *s, const double *v, size_t stride)
{
    char buf[16];
    bool first = true;
    int rc = MODEL_OK;
    for (size_t q = 0; q < stride && !rc; q++) {
        if (!q_shown(s, q)) continue;
        if (!first) rc = model_buf_append(b, ",", 1);
        first = false;
        if (!rc) rc = jm_buf_str(b, q_name(&s->spec, q, buf));
        if (!rc) rc = model_buf_append(b, ":[", 2);
        for (size_t i = 0; i < s->spec.ntimes && !rc; i++) {
            if (i) rc = model_buf_append(b, ",", 1);
            if (!rc) rc = jm_buf_real(b, v[i * stride + q]);
        }
        if (!rc) rc = model_buf_append(b, "]", 1);
    }
    return rc;
}

/* The result written straight into text (a jansson tree of a paths result would take about
 * ten times its text): the members in the order and form jm_dumps gives them. */
static int write_json(model_buf *b, const ensj_spec *s, const ens_result *r, const json_t *prov)
{
    int rc = model_buf_append(b, "{\"model\":", 9);
    if (!rc) rc = jm_buf_str(b, s->spec.cls->name);
    if (!rc) rc = model_buf_append(b, ",\"preset\":", 10);
    if (!rc) rc = jm_buf_str(b, s->spec.params.preset);
    if (!rc)
        rc = model_buf_printf(b,
                              ",\"initial_cells\":%lld,\"replicas\":%lld,\"seed\":%lld,\"K\":%lld",
                              (long long)r->initial_cells, (long long)r->replicas,
                              (long long)s->spec.params.seed, (long long)s->spec.kmax);
    if (!rc) rc = model_buf_append(b, ",\"times\":[", 10);
    for (size_t i = 0; i < s->spec.ntimes && !rc; i++) {
        if (i) rc = model_buf_append(b, ",", 1);
        if (!rc) rc = jm_buf_real(b, s->spec.times[i]);
    }
    if (!rc) rc = model_buf_append(b, "],\"mean\":{", 10);
    if (!rc) rc = columns(b, s, r->mean, r->nq);
    if (!rc) rc = model_buf_append(b, "},\"se\":{", 8);
    if (!rc) rc = columns(b, s, r->se, r->nq);
    if (!rc) rc = model_buf_append(b, "}", 1);
    if (r->values && !rc) {
        rc = model_buf_append(b, ",\"paths\":[", 10);
        for (uint64_t k = 0; k < r->replicas && !rc; k++) {
            rc = model_buf_append(b, k ? ",{" : "{", k ? 2 : 1);
            if (!rc) rc = columns(b, s, r->values + k * r->ntimes * r->nq, r->nq);
            if (!rc)
                rc = model_buf_printf(b, ",\"replica\":%lld,\"seed\":%lld}", (long long)k,
                                      (long long)ens_replica_seed(s->spec.params.seed, k));
        }
        if (!rc) rc = model_buf_append(b, "]", 1);
    }
    if (!rc) rc = model_buf_append(b, ",\"provenance\":", 14);
    if (!rc) rc = jm_buf_json(b, prov);
    if (!rc) rc = model_buf_append(b, "}\n", 2); /* a text file: ends with a newline */
    return rc;
}

static char *render_json(const ensj_spec *s, const ens_result *r, size_t *len)
{
    json_t *prov = ensj_provenance(s);
    if (!prov) return NULL;
    model_buf b = {0};
    int rc = write_json(&b, s, r, prov);
    json_decref(prov);
    if (rc) {
        model_buf_free(&b);
        return NULL;
    }
    *len = b.len;
    return b.data;
}

static int csv_num(model_buf *b, double x)
{
    char num[40];
    return isfinite(x) ? model_buf_printf(b, ",%.*s", jm_real(x, num, sizeof num), num)
                       : model_buf_append(b, ",", 1);
}

static char *render_csv(const ensj_spec *s, const ens_result *r, size_t *len)
{
    model_buf b = {0};
    char buf[16];
    int rc = model_buf_append(&b, "time", 4);
    for (size_t q = 0; q < r->nq && !rc; q++) {
        if (!q_shown(s, q)) continue;
        const char *nm = q_name(&s->spec, q, buf);
        rc = model_buf_printf(&b, ",%s_mean,%s_se", nm, nm);
    }
    if (!rc) rc = model_buf_append(&b, "\n", 1);
    for (size_t i = 0; i < r->ntimes && !rc; i++) {
        char num[40];
        rc = model_buf_append(&b, num, (size_t)jm_real(s->spec.times[i], num, sizeof num));
        for (size_t q = 0; q < r->nq && !rc; q++) {
            if (!q_shown(s, q)) continue;
            rc = csv_num(&b, r->mean[i * r->nq + q]);
            if (!rc) rc = csv_num(&b, r->se[i * r->nq + q]);
        }
        if (!rc) rc = model_buf_append(&b, "\n", 1);
    }
    if (rc) {
        model_buf_free(&b);
        return NULL;
    }
    *len = b.len;
    return b.data;
}

char *ensj_render(const ensj_spec *s, const ens_result *r, bool csv, size_t *len)
{
    return csv ? render_csv(s, r, len) : render_json(s, r, len);
}

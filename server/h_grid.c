/* h_grid.c -- GET /v1/sessions/ID/snapshots.svg|.csv?ruptures=0,250,...&columns=3: several
 * states of one foam side by side, G(m) for the rupture counts m asked (the paper's sample
 * path figures), or the side-number histogram of each as CSV.
 *
 * The session itself is not stepped (a GET changes nothing): its model is copied through a
 * checkpoint (model_save, taken while no step owns it), and a thread of its own loads the copy,
 * steps it from one count to the next and draws each state with the model's own picture
 * (model_get_svg), nested in one document. The counts are absolute and ascending, from the
 * session's own count on; at most max-snapshots of them. The copy and the checkpoint count
 * against memory-budget while it runs, and the grid holds a render slot like any picture. */
#include <inttypes.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http.h"
#include "plot.h"

enum { CELL_W = 400, LABEL_H = 24, GAP = 12, TITLE_H = 30 };

typedef struct grid_job {
    http_req *r;
    bool csv;
    uint64_t *counts;
    size_t ncounts;
    unsigned columns;
    model_buf ckpt; /* the session's model, saved */
    model_summary sum;
    size_t mem; /* the model's bytes (its copy's) */
    char id[24];
    size_t reserved;
    unsigned status;
    const char *slug;
    char msg[300];
    model_buf out;
} grid_job;

/* ---- the query ---- */

static int parse_counts(const char *s, uint64_t max, grid_job *j, char *msg, size_t cap)
{
    size_t n = 1;
    for (const char *p = s; *p; p++)
        n += *p == ',';
    if (n > max) {
        snprintf(msg, cap, "'ruptures' lists %zu counts; at most max-snapshots = %" PRIu64, n, max);
        return -1;
    }
    j->counts = malloc(n * sizeof *j->counts);
    if (!j->counts) return -2;
    const char *p = s;
    for (size_t i = 0; i < n; i++) {
        char *end;
        if (*p < '0' || *p > '9') goto bad;
        unsigned long long v = strtoull(p, &end, 10);
        if (end == p || (*end && *end != ',') || (*end == ',' && !end[1])) goto bad;
        if (i && v <= j->counts[i - 1]) {
            snprintf(msg, cap, "'ruptures' must ascend (%llu follows %" PRIu64 ")", v,
                     j->counts[i - 1]);
            return -1;
        }
        j->counts[i] = v;
        p = *end ? end + 1 : end;
    }
    j->ncounts = n;
    return 0;
bad:
    snprintf(msg, cap, "'ruptures' must be rupture counts such as 0,250,500 (got '%.40s')", s);
    return -1;
}

static int parse_query(http_req *r, grid_job *j, char *msg, size_t cap)
{
    static const char *const known[] = {"ruptures", "columns", NULL};
    char name[64];
    if (h_args_known(r, known, name, sizeof name)) {
        snprintf(msg, cap, "unknown parameter '%s' (known: ruptures, columns)", name);
        return -1;
    }
    const char *v = MHD_lookup_connection_value(r->conn, MHD_GET_ARGUMENT_KIND, "ruptures");
    if (!v) {
        snprintf(msg, cap, "'ruptures' is required: the rupture counts to draw, e.g. 0,250,500");
        return -1;
    }
    int rc = parse_counts(v, r->server->cfg.max_snapshots, j, msg, cap);
    if (rc) return rc;
    j->columns = j->ncounts < 3 ? (unsigned)j->ncounts : 3;
    if ((v = MHD_lookup_connection_value(r->conn, MHD_GET_ARGUMENT_KIND, "columns"))) {
        char *end;
        unsigned long c = strtoul(v, &end, 10);
        if (end == v || *end || c < 1 || c > 16) {
            snprintf(msg, cap, "'columns' must be 1..16 (got '%.40s')", v);
            return -1;
        }
        j->columns = (unsigned)c;
    }
    return 0;
}

/* ---- the document ---- */

/* Append text with every "sq" clip id renamed sqK (the snapshots' own ids are all "sq"). */
static int append_renamed(model_buf *b, const char *text, size_t len, size_t k)
{
    char id[24];
    snprintf(id, sizeof id, "sq%zu", k);
    const char *p = text, *end = text + len;
    int rc = 0;
    while (p < end && !rc) {
        const char *a = strstr(p, "\"sq\""), *u = strstr(p, "#sq)");
        const char *hit = a && (!u || a < u) ? a : u;
        if (!hit || hit >= end) {
            rc = model_buf_append(b, p, (size_t)(end - p));
            break;
        }
        rc = model_buf_append(b, p, (size_t)(hit - p) + 1);
        if (!rc) rc = model_buf_append(b, id, strlen(id));
        p = hit + 3;
    }
    return rc;
}

/* The rules of a snapshot's <style> (css[0..len)), each selector scoped to .snap: a <style>
 * applies to the whole document, so a nested copy's own would restyle the grid's labels. */
static int scoped_style(model_buf *b, const char *css, size_t len)
{
    int rc = plot_put(b, "<style>");
    const char *p = css, *end = css + len;
    while (p < end && !rc) {
        const char *open = memchr(p, '{', (size_t)(end - p));
        const char *close = open ? memchr(open, '}', (size_t)(end - open)) : NULL;
        if (!close) break;
        for (const char *sel = p; sel < open && !rc;) { /* "a,b{": each selector scoped */
            const char *comma = memchr(sel, ',', (size_t)(open - sel));
            const char *stop = comma ? comma : open;
            rc = plot_put(b, sel == p ? ".snap " : ",.snap ");
            if (!rc) rc = model_buf_append(b, sel, (size_t)(stop - sel));
            sel = stop + (comma != NULL);
        }
        if (!rc) rc = model_buf_append(b, open, (size_t)(close - open) + 1);
        p = close + 1;
    }
    return rc ? rc : plot_put(b, "</style>\n");
}

/* Nest one snapshot document (svg) at (x, y), CELL_W wide, under its label; its <style> is
 * left out (scoped once into style, from the first). */
static int nest(model_buf *b, model_buf *style, const model_buf *svg, size_t k, uint64_t ruptures,
                const model_summary *sum, int x, int y, int *cell_h)
{
    double vx, vy, vw, vh;
    const char *vb = strstr(svg->data, "viewBox=\"");
    const char *body = strchr(svg->data, '\n'), *end = svg->data + svg->len;
    if (!vb || !body || sscanf(vb, "viewBox=\"%lf %lf %lf %lf\"", &vx, &vy, &vw, &vh) != 4 ||
        vw <= 0 || vh <= 0)
        return -1;
    const char *st = strstr(body, "<style>"), *st_end = st ? strstr(st, "</style>") : NULL;
    if (st_end && !style->len && scoped_style(style, st + 7, (size_t)(st_end - st - 7))) return -2;
    int h = (int)(CELL_W * vh / vw + 0.5);
    *cell_h = h;
    int rc = model_buf_printf(b,
                              "<g class=\"snapshot\" data-ruptures=\"%" PRIu64
                              "\" data-cells=\"" PLOT_NUM "\" data-t=\"" PLOT_NUM
                              "\" data-gel=\"" PLOT_NUM "\">\n"
                              "<text x=\"%d\" y=\"%d\" font-size=\"15\" font-family=\"sans-serif\" "
                              "fill=\"#222\">G(%" PRIu64 ")</text>\n"
                              "<svg class=\"snap\" x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" "
                              "viewBox=\"%g %g %g %g\">",
                              ruptures, sum->cells, sum->time, sum->gel_fraction, x, y + 17,
                              ruptures, x, y + LABEL_H, CELL_W, h, vx, vy, vw, vh);
    if (st_end) {
        if (!rc) rc = append_renamed(b, body, (size_t)(st - body), k);
        st_end += strlen("</style>");
        if (*st_end == '\n') st_end++;
        if (!rc) rc = append_renamed(b, st_end, (size_t)(end - st_end), k);
    } else if (!rc) {
        rc = append_renamed(b, body, (size_t)(end - body), k);
    }
    if (!rc) rc = plot_put(b, "</g>\n");
    return rc ? -2 : 0;
}

static int put_hist(model_buf *b, const model *m, uint64_t ruptures, const model_summary *sum)
{
    model_hist h = {0};
    model_error e;
    int rc = model_get_histogram(m, &h, &e);
    for (size_t i = 0; i < h.n && !rc; i++)
        rc = model_buf_printf(b, "%" PRIu64 "," PLOT_NUM ",%" PRId64 "," PLOT_NUM "\n", ruptures,
                              sum->cells, h.v[i].sides, h.v[i].count);
    model_hist_free(&h);
    return rc;
}

/* Step the copy to each count and draw it: 0, -1 with a 422 in j, -2 out of memory, -3 no
 * picture (422 no-geometry), -4 a picture this file cannot nest (500). */
static int draw_all(grid_job *j, model *m)
{
    model_buf body = {0}, pic = {0}, style = {0};
    int rc = 0, x = GAP, y = TITLE_H, cell_h = 0;
    model_error e = {0};
    if (j->csv) rc = plot_put(&j->out, "ruptures,cells,sides,count\n") ? -2 : 0;
    for (size_t k = 0; k < j->ncounts && !rc; k++) {
        model_summary s;
        model_get_summary(m, &s);
        if (j->counts[k] > s.ruptures) {
            model_step_req req = {.ruptures = j->counts[k] - s.ruptures, .until_time = -1};
            model_step_result res;
            if (model_step(m, &req, &res, &e)) {
                snprintf(j->msg, sizeof j->msg, "stepping the copy failed: %s", e.msg);
                rc = e.code == MODEL_ENOMEM ? -2 : -1;
                break;
            }
            model_get_summary(m, &s);
        }
        if (s.ruptures != j->counts[k]) {
            snprintf(j->msg, sizeof j->msg,
                     "G(%" PRIu64 ") does not exist: the foam admits no rupture after %" PRIu64,
                     j->counts[k], s.ruptures);
            rc = -1;
            break;
        }
        if (j->csv) {
            rc = put_hist(&j->out, m, s.ruptures, &s) ? -2 : 0;
            continue;
        }
        pic.len = 0;
        int src = model_get_svg(m, &pic, &e);
        if (src == MODEL_ENOTSUP) {
            snprintf(j->msg, sizeof j->msg, "%s", e.msg);
            rc = -3;
            break;
        }
        if (src) { /* (a model_buf's text is always NUL-terminated: nest reads it so) */
            rc = -2;
            break;
        }
        if (k && k % j->columns == 0) x = GAP, y += LABEL_H + cell_h + GAP;
        rc = nest(&body, &style, &pic, k, s.ruptures, &s, x, y, &cell_h);
        if (rc == -1) {
            snprintf(j->msg, sizeof j->msg, "the model's picture has no viewBox");
            rc = -4;
        }
        x += CELL_W + GAP;
    }
    model_buf_free(&pic);
    if (!rc && !j->csv) {
        unsigned cols = j->columns < j->ncounts ? j->columns : (unsigned)j->ncounts;
        int w = GAP + (int)cols * (CELL_W + GAP), h = y + LABEL_H + cell_h + GAP;
        rc = model_buf_printf(&j->out,
                              "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %d %d\" "
                              "width=\"%d\" height=\"%d\" class=\"foamd-snapshots\">\n"
                              "<rect width=\"%d\" height=\"%d\" fill=\"#fff\"/>\n"
                              "<text class=\"title\" x=\"%d\" y=\"20\" font-size=\"15\" "
                              "font-family=\"sans-serif\" font-weight=\"600\" fill=\"#222\">"
                              "session %s: %zu states of one sample path</text>\n",
                              w, h, w, h, w, h, GAP, j->id, j->ncounts)
                 ? -2
                 : 0;
        if (!rc && style.len) rc = model_buf_append(&j->out, style.data, style.len) ? -2 : 0;
        if (!rc) rc = model_buf_append(&j->out, body.data, body.len) ? -2 : 0;
        if (!rc) rc = plot_put(&j->out, "</svg>\n") ? -2 : 0;
    }
    model_buf_free(&body);
    model_buf_free(&style);
    return rc;
}

static void *grid_thread(void *arg)
{
    grid_job *j = arg;
    sess_table *t = j->r->server->table;
    model *m = NULL;
    model_error e = {0};
    int rc = model_load(j->ckpt.data, j->ckpt.len, &m, &e) ? -2 : draw_all(j, m);
    model_free(m);
    model_buf_free(&j->ckpt);
    if (rc == -1 || rc == -3) {
        j->status = 422, j->slug = rc == -1 ? "invalid-plot" : "no-geometry";
    } else if (rc == -4) {
        j->status = 500, j->slug = "internal";
    } else if (rc) {
        j->status = 503, j->slug = "out-of-memory";
        snprintf(j->msg, sizeof j->msg, "out of memory drawing the snapshots");
    }
    if (j->status) model_buf_free(&j->out);
    http_wake(j->r); /* from here on j and its request may be gone */
    sess_table_job_end(t);
    return NULL;
}

static void job_free(grid_job *j)
{
    free(j->counts);
    model_buf_free(&j->ckpt);
    model_buf_free(&j->out);
    free(j);
}

static enum MHD_Result grid_answer(http_req *r)
{
    grid_job *j = r->wjob;
    r->wjob = NULL;
    enum MHD_Result res =
        h_send_drawing(r, j->reserved, j->status, j->slug, j->msg, j->csv, &j->out);
    job_free(j);
    return res;
}

/* Save the session's model (under its lock, while no step owns it). */
static int save_model(const model *m, void *ctx)
{
    grid_job *j = ctx;
    model_get_summary(m, &j->sum);
    j->mem = model_get_mem_usage(m);
    if (!model_can_save(m)) return MODEL_ENOTSUP;
    model_error e;
    return model_save(m, &j->ckpt, &e);
}

/* The checks that need the session: its count, its checkpoint; 0 or -1 (answered). */
static int take_copy(http_req *r, grid_job *j, enum MHD_Result *sent)
{
    session *s = h_lookup(r, sent);
    if (!s) return -1;
    snprintf(j->id, sizeof j->id, "%s", sess_id(s));
    int rc = MODEL_OK;
    sess_status st = sess_with_model(s, save_model, j, &rc);
    sess_release(r->server->table, s);
    if (st == SESS_EBUSY) {
        *sent = http_problem(r, 409, "session-busy",
                             "session '%s' is running a step; draw it when it is done", j->id);
        return -1;
    }
    if (rc == MODEL_ENOTSUP) {
        *sent = http_problem(r, 422, "no-geometry", "session '%s' cannot be copied", j->id);
        return -1;
    }
    if (rc) {
        *sent = http_problem(r, 503, "out-of-memory", "out of memory copying the session");
        return -1;
    }
    if (j->counts[0] < j->sum.ruptures) {
        *sent = http_problem(r, 422, "invalid-plot",
                             "ruptures = %" PRIu64 " is before the session's %" PRIu64
                             " ruptures: the counts go forward from it",
                             j->counts[0], j->sum.ruptures);
        return -1;
    }
    return 0;
}

static enum MHD_Result snapshots(http_req *r, bool csv)
{
    srv *sv = r->server;
    enum MHD_Result sent;
    if (!h_render_begin(r, &sent)) return sent;
    grid_job *j = calloc(1, sizeof *j);
    char msg[300];
    int rc = j ? parse_query(r, j, msg, sizeof msg) : -2;
    if (rc || take_copy(r, j, &sent)) {
        if (rc == -1) sent = http_problem(r, 422, "invalid-plot", "%s", msg);
        if (rc == -2) sent = http_problem(r, 503, "out-of-memory", "out of memory");
        if (j) job_free(j);
        h_render_end(sv);
        return sent;
    }
    j->r = r;
    j->csv = csv;
    size_t bytes = j->ckpt.len + j->mem;
    if (sess_table_reserve_bytes(sv->table, bytes) != SESS_OK) {
        job_free(j);
        h_render_end(sv);
        return http_problem(r, 503, "limit-exceeded",
                            "copying the session needs about %zu bytes; with what is held that "
                            "exceeds memory-budget = %llu",
                            bytes, (unsigned long long)sv->cfg.memory_budget);
    }
    j->reserved = bytes;
    return h_render_async(r, grid_thread, j, grid_answer);
}

enum MHD_Result h_session_snapshots_svg(http_req *r)
{
    return snapshots(r, false);
}
enum MHD_Result h_session_snapshots_csv(http_req *r)
{
    return snapshots(r, true);
}

/* h_query.c -- read-only handlers: histogram, gel fraction and the SVG snapshot. */
#include <stdlib.h>
#include <stdatomic.h>

#include "http.h"
#include "jsonmodel.h"
#include "jsonsession.h"

enum MHD_Result h_session_histogram(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    size_t len = 0;
    char *text = jm_histogram_text(s, &len);
    sess_release(r->server->table, s);
    if (!text) return http_problem(r, 503, "out-of-memory", "could not render the histogram");
    return http_raw(r, 200, "application/json", text, len);
}

enum MHD_Result h_session_gel(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    json_t *o = jm_gel(s);
    sess_release(r->server->table, s);
    return http_json(r, 200, o);
}

/* A drawing and why it failed. */
typedef struct drawing {
    model_buf b;
    model_error err;
} drawing;

static int draw(const model *m, void *ctx)
{
    drawing *d = ctx;
    return model_get_svg(m, &d->b, &d->err);
}

/* A picture being sent: its bytes are held against the memory budget and it occupies one of
 * max_renders slots until MHD frees it (a slow reader holds both). */
typedef struct render_hold {
    srv *sv;
    size_t bytes;
} render_hold;

static void render_done(void *arg)
{
    render_hold *h = arg;
    if (h->bytes) sess_table_unreserve_bytes(h->sv->table, h->bytes);
    h_render_end(h->sv);
    free(h);
}

bool h_render_begin(http_req *r, enum MHD_Result *sent)
{
    srv *sv = r->server;
    if (atomic_fetch_add(&sv->renders, 1) < sv->cfg.max_renders) return true;
    atomic_fetch_sub(&sv->renders, 1);
    r->retry_after = 1;
    *sent = http_problem(r, 503, "limit-exceeded",
                         "max-renders = %llu pictures are being drawn or sent; retry",
                         (unsigned long long)sv->cfg.max_renders);
    return false;
}

void h_render_end(srv *sv)
{
    atomic_fetch_sub(&sv->renders, 1);
}

enum MHD_Result h_send_picture(http_req *r, const char *ctype, model_buf *b)
{
    srv *sv = r->server;
    if (sess_table_reserve_bytes(sv->table, b->len) != SESS_OK) {
        size_t len = b->len;
        model_buf_free(b);
        h_render_end(sv);
        return http_problem(r, 503, "limit-exceeded",
                            "the picture (%zu bytes) with what is held exceeds memory-budget = "
                            "%llu",
                            len, (unsigned long long)sv->cfg.memory_budget);
    }
    render_hold *h = malloc(sizeof *h);
    if (!h) {
        sess_table_unreserve_bytes(sv->table, b->len);
        model_buf_free(b);
        h_render_end(sv);
        return http_problem(r, 503, "out-of-memory", "out of memory");
    }
    *h = (render_hold){sv, b->len};
    char *data = b->data;
    size_t len = b->len;
    *b = (model_buf){0};
    return http_raw_then(r, 200, ctype, data, len, render_done, h);
}

enum MHD_Result h_send_drawing(http_req *r, size_t reserved, int status, const char *slug,
                               const char *msg, bool csv, model_buf *out)
{
    srv *sv = r->server;
    sess_table_unreserve_bytes(sv->table, reserved);
    if (status) {
        h_render_end(sv);
        return http_problem(r, status, slug, "%s", msg);
    }
    return h_send_picture(r, csv ? "text/csv; charset=utf-8" : "image/svg+xml", out);
}

/* Draw s and send it, the picture counted as above; the render slot passes to the answer. */
static enum MHD_Result send_snapshot(http_req *r, session *s)
{
    drawing d = {0};
    int rc = MODEL_OK;
    enum MHD_Result res;
    /* drawing reads the model itself: only when no step owns it */
    if (sess_with_model(s, draw, &d, &rc) == SESS_EBUSY)
        res = http_problem(r, 409, "session-busy",
                           "session '%s' is running a step; draw it when it is done", sess_id(s));
    else if (rc == MODEL_ENOTSUP)
        res = http_problem(r, 422, "no-geometry", "%s", d.err.msg);
    else if (rc)
        res = http_problem(r, 503, "out-of-memory", "%s", d.err.msg);
    else
        return h_send_picture(r, "image/svg+xml", &d.b);
    model_buf_free(&d.b);
    h_render_end(r->server);
    return res;
}

enum MHD_Result h_session_snapshot(http_req *r)
{
    enum MHD_Result sent;
    if (!h_render_begin(r, &sent)) return sent;
    session *s = h_lookup(r, &sent);
    if (!s) {
        h_render_end(r->server);
        return sent;
    }
    enum MHD_Result res = send_snapshot(r, s);
    sess_release(r->server->table, s);
    return res;
}

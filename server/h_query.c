/* h_query.c -- read-only handlers: histogram, gel fraction and the SVG snapshot. */
#include <stdlib.h>

#include "http.h"
#include "jsonmodel.h"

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

enum MHD_Result h_session_snapshot(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    drawing d = {0};
    int rc = MODEL_OK;
    /* drawing reads the model itself: only when no step owns it */
    sess_status st = sess_with_model(s, draw, &d, &rc);
    enum MHD_Result res;
    if (st == SESS_EBUSY)
        res = http_problem(r, 409, "session-busy",
                           "session '%s' is running a step; draw it when it is done", sess_id(s));
    else if (rc == MODEL_ENOTSUP)
        res = http_problem(r, 422, "no-geometry", "%s", d.err.msg);
    else if (rc)
        res = http_problem(r, 503, "out-of-memory", "%s", d.err.msg);
    else
        res = http_raw(r, 200, "image/svg+xml", d.b.data, d.b.len);
    if (st != SESS_OK || rc) model_buf_free(&d.b);
    sess_release(r->server->table, s);
    return res;
}

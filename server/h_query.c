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

enum MHD_Result h_session_snapshot(http_req *r)
{
    enum MHD_Result sent;
    session *s = h_lookup(r, &sent);
    if (!s) return sent;
    model_buf b = {0};
    model_error err = {0};
    int rc;
    pthread_mutex_lock(&s->lock); /* drawing reads the model itself: only when no step owns it */
    bool busy = s->busy;
    rc = busy ? 0 : model_get_svg(s->m, &b, &err);
    pthread_mutex_unlock(&s->lock);
    const char *id = s->id;
    enum MHD_Result res;
    if (busy)
        res = http_problem(r, 409, "session-busy",
                           "session '%s' is running a step; draw it when it is done", id);
    else if (rc == MODEL_ENOTSUP)
        res = http_problem(r, 422, "no-geometry", "%s", err.msg);
    else if (rc)
        res = http_problem(r, 503, "out-of-memory", "%s", err.msg);
    else
        res = http_raw(r, 200, "image/svg+xml", b.data, b.len);
    if (busy || rc) model_buf_free(&b);
    sess_release(r->server->table, s);
    return res;
}

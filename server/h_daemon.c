/* h_daemon.c -- handlers for /v1/health, /v1/models and /metrics. */
#include <stdlib.h>

#include <gsl/gsl_version.h>

#include "http.h"
#include "jsonmodel.h"
#include "store.h"

enum MHD_Result h_health(http_req *r)
{
    /* the libraries as loaded at run time, which may differ from the headers built against */
    json_t *o = json_pack("{s:s,s:s,s:{s:s,s:s,s:s}}", "status", "ok", "version", FOAM_VERSION,
                          "versions", "gsl", gsl_version, "libmicrohttpd", MHD_get_version(),
                          "jansson", jansson_version_str());
    char why[512];
    if (o && r->server->store) { /* with --data-dir: whether writes are still acknowledged */
        bool failed = store_failed(r->server->store, why, sizeof why);
        json_t *st = failed ? json_pack("{s:s,s:s}", "state", "failed", "detail", why)
                            : json_pack("{s:s}", "state", "ok");
        json_object_set_new(o, "store", st);
        if (failed) json_object_set_new(o, "status", json_string("degraded"));
    }
    return http_json(r, 200, o);
}

enum MHD_Result h_models(http_req *r)
{
    json_t *a = json_array();
    for (const model_class *const *c = model_classes(); *c; c++)
        json_array_append_new(a, jm_class(*c));
    return http_json(r, 200, json_pack("{s:o}", "models", a));
}

enum MHD_Result h_metrics(http_req *r)
{
    size_t len = 0;
    char *text = metrics_render(r->server->metrics, r->server->table, &len);
    if (!text) return http_problem(r, 503, "out-of-memory", "could not render the metrics");
    return http_raw(r, 200, "text/plain; version=0.0.4", text, len);
}

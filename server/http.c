/* http.c -- libmicrohttpd glue: checks on a request's head (NUL bytes, Host, body size and
 * type, before any body is read), body accumulation with a size limit and a deadline (the
 * head's own deadline is headwatch.c's), authentication, CORS, routing to handlers,
 * JSON/problem responses (details always valid UTF-8), waiting requests, the request log and
 * request metrics. */
#include "http.h"

#include <arpa/inet.h>
#include <ctype.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>
#include <time.h>

#include "auth.h"
#include "headwatch.h"
#include "jsonmodel.h"
#include "openapi.h"
#include "problems.h"
#include "reqlog.h"
#include "tls.h"

/* ---- responses ---- */

static void add_common_headers(http_req *r, struct MHD_Response *resp)
{
    const srv_config *c = &r->server->cfg;
    if (r->location[0]) MHD_add_response_header(resp, "Location", r->location);
    if (r->retry_after) {
        char v[24];
        snprintf(v, sizeof v, "%u", r->retry_after);
        MHD_add_response_header(resp, "Retry-After", v);
    }
    if (c->cors_origin[0]) {
        MHD_add_response_header(resp, "Access-Control-Allow-Origin", c->cors_origin);
        if (strcmp(c->cors_origin, "*") != 0) MHD_add_response_header(resp, "Vary", "Origin");
    }
}

static enum MHD_Result queue(http_req *r, unsigned status, struct MHD_Response *resp)
{
    if (!resp) return MHD_NO;
    if (r->abandoned) { /* nobody to answer (see on_completed) */
        MHD_destroy_response(resp);
        return MHD_NO;
    }
    add_common_headers(r, resp);
    r->status = status;
    enum MHD_Result rc = MHD_queue_response(r->conn, status, resp);
    MHD_destroy_response(resp);
    return rc;
}

enum MHD_Result http_queue(http_req *r, unsigned status, struct MHD_Response *resp)
{
    return queue(r, status, resp);
}

/* A response that owns data (malloc'd here): freed through this program's free, the allocator
 * it came from (the library's own free would bypass a wrapped or replaced allocator). */
static struct MHD_Response *owning_response(size_t len, char *data)
{
    return MHD_create_response_from_buffer_with_free_callback(len, data, free);
}

enum MHD_Result http_raw(http_req *r, unsigned status, const char *ctype, char *data, size_t len)
{
    struct MHD_Response *resp = owning_response(len, data);
    if (!resp) {
        free(data);
        return MHD_NO;
    }
    MHD_add_response_header(resp, "Content-Type", ctype);
    return queue(r, status, resp);
}

/* A response buffer and whom to tell once MHD frees it. */
typedef struct raw_owner {
    char *data;
    void (*done)(void *ctx);
    void *ctx;
} raw_owner;

static void raw_free(void *arg)
{
    raw_owner *o = arg;
    free(o->data);
    if (o->done) o->done(o->ctx);
    free(o);
}

enum MHD_Result http_raw_then(http_req *r, unsigned status, const char *ctype, char *data,
                              size_t len, void (*done)(void *ctx), void *ctx)
{
    raw_owner *o = malloc(sizeof *o);
    struct MHD_Response *resp =
        o ? MHD_create_response_from_buffer_with_free_callback_cls(len, data, raw_free, o) : NULL;
    if (!resp) {
        free(o);
        free(data);
        if (done) done(ctx);
        return MHD_NO;
    }
    *o = (raw_owner){data, done, ctx};
    MHD_add_response_header(resp, "Content-Type", ctype);
    return queue(r, status, resp);
}

enum MHD_Result http_json(http_req *r, unsigned status, json_t *json)
{
    size_t len = 0;
    char *text = jm_dumps(json, &len);
    json_decref(json);
    /* a change that was made is never answered 503 (which says nothing was): no answer, the
     * connection closes and the client reads the state */
    bool changed = status < 300 && strcmp(r->method, "GET") != 0 && strcmp(r->method, "HEAD") != 0;
    if (!text && changed) return MHD_NO;
    if (!text) return http_problem(r, 503, "out-of-memory", "could not encode the response");
    char *body = realloc(text, len + 2);
    if (!body) {
        free(text);
        return MHD_NO;
    }
    body[len] = '\n';
    return http_raw(r, status, "application/json", body, len + 1);
}

static const char *status_title(unsigned status)
{
    switch (status) {
    case 400:
        return "Bad Request";
    case 401:
        return "Unauthorized";
    case 404:
        return "Not Found";
    case 405:
        return "Method Not Allowed";
    case 409:
        return "Conflict";
    case 413:
        return "Payload Too Large";
    case 415:
        return "Unsupported Media Type";
    case 421:
        return "Misdirected Request";
    case 422:
        return "Unprocessable Content";
    case 429:
        return "Too Many Requests";
    case 500:
        return "Internal Server Error";
    case 503:
        return "Service Unavailable";
    default:
        return "Error";
    }
}

/* The length of the valid UTF-8 sequence at p (at most n bytes), or 0 if it is not one. */
static size_t utf8_seq(const unsigned char *p, size_t n)
{
    size_t len = p[0] < 0x80                    ? 1
                 : p[0] >= 0xc2 && p[0] <= 0xdf ? 2
                 : p[0] >= 0xe0 && p[0] <= 0xef ? 3
                 : p[0] >= 0xf0 && p[0] <= 0xf4 ? 4
                                                : 0;
    if (len == 0 || len > n) return 0;
    for (size_t i = 1; i < len; i++)
        if ((p[i] & 0xc0) != 0x80) return 0;
    if (len == 3 && ((p[0] == 0xe0 && p[1] < 0xa0) || (p[0] == 0xed && p[1] >= 0xa0))) return 0;
    if (len == 4 && ((p[0] == 0xf0 && p[1] < 0x90) || (p[0] == 0xf4 && p[1] >= 0x90))) return 0;
    return len;
}

/* Copy src into dst (cap bytes) as valid UTF-8: every byte that starts no valid sequence
 * becomes U+FFFD, and the copy is cut on a character boundary. */
static void utf8_clean(char *dst, size_t cap, const char *src)
{
    static const char repl[] = "\xef\xbf\xbd";
    const unsigned char *p = (const unsigned char *)src;
    size_t n = strlen(src), k = 0;
    for (size_t i = 0; i < n;) {
        size_t len = utf8_seq(p + i, n - i);
        const char *c = len ? src + i : repl;
        size_t clen = len ? len : 3;
        if (k + clen + 1 > cap) break;
        memcpy(dst + k, c, clen);
        k += clen;
        i += len ? len : 1;
    }
    dst[k] = '\0';
}

enum MHD_Result http_problem(http_req *r, unsigned status, const char *slug, const char *fmt, ...)
{
    char raw[1024], detail[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap); /* may cut a character: utf8_clean mends it */
    va_end(ap);
    utf8_clean(detail, sizeof detail, raw);
    char type[96];
    snprintf(type, sizeof type, "/v1/problems/%s", slug);
    json_t *j = json_pack("{s:s,s:s,s:i,s:s}", "type", type, "title", status_title(status),
                          "status", (int)status, "detail", detail);
    char *text = j ? json_dumps(j, JSON_COMPACT) : NULL;
    json_decref(j);
    if (!text) return MHD_NO;
    struct MHD_Response *resp = owning_response(strlen(text), text);
    if (!resp) {
        free(text);
        return MHD_NO;
    }
    MHD_add_response_header(resp, "Content-Type", "application/problem+json");
    if (status == 401) MHD_add_response_header(resp, "WWW-Authenticate", "Bearer realm=\"foamd\"");
    if (status == 405 && r->allow[0]) MHD_add_response_header(resp, "Allow", r->allow);
    return queue(r, status, resp);
}

enum MHD_Result http_empty(http_req *r, unsigned status)
{
    struct MHD_Response *resp = MHD_create_response_from_buffer(0, NULL, MHD_RESPMEM_PERSISTENT);
    return queue(r, status, resp);
}

enum MHD_Result http_wait(http_req *r, enum MHD_Result (*resume)(http_req *r))
{
    pthread_mutex_lock(&r->wlock);
    if (r->wdone) { /* already over: answer in this call */
        pthread_mutex_unlock(&r->wlock);
        return resume(r);
    }
    r->resume = resume;
    r->wsuspended = true;
    r->wcounted = true;
    atomic_fetch_add(&r->server->waiting, 1);
    MHD_suspend_connection(r->conn);
    pthread_mutex_unlock(&r->wlock);
    return MHD_YES;
}

void http_wake(void *arg)
{
    http_req *r = arg;
    pthread_mutex_lock(&r->wlock);
    r->wdone = true;
    bool suspended = r->wsuspended;
    struct MHD_Connection *conn = r->conn;
    pthread_mutex_unlock(&r->wlock);
    /* after this call r may be answered and freed at any moment: touch nothing of it */
    if (suspended) MHD_resume_connection(conn);
}

json_t *http_body_json(http_req *r, bool allow_empty, enum MHD_Result *sent)
{
    const char *body = r->body.data;
    size_t len = r->body.len, i = 0;
    while (i < len && (body[i] == ' ' || body[i] == '\n' || body[i] == '\r' || body[i] == '\t'))
        i++;
    if (i == len) {
        if (allow_empty) return json_object();
        *sent = http_problem(r, 400, "malformed-json", "the request needs a JSON object body");
        return NULL;
    }
    json_error_t e;
    json_t *j = json_loadb(body, len, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &e);
    /* jansson names its own allocation failures, except the first (its reader's buffer),
     * after which the error is left as initialised: no position, no text */
    bool nomem = json_error_code(&e) == json_error_out_of_memory || (e.line == -1 && !e.text[0]);
    if (!j && nomem) { /* the body may be fine */
        *sent = http_problem(r, 503, "out-of-memory", "out of memory reading the body");
        return NULL;
    }
    if (!j) { /* jansson reports a failed allocation inside its lexer as a syntax error: an
               * error is the body's only if a second reading finds it at the same place */
        json_error_t e2;
        j = json_loadb(body, len, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &e2);
        if (!j && (e2.position != e.position || strcmp(e2.text, e.text) != 0)) {
            *sent = http_problem(r, 503, "out-of-memory", "out of memory reading the body");
            return NULL;
        }
    }
    if (!j && json_error_code(&e) == json_error_numeric_overflow) { /* valid JSON, huge value */
        *sent = http_problem(r, 422, "out-of-range", "number at line %d column %d: %s", e.line,
                             e.column, e.text);
        return NULL;
    }
    if (!j) {
        *sent = http_problem(r, 400, "malformed-json", "malformed JSON at line %d column %d: %s",
                             e.line, e.column, e.text);
        return NULL;
    }
    return j;
}

json_t *http_body_object(http_req *r, bool allow_empty, enum MHD_Result *sent)
{
    json_t *j = http_body_json(r, allow_empty, sent);
    if (j && !json_is_object(j)) {
        json_decref(j);
        *sent = http_problem(r, 400, "malformed-json", "the body must be a JSON object");
        return NULL;
    }
    return j;
}

bool http_body_no_fields(http_req *r, enum MHD_Result *sent)
{
    json_t *j = http_body_object(r, true, sent);
    if (!j) return false;
    const char *key = NULL;
    json_t *v;
    json_object_foreach(j, key, v) break;
    if (key)
        *sent = http_problem(
            r, 422, "invalid-field",
            "unknown field '%s': this request takes no fields (send {} or no body)", key);
    json_decref(j);
    return !key;
}

_Static_assert(sizeof(((http_req *)0)->userbuf) == AUTH_USER_MAX, "http_req.userbuf's size");

/* ---- routing ---- */

typedef enum MHD_Result (*handler)(http_req *r);

typedef struct route {
    const char *pattern; /* segments; "*" matches one path segment (a session id) */
    const char *method;
    handler fn;
    bool open; /* no authentication needed */
} route;

static const route routes[] = {
    {"/v1/health", "GET", h_health, true},
    {"/v1/openapi.yaml", "GET", h_openapi, true},
    {"/v1/problems/*", "GET", h_problem_page, true},
    {"/v1/models", "GET", h_models, false},
    {"/metrics", "GET", h_metrics, false},
    {"/v1/sessions", "GET", h_sessions_list, false},
    {"/v1/sessions", "POST", h_sessions_create, false},
    {"/v1/sessions/*", "GET", h_session_get, false},
    {"/v1/sessions/*", "DELETE", h_session_delete, false},
    {"/v1/sessions/*/step", "POST", h_session_step, false},
    {"/v1/sessions/*/cancel", "POST", h_session_cancel, false},
    {"/v1/sessions/*/histogram", "GET", h_session_histogram, false},
    {"/v1/sessions/*/gel", "GET", h_session_gel, false},
    {"/v1/sessions/*/snapshot.svg", "GET", h_session_snapshot, false},
    {"/v1/sessions/*/snapshots.svg", "GET", h_session_snapshots_svg, false},
    {"/v1/sessions/*/snapshots.csv", "GET", h_session_snapshots_csv, false},
    {"/v1/sessions/*/plot.svg", "GET", h_session_plot_svg, false},
    {"/v1/sessions/*/plot.csv", "GET", h_session_plot_csv, false},
    {"/v1/sessions/*/statistics", "GET", h_session_statistics, false},
    {"/v1/sessions/*/record", "POST", h_session_record, false},
    {"/v1/sessions/*/series", "GET", h_session_series, false},
    {"/v1/sessions/*/events", "GET", h_session_events, false},
    {"/v1/ensembles", "GET", h_ensembles_list, false},
    {"/v1/ensembles", "POST", h_ensembles_create, false},
    {"/v1/ensembles/*", "GET", h_ensemble_get, false},
    {"/v1/ensembles/*", "DELETE", h_ensemble_delete, false},
    {"/v1/ensembles/*/result", "GET", h_ensemble_result, false},
    {"/v1/ensembles/*/plot.svg", "GET", h_ensemble_plot_svg, false},
    {"/v1/ensembles/*/plot.csv", "GET", h_ensemble_plot_csv, false},
    {"/v1/ensembles/*/cancel", "POST", h_ensemble_cancel, false},
    {"/v1/ensembles/*/events", "GET", h_ensemble_events, false},
    {"/", "GET", h_ui_page, true},
    {"/ui/*", "GET", h_ui_asset, true},
};
#define NROUTES (sizeof routes / sizeof routes[0])

/* Match url against pattern, capturing "*" segments into r->argbuf. */
static bool match(const char *pattern, const char *url, http_req *r)
{
    int nargs = 0;
    const char *p = pattern, *u = url;
    while (*p && *u) {
        if (*p == '*') {
            const char *end = strchr(u, '/');
            size_t len = end ? (size_t)(end - u) : strlen(u);
            if (len == 0 || len >= sizeof r->argbuf[0] || nargs == 2) return false;
            memcpy(r->argbuf[nargs], u, len);
            r->argbuf[nargs][len] = '\0';
            r->args[nargs] = r->argbuf[nargs];
            nargs++;
            u += len;
            p++;
        } else if (*p == *u) {
            p++;
            u++;
        } else {
            return false;
        }
    }
    return *p == '\0' && *u == '\0';
}

static enum MHD_Result dispatch(http_req *r)
{
    const char *method = strcmp(r->method, "HEAD") == 0 ? "GET" : r->method;
    const route *hit = NULL;
    char allow[64] = "";
    bool path_known = false;
    for (size_t i = 0; i < NROUTES; i++) {
        if (!match(routes[i].pattern, r->url, r)) continue;
        path_known = true;
        r->route = routes[i].pattern;
        if (strlen(allow) + strlen(routes[i].method) + 3 < sizeof allow) {
            if (allow[0]) strcat(allow, ", ");
            strcat(allow, routes[i].method);
        }
        if (strcmp(routes[i].method, method) == 0) hit = &routes[i];
    }
    if (!path_known) {
        r->route = "unknown";
        return http_problem(r, 404, "not-found", "no resource at %s", r->url);
    }
    if (strcmp(r->method, "OPTIONS") == 0 && r->server->cfg.cors_origin[0]) {
        struct MHD_Response *resp =
            MHD_create_response_from_buffer(0, NULL, MHD_RESPMEM_PERSISTENT);
        if (!resp) return MHD_NO;
        MHD_add_response_header(resp, "Access-Control-Allow-Methods", allow);
        MHD_add_response_header(resp, "Access-Control-Allow-Headers",
                                "Authorization, Content-Type");
        MHD_add_response_header(resp, "Access-Control-Max-Age", "600");
        return queue(r, 204, resp);
    }
    if (!hit) {
        snprintf(r->allow, sizeof r->allow, "%s", allow); /* becomes the Allow header */
        return http_problem(r, 405, "method-not-allowed", "%s is not allowed on %s (allowed: %s)",
                            r->method, r->url, allow);
    }
    if (r->server->tokens && !hit->open) {
        const char *h = MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, "Authorization");
        if (!auth_user(r->server->tokens, h, r->userbuf))
            return http_problem(r, 401, "unauthorized",
                                h ? "the bearer token is not valid"
                                  : "an 'Authorization: Bearer' token is required");
        r->user = r->userbuf;
    }
    if (r->body_nomem)
        return http_problem(r, 503, "out-of-memory", "out of memory reading the body");
    if (r->too_large)
        return http_problem(r, 413, "body-too-large",
                            "request body over the limit max-body-bytes = %llu",
                            (unsigned long long)r->server->cfg.max_body_bytes);
    return hit->fn(r);
}

/* ---- checks on a request's head, before its body is read ---- */

/* MHD's unescaping of the path, except that %00 stays as written: a NUL would end the path
 * early (DELETE /v1/sessions/ID%00../x would name ID), and "%00" is refused whole. */
static size_t unescape(void *cls, struct MHD_Connection *c, char *uri)
{
    (void)cls;
    (void)c;
    char *w = uri;
    for (const char *p = uri; *p;) {
        if (p[0] == '%' && isxdigit((unsigned char)p[1]) && isxdigit((unsigned char)p[2])) {
            char hex[3] = {p[1], p[2], '\0'};
            long v = strtol(hex, NULL, 16);
            if (v) {
                *w++ = (char)v;
                p += 3;
                continue;
            }
        }
        *w++ = *p++;
    }
    *w = '\0';
    return (size_t)(w - uri);
}

/* The header name's value and whether it holds a NUL byte (which would cut it short). */
static const char *header(http_req *r, const char *name, bool *nul)
{
    const char *v = NULL;
    size_t len = 0;
    if (MHD_lookup_connection_value_n(r->conn, MHD_HEADER_KIND, name, strlen(name), &v, &len) !=
        MHD_YES)
        return NULL;
    if (nul && v && strlen(v) != len) *nul = true;
    return v;
}

/* True if host (a Host header: name or address, optional port) names this machine's loopback
 * or one of the comma-separated names in allow ("*" allows any). */
static bool host_allowed(const char *host, const char *allow)
{
    char name[256];
    size_t n;
    if (host[0] == '[') { /* [v6]:port */
        const char *end = strchr(host, ']');
        n = end ? (size_t)(end - host - 1) : 0;
        host++;
    } else {
        const char *colon = strchr(host, ':');
        n = colon && !strchr(colon + 1, ':') ? (size_t)(colon - host) : strlen(host);
    }
    if (n == 0 || n >= sizeof name) return false;
    memcpy(name, host, n);
    name[n] = '\0';
    if (strcasecmp(name, "localhost") == 0 || strcmp(name, "::1") == 0) return true;
    struct in_addr a4;
    if (inet_pton(AF_INET, name, &a4) == 1 && (ntohl(a4.s_addr) >> 24) == 127) return true;
    for (const char *p = allow; *p;) {
        size_t k = strcspn(p, ",");
        if ((k == 1 && p[0] == '*') || (k == n && strncasecmp(p, name, n) == 0)) return true;
        p += k + (p[k] == ',');
    }
    return false;
}

/* True if ctype is application/json (parameters such as charset allowed). */
static bool is_json_type(const char *ctype)
{
    static const char json[] = "application/json";
    size_t n = sizeof json - 1;
    if (!ctype || strncasecmp(ctype, json, n) != 0) return false;
    return ctype[n] == '\0' || ctype[n] == ';' || ctype[n] == ' ';
}

/* Refuse a request from its head alone (before any body is read, so an over-limit
 * Content-Length gets its 413 instead of a 100 Continue). Returns true with the answer in
 * *sent when refused. */
static bool refuse_head(http_req *r, enum MHD_Result *sent)
{
    const srv_config *c = &r->server->cfg;
    bool nul = false;
    const char *host = header(r, MHD_HTTP_HEADER_HOST, &nul);
    /* a token holding a NUL is refused where the library keeps the byte (0.9.75 ends the
     * header value there: the token is read up to the NUL) */
    header(r, MHD_HTTP_HEADER_AUTHORIZATION, &nul);
    const char *clen = header(r, MHD_HTTP_HEADER_CONTENT_LENGTH, NULL);
    const char *chunked = header(r, MHD_HTTP_HEADER_TRANSFER_ENCODING, NULL);
    if (strstr(r->url, "%00") || nul) {
        *sent = http_problem(r, 400, "bad-request", "a NUL byte in the path or a header");
        return true;
    }
    if (host && !host_allowed(host, c->allow_host)) { /* browsers always send Host */
        *sent = http_problem(r, 421, "misdirected-request",
                             "Host '%s' is not this server's (loopback names only; see "
                             "--allow-host)",
                             host);
        return true;
    }
    unsigned long long len = clen ? strtoull(clen, NULL, 10) : 0;
    if (len > c->max_body_bytes) {
        *sent = http_problem(r, 413, "body-too-large",
                             "request body over the limit max-body-bytes = %llu",
                             (unsigned long long)c->max_body_bytes);
        return true;
    }
    if ((len > 0 || chunked) && !is_json_type(header(r, MHD_HTTP_HEADER_CONTENT_TYPE, NULL))) {
        *sent = http_problem(r, 415, "unsupported-media-type",
                             "a request body must be sent as Content-Type: application/json");
        return true;
    }
    return false;
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *conn, const char *url,
                                  const char *method, const char *version, const char *upload,
                                  size_t *upload_size, void **con_cls)
{
    (void)version;
    srv *s = cls;
    http_req *r = *con_cls;
    if (!r) {
        r = calloc(1, sizeof *r);
        if (!r) return MHD_NO;
        r->server = s;
        r->conn = conn;
        r->method = method;
        r->url = url;
        r->t0 = sess_now();
        r->user = "";
        r->route = "unknown";
        reqlog_client(&s->cfg, conn, r->addr, sizeof r->addr);
        *con_cls = r;
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
        if (ci) hw_head_done(s->heads, ci->socket_context);
        enum MHD_Result sent;
        return refuse_head(r, &sent) ? sent : MHD_YES;
    }
    if (*upload_size) {
        size_t n = *upload_size;
        *upload_size = 0;
        /* a body still arriving after the deadline: MHD cannot answer while it reads a
         * body, so the connection is closed */
        if (sess_now() - r->t0 > (double)s->cfg.request_deadline) return MHD_NO;
        /* past the limit, or not kept: keep reading (and dropping) so the 413 or 503 is sent */
        if (!r->too_large && !r->body_nomem) {
            if (r->body.len + n > s->cfg.max_body_bytes)
                r->too_large = true;
            else if (model_buf_append(&r->body, upload, n))
                r->body_nomem = true;
        }
        return MHD_YES;
    }
    if (r->resume) { /* woken after http_wait: answer now */
        enum MHD_Result (*fn)(http_req *) = r->resume;
        r->resume = NULL;
        return fn(r);
    }
    if (!r->body.data && model_buf_append(&r->body, "", 0)) return MHD_NO;
    return dispatch(r);
}

static void on_completed(void *cls, struct MHD_Connection *conn, void **con_cls,
                         enum MHD_RequestTerminationCode toe)
{
    srv *s = cls;
    http_req *r = *con_cls;
    if (!r) return;
    if (toe == MHD_REQUEST_TERMINATED_COMPLETED_OK) { /* answered: the next head is due */
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
        if (ci) hw_head_again(s->heads, ci->socket_context);
    }
    double dt = sess_now() - r->t0;
    metrics_request(s->metrics, r->route, r->status, dt);
    if (!s->cfg.quiet)
        reqlog_write(&s->cfg, r->addr, r->user, r->method, r->url, r->status, dt * 1e3, stderr);
    bool woken = false;
    if (r->resume) {
        pthread_mutex_lock(&r->wlock);
        woken = r->wdone;
        pthread_mutex_unlock(&r->wlock);
    }
    if (woken) {
        /* woken, but the connection closed before MHD called back (poll() sees the client's
         * hang-up first): resume still owns the work (a built foam, a step's end state) */
        enum MHD_Result (*fn)(http_req *) = r->resume;
        r->resume = NULL;
        r->abandoned = true;
        fn(r);
    }
    if (r->wcounted) atomic_fetch_sub(&s->waiting, 1);
    if (r->wlock_init) pthread_mutex_destroy(&r->wlock);
    model_buf_free(&r->body);
    free(r);
    *con_cls = NULL;
}

/* Connections opened and closed: the header deadline's watch (headwatch.c). */
static void on_connection(void *cls, struct MHD_Connection *conn, void **socket_context,
                          enum MHD_ConnectionNotificationCode toe)
{
    srv *s = cls;
    if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        *socket_context = ci ? hw_opened(s->heads, ci->connect_fd) : NULL;
    } else if (toe == MHD_CONNECTION_NOTIFY_CLOSED) {
        hw_closed(s->heads, *socket_context);
        *socket_context = NULL;
    }
}

int http_start(srv *s, char *err, size_t errlen)
{
    struct sockaddr_storage ss;
    memset(&ss, 0, sizeof ss);
    /* poll(), not MHD_USE_AUTO's epoll: libmicrohttpd 0.9.75 (Debian 12) can abort the process
     * in MHD_quiesce_daemon on an epoll thread pool ("Failed to remove listen FD from epoll
     * set": the worker and the quiescing thread race to remove the listen socket, unlocked).
     * With poll() quiescing goes through each worker's inter-thread channel, which is safe. */
    unsigned flags =
        MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_POLL | MHD_USE_ITC | MHD_ALLOW_SUSPEND_RESUME;
    struct sockaddr_in *a4 = (struct sockaddr_in *)&ss;
    struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)&ss;
    if (inet_pton(AF_INET, s->cfg.bind, &a4->sin_addr) == 1) {
        a4->sin_family = AF_INET;
        a4->sin_port = htons((uint16_t)s->cfg.port);
    } else if (inet_pton(AF_INET6, s->cfg.bind, &a6->sin6_addr) == 1) {
        a6->sin6_family = AF_INET6;
        a6->sin6_port = htons((uint16_t)s->cfg.port);
        flags |= MHD_USE_IPv6;
    } else {
        snprintf(err, errlen, "--bind: '%s' is not an IPv4 or IPv6 address", s->cfg.bind);
        return -1;
    }
    s->heads = hw_start((double)s->cfg.header_deadline);
    if (!s->heads) {
        snprintf(err, errlen, "cannot start the header-deadline thread");
        return -1;
    }
    /* with TLS, the certificate comes from tls.c's callback at each handshake */
    struct MHD_OptionItem tls_opts[] = {{s->tls ? MHD_OPTION_HTTPS_CERT_CALLBACK : MHD_OPTION_END,
                                         0, s->tls ? tls_callback() : NULL},
                                        {MHD_OPTION_END, 0, NULL}};
    if (s->tls) flags |= MHD_USE_TLS;
    s->mhd = MHD_start_daemon(
        flags, (uint16_t)s->cfg.port, NULL, NULL, on_request, s, MHD_OPTION_SOCK_ADDR, &ss,
        MHD_OPTION_THREAD_POOL_SIZE, (unsigned)s->cfg.threads, MHD_OPTION_CONNECTION_LIMIT,
        (unsigned)s->cfg.max_connections, MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)s->cfg.connection_timeout, MHD_OPTION_PER_IP_CONNECTION_LIMIT,
        (unsigned)s->cfg.max_connections_per_address, MHD_OPTION_UNESCAPE_CALLBACK, unescape, NULL,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, s, MHD_OPTION_NOTIFY_CONNECTION, on_connection,
        s, MHD_OPTION_ARRAY, tls_opts, MHD_OPTION_END);
    if (!s->mhd) {
        hw_stop(s->heads);
        s->heads = NULL;
        snprintf(err, errlen, "cannot listen on %s port %llu (in use, or not permitted)",
                 s->cfg.bind, (unsigned long long)s->cfg.port);
        return -1;
    }
    const union MHD_DaemonInfo *info = MHD_get_daemon_info(s->mhd, MHD_DAEMON_INFO_BIND_PORT);
    if (info && info->port) s->cfg.port = info->port;
    return 0;
}

void http_quiesce(srv *s)
{
    if (!s->mhd || s->listen_fd >= 0) return;
    /* MHD's workers drop the socket from their poll sets asynchronously: closing it before
     * MHD_stop_daemon would let them poll a closed descriptor, so it is closed in http_stop */
    MHD_socket fd = MHD_quiesce_daemon(s->mhd);
    if (fd != MHD_INVALID_SOCKET) s->listen_fd = fd;
}

void http_drain(srv *s, uint64_t ms)
{
    double end = sess_now() + 1e-3 * (double)ms;
    struct timespec pause = {0, 2000000};
    while (atomic_load(&s->waiting) && sess_now() < end)
        nanosleep(&pause, NULL);
}

void http_stop(srv *s)
{
    if (s->mhd) MHD_stop_daemon(s->mhd);
    s->mhd = NULL;
    hw_stop(s->heads); /* after MHD: no connection callbacks any more */
    s->heads = NULL;
    if (s->listen_fd >= 0) close(s->listen_fd);
    s->listen_fd = -1;
}

/* net.c -- foamctl's HTTP transport over libcurl (multi interface, so waits can be ticked). */
#include "net.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <curl/curl.h>

#include "buf.h"

int net_global_init(void)
{
    return curl_global_init(CURL_GLOBAL_DEFAULT) == CURLE_OK ? 0 : -1;
}

void net_global_cleanup(void)
{
    curl_global_cleanup();
}

static char *net_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

int net_client_init(net_client *c, const char *base, const char *token)
{
    memset(c, 0, sizeof *c);
    if (!base || !*base) {
        snprintf(c->error, sizeof c->error, "the server URL is empty");
        return NET_EURL;
    }
    if (strncmp(base, "http://", 7) != 0 && strncmp(base, "https://", 8) != 0) {
        snprintf(c->error, sizeof c->error,
                 "invalid server URL '%.180s' (expected http://HOST:PORT)", base);
        return NET_EURL;
    }
    const char *host = strstr(base, "://") + 3;
    if (!*host || *host == '/' || *host == ':') {
        snprintf(c->error, sizeof c->error, "invalid server URL '%.180s' (no host)", base);
        return NET_EURL;
    }
    for (const char *p = base; *p; p++) {
        if (isspace((unsigned char)*p) || !isprint((unsigned char)*p)) {
            snprintf(c->error, sizeof c->error, "invalid server URL (it contains spaces)");
            return NET_EURL;
        }
    }
    c->base = net_strdup(base);
    if (!c->base) return NET_ENOMEM;
    size_t n = strlen(c->base);
    while (n > 0 && c->base[n - 1] == '/')
        c->base[--n] = '\0';
    if (token && *token) {
        if (strpbrk(token, "\r\n")) {
            free(c->base);
            c->base = NULL;
            snprintf(c->error, sizeof c->error, "the token contains a line break");
            return NET_EURL;
        }
        static const char prefix[] = "Authorization: Bearer ";
        c->auth = malloc(sizeof prefix + strlen(token));
        if (!c->auth) {
            free(c->base);
            c->base = NULL;
            return NET_ENOMEM;
        }
        memcpy(c->auth, prefix, sizeof prefix - 1);
        strcpy(c->auth + sizeof prefix - 1, token);
    }
    return NET_OK;
}

void net_client_free(net_client *c)
{
    free(c->base);
    free(c->auth);
    c->base = c->auth = NULL;
}

void net_response_free(net_response *r)
{
    free(r->body);
    free(r->content_type);
    memset(r, 0, sizeof *r);
}

int net_is_json(const net_response *r)
{
    if (!r->content_type) return 0;
    return strncmp(r->content_type, "application/json", 16) == 0 ||
           strncmp(r->content_type, "application/problem+json", 24) == 0;
}

char *net_escape(const char *s)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t n = strlen(s);
    char *out = malloc(3 * n + 1), *o = out;
    if (!out) return NULL;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (isalnum(*p) || *p == '-' || *p == '_' || *p == '.' || *p == '~') {
            *o++ = (char)*p;
        } else {
            *o++ = '%';
            *o++ = hex[*p >> 4];
            *o++ = hex[*p & 15];
        }
    }
    *o = '\0';
    return out;
}

/* curl's write callback: the body grows in a buf; returning short fails the transfer. */
static size_t net_write_cb(char *ptr, size_t size, size_t nmemb, void *userdata)
{
    buf *b = userdata;
    size_t n = size * nmemb;
    return buf_append(b, ptr, n) ? 0 : n;
}

/* A plain-language reason for a transport failure. */
static const char *net_reason(CURLcode rc)
{
    switch (rc) {
    case CURLE_COULDNT_CONNECT:
        return "connection refused";
    case CURLE_COULDNT_RESOLVE_HOST:
        return "unknown host";
    case CURLE_OPERATION_TIMEDOUT:
        return "no answer in time";
    case CURLE_GOT_NOTHING:
        return "the server closed the connection without answering";
    case CURLE_RECV_ERROR:
    case CURLE_SEND_ERROR:
        return "the connection was lost";
    case CURLE_SSL_CONNECT_ERROR:
        return "secure connection failed (does the server serve https?)";
    case CURLE_PEER_FAILED_VERIFICATION:
        return "the server's certificate is not trusted: give its CA with --cacert FILE or "
               "FOAMD_CACERT";
    case CURLE_SSL_CACERT_BADFILE:
        return "cannot read the CA file of --cacert or FOAMD_CACERT";
    default:
        return "the request failed";
    }
}

/* Append line to *list; 0 on allocation failure (*list is kept). */
static int net_header(struct curl_slist **list, const char *line)
{
    struct curl_slist *l = curl_slist_append(*list, line);
    if (!l) return 0;
    *list = l;
    return 1;
}

/* The headers of a request: what it accepts, its body's type, the token, no 100-continue. */
static int net_headers(const net_client *c, const char *json_body, struct curl_slist **hdr)
{
    return net_header(hdr, "Accept: application/json, application/problem+json, */*") &&
           (!json_body || net_header(hdr, "Content-Type: application/json")) &&
           (!c->auth || net_header(hdr, c->auth)) &&
           net_header(hdr, "Expect:"); /* no 100-continue round trip */
}

/* Set up the easy handle e for method on url; the body goes into *body. */
static void net_setup(const net_client *c, CURL *e, const char *url, const char *method,
                      const char *json_body, long timeout_s, struct curl_slist *hdr, buf *body)
{
    if (c->cacert) curl_easy_setopt(e, CURLOPT_CAINFO, c->cacert);
    curl_easy_setopt(e, CURLOPT_URL, url);
    curl_easy_setopt(e, CURLOPT_HTTPHEADER, hdr);
    curl_easy_setopt(e, CURLOPT_USERAGENT, "foamctl/" FOAM_VERSION);
    curl_easy_setopt(e, CURLOPT_WRITEFUNCTION, net_write_cb);
    curl_easy_setopt(e, CURLOPT_WRITEDATA, body);
    curl_easy_setopt(e, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(e, CURLOPT_CONNECTTIMEOUT, 10L);
    curl_easy_setopt(e, CURLOPT_PROTOCOLS_STR, "http,https");
    if (timeout_s > 0) curl_easy_setopt(e, CURLOPT_TIMEOUT, timeout_s);
    if (strcmp(method, "GET") == 0) {
        curl_easy_setopt(e, CURLOPT_HTTPGET, 1L);
    } else if (strcmp(method, "POST") == 0) {
        curl_easy_setopt(e, CURLOPT_POST, 1L);
        curl_easy_setopt(e, CURLOPT_POSTFIELDS, json_body ? json_body : "");
    } else {
        curl_easy_setopt(e, CURLOPT_CUSTOMREQUEST, method);
        if (json_body) curl_easy_setopt(e, CURLOPT_POSTFIELDS, json_body);
    }
}

/* Run the transfer of e on m, calling tick about every 100 ms. Returns 1 if tick asked to
 * stop, else 0 with *finished set when curl reported the end (and *rc its result). */
static int net_perform(CURLM *m, CURL *e, net_tick_fn tick, void *arg, CURLcode *rc, int *finished)
{
    int running = 1;
    while (running) {
        if (curl_multi_perform(m, &running) != CURLM_OK || !running) break;
        curl_multi_poll(m, NULL, 0, 100, NULL);
        if (tick && tick(arg)) return 1;
    }
    CURLMsg *msg;
    int left;
    while ((msg = curl_multi_info_read(m, &left)))
        if (msg->msg == CURLMSG_DONE && msg->easy_handle == e) {
            *rc = msg->data.result;
            *finished = 1;
        }
    return 0;
}

/* Explain a transfer that did not finish well in c->error; NET_EURL or NET_EUNREACH. */
static int net_failure(net_client *c, CURLcode rc, int finished)
{
    if (rc == CURLE_URL_MALFORMAT || rc == CURLE_UNSUPPORTED_PROTOCOL) {
        snprintf(c->error, sizeof c->error, "invalid server URL '%.180s'", c->base);
        return NET_EURL;
    }
    snprintf(c->error, sizeof c->error, "cannot reach the foamd server at %.150s (%s)", c->base,
             finished ? net_reason(rc) : "the request failed");
    return NET_EUNREACH;
}

/* Fill out from the finished transfer e and its body (handed over). NET_OK or NET_ENOMEM. */
static int net_answer(CURL *e, buf *body, net_response *out)
{
    curl_easy_getinfo(e, CURLINFO_RESPONSE_CODE, &out->status);
    char *ct = NULL;
    curl_easy_getinfo(e, CURLINFO_CONTENT_TYPE, &ct);
    if (ct && !(out->content_type = net_strdup(ct))) return NET_ENOMEM;
    out->body = buf_take(body, &out->len);
    if (!out->body) {
        free(out->content_type);
        out->content_type = NULL;
        return NET_ENOMEM;
    }
    return NET_OK;
}

/* A streamed answer's sink: the body goes to fn while the status is a success, else into
 * body (a problem to report). */
typedef struct net_sink {
    CURL *e;
    buf *body;
    net_chunk_fn fn;
    void *arg;
    int stopped; /* fn asked to stop */
} net_sink;

static size_t net_stream_cb(char *ptr, size_t size, size_t nmemb, void *userdata)
{
    net_sink *k = userdata;
    size_t n = size * nmemb;
    long status = 0;
    curl_easy_getinfo(k->e, CURLINFO_RESPONSE_CODE, &status);
    if (status >= 400) return buf_append(k->body, ptr, n) ? 0 : n;
    if (k->fn(k->arg, ptr, n)) {
        k->stopped = 1;
        return 0;
    }
    return n;
}

/* net_request, or with chunk set net_stream. */
static int net_run(net_client *c, const char *method, const char *path, const char *json_body,
                   long timeout_s, net_tick_fn tick, void *arg, net_chunk_fn chunk, void *carg,
                   net_response *out)
{
    memset(out, 0, sizeof *out);
    c->error[0] = '\0';
    size_t ulen = strlen(c->base) + strlen(path) + 1;
    char *url = malloc(ulen);
    CURL *e = curl_easy_init();
    CURLM *m = curl_multi_init();
    struct curl_slist *hdr = NULL;
    buf body = {0};
    int ret = NET_ENOMEM;
    if (!url || !e || !m || !net_headers(c, json_body, &hdr)) goto done;
    snprintf(url, ulen, "%s%s", c->base, path);
    net_setup(c, e, url, method, json_body, timeout_s, hdr, &body);
    net_sink sink = {e, &body, chunk, carg, 0};
    if (chunk) {
        curl_easy_setopt(e, CURLOPT_WRITEFUNCTION, net_stream_cb);
        curl_easy_setopt(e, CURLOPT_WRITEDATA, &sink);
    }
    if (curl_multi_add_handle(m, e) != CURLM_OK) goto done;
    CURLcode rc = CURLE_OK;
    int finished = 0;
    int aborted = net_perform(m, e, tick, arg, &rc, &finished);
    curl_multi_remove_handle(m, e);
    if (aborted) {
        snprintf(c->error, sizeof c->error, "interrupted");
        ret = NET_EABORTED;
    } else if (finished && rc == CURLE_WRITE_ERROR && sink.stopped) {
        ret = net_answer(e, &body, out); /* the caller's chunk function ended it */
    } else if (finished && rc == CURLE_WRITE_ERROR) {
        ret = NET_ENOMEM; /* net_write_cb ran out of memory */
    } else if (!finished || rc != CURLE_OK) {
        ret = net_failure(c, rc, finished);
    } else {
        ret = net_answer(e, &body, out);
    }
done:
    if (ret == NET_ENOMEM) snprintf(c->error, sizeof c->error, "out of memory");
    buf_free(&body);
    curl_slist_free_all(hdr);
    if (m) curl_multi_cleanup(m);
    if (e) curl_easy_cleanup(e);
    free(url);
    return ret;
}

int net_request(net_client *c, const char *method, const char *path, const char *json_body,
                long timeout_s, net_tick_fn tick, void *arg, net_response *out)
{
    return net_run(c, method, path, json_body, timeout_s, tick, arg, NULL, NULL, out);
}

int net_stream(net_client *c, const char *path, net_chunk_fn chunk, void *carg, net_tick_fn tick,
               void *arg, net_response *out)
{
    return net_run(c, "GET", path, NULL, 0, tick, arg, chunk, carg, out);
}

/* daemon.c -- start/stop a real foamd for API tests, a small libcurl request helper, and the
 * short calls the tests share (their checks count in test.h's tally). */
#include "daemon.h"
#include "spawn.h"

#include <curl/curl.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "test.h"

test_daemon D;
const char *const *D_AUTH;
const char *D_CACERT;

int daemon_start(test_daemon *d, const char *const *extra_args, int *exit_status)
{
    memset(d, 0, sizeof *d);
    pid_t pid = foamd_spawn(FOAMD_PATH, extra_args, &d->port, exit_status);
    if (pid < 0) return -1;
    d->pid = pid;
    bool tls = false; /* given --tls-cert (a test's TLS comes from its flags) */
    for (int i = 0; extra_args && extra_args[i]; i++)
        tls |= strncmp(extra_args[i], "--tls-cert", 10) == 0;
    snprintf(d->url, sizeof d->url, "%s://127.0.0.1:%d", tls ? "https" : "http", d->port);
    return 0;
}

int daemon_stop(test_daemon *d)
{
    if (!d->pid) return -1;
    int rc = foamd_stop(d->pid, SIGTERM);
    d->pid = 0;
    return rc;
}

typedef struct sink {
    char *p;
    size_t n;
} sink;

static size_t on_data(char *ptr, size_t size, size_t nmemb, void *ud)
{
    sink *s = ud;
    size_t k = size * nmemb;
    char *q = realloc(s->p, s->n + k + 1);
    if (!q) return 0;
    memcpy(q + s->n, ptr, k);
    s->p = q;
    s->n += k;
    s->p[s->n] = '\0';
    return k;
}

static size_t on_header(char *ptr, size_t size, size_t nmemb, void *ud)
{
    test_resp *r = ud;
    size_t k = size * nmemb, have = strlen(r->headers);
    if (have + k + 1 < sizeof r->headers) {
        memcpy(r->headers + have, ptr, k);
        r->headers[have + k] = '\0';
    }
    if (k > 13 && strncasecmp(ptr, "Content-Type:", 13) == 0) {
        size_t i = 13;
        while (i < k && ptr[i] == ' ')
            i++;
        size_t j = k;
        while (j > i && (ptr[j - 1] == '\r' || ptr[j - 1] == '\n'))
            j--;
        snprintf(r->ctype, sizeof r->ctype, "%.*s", (int)(j - i), ptr + i);
    }
    /* the head of an event stream has ended: stop there (the stream itself never ends) */
    if (k == 2 && ptr[0] == '\r' && strncmp(r->ctype, "text/event-stream", 17) == 0) {
        r->stream = true;
        return 0;
    }
    return k;
}

/* With FOAMD_CONTRACT_LOG set, append the exchange to that file as one JSON line for the
 * contract test (tests/contract/validate.js): one write() on an O_APPEND descriptor, so lines
 * from concurrent calls don't mix. */
/* True if the k bytes at p are one valid UTF-8 character (jansson decides). */
static bool utf8_char(const char *p, size_t k)
{
    json_t *j = json_stringn(p, k);
    json_decref(j);
    return j != NULL;
}

/* A JSON string of what the test sent, which may be deliberately broken UTF-8 (the hardening
 * tests send such paths and bodies): bytes that are not UTF-8 become U+FFFD. */
static json_t *sent_string(const char *text)
{
    if (!text) return json_null();
    json_t *j = json_string(text);
    if (j) return j;
    size_t n = strlen(text), o = 0;
    char *c = malloc(3 * n + 1);
    if (!c) return NULL;
    for (size_t i = 0; i < n;) {
        size_t k = 1;
        while (k <= 4 && i + k <= n && !utf8_char(text + i, k))
            k++;
        if (k <= 4 && i + k <= n) {
            memcpy(c + o, text + i, k);
            o += k;
            i += k;
        } else {
            memcpy(c + o, "\xEF\xBF\xBD", 3);
            o += 3;
            i++;
        }
    }
    j = json_stringn(c, o);
    free(c);
    return j;
}

static void contract_log(const char *method, const char *path, const char *body, const test_resp *r)
{
    const char *file = getenv("FOAMD_CONTRACT_LOG");
    if (!file || !*file) return;
    json_t *answer = json_stringn(r->body, r->len);
    json_t *e = !answer ? NULL
                        : json_pack("{s:s,s:o,s:i,s:s,s:o,s:o}", "method", method, "path",
                                    sent_string(path), "status", (int)r->status, "ctype", r->ctype,
                                    "request", sent_string(body), "body", answer);
    char *line = e ? json_dumps(e, JSON_COMPACT) : NULL;
    json_decref(e);
    if (!line) { /* an answer that is not UTF-8 cannot be logged: say so, the check fails */
        line = strdup("{\"unloggable\":true}");
        if (!line) return;
    }
    int fd = open(file, O_WRONLY | O_APPEND | O_CREAT, 0644);
    size_t n = strlen(line);
    line[n] = '\n'; /* replaces the NUL: written with its length */
    if (fd >= 0) {
        ssize_t w = write(fd, line, n + 1);
        (void)w;
        close(fd);
    }
    free(line);
}

int http_call(const char *base, const char *method, const char *path, const char *body,
              const char *const *headers, test_resp *out)
{
    memset(out, 0, sizeof *out);
    CURL *c = curl_easy_init();
    if (!c) return -1;
    char url[1024];
    snprintf(url, sizeof url, "%s%s", base, path);
    sink s = {0};
    struct curl_slist *h = NULL;
    for (int i = 0; headers && headers[i]; i++)
        h = curl_slist_append(h, headers[i]);
    if (body) h = curl_slist_append(h, "Content-Type: application/json");
    curl_easy_setopt(c, CURLOPT_URL, url);
    if (D_CACERT) curl_easy_setopt(c, CURLOPT_CAINFO, D_CACERT);
    curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, method);
    if (strcmp(method, "HEAD") == 0) curl_easy_setopt(c, CURLOPT_NOBODY, 1L);
    if (body) {
        curl_easy_setopt(c, CURLOPT_POSTFIELDS, body);
        curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE, (long)strlen(body));
    }
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, h);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
    curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(c, CURLOPT_HEADERDATA, out);
    curl_easy_setopt(c, CURLOPT_TIMEOUT, 120L);
    curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(c, CURLOPT_PATH_AS_IS, 1L); /* send "../" as written: tests probe it */
    CURLcode rc = curl_easy_perform(c);
    if (rc == CURLE_WRITE_ERROR && out->stream) rc = CURLE_OK; /* on_header stopped it */
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &out->status);
    curl_slist_free_all(h);
    curl_easy_cleanup(c);
    out->body = s.p ? s.p : calloc(1, 1);
    out->len = s.n;
    if (out->body && out->len) out->json = json_loads(out->body, 0, NULL);
    if (rc == CURLE_OK && out->body) contract_log(method, path, body, out);
    return rc == CURLE_OK ? 0 : -1;
}

void test_resp_free(test_resp *r)
{
    free(r->body);
    json_decref(r->json);
    memset(r, 0, sizeof *r);
}

/* ---- short calls ---- */

void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

const char *jstr(const json_t *o, const char *k)
{
    const char *s = json_string_value(json_object_get(o, k));
    return s ? s : "";
}

double jnum(const json_t *o, const char *k)
{
    return json_number_value(json_object_get(o, k));
}

long jint(const json_t *o, const char *k)
{
    return (long)json_integer_value(json_object_get(o, k));
}

test_resp call(const char *method, const char *path, const char *body)
{
    test_resp r;
    CHECKF(http_call(D.url, method, path, body, D_AUTH, &r) == 0, "%s %s: transport error", method,
           path);
    return r;
}

long call_status(const char *base, const char *method, const char *path, const char *body,
                 test_resp *out)
{
    test_resp r;
    if (http_call(base, method, path, body, NULL, &r)) {
        test_resp_free(&r);
        if (out) *out = r; /* empty */
        return -1;
    }
    long st = r.status;
    if (out)
        *out = r;
    else
        test_resp_free(&r);
    return st;
}

void check_problem(const test_resp *r, long status, const char *what)
{
    CHECKF(r->status == status, "%s: got %ld, want %ld (%s)", what, r->status, status, r->body);
    CHECKF(strcmp(r->ctype, "application/problem+json") == 0, "%s: content type '%s'", what,
           r->ctype);
    CHECKF(r->json && jint(r->json, "status") == status &&
               json_is_string(json_object_get(r->json, "type")) &&
               json_is_string(json_object_get(r->json, "title")) &&
               json_is_string(json_object_get(r->json, "detail")),
           "%s: body %s", what, r->body);
}

void expect_problem(const char *method, const char *path, const char *body, long status)
{
    char what[512];
    snprintf(what, sizeof what, "%s %s %s", method, path, body ? body : "");
    test_resp r = call(method, path, body);
    check_problem(&r, status, what);
    test_resp_free(&r);
}

void create_at(const char *base, const char *body, char *id)
{
    test_resp r;
    long st = call_status(base, "POST", "/v1/sessions", body, &r);
    CHECKF(st == 201, "create %s: %ld %s", body, st, r.body);
    snprintf(id, 32, "%s", st == 201 && r.json ? jstr(r.json, "id") : "");
    test_resp_free(&r);
}

void create(const char *body, char *id)
{
    create_at(D.url, body, id);
}

long step_at(const char *base, const char *id, const char *body)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    return call_status(base, "POST", path, body, NULL);
}

test_resp post_step(const char *id, const char *body)
{
    char path[192];
    snprintf(path, sizeof path, "/v1/sessions/%s/step", id);
    return call("POST", path, body);
}

void step(const char *id, const char *body)
{
    test_resp r = post_step(id, body);
    CHECKF(r.status == 200, "step %s %s: %ld %s", id, body, r.status, r.body);
    test_resp_free(&r);
}

size_t count_sessions(void)
{
    test_resp r;
    size_t n = (size_t)-1;
    if (http_call(D.url, "GET", "/v1/sessions", NULL, D_AUTH, &r) == 0 && r.status == 200)
        n = json_array_size(json_object_get(r.json, "sessions"));
    test_resp_free(&r);
    return n;
}

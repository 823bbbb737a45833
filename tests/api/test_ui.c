/* test_ui.c -- the dashboard's serving over real HTTP: the page and every asset it names come
 * from the binary with their types and cache headers, conditional requests answer 304, unknown
 * assets answer problem+json, and neither needs a token on a --tokens server while the API does.
 * (What the page does in a browser is tests/ui/dashboard.test.mjs.) */
#include <curl/curl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

static bool has_header(const test_resp *r, const char *line)
{
    return strstr(r->headers, line) != NULL;
}

/* Copy the value of header name (without CRLF) into out. */
static void header_value(const test_resp *r, const char *name, char *out, size_t len)
{
    out[0] = '\0';
    const char *p = strstr(r->headers, name);
    if (!p) return;
    p += strlen(name);
    size_t n = strcspn(p, "\r\n");
    snprintf(out, len, "%.*s", (int)(n < len ? n : len - 1), p);
}

/* The asset names ("ui/NAME.HASH.EXT") the page references, in order; returns how many. */
static int page_assets(const char *page, char names[][96], int max)
{
    int n = 0;
    for (const char *p = page; n < max && (p = strstr(p, "\"ui/")); p += 4) {
        size_t len = strcspn(p + 1, "\"");
        snprintf(names[n++], 96, "/%.*s", (int)len, p + 1);
    }
    return n;
}

static void test_page_and_assets(void)
{
    test_resp r;
    CHECK(http_call(D.url, "GET", "/", NULL, NULL, &r) == 0);
    CHECKF(r.status == 200, "GET /: %ld", r.status);
    CHECK(strcmp(r.ctype, "text/html; charset=utf-8") == 0);
    CHECK(has_header(&r, "Cache-Control: no-cache"));
    CHECK(has_header(&r, "Content-Security-Policy: default-src 'none'; script-src 'self'"));
    CHECK(strstr(r.body, "<title>foamd dashboard</title>") != NULL);
    char etag[64];
    header_value(&r, "ETag: ", etag, sizeof etag);
    CHECK(etag[0] == '"');

    char names[16][96];
    int n = page_assets(r.body, names, 16);
    CHECKF(n == 2, "the page names %d assets (its stylesheet and its one script)", n);
    size_t total = r.len;
    for (int i = 0; i < n; i++) {
        /* NAME.HASH.EXT with a 12-digit hash: the build rewrote the reference */
        const char *dot = strchr(names[i] + 4, '.');
        CHECKF(dot && strspn(dot + 1, "0123456789abcdef") == 12, "asset %s is not hashed",
               names[i]);
        test_resp a;
        CHECK(http_call(D.url, "GET", names[i], NULL, NULL, &a) == 0);
        CHECKF(a.status == 200 && a.len > 100, "GET %s: %ld, %zu bytes", names[i], a.status, a.len);
        CHECK(has_header(&a, "Cache-Control: public, max-age=31536000, immutable"));
        CHECK(has_header(&a, "X-Content-Type-Options: nosniff"));
        const char *want =
            strstr(names[i], ".css") ? "text/css; charset=utf-8" : "text/javascript; charset=utf-8";
        CHECKF(strcmp(a.ctype, want) == 0, "%s: %s", names[i], a.ctype);
        total += a.len;
        test_resp_free(&a);
    }
    printf("dashboard: page and %d assets, %zu bytes in total\n", n, total);
    CHECKF(total < 150 * 1024, "the page weighs %zu bytes", total);
    test_resp_free(&r);

    /* revalidation of the page, HEAD, a stale or unknown asset, a wrong method */
    char inm[96];
    snprintf(inm, sizeof inm, "If-None-Match: %s", etag);
    const char *cond[] = {inm, NULL};
    CHECK(http_call(D.url, "GET", "/", NULL, cond, &r) == 0);
    CHECKF(r.status == 304 && r.len == 0, "conditional GET /: %ld", r.status);
    test_resp_free(&r);
    CHECK(http_call(D.url, "HEAD", "/", NULL, NULL, &r) == 0);
    CHECK(r.status == 200 && r.len == 0);
    test_resp_free(&r);
    /* a stale or unhashed asset name is an unknown asset; other paths are not routed */
    const char *bad[] = {"/ui/app.000000000000.js", "/ui/app.js", "/ui/", "/index.html"};
    const char *slug[] = {"unknown-asset", "unknown-asset", "not-found", "not-found"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CHECK(http_call(D.url, "GET", bad[i], NULL, NULL, &r) == 0);
        CHECKF(r.status == 404 && strcmp(r.ctype, "application/problem+json") == 0,
               "GET %s: %ld %s", bad[i], r.status, r.ctype);
        const char *type = r.json ? json_string_value(json_object_get(r.json, "type")) : NULL;
        CHECKF(type && strstr(type, slug[i]), "GET %s: type %s", bad[i], type ? type : "-");
        test_resp_free(&r);
    }
    CHECK(http_call(D.url, "POST", "/", "{}", NULL, &r) == 0);
    CHECK(r.status == 405 && has_header(&r, "Allow: GET"));
    test_resp_free(&r);
}

static void test_tokens_server(void)
{
    char path[] = "/tmp/foamd-ui-tokens-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    const char *text = "tok-ui alice\n";
    CHECK(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    chmod(path, 0600);
    test_daemon T;
    const char *args[] = {"--tokens", path, NULL};
    CHECK(daemon_start(&T, args, NULL) == 0);
    test_resp r;
    CHECK(http_call(T.url, "GET", "/", NULL, NULL, &r) == 0);
    CHECKF(r.status == 200, "GET / without a token: %ld", r.status);
    char names[16][96];
    int n = page_assets(r.body, names, 16);
    test_resp_free(&r);
    CHECK(n > 0 && http_call(T.url, "GET", names[0], NULL, NULL, &r) == 0);
    CHECK(r.status == 200);
    test_resp_free(&r);
    CHECK(http_call(T.url, "GET", "/v1/models", NULL, NULL, &r) == 0);
    CHECK(r.status == 401);
    test_resp_free(&r);
    CHECK(daemon_stop(&T) == 0);
    unlink(path);
}

int main(void)
{
    curl_global_init(CURL_GLOBAL_DEFAULT);
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "could not start %s\n", FOAMD_PATH);
        return 1;
    }
    test_page_and_assets();
    CHECK(daemon_stop(&D) == 0);
    test_tokens_server();
    curl_global_cleanup();
    return TEST_DONE();
}

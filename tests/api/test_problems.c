/* test_problems.c -- the server's self-description against a real foamd: every problem slug
 * the server's sources send has its page at /v1/problems/<slug> (and so does every slug the
 * description lists), unknown slugs are 404, /v1/openapi.yaml is the description the binary was
 * built from, and health names the library versions. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"
#include "test.h"

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0, k;
    char *s = malloc(cap + 1);
    while (s && (k = fread(s + n, 1, cap - n, f)) > 0) {
        n += k;
        if (n == cap) {
            char *t = realloc(s, 2 * cap + 1);
            if (!t) {
                free(s);
                s = NULL;
                break;
            }
            s = t;
            cap *= 2;
        }
    }
    fclose(f);
    if (s) s[n] = '\0';
    if (len) *len = n;
    return s;
}

/* GET the page of slug and check it is a page about it. */
static void check_page(const char *slug, const char *where)
{
    char path[160];
    snprintf(path, sizeof path, "/v1/problems/%s", slug);
    test_resp r;
    CHECK(http_call(D.url, "GET", path, NULL, NULL, &r) == 0);
    CHECKF(r.status == 200, "%s: slug '%s' has no page (%ld)", where, slug, r.status);
    CHECKF(strncmp(r.ctype, "text/html", 9) == 0, "%s: page type '%s'", slug, r.ctype);
    CHECKF(r.body && strstr(r.body, path) && strstr(r.body, "What to do"),
           "page of %s does not name it or has no remedy", slug);
    test_resp_free(&r);
}

/* Every "slug" right after a status in a problem(r, STATUS, "slug", ...) call of src. */
static int scan_source(const char *file, const char *src)
{
    int found = 0;
    for (const char *p = src; (p = strstr(p, "problem(")); p += 8) {
        const char *q = p + 8;
        while (*q == ' ' || *q == '\n')
            q++;
        while (*q && *q != ',' && *q != ')') /* the request argument */
            q++;
        if (*q != ',') continue;
        char *end;
        long status = strtol(q + 1, &end, 10);
        if (status < 400 || status > 599) continue; /* a declaration or a variable status */
        while (*end == ',' || *end == ' ' || *end == '\n')
            end++;
        if (*end != '"') continue;
        char slug[64];
        size_t n = strcspn(end + 1, "\"");
        if (n == 0 || n >= sizeof slug) continue;
        memcpy(slug, end + 1, n);
        slug[n] = '\0';
        check_page(slug, file);
        found++;
    }
    return found;
}

static void test_source_slugs(void)
{
    DIR *d = opendir(FOAM_SOURCE_DIR "/server");
    CHECK(d != NULL);
    if (!d) return;
    int found = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        if (n < 3 || strcmp(e->d_name + n - 2, ".c") != 0) continue;
        char path[512];
        snprintf(path, sizeof path, "%s/server/%s", FOAM_SOURCE_DIR, e->d_name);
        char *src = slurp(path, NULL);
        CHECKF(src != NULL, "cannot read %s", path);
        if (src) found += scan_source(e->d_name, src);
        free(src);
    }
    closedir(d);
    /* the scan itself works: the server sends at least these many problems */
    CHECKF(found >= 30, "only %d problem calls found in server/*.c", found);
}

/* Every slug of the description's ProblemSlug enum ("        - slug" lines after it). */
static void test_described_slugs(void)
{
    char *y = slurp(OPENAPI_PATH, NULL);
    CHECK(y != NULL);
    const char *p = y ? strstr(y, "\n    ProblemSlug:") : NULL;
    p = p ? strstr(p, "enum:\n") : NULL;
    CHECK(p != NULL);
    int n = 0;
    if (p) p += 6;
    while (p && strncmp(p, "        - ", 10) == 0) {
        char slug[64];
        size_t k = strcspn(p + 10, "\n");
        snprintf(slug, sizeof slug, "%.*s", (int)k, p + 10);
        check_page(slug, "openapi.yaml");
        n++;
        p += 10 + k + 1;
    }
    CHECKF(n >= 15, "only %d slugs in ProblemSlug", n);
    free(y);
}

static void test_unknown_slug(void)
{
    const char *bad[] = {"/v1/problems/no-such-problem", "/v1/problems/%3Cscript%3E",
                         "/v1/problems/"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        test_resp r;
        CHECK(http_call(D.url, "GET", bad[i], NULL, NULL, &r) == 0);
        CHECKF(r.status == 404, "%s: %ld", bad[i], r.status);
        CHECKF(strcmp(r.ctype, "application/problem+json") == 0, "%s: %s", bad[i], r.ctype);
        CHECK(r.body && !strstr(r.body, "<script>"));
        test_resp_free(&r);
    }
}

static void test_openapi_served(void)
{
    size_t n = 0;
    char *file = slurp(OPENAPI_PATH, &n);
    test_resp r;
    CHECK(http_call(D.url, "GET", "/v1/openapi.yaml", NULL, NULL, &r) == 0);
    CHECK(r.status == 200 && strcmp(r.ctype, "application/yaml") == 0);
    CHECKF(file && r.len == n && memcmp(r.body, file, n) == 0,
           "served description (%zu bytes) differs from api/openapi.yaml (%zu bytes)", r.len, n);
    test_resp_free(&r);
    free(file);
}

static void test_health_versions(void)
{
    test_resp r;
    CHECK(http_call(D.url, "GET", "/v1/health", NULL, NULL, &r) == 0);
    json_t *v = json_object_get(r.json, "versions");
    const char *libs[] = {"gsl", "libmicrohttpd", "jansson"};
    for (size_t i = 0; i < 3; i++) {
        const char *s = json_string_value(json_object_get(v, libs[i]));
        CHECKF(s && s[0] >= '0' && s[0] <= '9' && strchr(s, '.'), "%s version '%s'", libs[i],
               s ? s : "(none)");
    }
    test_resp_free(&r);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL) != 0) {
        fprintf(stderr, "foamd did not start\n");
        return 1;
    }
    test_source_slugs();
    test_described_slugs();
    test_unknown_slug();
    test_openapi_served();
    test_health_versions();
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}

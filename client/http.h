/* http.h -- foamctl's HTTP transport: JSON requests to a foamd server over libcurl. */
#ifndef FOAMCTL_HTTP_H
#define FOAMCTL_HTTP_H

#include <stddef.h>

/* Transport outcome of http_request (not the HTTP status, which is in the response). */
enum {
    HTTP_OK = 0,       /* the server answered (any status) */
    HTTP_EUNREACH = 1, /* no answer: refused, unknown host, timeout, connection lost */
    HTTP_EABORTED = 2, /* the tick callback asked to stop */
    HTTP_EURL = 3,     /* the server URL is unusable (bad scheme, malformed) */
    HTTP_ENOMEM = 4,   /* allocation failed */
};

typedef struct http_client {
    char *base;      /* server URL without trailing '/' */
    char *auth;      /* "Authorization: Bearer ..." or NULL */
    char error[256]; /* human explanation of the last non-HTTP_OK outcome */
} http_client;

typedef struct http_response {
    long status;        /* HTTP status code */
    char *body;         /* NUL-terminated body (may hold NULs for binary data; see len) */
    size_t len;         /* body length in bytes */
    char *content_type; /* Content-Type header value, or NULL */
} http_response;

/* Called about every 100 ms while a request is in flight; nonzero aborts it. */
typedef int (*http_tick_fn)(void *arg);

/* Initialise the library once per process (before any thread). Returns 0 or -1. */
int http_global_init(void);
void http_global_cleanup(void);

/* Set up c for server base ("http://host:port", trailing '/' ignored) and token (NULL or ""
 * for none). Returns HTTP_OK, HTTP_EURL (c->error says why) or HTTP_ENOMEM. On failure c
 * needs no cleanup. */
int http_client_init(http_client *c, const char *base, const char *token);
void http_client_free(http_client *c);

/* Perform method on base + path (path starts with '/'), sending json_body (NULL for none)
 * as application/json. timeout_s bounds the whole exchange (0 = no bound). tick, if not
 * NULL, is called with arg while waiting. On HTTP_OK *out holds the answer (free it with
 * http_response_free); otherwise *out is empty and c->error says what went wrong. */
int http_request(http_client *c, const char *method, const char *path, const char *json_body,
                 long timeout_s, http_tick_fn tick, void *arg, http_response *out);
void http_response_free(http_response *r);

/* True if r's content type is JSON (application/json or application/problem+json). */
int http_is_json(const http_response *r);

/* Percent-encode s for use as one path segment; NULL on allocation failure. free() it. */
char *http_escape(const char *s);

#endif

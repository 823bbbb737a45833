/* net.h -- foamctl's HTTP transport: JSON requests to a foamd server over libcurl. */
#ifndef FOAMCTL_NET_H
#define FOAMCTL_NET_H

#include <stddef.h>

/* Transport outcome of net_request (not the HTTP status, which is in the response). */
enum {
    NET_OK = 0,       /* the server answered (any status) */
    NET_EUNREACH = 1, /* no answer: refused, unknown host, timeout, connection lost */
    NET_EABORTED = 2, /* the tick callback asked to stop */
    NET_EURL = 3,     /* the server URL is unusable (bad scheme, malformed) */
    NET_ENOMEM = 4,   /* allocation failed */
};

typedef struct net_client {
    char *base;         /* server URL without trailing '/' */
    char *auth;         /* "Authorization: Bearer ..." or NULL */
    const char *cacert; /* CA file that verifies an https server (not owned), NULL: the
                         * system's CAs */
    char error[512];    /* human explanation of the last non-NET_OK outcome */
} net_client;

typedef struct net_response {
    long status;        /* HTTP status code */
    char *body;         /* NUL-terminated body (may hold NULs for binary data; see len) */
    size_t len;         /* body length in bytes */
    char *content_type; /* Content-Type header value, or NULL */
} net_response;

/* Called about every 100 ms while a request is in flight; nonzero aborts it. */
typedef int (*net_tick_fn)(void *arg);

/* Initialise the library once per process (before any thread). Returns 0 or -1. */
int net_global_init(void);
/* Release what net_global_init took; no request may run afterwards. */
void net_global_cleanup(void);

/* Set up c for server base ("http://host:port", trailing '/' ignored) and token (NULL or ""
 * for none). Returns NET_OK, NET_EURL (c->error says why) or NET_ENOMEM. On failure c
 * needs no cleanup. */
int net_client_init(net_client *c, const char *base, const char *token);
/* Free what net_client_init allocated; c may then be initialised again. */
void net_client_free(net_client *c);

/* Perform method on base + path (path starts with '/'), sending json_body (NULL for none)
 * as application/json. timeout_s bounds the whole exchange (0 = no bound). tick, if not
 * NULL, is called with arg while waiting. On NET_OK *out holds the answer (free it with
 * net_response_free); otherwise *out is empty and c->error says what went wrong. */
int net_request(net_client *c, const char *method, const char *path, const char *json_body,
                long timeout_s, net_tick_fn tick, void *arg, net_response *out);
/* Called with each piece of a streamed answer's body as it arrives; nonzero ends it. */
typedef int (*net_chunk_fn)(void *arg, const char *data, size_t len);
/* GET path and hand its body to chunk as it arrives (an event stream), with no time bound,
 * until the server ends it, chunk returns nonzero (then NET_OK too) or tick aborts. An error
 * status's body is kept in *out instead. Outcomes as net_request. */
int net_stream(net_client *c, const char *path, net_chunk_fn chunk, void *carg, net_tick_fn tick,
               void *arg, net_response *out);
/* Free r's buffers and empty it (an empty response is a no-op). */
void net_response_free(net_response *r);

/* True if r's content type is JSON (application/json or application/problem+json). */
int net_is_json(const net_response *r);

/* Percent-encode s for use as one path segment; NULL on allocation failure. free() it. */
char *net_escape(const char *s);

#endif

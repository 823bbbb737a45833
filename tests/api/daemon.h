/* daemon.h -- test helpers: run a real foamd on a free loopback port, and call it over HTTP. */
#ifndef FOAM_TEST_DAEMON_H
#define FOAM_TEST_DAEMON_H

#include <jansson.h>
#include <stdbool.h>
#include <sys/types.h>

typedef struct test_daemon {
    pid_t pid;
    char url[64]; /* http://127.0.0.1:PORT */
    int port;
} test_daemon;

/* Start FOAMD_PATH with --port 0 --quiet and extra_args (NULL-terminated, may be NULL);
 * waits for its "listening on" line. Returns 0, or -1 if it did not start (d->pid = 0;
 * the daemon's exit status, if it exited, in *exit_status when not NULL). */
int daemon_start(test_daemon *d, const char *const *extra_args, int *exit_status);
/* SIGTERM and wait; returns the exit status (or 128+signal, -1 on error). */
int daemon_stop(test_daemon *d);

typedef struct test_resp {
    long status;
    char *body; /* NUL-terminated, malloc'd */
    size_t len;
    json_t *json;       /* parsed body if JSON, else NULL */
    char ctype[128];    /* Content-Type */
    char headers[4096]; /* all response headers */
    bool stream;        /* a text/event-stream answer: only its head is read (body empty) */
} test_resp;

/* One request: method, url + path, optional body (NULL = none) and extra header lines
 * (NULL-terminated, may be NULL). Returns 0 on a transport success (any HTTP status). */
int http_call(const char *base, const char *method, const char *path, const char *body,
              const char *const *headers, test_resp *out);
void test_resp_free(test_resp *r);

#endif

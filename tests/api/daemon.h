/* daemon.h -- test helpers: run a real foamd on a free loopback port, call it over HTTP, and
 * the short calls every API test makes (create, step, expect a problem), written once here. */
#ifndef FOAM_TEST_DAEMON_H
#define FOAM_TEST_DAEMON_H

#include <jansson.h>
#include <stdbool.h>
#include <sys/types.h>

typedef struct test_daemon {
    pid_t pid;
    char url[64]; /* http://127.0.0.1:PORT (https:// when started with --tls-cert) */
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

/* ---- the daemon a test talks to, and short calls to it ---- */

extern test_daemon D;             /* the test's daemon: call() and the helpers below use D.url */
extern const char *const *D_AUTH; /* header lines every call() adds (a user's token), or NULL */
extern const char *D_CACERT;      /* the CA file http_call trusts for https, or NULL */

void sleep_ms(long ms);
double now_s(void); /* CLOCK_MONOTONIC, in seconds */
/* o's member k as a string ("" when absent or not a string), number, integer. */
const char *jstr(const json_t *o, const char *k);
double jnum(const json_t *o, const char *k);
long jint(const json_t *o, const char *k);

/* One request to D; a transport error fails a check. The caller frees the answer. */
test_resp call(const char *method, const char *path, const char *body);
/* One request to base (no check); its status, or -1 on a transport error. The answer in *out
 * when out is not NULL (the caller frees it), else freed here. */
long call_status(const char *base, const char *method, const char *path, const char *body,
                 test_resp *out);

/* Check r is a problem+json answer of status (status, type, title and detail in its body). */
void check_problem(const test_resp *r, long status, const char *what);
/* call() and check_problem. */
void expect_problem(const char *method, const char *path, const char *body, long status);

/* Create a session from body on base (D for create); a 201 is checked. Its id in id (at
 * least 32 bytes), "" when refused. */
void create_at(const char *base, const char *body, char *id);
void create(const char *body, char *id);
/* POST body to session id's step on base; the status (-1 on a transport error). */
long step_at(const char *base, const char *id, const char *body);
/* The same on D: step checks a 200; post_step returns the answer (the caller frees it). */
void step(const char *id, const char *body);
test_resp post_step(const char *id, const char *body);
/* How many sessions GET /v1/sessions lists on D ((size_t)-1 if it fails). */
size_t count_sessions(void);

#endif

/* lifecycle.h -- a server's parts brought up in order and taken down in order (lifecycle.c):
 * what foamd's main does between its flags and its signal, and what in-process tests do. */
#ifndef FOAMD_LIFECYCLE_H
#define FOAMD_LIFECYCLE_H

#include <stdio.h>

#include "http.h"

/* Bring up the server s->cfg describes (s->tokens already loaded, or NULL): metrics, the
 * session and ensemble tables, the event hub, with --data-dir the store and every stored
 * session restored (progress lines to log), then the listening port. Returns 0, or -1 with a
 * message in err and every part taken down again (s->tokens stays the caller's). */
int srv_open(srv *s, FILE *log, char *err, size_t errlen);
/* Orderly shutdown of an opened server: no new connections, event streams end, running steps
 * stop at a consistent state and the requests waiting for them answer, the port closes, a
 * checkpoint of every session (with a store), then every part is freed (not s->tokens). */
void srv_close(srv *s);

#endif

/* reqlog.h -- the request log's lines (text or JSON) and the client address they name. */
#ifndef FOAMD_REQLOG_H
#define FOAMD_REQLOG_H

#include <microhttpd.h>
#include <stdbool.h>
#include <stdio.h>

#include "config.h"

/* The client's address of a request into out: the peer's, or, when the peer is
 * --trusted-proxy, the last address of its X-Forwarded-For (if it is an address). */
void reqlog_client(const srv_config *c, struct MHD_Connection *conn, char *out, size_t len);
/* One line for a request on out, in --log-format. user "" means none. */
void reqlog_write(const srv_config *c, const char *addr, const char *user, const char *method,
                  const char *path, unsigned status, double ms, FILE *out);
/* True if s is an IPv4 or IPv6 address (what --trusted-proxy takes). */
bool reqlog_valid_addr(const char *s);

#endif

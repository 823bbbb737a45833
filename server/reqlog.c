/* reqlog.c -- the request log: one line per request on stderr (journald takes it), as text or
 * as JSON (--log-format), with the client's address, which behind a trusted reverse proxy
 * (--trusted-proxy) is the one its X-Forwarded-For names.
 *
 * text: ADDR USER "METHOD PATH" STATUS MSms, e.g.
 *     127.0.0.1 alice "POST /v1/sessions" 201 3.214ms
 * json: {"time":"2026-12-24T16:56:01.123Z","addr":"127.0.0.1","user":"alice",
 *        "method":"POST","path":"/v1/sessions","status":201,"ms":3.214}
 * USER is "-" without a token (and "" in JSON); STATUS 0 when the connection ended before an
 * answer. Bytes of the path outside printable ASCII, '"' and '\' are written \xHH, so a line
 * is one line and the JSON is ASCII. Each line is one fprintf on unbuffered stderr. */
#include "reqlog.h"

#include <arpa/inet.h>
#include <jansson.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

/* The textual form of an address (v4 or v6) into out, or false if s is not one. */
static bool normal_addr(const char *s, char *out, size_t len)
{
    unsigned char b[sizeof(struct in6_addr)];
    if (inet_pton(AF_INET, s, b) == 1) return inet_ntop(AF_INET, b, out, (socklen_t)len) != NULL;
    if (inet_pton(AF_INET6, s, b) == 1) return inet_ntop(AF_INET6, b, out, (socklen_t)len) != NULL;
    return false;
}

bool reqlog_valid_addr(const char *s)
{
    char buf[64];
    return normal_addr(s, buf, sizeof buf);
}

/* The connection's peer address into out ("-" if unknown). */
static void peer_addr(struct MHD_Connection *conn, char *out, size_t len)
{
    snprintf(out, len, "-");
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    const struct sockaddr *sa = ci ? ci->client_addr : NULL;
    if (!sa) return;
    if (sa->sa_family == AF_INET)
        inet_ntop(AF_INET, &((const struct sockaddr_in *)sa)->sin_addr, out, (socklen_t)len);
    else if (sa->sa_family == AF_INET6)
        inet_ntop(AF_INET6, &((const struct sockaddr_in6 *)sa)->sin6_addr, out, (socklen_t)len);
}

void reqlog_client(const srv_config *c, struct MHD_Connection *conn, char *out, size_t len)
{
    peer_addr(conn, out, len);
    char proxy[64];
    if (!c->trusted_proxy[0] || !normal_addr(c->trusted_proxy, proxy, sizeof proxy) ||
        strcmp(proxy, out) != 0)
        return;
    /* the proxy appends the address it saw: the last element is the one it vouches for */
    const char *xff = MHD_lookup_connection_value(conn, MHD_HEADER_KIND, "X-Forwarded-For");
    if (!xff) return;
    const char *last = strrchr(xff, ',');
    last = last ? last + 1 : xff;
    char one[64];
    size_t n = 0;
    while (*last == ' ' || *last == '\t')
        last++;
    while (last[n] && last[n] != ' ' && last[n] != '\t' && n < sizeof one - 1)
        n++;
    memcpy(one, last, n);
    one[n] = '\0';
    char norm[64];
    if (normal_addr(one, norm, sizeof norm)) snprintf(out, len, "%s", norm);
}

/* s into out (cap bytes) with \xHH for what is not printable ASCII, '"' and '\'. */
static void escape(const char *s, char *out, size_t cap)
{
    size_t k = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p && k + 5 < cap; p++) {
        if (*p < 0x20 || *p >= 0x7f || *p == '"' || *p == '\\')
            k += (size_t)snprintf(out + k, cap - k, "\\x%02x", *p);
        else
            out[k++] = (char)*p;
    }
    out[k] = '\0';
}

void reqlog_write(const srv_config *c, const char *addr, const char *user, const char *method,
                  const char *path, unsigned status, double ms, FILE *out)
{
    char epath[2048], emethod[64];
    escape(path, epath, sizeof epath);
    escape(method, emethod, sizeof emethod);
    if (strcmp(c->log_format, "json") != 0) {
        fprintf(out, "%s %s \"%s %s\" %u %.3fms\n", addr, user[0] ? user : "-", emethod, epath,
                status, ms);
        return;
    }
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    char when[40];
    size_t n = strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(when + n, sizeof when - n, ".%03ldZ", ts.tv_nsec / 1000000);
    json_t *j = json_pack("{s:s,s:s,s:s,s:s,s:s,s:i,s:f}", "time", when, "addr", addr, "user", user,
                          "method", emethod, "path", epath, "status", (int)status, "ms", ms);
    char *text = j ? json_dumps(j, JSON_COMPACT | JSON_ENSURE_ASCII) : NULL;
    if (text) fprintf(out, "%s\n", text);
    free(text);
    json_decref(j);
}

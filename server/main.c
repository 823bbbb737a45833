/* main.c -- foamd: flags (and --config), the token commands, start-up checks, then the
 * server (lifecycle.c) until SIGTERM or SIGINT; SIGHUP re-reads the token file and the TLS
 * certificate and key. */
#include <gsl/gsl_errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "auth.h"
#include "lifecycle.h"
#include "notify.h"
#include "reqlog.h"
#include "store.h"
#include "tls.h"
#include "token_cmd.h"

static bool is_loopback(const char *addr)
{
    return strncmp(addr, "127.", 4) == 0 || strcmp(addr, "::1") == 0;
}

/* SIGHUP: the token file and the certificate again (sessions and streams carry on; a file
 * that cannot be read keeps what was in force). */
static void reload(srv *s)
{
    char err[512];
    if (!s->tokens && !s->tls) {
        fprintf(stderr, "foamd: SIGHUP: nothing to reload (no --tokens, no --tls-cert)\n");
        return;
    }
    if (s->tokens) {
        int n = auth_reload(s->tokens, stderr, err, sizeof err);
        if (n < 0)
            fprintf(stderr, "foamd: SIGHUP: %s; the tokens read before stay in force\n", err);
        else
            fprintf(stderr, "foamd: SIGHUP: %d token(s) read from '%s'\n", n, s->cfg.tokens);
    }
    if (s->tls) {
        if (tls_reload(s->tls, err, sizeof err))
            fprintf(stderr, "foamd: SIGHUP: %s; the certificate read before stays in force\n", err);
        else
            fprintf(stderr, "foamd: SIGHUP: certificate read from '%s'\n", s->cfg.tls_cert);
    }
}

/* A bind other than loopback needs tokens and TLS, unless --insecure-bind. */
static int check_bind(const srv_config *c)
{
    if (is_loopback(c->bind) || c->insecure_bind || (c->tokens[0] && c->tls_cert[0])) return 0;
    fprintf(stderr, "foamd: refusing to bind %s without %s%s%s (use --insecure-bind to override)\n",
            c->bind, c->tokens[0] ? "" : "--tokens",
            !c->tokens[0] && !c->tls_cert[0] ? " and " : "",
            c->tls_cert[0] ? "" : "TLS (--tls-cert, --tls-key)");
    return -1;
}

int main(int argc, char **argv)
{
    srv s;
    memset(&s, 0, sizeof s);
    s.listen_fd = -1;
    cfg_defaults(&s.cfg);
    char err[512];
    int rc = cfg_parse(&s.cfg, argc, argv, err, sizeof err);
    if (rc > 0) return 0;
    if (rc < 0) {
        fprintf(stderr, "foamd: %s\n", err);
        return 2;
    }
    if (s.cfg.command)
        return token_command(s.cfg.tokens, argc - s.cfg.command, argv + s.cfg.command);
    if (check_bind(&s.cfg)) return 2;
    if (s.cfg.trusted_proxy[0] && !reqlog_valid_addr(s.cfg.trusted_proxy)) {
        fprintf(stderr, "foamd: --trusted-proxy: '%s' is not an IPv4 or IPv6 address\n",
                s.cfg.trusted_proxy);
        return 2;
    }
    if (s.cfg.tokens[0] && !(s.tokens = auth_load(s.cfg.tokens, err, sizeof err))) {
        fprintf(stderr, "foamd: %s\n", err);
        return 2;
    }
    if ((s.cfg.tls_cert[0] || s.cfg.tls_key[0]) &&
        !(s.tls = tls_load(s.cfg.tls_cert, s.cfg.tls_key, err, sizeof err))) {
        fprintf(stderr, "foamd: %s\n", err);
        auth_free(s.tokens);
        return 2;
    }
    gsl_set_error_handler_off(); /* the core checks every GSL status; never abort */
    if (s.cfg.check_data[0]) {
        rc = store_check(s.cfg.check_data, &s.cfg, stderr);
        tls_free(s.tls);
        auth_free(s.tokens);
        return rc;
    }

    /* signals are taken by this thread alone (sigwait), never by the HTTP workers */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, NULL);
    signal(SIGPIPE, SIG_IGN);

    if (srv_open(&s, stderr, err, sizeof err)) {
        fprintf(stderr, "foamd: %s\n", err);
        tls_free(s.tls);
        auth_free(s.tokens);
        return 1;
    }
    const char *host = s.cfg.bind, *scheme = s.tls ? "https" : "http";
    printf(strchr(host, ':') ? "foamd %s listening on %s://[%s]:%llu\n"
                             : "foamd %s listening on %s://%s:%llu\n",
           FOAM_VERSION, scheme, host, (unsigned long long)s.cfg.port);
    fflush(stdout);
    /* every stored session is back and the port is open: ready (Type=notify) */
    char status[200];
    snprintf(status, sizeof status, "READY=1\nSTATUS=serving on port %llu",
             (unsigned long long)s.cfg.port);
    if (notify_send(status) < 0) perror("foamd: NOTIFY_SOCKET");

    int sig = 0;
    while (sigwait(&set, &sig) == 0 && sig == SIGHUP) {
        notify_send("RELOADING=1");
        reload(&s);
        notify_send(status);
    }
    notify_send("STOPPING=1");
    if (!s.cfg.quiet) fprintf(stderr, "foamd: signal %d, shutting down\n", sig);
    srv_close(&s);
    tls_free(s.tls); /* after the HTTP daemon: no handshake left */
    auth_free(s.tokens);
    if (!s.cfg.quiet) fprintf(stderr, "foamd: stopped\n");
    return 0;
}

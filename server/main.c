/* main.c -- foamd: flags, start-up checks, then the server (lifecycle.c) until a signal. */
#include <gsl/gsl_errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "auth.h"
#include "lifecycle.h"
#include "store.h"

static bool is_loopback(const char *addr)
{
    return strncmp(addr, "127.", 4) == 0 || strcmp(addr, "::1") == 0;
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
    if (!s.cfg.tokens[0] && !is_loopback(s.cfg.bind) && !s.cfg.insecure_bind) {
        fprintf(stderr,
                "foamd: refusing to bind %s without --tokens (use --insecure-bind to override)\n",
                s.cfg.bind);
        return 2;
    }
    if (s.cfg.tokens[0] && !(s.tokens = auth_load(s.cfg.tokens, err, sizeof err))) {
        fprintf(stderr, "foamd: %s\n", err);
        return 2;
    }
    gsl_set_error_handler_off(); /* the core checks every GSL status; never abort */
    if (s.cfg.check_data[0]) return store_check(s.cfg.check_data, &s.cfg, stderr);

    /* signals are taken by this thread alone (sigwait), never by the HTTP workers */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    pthread_sigmask(SIG_BLOCK, &set, NULL);
    signal(SIGPIPE, SIG_IGN);

    if (srv_open(&s, stderr, err, sizeof err)) {
        fprintf(stderr, "foamd: %s\n", err);
        auth_free(s.tokens);
        return 1;
    }
    const char *host = s.cfg.bind;
    printf(strchr(host, ':') ? "foamd %s listening on http://[%s]:%llu\n"
                             : "foamd %s listening on http://%s:%llu\n",
           FOAM_VERSION, host, (unsigned long long)s.cfg.port);
    fflush(stdout);

    int sig = 0;
    sigwait(&set, &sig);
    if (!s.cfg.quiet) fprintf(stderr, "foamd: signal %d, shutting down\n", sig);
    srv_close(&s);
    auth_free(s.tokens);
    if (!s.cfg.quiet) fprintf(stderr, "foamd: stopped\n");
    return 0;
}

/* main.c -- foamd: flags, start-up checks, signal handling and orderly shutdown. */
#include <gsl/gsl_errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "auth.h"
#include "ensemble_run.h"
#include "http.h"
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

    s.metrics = metrics_new();
    s.table = sess_table_new(&s.cfg);
    s.ensembles = s.table ? ens_table_new(&s.cfg, s.table) : NULL;
    if (!s.metrics || !s.table || !s.ensembles) {
        fprintf(stderr, "foamd: out of memory\n");
        return 1;
    }
    sess_table_set_hook(s.table, metrics_step, s.metrics);
    /* every stored session is back before the port opens */
    if (s.cfg.data_dir[0] && (!(s.store = store_open(s.cfg.data_dir, &s.cfg, err, sizeof err)) ||
                              store_restore(s.store, s.table, stderr, err, sizeof err))) {
        fprintf(stderr, "foamd: refusing to start: %s\n", err);
        ens_table_free(s.ensembles);
        sess_table_free(s.table);
        store_close(s.store);
        metrics_free(s.metrics);
        auth_free(s.tokens);
        return 1;
    }
    if (s.store) sess_table_set_persist(s.table, store_persist_step, s.store);
    if (http_start(&s, err, sizeof err)) {
        fprintf(stderr, "foamd: %s\n", err);
        ens_table_free(s.ensembles);
        sess_table_free(s.table);
        store_close(s.store);
        metrics_free(s.metrics);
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
    http_quiesce(&s);                        /* no new connections */
    sess_table_cancel_all(s.table);          /* running steps stop at a consistent state */
    sess_table_wait_idle(s.table);           /* ... and wake the requests waiting for them */
    http_drain(&s, s.cfg.shutdown_grace_ms); /* which answer */
    http_stop(&s);
    if (s.store) store_checkpoint_all(s.store, s.table); /* a quick restore next time */
    ens_table_free(s.ensembles); /* cancels and waits for the running ensemble */
    sess_table_free(s.table);    /* waits for background steps, frees every session */
    store_close(s.store);        /* after the last step is stored */
    metrics_free(s.metrics);
    auth_free(s.tokens);
    if (!s.cfg.quiet) fprintf(stderr, "foamd: stopped\n");
    return 0;
}

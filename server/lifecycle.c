/* lifecycle.c -- the order a server's parts come up in and go down in. It is written once
 * here because foamd's main and the in-process tests (the allocation-failure sweep, the
 * HTTP fuzzer) run the same server: every stored session is back before the port opens, and
 * at shutdown nothing is freed while a request or a step may still use it. */
#include "lifecycle.h"

#include "ensemble_run.h"
#include "events.h"
#include "render.h"
#include "store.h"

/* Free what srv_open built (each part may be NULL). */
static void free_parts(srv *s)
{
    ev_hub_free(s->events);          /* every stream is gone with the HTTP daemon */
    render_hub_free(s->renders_hub); /* every response and render thread is gone too */
    s->renders_hub = NULL;
    ens_table_free(s->ensembles); /* cancels and waits for the running ensemble */
    sess_table_free(s->table);    /* waits for background steps, frees every session */
    store_close(s->store);        /* after the last step is stored */
    metrics_free(s->metrics);
    s->events = NULL;
    s->ensembles = NULL;
    s->table = NULL;
    s->store = NULL;
    s->metrics = NULL;
}

int srv_open(srv *s, FILE *log, char *err, size_t errlen)
{
    s->listen_fd = -1;
    s->metrics = metrics_new();
    s->table = sess_table_new(&s->cfg);
    s->ensembles = s->table ? ens_table_new(&s->cfg, s->table) : NULL;
    s->events = ev_hub_new(&s->cfg);
    s->renders_hub = render_hub_new();
    if (!s->metrics || !s->table || !s->ensembles || !s->events || !s->renders_hub) {
        snprintf(err, errlen, "out of memory");
        free_parts(s);
        return -1;
    }
    sess_table_set_hook(s->table, metrics_step, s->metrics);
    /* every stored session is back before the port opens */
    if (s->cfg.data_dir[0]) {
        char why[448];
        if (!(s->store = store_open(s->cfg.data_dir, &s->cfg, why, sizeof why)) ||
            store_restore(s->store, s->table, log, why, sizeof why)) {
            snprintf(err, errlen, "refusing to start: %s", why);
            free_parts(s);
            return -1;
        }
        sess_table_set_persist(s->table, store_persist_step, s->store);
    }
    if (http_start(s, err, errlen)) {
        free_parts(s);
        return -1;
    }
    return 0;
}

void srv_close(srv *s)
{
    http_quiesce(s);                         /* no new connections */
    ev_hub_shutdown(s->events);              /* event streams end now */
    sess_table_cancel_all(s->table);         /* running steps stop at a consistent state */
    sess_table_wait_idle(s->table);          /* ... and wake the requests waiting for them */
    http_drain(s, s->cfg.shutdown_grace_ms); /* which answer */
    http_stop(s);
    if (s->store) store_checkpoint_all(s->store, s->table); /* a quick restore next time */
    free_parts(s);
}

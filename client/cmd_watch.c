/* cmd_watch.c -- foamctl watch: follow a session's live progress (GET .../events, Server-Sent
 * Events) and print a line per progress event and per recorded series point, until the step
 * ends (or the session is deleted); for an ensemble (ids starting with 'e') a line per
 * replica done, until the run ends. The stream is parsed here line by line; only the event
 * types and JSON fields of the API are known (api/openapi.yaml). */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api.h"
#include "cli.h"
#include "cmd_entries.h"

#define WATCH_LINE 65536 /* longest event line kept; longer ones are cut */

typedef struct watch {
    cmd_ctx *c;
    char line[WATCH_LINE];
    size_t n;
    char type[32];
    char *data; /* the event's data line, or NULL */
    int done;   /* the end (or closed) was seen */
} watch;

static double num(json_t *o, const char *key)
{
    return json_number_value(json_object_get(o, key));
}

/* Print one complete event. */
static void watch_print(watch *w)
{
    json_t *o = w->data ? json_loads(w->data, 0, NULL) : NULL;
    if (w->c->json) {
        if (w->data) printf("{\"event\":\"%s\",\"data\":%s}\n", w->type, w->data);
    } else if (json_object_get(o, "replicas")) { /* an ensemble's state */
        const char *state = json_string_value(json_object_get(o, "state"));
        printf("%-8s %s  replicas %.0f/%.0f", w->type, state ? state : "?", num(o, "replicas_done"),
               num(o, "replicas"));
        if (json_is_number(json_object_get(o, "eta_seconds")))
            printf("  eta %.1fs", num(o, "eta_seconds"));
        putchar('\n');
    } else if (strcmp(w->type, "progress") == 0 || strcmp(w->type, "end") == 0) {
        printf("%-8s ruptures %.0f  t %.6g  cells %.0f  gel %.6g", w->type, num(o, "ruptures"),
               num(o, "time"), num(o, "cells"), num(o, "gel_fraction"));
        const char *stop = json_string_value(json_object_get(o, "stop"));
        if (stop) printf("  stop %s", stop);
        putchar('\n');
    } else if (strcmp(w->type, "point") == 0) {
        printf("point    t %.6g  cells %.0f  gel %.6g", num(o, "time"), num(o, "cells"),
               num(o, "gel_fraction"));
        for (int k = 3; k <= 8; k++) {
            char key[8];
            snprintf(key, sizeof key, "p%d", k);
            if (json_object_get(o, key)) printf("  %s %.4f", key, num(o, key));
        }
        putchar('\n');
    } else if (strcmp(w->type, "reset") == 0) {
        printf("reset    events were missed: refetch with 'foamctl show' and 'foamctl series'\n");
    } else if (strcmp(w->type, "closed") == 0) {
        printf("closed   the session was deleted\n");
    }
    fflush(stdout);
    json_decref(o);
    if (strcmp(w->type, "end") == 0 || strcmp(w->type, "closed") == 0) w->done = 1;
}

/* One line of the stream: a field of the event, a comment, or the blank line ending it. */
static void watch_line(watch *w, char *l)
{
    if (l[0] == '\0') {
        if (w->type[0]) watch_print(w);
        w->type[0] = '\0';
        free(w->data);
        w->data = NULL;
    } else if (strncmp(l, "event: ", 7) == 0) {
        snprintf(w->type, sizeof w->type, "%s", l + 7);
    } else if (strncmp(l, "data: ", 6) == 0) {
        free(w->data);
        w->data = strdup(l + 6);
    } /* id: and comments (heartbeats) need nothing */
}

static int watch_chunk(void *arg, const char *data, size_t len)
{
    watch *w = arg;
    for (size_t i = 0; i < len && !w->done; i++) {
        if (data[i] == '\n') {
            w->line[w->n] = '\0';
            watch_line(w, w->line);
            w->n = 0;
        } else if (w->n + 1 < sizeof w->line) {
            w->line[w->n++] = data[i];
        }
    }
    return w->done; /* stop once the step has ended */
}

/* "/v1/ensembles/<escaped id>/events", or NULL (no memory). */
static char *ensemble_path(const char *id)
{
    char *esc = net_escape(id);
    if (!esc) return NULL;
    size_t n = strlen("/v1/ensembles//events") + strlen(esc) + 1;
    char *p = malloc(n);
    if (p) snprintf(p, n, "/v1/ensembles/%s/events", esc);
    free(esc);
    return p;
}

int cmd_watch(cmd_ctx *c, int argc, char **argv)
{
    const char *id = NULL;
    for (int i = 1; i < argc; i++) {
        if (argv[i][0] == '-' || id) {
            fprintf(stderr, "foamctl %s: unexpected '%s' (see foamctl %s --help)\n", argv[0],
                    argv[i], argv[0]);
            return CMD_EUSAGE;
        }
        id = argv[i];
    }
    if (!id) {
        fprintf(stderr, "foamctl %s: a session ID is required (see foamctl %s --help)\n", argv[0],
                argv[0]);
        return CMD_EUSAGE;
    }
    char *path = id[0] == 'e' ? ensemble_path(id) : api_session_path(id, "/events");
    watch *w = calloc(1, sizeof *w);
    if (!path || !w) {
        free(path);
        free(w);
        cli_error("out of memory");
        return CMD_ESERVER;
    }
    w->c = c;
    int rc = api_stream(c, path, watch_chunk, w);
    free(w->data);
    free(w);
    free(path);
    return rc;
}

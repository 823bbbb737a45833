/* config.c -- the table of named settings: defaults, documentation and flag parsing.
 *
 * Most settings are rows of settings[]. The cell limits are one per model class, generated
 * from model_classes() (--max-cells-NAME, default and ceiling from the class), so a new
 * model needs no edit here. */
#include "config.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum { SET_U64, SET_STR, SET_BOOL } set_type;

typedef struct setting {
    const char *flag;
    set_type type;
    size_t off;  /* offset in srv_config */
    size_t size; /* SET_STR: buffer size */
    uint64_t min, max;
    const char *def; /* default, as text */
    const char *doc;
} setting;

#define U64(flag, field, lo, hi, def, doc)                                                         \
    {                                                                                              \
        flag, SET_U64, offsetof(srv_config, field), 0, lo, hi, def, doc                            \
    }
#define STR(flag, field, def, doc)                                                                 \
    {                                                                                              \
        flag, SET_STR, offsetof(srv_config, field), sizeof(((srv_config *)0)->field), 0, 0, def,   \
            doc                                                                                    \
    }
#define BOOL(flag, field, doc)                                                                     \
    {                                                                                              \
        flag, SET_BOOL, offsetof(srv_config, field), 0, 0, 1, "off", doc                           \
    }

static const setting settings[] = {
    STR("bind", bind, "127.0.0.1", "address to listen on"),
    U64("port", port, 0, 65535, "8080", "TCP port (0: any free port)"),
    U64("threads", threads, 1, 256, "4", "HTTP worker threads"),
    U64("max-body-bytes", max_body_bytes, 64, 1ULL << 30, "1048576", "largest request body (413)"),
    U64("max-sessions", max_sessions, 1, 1000000, "1000", "sessions in total (503)"),
    U64("max-sessions-per-user", max_sessions_user, 1, 1000000, "100", "sessions per user (429)"),
    U64("memory-budget", memory_budget, 1 << 20, 1ULL << 50, "8589934592",
        "bytes all sessions may hold, checked before allocating (503)"),
    U64("chunk-ruptures", chunk_ruptures, 1, UINT64_MAX, "65536",
        "ruptures between progress snapshots (models poll cancel within 50 ms)"),
    U64("step-nice", step_nice, 0, 19, "10",
        "nice value of step threads (queries stay responsive)"),
    U64("max-operations", max_operations, 1, 4096, "16", "steps running at once (503)"),
    U64("ensemble-threads", ensemble_threads, 1, 256, "2",
        "replica threads; ensembles run one at a time on them, the others queue"),
    U64("max-ensemble-replicas", max_ensemble_replicas, 1, 4294967295ULL, "10000",
        "replicas of one ensemble (413)"),
    U64("max-ensemble-times", max_ensemble_times, 1, 1000000, "10000",
        "recording times of one ensemble or session series (413)"),
    U64("max-ensemble-points", max_ensemble_points, 1, 10000000000ULL, "10000000",
        "replicas x times of one ensemble (413)"),
    U64("max-connections", max_connections, 4, 100000, "512", "open connections"),
    U64("connection-timeout", connection_timeout, 1, 86400, "60",
        "idle connection timeout, seconds"),
    U64("max-connections-per-address", max_connections_per_address, 1, 100000, "256",
        "open connections from one client address"),
    U64("header-deadline", header_deadline, 1, 86400, "10",
        "seconds a request head may take to arrive, from the connection's accept or its "
        "previous answer (then closed)"),
    U64("request-deadline", request_deadline, 1, 86400, "30",
        "seconds a request's body may take once its head has arrived (then closed)"),
    U64("max-renders", max_renders, 1, 1024, "2",
        "snapshot pictures built or being sent at once (503 above)"),
    U64("max-event-streams", max_event_streams, 1, 100000, "256",
        "event streams (GET .../events) open at once (503 above)"),
    U64("event-ring", event_ring, 1, 1000000, "256",
        "recent events a session keeps for streams that reconnect (Last-Event-ID)"),
    U64("event-heartbeat-ms", event_heartbeat_ms, 10, 3600000, "15000",
        "a comment on idle event streams this often, so proxies keep them"),
    STR("allow-host", allow_host, "",
        "comma-separated Host names accepted besides loopback ones (* any; 421 otherwise)"),
    U64("shutdown-grace-ms", shutdown_grace_ms, 0, 600000, "2000",
        "at shutdown, time left to send the answers of stopped steps"),
    STR("tokens", tokens, "", "file of 'token user' lines; requests then need a Bearer token"),
    STR("cors-origin", cors_origin, "", "allowed browser origin (or *) for CORS; off if empty"),
    STR("data-dir", data_dir, "",
        "keep sessions in DIR (SQLite): every answered create, step and delete survives a "
        "restart or crash; off if empty"),
    STR("check-data", check_data, "", "verify the store in DIR offline, then exit (1: damaged)"),
    U64("checkpoint-seconds", checkpoint_seconds, 0, 86400, "10",
        "checkpoint a session after a step once replaying its steps since the last "
        "checkpoint would take longer (0: every step); and at orderly shutdown"),
    U64("restore-seconds", restore_seconds, 0, 86400, "10",
        "checkpoint the session just stepped once replaying every session's steps since its "
        "last checkpoint would take longer in total (bounds the replay part of a restart)"),
    U64("restore-threads", restore_threads, 0, 256, "0",
        "threads rebuilding the stored sessions at start and in --check-data, each with its own "
        "read connection (0: the number of online CPUs)"),
    U64("data-max-bytes", data_max_bytes, 0, 1ULL << 50, "0",
        "largest store file; writes beyond it are refused (503 storage-full); 0: the disk"),
    BOOL("insecure-bind", insecure_bind, "allow a non-loopback bind without --tokens"),
    BOOL("quiet", quiet, "no request log on stderr"),
};
#define NSETTINGS (sizeof settings / sizeof settings[0])

/* Parse val as an integer in [min, max] into *out; -1 with a message naming --flag. */
static int parse_u64(const char *flag, const char *val, uint64_t min, uint64_t max, uint64_t *out,
                     char *err, size_t errlen)
{
    char *end;
    errno = 0;
    if (*val == '-' || *val == '\0') goto bad;
    unsigned long long v = strtoull(val, &end, 10);
    if (errno || *end || v < min || v > max) goto bad;
    *out = v;
    return 0;
bad:
    snprintf(err, errlen, "--%s: '%s' is not an integer in [%llu, %llu]", flag, val,
             (unsigned long long)min, (unsigned long long)max);
    return -1;
}

/* ---- the per-class cell limits ---- */

#define CELLS_PREFIX "max-cells-"

/* The index of the class whose --max-cells-NAME is flag (len bytes), or -1. */
static int cells_flag(const char *flag, size_t len)
{
    size_t plen = strlen(CELLS_PREFIX);
    if (len <= plen || strncmp(flag, CELLS_PREFIX, plen) != 0) return -1;
    const model_class *const *v = model_classes();
    for (int i = 0; v[i] && i < CFG_MAX_CLASSES; i++)
        if (strlen(v[i]->name) == len - plen && strncmp(v[i]->name, flag + plen, len - plen) == 0)
            return i;
    return -1;
}

uint64_t cfg_max_cells(const srv_config *c, const model_class *cls)
{
    const model_class *const *v = model_classes();
    for (int i = 0; v[i] && i < CFG_MAX_CLASSES; i++)
        if (v[i] == cls) return c->max_cells[i];
    return 0;
}

static int set_value(srv_config *c, const setting *s, const char *val, char *err, size_t errlen)
{
    char *base = (char *)c + s->off;
    if (s->type == SET_STR) {
        if (strlen(val) >= s->size) {
            snprintf(err, errlen, "--%s: value too long (at most %zu bytes)", s->flag, s->size - 1);
            return -1;
        }
        strcpy(base, val);
        return 0;
    }
    if (s->type == SET_BOOL) {
        *(bool *)base = true;
        return 0;
    }
    return parse_u64(s->flag, val, s->min, s->max, (uint64_t *)base, err, errlen);
}

void cfg_defaults(srv_config *c)
{
    memset(c, 0, sizeof *c);
    char err[128];
    for (size_t i = 0; i < NSETTINGS; i++)
        if (settings[i].type != SET_BOOL)
            set_value(c, &settings[i], settings[i].def, err, sizeof err);
    const model_class *const *v = model_classes();
    for (int i = 0; v[i] && i < CFG_MAX_CLASSES; i++)
        c->max_cells[i] = v[i]->max_cells_default;
}

void cfg_usage(const char *prog)
{
    printf("usage: %s [--SETTING VALUE | --SETTING=VALUE]...\n\n"
           "foamd serves foam-rupture simulations (meanfield, network, kinetic) as JSON over "
           "HTTP.\n\n",
           prog);
    for (size_t i = 0; i < NSETTINGS; i++) {
        const setting *s = &settings[i];
        char head[64];
        snprintf(head, sizeof head, "--%s%s", s->flag, s->type == SET_BOOL ? "" : " V");
        printf("  %-28s %s (default: %s)\n", head, s->doc, *s->def ? s->def : "none");
    }
    const model_class *const *v = model_classes();
    for (int i = 0; v[i] && i < CFG_MAX_CLASSES; i++) {
        char head[64];
        snprintf(head, sizeof head, "--%s%s V", CELLS_PREFIX, v[i]->name);
        printf("  %-28s largest %s session, in cells (422; at most %llu) (default: %llu)\n", head,
               v[i]->name, (unsigned long long)v[i]->max_cells_ceiling,
               (unsigned long long)v[i]->max_cells_default);
    }
    printf("  %-28s this text\n", "--help");
}

int cfg_parse(srv_config *c, int argc, char **argv, char *err, size_t errlen)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            cfg_usage(argv[0]);
            return 1;
        }
        if (strncmp(a, "--", 2) != 0) {
            snprintf(err, errlen, "unexpected argument '%s' (see --help)", a);
            return -1;
        }
        a += 2;
        const char *eq = strchr(a, '=');
        size_t len = eq ? (size_t)(eq - a) : strlen(a);
        const setting *s = NULL;
        for (size_t k = 0; k < NSETTINGS; k++)
            if (strlen(settings[k].flag) == len && strncmp(settings[k].flag, a, len) == 0)
                s = &settings[k];
        int cls = s ? -1 : cells_flag(a, len);
        if (!s && cls < 0) {
            snprintf(err, errlen, "unknown option '%s' (see --help)", argv[i]);
            return -1;
        }
        const char *val = eq ? eq + 1 : NULL;
        if (cls >= 0) {
            if (!val && i + 1 >= argc) {
                snprintf(err, errlen, "--%.*s needs a value", (int)len, a);
                return -1;
            }
            if (!val) val = argv[++i];
            char flag[64];
            snprintf(flag, sizeof flag, "%.*s", (int)len, a);
            if (parse_u64(flag, val, 1, model_classes()[cls]->max_cells_ceiling, &c->max_cells[cls],
                          err, errlen))
                return -1;
            continue;
        }
        if (s->type == SET_BOOL) {
            if (val) {
                snprintf(err, errlen, "--%s takes no value", s->flag);
                return -1;
            }
            val = "1";
        } else if (!val) {
            if (i + 1 >= argc) {
                snprintf(err, errlen, "--%s needs a value", s->flag);
                return -1;
            }
            val = argv[++i];
        }
        if (set_value(c, s, val, err, errlen)) return -1;
    }
    return 0;
}

/* config.c -- the table of named settings: defaults, documentation, the flags, the
 * configuration file (--config) and the report of what is in force (--print-config).
 *
 * Most settings are rows of settings[]. The cell limits are one per model class, generated
 * from model_classes() (--max-cells-NAME, default and ceiling from the class), so a new
 * model needs no edit here. A setting is named by its key: a row's index, or NSETTINGS plus
 * the class's index for a cell limit; c->origin[key] says where its value came from.
 *
 * The file holds "name = value" lines with the flags' names; '#' at the start of a line or
 * after white space begins a comment; a boolean takes on/off (true/false, yes/no, 1/0).
 * The flags are read after the file, so the command line overrides it. --print-config
 * writes the same format, so its output can be read back as a file. */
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
    bool cli_only;       /* a flag only: not in a file, not in --print-config */
    const char *choices; /* SET_STR: the values allowed, '|'-separated (NULL: any) */
} setting;

#define U64(flag, field, lo, hi, def, doc)                                                         \
    {                                                                                              \
        flag, SET_U64, offsetof(srv_config, field), 0, lo, hi, def, doc, false, NULL               \
    }
#define STR(flag, field, def, doc)                                                                 \
    {                                                                                              \
        flag, SET_STR, offsetof(srv_config, field), sizeof(((srv_config *)0)->field), 0, 0, def,   \
            doc, false, NULL                                                                       \
    }
#define BOOL(flag, field, doc)                                                                     \
    {                                                                                              \
        flag, SET_BOOL, offsetof(srv_config, field), 0, 0, 1, "off", doc, false, NULL              \
    }
#define CHOICE(flag, field, choices, def, doc)                                                     \
    {                                                                                              \
        flag, SET_STR, offsetof(srv_config, field), sizeof(((srv_config *)0)->field), 0, 0, def,   \
            doc, false, choices                                                                    \
    }
/* rows that are command-line flags only */
#define CLI_STR(flag, field, doc)                                                                  \
    {                                                                                              \
        flag, SET_STR, offsetof(srv_config, field), sizeof(((srv_config *)0)->field), 0, 0, "",    \
            doc, true, NULL                                                                        \
    }
#define CLI_BOOL(flag, field, doc)                                                                 \
    {                                                                                              \
        flag, SET_BOOL, offsetof(srv_config, field), 0, 0, 1, "off", doc, true, NULL               \
    }

static const setting settings[] = {
    CLI_STR("config", config,
            "read settings from FILE ('name = value' lines, the flags' names; flags override it)"),
    CLI_BOOL("print-config", print_config,
             "print the settings in force, each with where it came from, then exit"),
    CLI_BOOL("help-man", help_man, "print the manual page foamd(1) (roff), then exit"),
    CLI_BOOL("help-conf", help_conf,
             "print every setting with its default as a commented configuration file, then exit"),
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
    U64("max-operations", max_operations, 1, 4096, "16",
        "steps and foam builds (creates) running at once (503)"),
    U64("ensemble-threads", ensemble_threads, 1, 256, "2",
        "replica threads; ensembles run one at a time on them, the others queue"),
    U64("max-ensemble-replicas", max_ensemble_replicas, 1, 4294967295ULL, "10000",
        "replicas of one ensemble (413)"),
    U64("max-ensemble-times", max_ensemble_times, 1, 1000000, "10000",
        "recording times of one ensemble or session series (413)"),
    U64("max-ensemble-points", max_ensemble_points, 1, 10000000000ULL, "10000000",
        "replicas x times of one ensemble (413)"),
    STR("cluster-launcher", cluster_launcher, "",
        "command that starts foam-ensemble on a cluster, split at spaces, {ranks} replaced, "
        "the program and its arguments appended (e.g. 'srun -n {ranks}'); off if empty"),
    STR("cluster-program", cluster_program, "",
        "path of foam-ensemble as the launcher's nodes see it (empty: beside foamd)"),
    U64("cluster-ranks", cluster_ranks, 1, 65536, "2",
        "ranks of a cluster ensemble that names none (one sent there by cluster-threshold)"),
    U64("max-cluster-ranks", max_cluster_ranks, 1, 65536, "64",
        "ranks one cluster ensemble may ask for (422 above)"),
    U64("cluster-threshold", cluster_threshold, 0, UINT64_MAX, "0",
        "replicas x cells above which an ensemble that names no 'where' goes to the cluster "
        "(0: only when asked)"),
    U64("max-cluster-ensembles", max_cluster_ensembles, 1, 100000, "4",
        "cluster ensembles launched at once in total (503 above)"),
    U64("max-cluster-ensembles-per-user", max_cluster_ensembles_user, 1, 100000, "2",
        "cluster ensembles launched at once per user (429 above)"),
    U64("cluster-grace-ms", cluster_grace_ms, 0, 600000, "5000",
        "after a cancel, time the launcher has to end on SIGTERM before SIGKILL"),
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
        "heavy answers (series, statistics) being built and pictures (snapshots, plots, "
        "snapshot grids) being built or sent, at once (503 above)"),
    U64("max-snapshots", max_snapshots, 1, 1024, "16",
        "states of a foam one snapshots.svg draws (422 above)"),
    U64("max-event-streams", max_event_streams, 1, 100000, "256",
        "event streams (GET .../events) open at once (503 above)"),
    U64("max-event-streams-per-user", max_event_streams_user, 1, 100000, "32",
        "event streams one user (--tokens) may have open at once (429 above)"),
    U64("max-event-streams-per-address", max_event_streams_address, 1, 100000, "64",
        "event streams open from one client address (503 above); always at most "
        "--max-connections-per-address minus one, so that its other requests have room"),
    U64("event-ring", event_ring, 1, 1000000, "256",
        "recent events a session keeps for streams that reconnect (Last-Event-ID)"),
    U64("event-heartbeat-ms", event_heartbeat_ms, 10, 3600000, "15000",
        "a comment on idle event streams this often, so proxies keep them"),
    STR("allow-host", allow_host, "",
        "comma-separated Host names accepted besides loopback ones (* any; 421 otherwise)"),
    U64("shutdown-grace-ms", shutdown_grace_ms, 0, 600000, "2000",
        "at shutdown, time left to send the answers of stopped steps"),
    STR("tokens", tokens, "", "file of 'token user' lines; requests then need a Bearer token"),
    STR("tls-cert", tls_cert, "",
        "serve HTTPS with this PEM certificate (chain); with --tls-key; re-read on SIGHUP"),
    STR("tls-key", tls_key, "",
        "the certificate's PEM private key (refused if others may read it); re-read on SIGHUP"),
    STR("cors-origin", cors_origin, "", "allowed browser origin (or *) for CORS; off if empty"),
    STR("data-dir", data_dir, "",
        "keep sessions in DIR (SQLite): every answered create, step and delete survives a "
        "restart or crash; off if empty"),
    CLI_STR("check-data", check_data, "verify the store in DIR offline, then exit (1: damaged)"),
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
    U64("data-reserve-bytes", data_reserve_bytes, 0, 1ULL << 40, "4194304",
        "disk space the store holds back (DIR/foamd.reserve) and gives up when the disk is "
        "full, so deletes are still recorded; 0: none"),
    BOOL("insecure-bind", insecure_bind,
         "allow a non-loopback bind without --tokens and TLS (--tls-cert, --tls-key)"),
    BOOL("quiet", quiet, "no request log on stderr"),
    CHOICE("log-format", log_format, "text|json", "text",
           "the request log's lines: text (ADDR USER \"METHOD PATH\" STATUS MSms) or json"),
    STR("trusted-proxy", trusted_proxy, "",
        "address of a reverse proxy whose X-Forwarded-For names the client (in the log); off "
        "if empty"),
};
#define NSETTINGS (sizeof settings / sizeof settings[0])
_Static_assert(NSETTINGS + CFG_MAX_CLASSES <= CFG_MAX_KEYS, "srv_config.origin is too small");

/* ---- keys: a row of settings[], or a class's cell limit ---- */

#define CELLS_PREFIX "max-cells-"

static size_t nclasses(void)
{
    const model_class *const *v = model_classes();
    size_t n = 0;
    while (v[n] && n < CFG_MAX_CLASSES)
        n++;
    return n;
}

/* The key of the setting called name (len bytes), or -1. */
static int find_key(const char *name, size_t len)
{
    for (size_t k = 0; k < NSETTINGS; k++)
        if (strlen(settings[k].flag) == len && strncmp(settings[k].flag, name, len) == 0)
            return (int)k;
    size_t plen = strlen(CELLS_PREFIX);
    if (len <= plen || strncmp(name, CELLS_PREFIX, plen) != 0) return -1;
    const model_class *const *v = model_classes();
    for (size_t i = 0; i < nclasses(); i++)
        if (strlen(v[i]->name) == len - plen && strncmp(v[i]->name, name + plen, len - plen) == 0)
            return (int)(NSETTINGS + i);
    return -1;
}

static bool is_bool(int key)
{
    return (size_t)key < NSETTINGS && settings[key].type == SET_BOOL;
}

/* The key's name (its flag without "--") into buf. */
static const char *key_name(int key, char *buf, size_t len)
{
    if ((size_t)key < NSETTINGS) return settings[key].flag;
    snprintf(buf, len, "%s%s", CELLS_PREFIX, model_classes()[key - (int)NSETTINGS]->name);
    return buf;
}

uint64_t cfg_max_cells(const srv_config *c, const model_class *cls)
{
    const model_class *const *v = model_classes();
    for (size_t i = 0; i < nclasses(); i++)
        if (v[i] == cls) return c->max_cells[i];
    return 0;
}

/* ---- values ---- */

/* Parse val as an integer in [min, max] into *out; -1 with a message after "what: ". */
static int parse_u64(const char *what, const char *val, uint64_t min, uint64_t max, uint64_t *out,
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
    snprintf(err, errlen, "%s: '%s' is not an integer in [%llu, %llu]", what, val,
             (unsigned long long)min, (unsigned long long)max);
    return -1;
}

static int parse_bool(const char *what, const char *val, bool *out, char *err, size_t errlen)
{
    static const char *const yes[] = {"on", "true", "yes", "1"}, *const no[] = {"off", "false",
                                                                                "no", "0"};
    for (size_t i = 0; i < 4; i++) {
        if (strcmp(val, yes[i]) == 0) return *out = true, 0;
        if (strcmp(val, no[i]) == 0) return *out = false, 0;
    }
    snprintf(err, errlen, "%s: '%s' is not on or off", what, val);
    return -1;
}

/* True if val is one of the '|'-separated choices. */
static bool is_choice(const char *choices, const char *val)
{
    size_t n = strlen(val);
    for (const char *p = choices; *p;) {
        size_t k = strcspn(p, "|");
        if (k == n && strncmp(p, val, n) == 0) return true;
        p += k + (p[k] == '|');
    }
    return false;
}

/* Set key to val (text); what names it in a message ("--port", "FILE:LINE: port"). */
static int set_value(srv_config *c, int key, const char *val, const char *what, char *err,
                     size_t errlen)
{
    if ((size_t)key >= NSETTINGS) {
        size_t i = (size_t)key - NSETTINGS;
        return parse_u64(what, val, 1, model_classes()[i]->max_cells_ceiling, &c->max_cells[i], err,
                         errlen);
    }
    const setting *s = &settings[key];
    char *base = (char *)c + s->off;
    if (s->type == SET_STR && s->choices && !is_choice(s->choices, val)) {
        snprintf(err, errlen, "%s: '%s' is not one of %s", what, val, s->choices);
        return -1;
    }
    if (s->type == SET_STR) {
        if (strlen(val) >= s->size) {
            snprintf(err, errlen, "%s: value too long (at most %zu bytes)", what, s->size - 1);
            return -1;
        }
        strcpy(base, val);
        return 0;
    }
    if (s->type == SET_BOOL) return parse_bool(what, val, (bool *)base, err, errlen);
    return parse_u64(what, val, s->min, s->max, (uint64_t *)base, err, errlen);
}

/* The key's value as text into buf. */
static const char *value_text(const srv_config *c, int key, char *buf, size_t len)
{
    if ((size_t)key >= NSETTINGS) {
        snprintf(buf, len, "%llu", (unsigned long long)c->max_cells[key - (int)NSETTINGS]);
        return buf;
    }
    const setting *s = &settings[key];
    const char *base = (const char *)c + s->off;
    if (s->type == SET_STR) return base;
    if (s->type == SET_BOOL) return *(const bool *)base ? "on" : "off";
    snprintf(buf, len, "%llu", (unsigned long long)*(const uint64_t *)base);
    return buf;
}

void cfg_defaults(srv_config *c)
{
    memset(c, 0, sizeof *c);
    char err[128];
    for (size_t i = 0; i < NSETTINGS; i++)
        set_value(c, (int)i, settings[i].def, "", err, sizeof err);
    const model_class *const *v = model_classes();
    for (size_t i = 0; i < nclasses(); i++)
        c->max_cells[i] = v[i]->max_cells_default;
}

/* ---- the usage text, the manual page and the commented file: all from the table ---- */

/* The key's meaning into buf. */
static const char *key_doc(int key, char *buf, size_t len)
{
    if ((size_t)key < NSETTINGS) return settings[key].doc;
    const model_class *cls = model_classes()[key - (int)NSETTINGS];
    snprintf(buf, len, "largest %s session, in cells (422; at most %llu)", cls->name,
             (unsigned long long)cls->max_cells_ceiling);
    return buf;
}

/* The key's default as text into buf ("" for none). */
static const char *key_default(int key, char *buf, size_t len)
{
    if ((size_t)key < NSETTINGS) return settings[key].def;
    snprintf(buf, len, "%llu",
             (unsigned long long)model_classes()[key - (int)NSETTINGS]->max_cells_default);
    return buf;
}

#define USAGE_TOKEN "[--config FILE | --tokens FILE] token add USER | list | revoke USER | convert"
#define SUMMARY "serves foam-rupture simulations (meanfield, network, kinetic) as JSON over HTTP"

void cfg_usage(const char *prog)
{
    printf("usage: %s [--SETTING VALUE | --SETTING=VALUE]...\n"
           "       %s " USAGE_TOKEN "\n\n"
           "foamd " SUMMARY ".\n\n",
           prog, prog);
    for (int key = 0; (size_t)key < NSETTINGS + nclasses(); key++) {
        char head[80], nb[64], db[160], vb[32];
        snprintf(head, sizeof head, "--%s%s", key_name(key, nb, sizeof nb),
                 is_bool(key) ? "" : " V");
        const char *def = key_default(key, vb, sizeof vb);
        printf("  %-28s %s (default: %s)\n", head, key_doc(key, db, sizeof db),
               *def ? def : "none");
    }
    printf("  %-28s this text\n", "--help");
}

/* text into out with roff's special characters escaped. */
static void roff(FILE *out, const char *text)
{
    if (*text == '.' || *text == '\'') fputs("\\&", out);
    for (const char *p = text; *p; p++) {
        if (*p == '\\')
            fputs("\\e", out);
        else if (*p == '-')
            fputs("\\-", out);
        else
            fputc(*p, out);
    }
}

void cfg_man(FILE *out)
{
    fprintf(out,
            ".\\\" foamd(1), generated by foamd --help-man from its settings table\n"
            ".TH FOAMD 1 \"\" \"foamd %s\" \"User Commands\"\n"
            ".SH NAME\nfoamd \\- " SUMMARY "\n"
            ".SH SYNOPSIS\n.B foamd\n[\\fB\\-\\-config\\fR \\fIFILE\\fR] "
            "[\\fB\\-\\-\\fISETTING\\fR \\fIVALUE\\fR]...\n.br\n.B foamd\n",
            FOAM_VERSION);
    roff(out, USAGE_TOKEN);
    fputs("\n.SH DESCRIPTION\n"
          "foamd keeps simulation sessions of two-dimensional foams coarsening by edge rupture "
          "and answers their creation, steps and queries over HTTP (or HTTPS), as JSON; its API "
          "is described at /v1/openapi.yaml. Every setting below is a flag, and can be written "
          "in a configuration file instead.\n"
          ".SH OPTIONS\n",
          out);
    for (int key = 0; (size_t)key < NSETTINGS + nclasses(); key++) {
        char nb[64], db[160], vb[32];
        const char *def = key_default(key, vb, sizeof vb);
        fputs(".TP\n.B \\-\\-", out);
        roff(out, key_name(key, nb, sizeof nb));
        fputs(is_bool(key) ? "\n" : " \\fIV\\fR\n", out);
        roff(out, key_doc(key, db, sizeof db));
        fputs(" (default: ", out);
        roff(out, *def ? def : "none");
        fputs(")\n", out);
    }
    fputs(".TP\n.B \\-\\-help\nthe usage text\n"
          ".SH CONFIGURATION FILE\n"
          "\\fB\\-\\-config\\fR \\fIFILE\\fR reads one \\fIname\\fR = \\fIvalue\\fR per "
          "line, the names of the options above without their dashes (but config, print\\-config, "
          "check\\-data and the help options, which are flags only). A # at the start of a line "
          "or after a space begins a comment. A switch takes on or off. Flags on the command "
          "line override the file. An unknown name or a bad value stops foamd with a message "
          "naming the file and the line. \\fB\\-\\-print\\-config\\fR prints the settings "
          "in force in this format, each with where it came from.\n"
          ".SH TOKENS\n"
          "With \\fB\\-\\-tokens\\fR \\fIFILE\\fR requests need an Authorization: Bearer "
          "token. The file holds one \\fBsha256:\\fR\\fIDIGEST\\fR \\fIuser\\fR line per "
          "token (the SHA\\-256 of the token, in hex) and must be its owner's only. "
          "\\fBfoamd token add\\fR \\fIUSER\\fR prints a new random token once and stores its "
          "digest; \\fBtoken list\\fR lists the users; \\fBtoken revoke\\fR \\fIUSER\\fR "
          "removes the user's tokens; \\fBtoken convert\\fR replaces plain tokens (an older "
          "format, still read with a warning) by their digests.\n"
          ".SH SIGNALS\n"
          ".TP\n.B SIGHUP\nre\\-read the token file and the TLS certificate and key; sessions, "
          "steps and open connections carry on; a file that cannot be read keeps what was in "
          "force.\n"
          ".TP\n.B SIGTERM, SIGINT\norderly shutdown: running steps stop at a consistent state, "
          "waiting requests are answered, sessions are checkpointed.\n"
          ".SH ENVIRONMENT\n.TP\n.B NOTIFY_SOCKET\nwhere to say READY=1 (after the stored "
          "sessions are restored and the port is open), RELOADING=1 and STOPPING=1, as a "
          "Type=notify service of systemd.\n"
          ".SH EXIT STATUS\n0 after an orderly shutdown; 1 when the server cannot start (the "
          "store, the port) or \\-\\-check\\-data finds damage; 2 for a bad command line, "
          "configuration file, token file or certificate.\n"
          ".SH FILES\n.TP\n.I /etc/foamd/foamd.conf\nthe installed service's configuration\n"
          ".TP\n.I /var/lib/foamd\nthe installed service's store (\\-\\-data\\-dir)\n"
          ".SH SEE ALSO\n.BR foamctl (1)\n",
          out);
}

void cfg_conf(FILE *out)
{
    fprintf(out,
            "# Every setting of foamd %s with its default, commented out (foamd "
            "--help-conf).\n# Uncomment and change a line to set it; flags override this "
            "file.\n",
            FOAM_VERSION);
    for (int key = 0; (size_t)key < NSETTINGS + nclasses(); key++) {
        if ((size_t)key < NSETTINGS && settings[key].cli_only) continue;
        char nb[64], db[160], vb[32];
        fprintf(out, "\n# %s\n#%s = %s\n", key_doc(key, db, sizeof db),
                key_name(key, nb, sizeof nb), key_default(key, vb, sizeof vb));
    }
}

/* ---- the configuration file ---- */

/* Cut a line at its comment and trim it; returns its first non-blank byte. */
static char *strip_line(char *line)
{
    for (char *p = line; *p; p++)
        if (*p == '#' && (p == line || p[-1] == ' ' || p[-1] == '\t')) {
            *p = '\0';
            break;
        }
    char *b = line;
    while (*b == ' ' || *b == '\t')
        b++;
    size_t n = strlen(b);
    while (n && (b[n - 1] == ' ' || b[n - 1] == '\t' || b[n - 1] == '\n' || b[n - 1] == '\r'))
        b[--n] = '\0';
    return b;
}

/* One "name = value" line (stripped) of path, line number no, into c. */
static int file_line(srv_config *c, const char *path, int no, char *b, char *err, size_t errlen)
{
    char *eq = strchr(b, '=');
    if (!eq) {
        snprintf(err, errlen, "%s:%d: expected 'name = value'", path, no);
        return -1;
    }
    char *ne = eq;
    while (ne > b && (ne[-1] == ' ' || ne[-1] == '\t'))
        ne--;
    char *val = eq + 1;
    while (*val == ' ' || *val == '\t')
        val++;
    int key = find_key(b, (size_t)(ne - b));
    if (key < 0 || ((size_t)key < NSETTINGS && settings[key].cli_only)) {
        snprintf(err, errlen, "%s:%d: %s setting '%.*s' (see foamd --help)", path, no,
                 key < 0 ? "unknown" : "command-line only", (int)(ne - b), b);
        return -1;
    }
    char what[4200], nb[64];
    if (c->origin[key] > 0) {
        snprintf(err, errlen, "%s:%d: %s is set twice (first on line %d)", path, no,
                 key_name(key, nb, sizeof nb), (int)c->origin[key]);
        return -1;
    }
    snprintf(what, sizeof what, "%s:%d: %s", path, no, key_name(key, nb, sizeof nb));
    if (set_value(c, key, val, what, err, errlen)) return -1;
    c->origin[key] = no;
    return 0;
}

/* Read the configuration file path into c. */
static int read_file(srv_config *c, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "--config: cannot read '%s': %s", path, strerror(errno));
        return -1;
    }
    char *line = NULL;
    size_t cap = 0;
    int no = 0, rc = 0;
    while (rc == 0 && getline(&line, &cap, f) >= 0) {
        no++;
        char *b = strip_line(line);
        if (*b) rc = file_line(c, path, no, b, err, errlen);
    }
    if (rc == 0 && ferror(f)) {
        snprintf(err, errlen, "--config: error reading '%s'", path);
        rc = -1;
    }
    free(line);
    fclose(f);
    return rc;
}

/* ---- the command line ---- */

/* The flag at argv[*i] (advanced past its value): its key and value. Returns 0, 1 for
 * --help, 2 for a command word, or -1 with a message. */
static int next_flag(int argc, char **argv, int *i, int *key, const char **val, char *err,
                     size_t errlen)
{
    const char *a = argv[*i];
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) return 1;
    if (strcmp(a, "token") == 0) return 2; /* a command: the rest of argv is its own */
    if (strncmp(a, "--", 2) != 0) {
        snprintf(err, errlen, "unexpected argument '%s' (see --help)", a);
        return -1;
    }
    a += 2;
    const char *eq = strchr(a, '=');
    size_t len = eq ? (size_t)(eq - a) : strlen(a);
    if ((*key = find_key(a, len)) < 0) {
        snprintf(err, errlen, "unknown option '%s' (see --help)", argv[*i]);
        return -1;
    }
    *val = eq ? eq + 1 : NULL;
    if (is_bool(*key)) {
        if (!*val) *val = "on"; /* --NAME, or --NAME=on|off */
    } else if (!*val) {
        if (*i + 1 >= argc) {
            snprintf(err, errlen, "--%.*s needs a value", (int)len, a);
            return -1;
        }
        *val = argv[++*i];
    }
    return 0;
}

int cfg_parse(srv_config *c, int argc, char **argv, char *err, size_t errlen)
{
    /* the file first (wherever --config stands), then every flag over it */
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 1; i < argc; i++) {
            int key;
            const char *val;
            int rc = next_flag(argc, argv, &i, &key, &val, err, errlen);
            if (rc == 2) {
                c->command = i;
                break;
            }
            if (rc > 0) {
                cfg_usage(argv[0]);
                return 1;
            }
            if (rc < 0) return -1;
            bool is_config =
                (size_t)key < NSETTINGS && settings[key].off == offsetof(srv_config, config);
            if (pass == 0 && !is_config) continue;
            if (pass == 0 && c->config[0]) {
                snprintf(err, errlen, "--config is given twice");
                return -1;
            }
            char what[80], nb[64];
            snprintf(what, sizeof what, "--%s", key_name(key, nb, sizeof nb));
            if (set_value(c, key, val, what, err, errlen)) return -1;
            c->origin[key] = CFG_FROM_ARGV;
            if (pass == 0 && read_file(c, c->config, err, errlen)) return -1;
        }
    }
    if (c->command) return 0;
    if (c->print_config) cfg_print(c, stdout);
    if (c->help_man) cfg_man(stdout);
    if (c->help_conf) cfg_conf(stdout);
    if (c->print_config || c->help_man || c->help_conf) return 1;
    return 0;
}

void cfg_print(const srv_config *c, FILE *out)
{
    fprintf(out, "# foamd %s: the settings in force, each with where it came from\n", FOAM_VERSION);
    if (c->config[0]) fprintf(out, "# config file: %s\n", c->config);
    for (size_t key = 0; key < NSETTINGS + nclasses(); key++) {
        if (key < NSETTINGS && settings[key].cli_only) continue;
        char nb[64], vb[32], line[4200], from[4120];
        snprintf(line, sizeof line, "%s = %s", key_name((int)key, nb, sizeof nb),
                 value_text(c, (int)key, vb, sizeof vb));
        int o = c->origin[key];
        if (o > 0) snprintf(from, sizeof from, "%s:%d", c->config, o);
        fprintf(out, "%-40s # %s\n", line,
                o == CFG_FROM_DEFAULT ? "default"
                : o == CFG_FROM_ARGV  ? "command line"
                                      : from);
    }
}

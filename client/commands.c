/* commands.c -- foamctl's commands: argument parsing, API calls and human/JSON output. */
#include "commands.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <jansson.h>

#include "progress.h"
#include "table.h"

/* ---- messages ---- */

/* Print "foamctl CMD: message" and the help hint on stderr; returns CMD_EUSAGE. */
static int cmd_usage(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int cmd_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "foamctl %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry 'foamctl %s --help'.\n", cmd);
    return CMD_EUSAGE;
}

static void cmd_errorf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void cmd_errorf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("foamctl: ", stderr);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* Print the problem detail of an error answer on stderr. */
static void cmd_problem(const net_response *r)
{
    json_t *p = net_is_json(r) ? json_loadb(r->body, r->len, 0, NULL) : NULL;
    const char *title = p ? json_string_value(json_object_get(p, "title")) : NULL;
    const char *detail = p ? json_string_value(json_object_get(p, "detail")) : NULL;
    if (title && detail)
        cmd_errorf("%s: %s (HTTP %ld)", title, detail, r->status);
    else if (title || detail)
        cmd_errorf("%s (HTTP %ld)", title ? title : detail, r->status);
    else
        cmd_errorf("the server answered HTTP %ld", r->status);
    if (r->status == 401)
        fputs("foamctl: this server needs a token: pass --token T or set FOAMD_TOKEN\n", stderr);
    json_decref(p);
}

/* ---- requests ---- */

static int cmd_tick_sigint(void *arg)
{
    (void)arg;
    return prog_interrupted();
}

/* Map a transport failure to an exit status, printing why. */
static int cmd_transport(cmd_ctx *c, int rc)
{
    switch (rc) {
    case NET_EUNREACH:
        cmd_errorf("%s", c->http->error);
        fputs("foamctl: is foamd running? Choose the server with --server URL or FOAMD_URL.\n",
              stderr);
        return CMD_EUNREACH;
    case NET_EURL:
        cmd_errorf("%s", c->http->error);
        return CMD_EUSAGE;
    case NET_EABORTED:
        return CMD_EINTR;
    default:
        cmd_errorf("%s", c->http->error);
        return CMD_ESERVER;
    }
}

/* Perform a request. body (may be NULL) is serialised, not consumed. tick NULL means "stop
 * on Ctrl-C". On CMD_OK *resp is a 2xx answer (caller frees it) and, if js is not NULL,
 * *js its JSON (NULL for an empty body; the caller decrefs). Errors are printed. */
static int cmd_call(cmd_ctx *c, const char *method, const char *path, const json_t *body,
                    net_tick_fn tick, void *arg, net_response *resp, json_t **js)
{
    if (js) *js = NULL;
    char *text = NULL;
    if (body) {
        text = json_dumps(body, JSON_COMPACT);
        if (!text) {
            cmd_errorf("out of memory");
            return CMD_ESERVER;
        }
    }
    int rc = net_request(c->http, method, path, text, 0, tick ? tick : cmd_tick_sigint, arg, resp);
    free(text);
    if (rc != NET_OK) return cmd_transport(c, rc);
    if (resp->status < 200 || resp->status > 299) {
        cmd_problem(resp);
        net_response_free(resp);
        return CMD_ESERVER;
    }
    if (js && resp->len > 0) {
        json_error_t err;
        *js = net_is_json(resp) ? json_loadb(resp->body, resp->len, 0, &err) : NULL;
        if (!*js) {
            cmd_errorf("unexpected answer from the server (HTTP %ld, not JSON)", resp->status);
            net_response_free(resp);
            return CMD_ESERVER;
        }
    }
    return CMD_OK;
}

/* "/v1/sessions/<escaped id><suffix>", or NULL (no memory). free() it. */
static char *cmd_session_path(const char *id, const char *suffix)
{
    char *esc = net_escape(id);
    if (!esc) return NULL;
    size_t n = strlen("/v1/sessions/") + strlen(esc) + strlen(suffix) + 1;
    char *p = malloc(n);
    if (p) snprintf(p, n, "/v1/sessions/%s%s", esc, suffix);
    free(esc);
    return p;
}

/* GET a JSON document; *js on success (caller decrefs). With raw, the body is also printed
 * unchanged (for --json). */
static int cmd_get(cmd_ctx *c, const char *path, bool raw, json_t **js)
{
    net_response r;
    int rc = cmd_call(c, "GET", path, NULL, NULL, NULL, &r, js);
    if (rc) return rc;
    if (raw) {
        fwrite(r.body, 1, r.len, stdout);
        if (r.len == 0 || r.body[r.len - 1] != '\n') putchar('\n');
    }
    net_response_free(&r);
    if (!*js) {
        cmd_errorf("unexpected empty answer from the server");
        return CMD_ESERVER;
    }
    return CMD_OK;
}

static void cmd_print_raw(const net_response *r)
{
    fwrite(r->body, 1, r->len, stdout);
    if (r->len == 0 || r->body[r->len - 1] != '\n') putchar('\n');
}

/* ---- formatting ---- */

/* Format a JSON scalar for people: integers as is, reals with 6 significant digits, null as
 * "-", booleans as yes/no, objects and arrays as compact JSON. */
static void cmd_fmt(char *buf, size_t n, const json_t *v)
{
    if (!v || json_is_null(v)) {
        snprintf(buf, n, "-");
    } else if (json_is_integer(v)) {
        snprintf(buf, n, "%lld", (long long)json_integer_value(v));
    } else if (json_is_real(v)) {
        double x = json_real_value(v);
        if (x == floor(x) && fabs(x) < 1e9)
            snprintf(buf, n, "%.0f", x);
        else
            snprintf(buf, n, "%.6g", x);
    } else if (json_is_boolean(v)) {
        snprintf(buf, n, "%s", json_is_true(v) ? "yes" : "no");
    } else if (json_is_string(v)) {
        snprintf(buf, n, "%s", json_string_value(v));
    } else {
        char *s = json_dumps(v, JSON_COMPACT | JSON_SORT_KEYS);
        snprintf(buf, n, "%s", s ? s : "?");
        free(s);
    }
}

static double cmd_num(const json_t *v, double def)
{
    return json_is_number(v) ? json_number_value(v) : def;
}

static void cmd_bytes(char *buf, size_t n, const json_t *v)
{
    if (!json_is_number(v)) {
        snprintf(buf, n, "-");
        return;
    }
    double b = json_number_value(v);
    const char *unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int u = 0;
    while (b >= 1024 && u < 4) {
        b /= 1024;
        u++;
    }
    if (u == 0)
        snprintf(buf, n, "%.0f B", b);
    else
        snprintf(buf, n, "%.1f %s", b, unit[u]);
}

/* Describe an operation object in one line ("none" when null). */
static void cmd_fmt_operation(char *buf, size_t n, const json_t *op)
{
    if (!json_is_object(op)) {
        snprintf(buf, n, "none");
        return;
    }
    const char *state = json_string_value(json_object_get(op, "state"));
    char done[32], target[32], elapsed[32], eta[32];
    cmd_fmt(done, sizeof done, json_object_get(op, "ruptures_done"));
    cmd_fmt(target, sizeof target, json_object_get(op, "target_ruptures"));
    snprintf(elapsed, sizeof elapsed, "%.1f s", cmd_num(json_object_get(op, "elapsed_seconds"), 0));
    const json_t *e = json_object_get(op, "eta_seconds");
    if (json_is_number(e))
        snprintf(eta, sizeof eta, ", eta %.1f s", json_number_value(e));
    else
        eta[0] = '\0';
    const json_t *ut = json_object_get(op, "until_time");
    if (json_is_number(ut)) snprintf(target, sizeof target, "t=%g", json_number_value(ut));
    snprintf(buf, n, "%s (%s ruptures, target %s, %s%s)", state ? state : "?", done, target,
             elapsed, strcmp(state ? state : "", "running") == 0 ? eta : "");
}

/* Print the main fields of a session object as aligned "key  value" lines. */
static int cmd_print_session(const json_t *s)
{
    tbl t;
    if (tbl_init(&t, 2)) return CMD_ESERVER;
    char v[512];
    static const struct {
        const char *key, *label;
    } rows[] = {
        {"id", "id"},
        {"model", "model"},
        {"preset", "preset"},
        {"seed", "seed"},
        {"initial_cells", "initial cells"},
        {"cells", "cells"},
        {"ruptures", "ruptures"},
        {"time", "time"},
        {"absorbed", "absorbed"},
        {"total_sides", "total sides"},
        {"max_sides", "max sides"},
        {"gel_fraction", "gel fraction"},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        const json_t *x = json_object_get(s, rows[i].key);
        if (!x) continue;
        cmd_fmt(v, sizeof v, x);
        tbl_cell(&t, "%s", rows[i].label);
        tbl_cell(&t, "%s", v);
    }
    if (json_object_get(s, "memory_bytes")) {
        cmd_bytes(v, sizeof v, json_object_get(s, "memory_bytes"));
        tbl_cell(&t, "memory");
        tbl_cell(&t, "%s", v);
    }
    const char *groups[] = {"options", "diagnostics"};
    for (size_t g = 0; g < 2; g++) {
        const json_t *o = json_object_get(s, groups[g]);
        if (!json_is_object(o) || json_object_size(o) == 0) continue;
        const char *k;
        const json_t *x;
        int first = 1;
        json_object_foreach((json_t *)o, k, x)
        {
            cmd_fmt(v, sizeof v, x);
            tbl_cell(&t, "%s", first ? groups[g] : "");
            tbl_cell(&t, "%s = %s", k, v);
            first = 0;
        }
    }
    cmd_fmt_operation(v, sizeof v, json_object_get(s, "operation"));
    tbl_cell(&t, "operation");
    tbl_cell(&t, "%s", v);
    int rc = tbl_print(&t, stdout, false);
    tbl_free(&t);
    return rc ? CMD_ESERVER : CMD_OK;
}

/* ---- argument helpers ---- */

/* If argv[*i] is option name ("--name value" or "--name=value"), set *val, advance *i past
 * the value and return 1; -1 if the value is missing (message printed); 0 if not name. */
static int cmd_opt(const char *cmd, int argc, char **argv, int *i, const char *name,
                   const char **val)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0) return 0;
    if (a[n] == '=') {
        *val = a + n + 1;
        return 1;
    }
    if (a[n] != '\0') return 0;
    if (*i + 1 >= argc) {
        cmd_usage(cmd, "option %s needs a value", name);
        return -1;
    }
    *val = argv[++*i];
    return 1;
}

/* Parse a nonnegative integer (also written like 1e6); 0 on success. */
static int cmd_parse_u64(const char *s, uint64_t *out)
{
    if (!*s || *s == '-' || *s == '+') return -1;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (!*end && errno == 0) {
        *out = v;
        return 0;
    }
    errno = 0;
    double d = strtod(s, &end);
    if (*end || errno || !(d >= 0) || d != floor(d) || d > 9007199254740992.0) return -1;
    *out = (uint64_t)d;
    return 0;
}

static int cmd_parse_real(const char *s, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (!*s || *end || errno || !isfinite(d)) return -1;
    *out = d;
    return 0;
}

static int cmd_need_id(const char *cmd, const char *id)
{
    if (!id) return cmd_usage(cmd, "missing session ID");
    if (!*id) return cmd_usage(cmd, "the session ID is empty");
    return CMD_OK;
}

/* Reject options a command doesn't know; returns CMD_EUSAGE (printed) or CMD_OK. */
static int cmd_unknown(const char *cmd, const char *arg)
{
    if (arg[0] == '-' && arg[1] != '\0') return cmd_usage(cmd, "unknown option '%s'", arg);
    return cmd_usage(cmd, "unexpected argument '%s'", arg);
}

/* ---- create options (shared by create and run) ---- */

typedef struct cmd_modelopt {
    const char *name; /* without "--" (and without "no-" when negated) */
    size_t namelen;
    const char *value; /* NULL: given as a bare flag */
    bool negated;      /* --no-NAME */
} cmd_modelopt;

typedef struct cmd_spec {
    const char *model, *preset;
    json_t *body;        /* the request being built (cells, seed, --set options) */
    cmd_modelopt *mopts; /* --NAME options resolved against the model's schema */
    size_t nmopts;
    int nargs; /* leftover arguments, for the caller */
    const char **args;
    bool given; /* any create option was given */
} cmd_spec;

static void cmd_spec_free(cmd_spec *s)
{
    json_decref(s->body);
    free(s->mopts);
    free(s->args);
}

/* Parse "5:10,6:80" (or '=' for ':') or a JSON object into an object of side -> count. */
static json_t *cmd_parse_histogram(const char *s)
{
    while (*s == ' ')
        s++;
    if (*s == '{') {
        json_t *o = json_loads(s, 0, NULL);
        if (!json_is_object(o)) {
            json_decref(o);
            return NULL;
        }
        return o;
    }
    json_t *o = json_object();
    const char *p = s;
    while (o && *p) {
        char *end;
        errno = 0;
        long long side = strtoll(p, &end, 10);
        if (end == p || errno || side < 0 || (*end != ':' && *end != '=')) goto bad;
        p = end + 1;
        double cnt = strtod(p, &end);
        if (end == p || !isfinite(cnt) || cnt < 0) goto bad;
        p = end;
        if (*p == ',') {
            p++;
            if (!*p) goto bad;
        } else if (*p) {
            goto bad;
        }
        char key[32];
        snprintf(key, sizeof key, "%lld", side);
        json_t *v =
            cnt == floor(cnt) && cnt < 9e15 ? json_integer((json_int_t)cnt) : json_real(cnt);
        if (json_object_set_new(o, key, v)) goto bad;
    }
    if (o && json_object_size(o) == 0) goto bad;
    return o;
bad:
    json_decref(o);
    return NULL;
}

/* A --set value: JSON if it parses as JSON, else the text as a string. */
static json_t *cmd_parse_any(const char *s)
{
    json_t *v = json_loads(s, JSON_DECODE_ANY, NULL);
    return v ? v : json_string(s);
}

/* Convert opt by the option spec's type (from GET /v1/models). NULL + message on error. */
static json_t *cmd_convert(const char *cmd, const cmd_modelopt *o, const json_t *spec)
{
    const char *type = json_string_value(json_object_get(spec, "type"));
    if (!type) type = "";
    int isbool = strcmp(type, "bool") == 0 || strcmp(type, "boolean") == 0;
    if (isbool) {
        if (o->negated) {
            if (o->value) {
                cmd_usage(cmd, "--no-%.*s takes no value", (int)o->namelen, o->name);
                return NULL;
            }
            return json_false();
        }
        if (!o->value) return json_true();
        const char *t[] = {"true", "yes", "on", "1"}, *f[] = {"false", "no", "off", "0"};
        for (int i = 0; i < 4; i++) {
            if (strcmp(o->value, t[i]) == 0) return json_true();
            if (strcmp(o->value, f[i]) == 0) return json_false();
        }
        cmd_usage(cmd, "--%.*s expects true or false, not '%s'", (int)o->namelen, o->name,
                  o->value);
        return NULL;
    }
    if (o->negated) {
        cmd_usage(cmd, "--%.*s is not a yes/no option; give it a value", (int)o->namelen, o->name);
        return NULL;
    }
    if (!o->value) {
        cmd_usage(cmd, "option --%.*s needs a value", (int)o->namelen, o->name);
        return NULL;
    }
    if (strcmp(type, "int") == 0 || strcmp(type, "integer") == 0) {
        char *end;
        errno = 0;
        long long v = strtoll(o->value, &end, 10);
        if (*o->value && !*end && !errno) return json_integer(v);
        cmd_usage(cmd, "--%.*s expects an integer, not '%s'", (int)o->namelen, o->name, o->value);
        return NULL;
    }
    if (strcmp(type, "real") == 0 || strcmp(type, "number") == 0 || strcmp(type, "double") == 0) {
        double d;
        if (cmd_parse_real(o->value, &d) == 0) return json_real(d);
        cmd_usage(cmd, "--%.*s expects a number, not '%s'", (int)o->namelen, o->name, o->value);
        return NULL;
    }
    if (strcmp(type, "histogram") == 0) {
        json_t *h = cmd_parse_histogram(o->value);
        if (h) return h;
        cmd_usage(cmd, "--%.*s expects side:count pairs like 5:10,6:80, not '%s'", (int)o->namelen,
                  o->name, o->value);
        return NULL;
    }
    if (strcmp(type, "string") == 0 || strcmp(type, "choice") == 0) {
        const json_t *ch = json_object_get(spec, "choices");
        if (json_is_array(ch) && json_array_size(ch) > 0) {
            size_t i;
            const json_t *x;
            json_array_foreach(ch, i,
                               x) if (json_is_string(x) && strcmp(json_string_value(x), o->value) ==
                                                               0) return json_string(o->value);
            char list[256] = "";
            json_array_foreach(ch, i, x)
            {
                size_t l = strlen(list);
                snprintf(list + l, sizeof list - l, "%s%s", i ? ", " : "",
                         json_is_string(x) ? json_string_value(x) : "?");
            }
            cmd_usage(cmd, "--%.*s must be one of %s, not '%s'", (int)o->namelen, o->name, list,
                      o->value);
            return NULL;
        }
        return json_string(o->value);
    }
    return cmd_parse_any(o->value); /* a type this client doesn't know: best effort */
}

/* True if option name equals the n bytes of flag, '-' in flag matching '_' in name. */
static bool cmd_same_name(const char *name, const char *flag, size_t n)
{
    if (strlen(name) != n) return false;
    for (size_t i = 0; i < n; i++)
        if (name[i] != flag[i] && !(name[i] == '_' && flag[i] == '-')) return false;
    return true;
}

/* Fetch the schema of s->model and add s->mopts to s->body. */
static int cmd_resolve_modelopts(cmd_ctx *c, const char *cmd, cmd_spec *s)
{
    json_t *models;
    int rc = cmd_get(c, "/v1/models", false, &models);
    if (rc) return rc;
    const json_t *arr = json_object_get(models, "models"), *m = NULL, *x;
    size_t i;
    char known[256] = "";
    json_array_foreach(arr, i, x)
    {
        const char *name = json_string_value(json_object_get(x, "name"));
        if (!name) continue;
        if (strcmp(name, s->model) == 0) m = x;
        size_t l = strlen(known);
        snprintf(known + l, sizeof known - l, "%s%s", l ? ", " : "", name);
    }
    if (!m) {
        rc = cmd_usage(cmd, "unknown model '%s' (this server has: %s)", s->model, known);
        goto out;
    }
    if (!s->preset) { /* the model's first preset */
        const char *p = json_string_value(json_array_get(json_object_get(m, "presets"), 0));
        if (p) json_object_set_new(s->body, "preset", json_string(p));
    }
    const json_t *opts = json_object_get(m, "options");
    for (size_t k = 0; k < s->nmopts; k++) {
        const cmd_modelopt *o = &s->mopts[k];
        const json_t *spec = NULL;
        json_array_foreach(opts, i, x)
        {
            const char *name = json_string_value(json_object_get(x, "name"));
            if (name && cmd_same_name(name, o->name, o->namelen)) spec = x;
        }
        if (!spec) {
            char list[256] = "";
            json_array_foreach(opts, i, x)
            {
                size_t l = strlen(list);
                const char *name = json_string_value(json_object_get(x, "name"));
                snprintf(list + l, sizeof list - l, "%s--%s", l ? ", " : "", name ? name : "?");
            }
            rc = cmd_usage(cmd, "unknown option '--%s%.*s' for model %s (its options: %s)",
                           o->negated ? "no-" : "", (int)o->namelen, o->name, s->model,
                           *list ? list : "none");
            goto out;
        }
        json_t *v = cmd_convert(cmd, o, spec);
        if (!v) {
            rc = CMD_EUSAGE;
            goto out;
        }
        json_object_set_new(s->body, json_string_value(json_object_get(spec, "name")), v);
    }
out:
    json_decref(models);
    return rc;
}

/* Parse a create request from argv[1..]: [MODEL [PRESET]] then --model, --preset, --cells,
 * --seed, --set NAME=VALUE and the model's own --NAME options. Options in extra (a
 * NULL-terminated list of "--name" or "--name=" for options taking a value) are left in
 * s->args for the caller. Returns CMD_OK or an error status (printed). */
static int cmd_parse_spec(int argc, char **argv, const char *const *extra, cmd_spec *s)
{
    const char *cmd = argv[0];
    memset(s, 0, sizeof *s);
    s->body = json_object();
    s->mopts = calloc((size_t)argc, sizeof *s->mopts);
    s->args = calloc((size_t)argc + 1, sizeof *s->args);
    if (!s->body || !s->mopts || !s->args) {
        cmd_errorf("out of memory");
        return CMD_ESERVER;
    }
    int npos = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        int r;
        if (a[0] != '-' && npos < 2) { /* MODEL, then PRESET */
            if (npos++ == 0)
                s->model = a;
            else
                s->preset = a;
            continue;
        }
        if (strcmp(a, "-q") == 0) a = "--quiet"; /* only create knows it (via extra) */
        if (strncmp(a, "--", 2) != 0 || a[2] == '\0') return cmd_unknown(cmd, argv[i]);
        /* the caller's own options */
        bool mine = false;
        for (size_t k = 0; extra && extra[k]; k++) {
            size_t n = strlen(extra[k]);
            bool takes = extra[k][n - 1] == '=';
            if (takes) n--;
            if (strncmp(a, extra[k], n) != 0 || (a[n] != '\0' && a[n] != '=')) continue;
            mine = true;
            s->args[s->nargs++] = a;
            if (takes && a[n] == '\0') {
                if (i + 1 >= argc) return cmd_usage(cmd, "option %.*s needs a value", (int)n, a);
                s->args[s->nargs++] = argv[++i];
            }
            break;
        }
        if (mine) continue;
        if ((r = cmd_opt(cmd, argc, argv, &i, "--model", &v))) {
            if (r < 0) return CMD_EUSAGE;
            s->model = v;
        } else if ((r = cmd_opt(cmd, argc, argv, &i, "--preset", &v))) {
            if (r < 0) return CMD_EUSAGE;
            s->preset = v;
        } else if ((r = cmd_opt(cmd, argc, argv, &i, "--cells", &v))) {
            uint64_t n;
            if (r < 0) return CMD_EUSAGE;
            if (cmd_parse_u64(v, &n) || n == 0)
                return cmd_usage(cmd, "--cells expects a positive integer, not '%s'", v);
            json_object_set_new(s->body, "cells", json_integer((json_int_t)n));
        } else if ((r = cmd_opt(cmd, argc, argv, &i, "--seed", &v))) {
            uint64_t n;
            if (r < 0) return CMD_EUSAGE;
            if (cmd_parse_u64(v, &n) || n > INT64_MAX)
                return cmd_usage(cmd, "--seed expects a nonnegative integer, not '%s'", v);
            json_object_set_new(s->body, "seed", json_integer((json_int_t)n));
        } else if ((r = cmd_opt(cmd, argc, argv, &i, "--set", &v))) {
            if (r < 0) return CMD_EUSAGE;
            const char *eq = strchr(v, '=');
            if (!eq || eq == v) return cmd_usage(cmd, "--set expects NAME=VALUE, not '%s'", v);
            char key[128];
            snprintf(key, sizeof key, "%.*s", (int)(eq - v), v);
            json_object_set_new(s->body, key, cmd_parse_any(eq + 1));
        } else {
            /* a model option: --NAME, --NAME=V, --NAME V, --no-NAME */
            cmd_modelopt *o = &s->mopts[s->nmopts++];
            const char *name = a + 2;
            const char *eq = strchr(name, '=');
            o->namelen = eq ? (size_t)(eq - name) : strlen(name);
            o->name = name;
            if (eq) o->value = eq + 1;
            if (strncmp(name, "no-", 3) == 0 && o->namelen > 3) {
                o->negated = true;
                o->name += 3;
                o->namelen -= 3;
            } else if (!eq && i + 1 < argc && strncmp(argv[i + 1], "--", 2) != 0) {
                o->value = argv[++i]; /* a value; cmd_convert decides for yes/no options */
            }
        }
    }
    s->given = npos > 0 || json_object_size(s->body) > 0 || s->model || s->preset || s->nmopts;
    if (!s->model) s->model = "meanfield";
    json_object_set_new(s->body, "model", json_string(s->model));
    if (s->preset) json_object_set_new(s->body, "preset", json_string(s->preset));
    return CMD_OK;
}

/* POST the session described by s; on success *out is the created session. */
static int cmd_create_session(cmd_ctx *c, const char *cmd, cmd_spec *s, bool raw, json_t **out)
{
    *out = NULL;
    if (s->nmopts || !s->preset) {
        int rc = cmd_resolve_modelopts(c, cmd, s);
        if (rc) return rc;
    }
    net_response r;
    int rc = cmd_call(c, "POST", "/v1/sessions", s->body, NULL, NULL, &r, out);
    if (rc) return rc;
    if (raw) cmd_print_raw(&r);
    net_response_free(&r);
    if (!*out || !json_is_string(json_object_get(*out, "id"))) {
        json_decref(*out);
        *out = NULL;
        cmd_errorf("unexpected answer from the server (no session id)");
        return CMD_ESERVER;
    }
    return CMD_OK;
}

/* ---- stepping with progress and Ctrl-C ---- */

typedef struct cmd_watch {
    cmd_ctx *c;
    const char *path; /* the session's path */
    double started, next_poll;
    bool progress;
    double delay; /* seconds before the bar shows */
} cmd_watch;

/* Seconds a step runs before its progress bar shows: FOAMCTL_PROGRESS_DELAY, default 0.5. */
static double cmd_progress_delay(void)
{
    const char *v = getenv("FOAMCTL_PROGRESS_DELAY");
    char *end;
    double d = v ? strtod(v, &end) : 0.5;
    return v && (*end || !(d >= 0) || d > 3600) ? 0.5 : d;
}

/* Draw the bar from a session object polled while an operation runs. */
static void cmd_draw(const json_t *s)
{
    const json_t *op = json_object_get(s, "operation");
    const char *state = json_string_value(json_object_get(op, "state"));
    if (!state || strcmp(state, "running") != 0) return;
    double done = cmd_num(json_object_get(op, "ruptures_done"), 0);
    double target = cmd_num(json_object_get(op, "target_ruptures"), -1);
    double elapsed = cmd_num(json_object_get(op, "elapsed_seconds"), 0);
    double eta = cmd_num(json_object_get(op, "eta_seconds"), -1);
    double f = -1;
    if (target > 0)
        f = done / target;
    else if (eta >= 0 && elapsed + eta > 0)
        f = elapsed / (elapsed + eta);
    char text[160], etas[32] = "";
    if (eta >= 0) snprintf(etas, sizeof etas, "  eta %.0f s", ceil(eta));
    snprintf(text, sizeof text, "t=%.4g  %.0f ruptures  %.1f s%s",
             cmd_num(json_object_get(s, "time"), 0), done, elapsed, etas);
    prog_draw(f, text);
}

/* Poll the session for the progress bar (at most 4 times a second, after half a second). */
static void cmd_watch_poll(cmd_watch *w)
{
    if (!w->progress) return;
    double now = prog_now();
    if (now < w->next_poll || now - w->started < w->delay) return;
    w->next_poll = now + 0.25;
    net_response r;
    if (net_request(w->c->http, "GET", w->path, NULL, 5, NULL, NULL, &r) != NET_OK) return;
    json_t *s = r.status == 200 ? json_loadb(r.body, r.len, 0, NULL) : NULL;
    if (s) cmd_draw(s);
    json_decref(s);
    net_response_free(&r);
}

static int cmd_watch_tick(void *arg)
{
    cmd_watch *w = arg;
    if (prog_interrupted()) return 1;
    cmd_watch_poll(w);
    return 0;
}

/* After Ctrl-C: cancel the session's operation (retrying while one still runs), report, and
 * return CMD_EINTR. */
static int cmd_interrupted(cmd_ctx *c, const char *path)
{
    prog_clear();
    size_t n = strlen(path) + 8;
    char *cpath = malloc(n);
    if (cpath) snprintf(cpath, n, "%s/cancel", path);
    double t = -1;
    for (int tries = 0; cpath && tries < 20; tries++) {
        net_response r;
        if (net_request(c->http, "POST", cpath, "{}", 10, NULL, NULL, &r) != NET_OK) break;
        net_response_free(&r);
        if (net_request(c->http, "GET", path, NULL, 10, NULL, NULL, &r) != NET_OK) break;
        json_t *s = r.status == 200 ? json_loadb(r.body, r.len, 0, NULL) : NULL;
        net_response_free(&r);
        const json_t *op = json_object_get(s, "operation");
        const char *state = json_string_value(json_object_get(op, "state"));
        bool running = state && strcmp(state, "running") == 0;
        t = cmd_num(json_object_get(s, "time"), -1);
        json_decref(s);
        if (!running) break;
        struct timespec ts = {0, 100000000};
        nanosleep(&ts, NULL);
    }
    free(cpath);
    if (t >= 0)
        cmd_errorf("interrupted: the step was cancelled at t=%g", t);
    else
        cmd_errorf("interrupted");
    return CMD_EINTR;
}

/* Run a step (body: ruptures/until_time/time) on the session at path and wait for its end,
 * polling when the server answers 202. On CMD_OK *out is the final JSON (200: the step
 * answer with performed/stop; 202: the last polled session) and *raw its text, if raw is
 * not NULL (free()). */
static int cmd_step_wait(cmd_ctx *c, const char *path, const json_t *body, json_t **out, char **raw)
{
    *out = NULL;
    if (raw) *raw = NULL;
    size_t n = strlen(path) + 8;
    char *spath = malloc(n);
    if (!spath) return CMD_ESERVER;
    snprintf(spath, n, "%s/step", path);
    cmd_watch w = {c, path, prog_now(), 0, prog_enabled(), cmd_progress_delay()};
    net_response r;
    json_t *js;
    int rc = cmd_call(c, "POST", spath, body, cmd_watch_tick, &w, &r, &js);
    free(spath);
    if (rc == CMD_EINTR) return cmd_interrupted(c, path);
    if (rc) {
        prog_clear();
        return rc;
    }
    if (!js) {
        prog_clear();
        net_response_free(&r);
        cmd_errorf("unexpected empty answer from the server");
        return CMD_ESERVER;
    }
    while (r.status == 202) {
        const json_t *op = json_object_get(js, "operation");
        const char *state = json_string_value(json_object_get(op, "state"));
        if (!state || strcmp(state, "running") != 0) break;
        for (int k = 0; k < 4 && !prog_interrupted(); k++) {
            struct timespec ts = {0, 25000000};
            nanosleep(&ts, NULL);
        }
        if (prog_interrupted()) {
            json_decref(js);
            net_response_free(&r);
            return cmd_interrupted(c, path);
        }
        net_response_free(&r);
        json_decref(js);
        rc = cmd_call(c, "GET", path, NULL, NULL, NULL, &r, &js);
        if (rc == CMD_EINTR) return cmd_interrupted(c, path);
        if (rc) {
            prog_clear();
            return rc;
        }
        if (!js) {
            prog_clear();
            net_response_free(&r);
            cmd_errorf("unexpected empty answer from the server");
            return CMD_ESERVER;
        }
        if (w.progress && prog_now() - w.started >= w.delay) cmd_draw(js);
        r.status = 202; /* keep polling until the operation ends */
    }
    prog_clear();
    if (raw) {
        *raw = malloc(r.len + 1);
        if (*raw) memcpy(*raw, r.body, r.len + 1);
    }
    net_response_free(&r);
    *out = js;
    return CMD_OK;
}

/* The outcome of a finished step: "done", "time", ..., from a step answer or a session. */
static const char *cmd_step_stop(const json_t *js)
{
    const char *stop = json_string_value(json_object_get(js, "stop"));
    if (stop) return stop;
    const json_t *op = json_object_get(js, "operation");
    stop = json_string_value(json_object_get(op, "stop"));
    if (stop) return stop;
    const char *state = json_string_value(json_object_get(op, "state"));
    if (state && strcmp(state, "done") == 0 && json_is_true(json_object_get(js, "absorbed")))
        return "absorbed";
    return state ? state : "done";
}

/* ---- the commands ---- */

static int cmd_health(cmd_ctx *c, int argc, char **argv)
{
    if (argc > 1) return cmd_unknown(argv[0], argv[1]);
    json_t *js;
    int rc = cmd_get(c, "/v1/health", c->json, &js);
    if (rc) return rc;
    if (!c->json) {
        char ver[64];
        cmd_fmt(ver, sizeof ver, json_object_get(js, "version"));
        const char *st = json_string_value(json_object_get(js, "status"));
        printf("%s: foamd %s at %s\n", st ? st : "?", ver, c->http->base);
    }
    json_decref(js);
    return CMD_OK;
}

static int cmd_presets(cmd_ctx *c, int argc, char **argv)
{
    const char *only = NULL;
    for (int i = 1; i < argc; i++) {
        if (argv[i][0] == '-' || only) return cmd_unknown(argv[0], argv[i]);
        only = argv[i];
    }
    json_t *js;
    int rc = cmd_get(c, "/v1/models", c->json, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    const json_t *models = json_object_get(js, "models"), *m;
    size_t i;
    bool found = false;
    json_array_foreach(models, i, m)
    {
        const char *name = json_string_value(json_object_get(m, "name"));
        if (!name || (only && strcmp(name, only) != 0)) continue;
        char presets[512] = "";
        const json_t *p;
        size_t k;
        json_array_foreach(json_object_get(m, "presets"), k, p)
        {
            size_t l = strlen(presets);
            snprintf(presets + l, sizeof presets - l, "%s%s", k ? ", " : "",
                     json_is_string(p) ? json_string_value(p) : "?");
        }
        printf("%s%s\n  presets: %s\n", found ? "\n" : "", name, presets);
        found = true;
        const json_t *opts = json_object_get(m, "options"), *o;
        if (json_array_size(opts) == 0) {
            printf("  options: none\n");
            continue;
        }
        printf("  options:\n");
        tbl t;
        if (tbl_init(&t, 5)) break;
        tbl_cell(&t, "    OPTION");
        tbl_cell(&t, "TYPE");
        tbl_cell(&t, "DEFAULT");
        tbl_cell(&t, "VALUES");
        tbl_cell(&t, "DESCRIPTION");
        json_array_foreach(opts, k, o)
        {
            char def[128], lo[32], hi[32], vals[256] = "";
            cmd_fmt(def, sizeof def, json_object_get(o, "default"));
            const json_t *ch = json_object_get(o, "choices");
            if (json_is_array(ch) && json_array_size(ch)) {
                const json_t *x;
                size_t j;
                json_array_foreach(ch, j, x)
                {
                    size_t l = strlen(vals);
                    snprintf(vals + l, sizeof vals - l, "%s%s", j ? "|" : "",
                             json_is_string(x) ? json_string_value(x) : "?");
                }
            } else if (json_object_get(o, "min") || json_object_get(o, "max")) {
                cmd_fmt(lo, sizeof lo, json_object_get(o, "min"));
                cmd_fmt(hi, sizeof hi, json_object_get(o, "max"));
                snprintf(vals, sizeof vals, "%s..%s", lo, hi);
            } else {
                snprintf(vals, sizeof vals, "-");
            }
            const char *oname = json_string_value(json_object_get(o, "name"));
            const char *type = json_string_value(json_object_get(o, "type"));
            const char *doc = json_string_value(json_object_get(o, "doc"));
            tbl_cell(&t, "    --%s", oname ? oname : "?");
            tbl_cell(&t, "%s", type ? type : "?");
            tbl_cell(&t, "%s", def);
            tbl_cell(&t, "%s", vals);
            tbl_cell(&t, "%s", doc ? doc : "");
        }
        tbl_print(&t, stdout, false);
        tbl_free(&t);
    }
    json_decref(js);
    if (only && !found) return cmd_usage(argv[0], "unknown model '%s'", only);
    return CMD_OK;
}

static int cmd_create(cmd_ctx *c, int argc, char **argv)
{
    static const char *const extra[] = {"--quiet", NULL};
    cmd_spec s;
    int rc = cmd_parse_spec(argc, argv, extra, &s);
    bool quiet = s.nargs > 0;
    json_t *js = NULL;
    if (!rc) rc = cmd_create_session(c, argv[0], &s, c->json, &js);
    if (!rc && !c->json) {
        if (quiet) {
            printf("%s\n", json_string_value(json_object_get(js, "id")));
        } else {
            printf("created session %s\n", json_string_value(json_object_get(js, "id")));
            rc = cmd_print_session(js);
        }
    }
    json_decref(js);
    cmd_spec_free(&s);
    return rc;
}

static int cmd_list(cmd_ctx *c, int argc, char **argv)
{
    if (argc > 1) return cmd_unknown(argv[0], argv[1]);
    json_t *js;
    int rc = cmd_get(c, "/v1/sessions", c->json, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    const json_t *arr = json_object_get(js, "sessions"), *s;
    if (json_array_size(arr) == 0) {
        printf("no sessions\n");
        json_decref(js);
        return CMD_OK;
    }
    tbl t;
    if (tbl_init(&t, 9)) {
        json_decref(js);
        return CMD_ESERVER;
    }
    const char *head[] = {"ID",       "MODEL", "PRESET", "CELLS",    "INITIAL",
                          "RUPTURES", "TIME",  "GEL",    "OPERATION"};
    for (size_t k = 0; k < 9; k++) {
        tbl_cell(&t, "%s", head[k]);
        if (k >= 3 && k <= 7) tbl_right(&t, k);
    }
    size_t i;
    json_array_foreach(arr, i, s)
    {
        const char *keys[] = {"id",       "model", "preset",      "cells", "initial_cells",
                              "ruptures", "time",  "gel_fraction"};
        char v[128];
        for (size_t k = 0; k < 8; k++) {
            cmd_fmt(v, sizeof v, json_object_get(s, keys[k]));
            tbl_cell(&t, "%s", v);
        }
        const json_t *op = json_object_get(s, "operation");
        const char *state = json_string_value(json_object_get(op, "state"));
        tbl_cell(&t, "%s", state ? state : "-");
    }
    rc = tbl_print(&t, stdout, false) ? CMD_ESERVER : CMD_OK;
    tbl_free(&t);
    json_decref(js);
    return rc;
}

/* Parse "COMMAND ID" (no options); *id on success. */
static int cmd_one_id(int argc, char **argv, const char **id)
{
    *id = NULL;
    for (int i = 1; i < argc; i++) {
        if ((argv[i][0] == '-' && argv[i][1]) || *id) return cmd_unknown(argv[0], argv[i]);
        *id = argv[i];
    }
    return cmd_need_id(argv[0], *id);
}

/* GET the session named by the one ID argument, or its sub-resource suffix ("", "/gel",
 * ...). Returns CMD_OK with *js owned by the caller (NULL when --json printed the answer
 * raw), or an exit code with *js = NULL. */
static int cmd_get_session(cmd_ctx *c, int argc, char **argv, const char *suffix, const char **id,
                           json_t **js)
{
    *js = NULL;
    int rc = cmd_one_id(argc, argv, id);
    if (rc) return rc;
    char *path = cmd_session_path(*id, suffix);
    rc = path ? cmd_get(c, path, c->json, js) : CMD_ESERVER;
    free(path);
    return rc;
}

static int cmd_show(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    json_t *js;
    int rc = cmd_get_session(c, argc, argv, "", &id, &js);
    if (!rc && !c->json) rc = cmd_print_session(js);
    json_decref(js);
    return rc;
}

/* Print a finished step: the raw JSON, or the outcome and the new state. */
static int cmd_print_step(cmd_ctx *c, const char *id, const json_t *js, const char *raw,
                          double ruptures_before)
{
    const char *stop = cmd_step_stop(js);
    if (c->json) {
        if (raw) printf("%s%s", raw, raw[0] && raw[strlen(raw) - 1] == '\n' ? "" : "\n");
    } else {
        double performed = cmd_num(json_object_get(js, "performed"), -1);
        if (performed < 0)
            performed = cmd_num(json_object_get(js, "ruptures"), 0) - ruptures_before;
        char t[64], cells[64], gel[64];
        cmd_fmt(t, sizeof t, json_object_get(js, "time"));
        cmd_fmt(cells, sizeof cells, json_object_get(js, "cells"));
        cmd_fmt(gel, sizeof gel, json_object_get(js, "gel_fraction"));
        printf("session %s: %.0f ruptures (%s); t=%s, cells=%s, gel fraction=%s\n", id, performed,
               stop, t, cells, gel);
    }
    if (strcmp(stop, "cancelled") == 0) {
        cmd_errorf("the step was cancelled");
        return CMD_ESERVER;
    }
    if (strcmp(stop, "failed") == 0) {
        const char *why =
            json_string_value(json_object_get(json_object_get(js, "operation"), "error"));
        cmd_errorf("the step failed: %s", why ? why : "(no reason given)");
        return CMD_ESERVER;
    }
    if (strcmp(stop, "numeric") == 0)
        cmd_errorf("warning: the model cannot continue (see 'foamctl show %s')", id);
    return CMD_OK;
}

static int cmd_step(cmd_ctx *c, int argc, char **argv)
{
    const char *cmd = argv[0], *id = NULL, *k = NULL, *until = NULL, *dt = NULL;
    bool nowait = false;
    for (int i = 1; i < argc; i++) {
        int r;
        const char *v;
        if ((r = cmd_opt(cmd, argc, argv, &i, "--until-time", &v))) {
            if (r < 0) return CMD_EUSAGE;
            until = v;
        } else if ((r = cmd_opt(cmd, argc, argv, &i, "--time", &v))) {
            if (r < 0) return CMD_EUSAGE;
            dt = v;
        } else if (strcmp(argv[i], "--no-wait") == 0) {
            nowait = true;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cmd_unknown(cmd, argv[i]);
        } else if (!id) {
            id = argv[i];
        } else if (!k) {
            k = argv[i];
        } else {
            return cmd_unknown(cmd, argv[i]);
        }
    }
    int rc = cmd_need_id(cmd, id);
    if (rc) return rc;
    if ((k != NULL) + (until != NULL) + (dt != NULL) != 1)
        return cmd_usage(cmd, "give exactly one of K (ruptures), --until-time T or --time DT");
    json_t *body = json_object();
    if (k) {
        uint64_t n;
        if (cmd_parse_u64(k, &n) || n > INT64_MAX) {
            json_decref(body);
            return cmd_usage(cmd, "K must be a nonnegative integer, not '%s'", k);
        }
        json_object_set_new(body, "ruptures", json_integer((json_int_t)n));
    } else {
        double t;
        if (cmd_parse_real(until ? until : dt, &t) || t < 0) {
            json_decref(body);
            return cmd_usage(cmd, "%s expects a nonnegative number, not '%s'",
                             until ? "--until-time" : "--time", until ? until : dt);
        }
        json_object_set_new(body, until ? "until_time" : "time", json_real(t));
    }
    char *path = cmd_session_path(id, "");
    if (!path) {
        json_decref(body);
        return CMD_ESERVER;
    }
    if (nowait) {
        json_object_set_new(body, "wait", json_false());
        size_t n = strlen(path) + 8;
        char *spath = malloc(n);
        net_response r;
        json_t *js = NULL;
        rc = CMD_ESERVER;
        if (spath) {
            snprintf(spath, n, "%s/step", path);
            rc = cmd_call(c, "POST", spath, body, NULL, NULL, &r, &js);
        }
        if (!rc) {
            if (c->json) {
                cmd_print_raw(&r);
            } else {
                char op[256];
                cmd_fmt_operation(op, sizeof op, json_object_get(js, "operation"));
                printf("session %s: operation %s\n", id, op);
            }
            net_response_free(&r);
        }
        json_decref(js);
        free(spath);
    } else {
        /* ruptures before, to report what a polled (202) step performed */
        json_t *before = NULL;
        rc = cmd_get(c, path, false, &before);
        double r0 = cmd_num(json_object_get(before, "ruptures"), 0);
        json_decref(before);
        json_t *js = NULL;
        char *raw = NULL;
        if (!rc) rc = cmd_step_wait(c, path, body, &js, &raw);
        if (!rc) rc = cmd_print_step(c, id, js, raw, r0);
        json_decref(js);
        free(raw);
    }
    json_decref(body);
    free(path);
    return rc;
}

static int cmd_cancel(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    int rc = cmd_one_id(argc, argv, &id);
    if (rc) return rc;
    char *path = cmd_session_path(id, "/cancel");
    net_response r;
    json_t *js = NULL;
    rc = path ? cmd_call(c, "POST", path, NULL, NULL, NULL, &r, &js) : CMD_ESERVER;
    free(path);
    if (rc) return rc;
    if (c->json) {
        cmd_print_raw(&r);
    } else if (json_is_false(json_object_get(js, "cancelled"))) {
        printf("session %s: no step was running\n", id);
    } else {
        char t[64], rup[64];
        cmd_fmt(t, sizeof t, json_object_get(js, "time"));
        cmd_fmt(rup, sizeof rup, json_object_get(js, "ruptures"));
        printf("session %s: step cancelled at t=%s (%s ruptures)\n", id, t, rup);
    }
    net_response_free(&r);
    json_decref(js);
    return CMD_OK;
}

static int cmd_side_cmp(const void *a, const void *b)
{
    long long x = atoll(*(const char *const *)a), y = atoll(*(const char *const *)b);
    return (x > y) - (x < y);
}

/* The keys of obj sorted as side numbers; *n set; NULL if empty or no memory. free() it. */
static const char **cmd_sides(const json_t *obj, size_t *n)
{
    *n = json_is_object(obj) ? json_object_size(obj) : 0;
    if (!*n) return NULL;
    const char **keys = malloc(*n * sizeof *keys);
    if (!keys) {
        *n = 0;
        return NULL;
    }
    size_t i = 0;
    const char *k;
    const json_t *v;
    json_object_foreach((json_t *)obj, k, v) keys[i++] = k;
    qsort(keys, *n, sizeof *keys, cmd_side_cmp);
    return keys;
}

static int cmd_hist(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    json_t *js;
    int rc = cmd_get_session(c, argc, argv, "/histogram", &id, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    const json_t *counts = json_object_get(js, "counts"), *fr = json_object_get(js, "fractions");
    double initial = cmd_num(json_object_get(js, "initial_cells"), 0);
    char t[64], cells[64], init[64], rup[64];
    cmd_fmt(t, sizeof t, json_object_get(js, "time"));
    cmd_fmt(cells, sizeof cells, json_object_get(js, "cells"));
    cmd_fmt(init, sizeof init, json_object_get(js, "initial_cells"));
    cmd_fmt(rup, sizeof rup, json_object_get(js, "ruptures"));
    printf("session %s at t=%s (%s ruptures): %s cells of %s initially\n", id, t, rup, cells, init);
    size_t n;
    const char **keys = cmd_sides(counts, &n);
    tbl tb;
    if (tbl_init(&tb, 4)) {
        free(keys);
        json_decref(js);
        return CMD_ESERVER;
    }
    for (size_t k = 0; k < 4; k++)
        tbl_right(&tb, k);
    tbl_cell(&tb, "SIDES");
    tbl_cell(&tb, "COUNT");
    tbl_cell(&tb, "FRACTION");
    tbl_cell(&tb, "COUNT/N");
    for (size_t i = 0; i < n; i++) {
        char cnt[64];
        const json_t *cv = json_object_get(counts, keys[i]);
        cmd_fmt(cnt, sizeof cnt, cv);
        tbl_cell(&tb, "%s", keys[i]);
        tbl_cell(&tb, "%s", cnt);
        tbl_cell(&tb, "%.6f", cmd_num(json_object_get(fr, keys[i]), 0));
        tbl_cell(&tb, "%.6f", initial > 0 ? cmd_num(cv, 0) / initial : 0.0);
    }
    rc = tbl_print(&tb, stdout, false) ? CMD_ESERVER : CMD_OK;
    tbl_free(&tb);
    free(keys);
    json_decref(js);
    return rc;
}

static int cmd_gel(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    json_t *js;
    int rc = cmd_get_session(c, argc, argv, "/gel", &id, &js);
    if (rc || c->json) {
        json_decref(js);
        return rc;
    }
    tbl t;
    if (tbl_init(&t, 2)) {
        json_decref(js);
        return CMD_ESERVER;
    }
    const char *keys[] = {"time", "ruptures", "gel_fraction", "max_sides", "total_sides"};
    const char *labels[] = {"time", "ruptures", "gel fraction", "max sides", "total sides"};
    for (size_t k = 0; k < 5; k++) {
        char v[64];
        cmd_fmt(v, sizeof v, json_object_get(js, keys[k]));
        tbl_cell(&t, "%s", labels[k]);
        tbl_cell(&t, "%s", v);
    }
    rc = tbl_print(&t, stdout, false) ? CMD_ESERVER : CMD_OK;
    tbl_free(&t);
    json_decref(js);
    return rc;
}

static int cmd_snapshot(cmd_ctx *c, int argc, char **argv)
{
    const char *cmd = argv[0], *id = NULL, *file = NULL;
    for (int i = 1; i < argc; i++) {
        int r;
        const char *v;
        if ((r = cmd_opt(cmd, argc, argv, &i, "-o", &v)) ||
            (r = cmd_opt(cmd, argc, argv, &i, "--output", &v))) {
            if (r < 0) return CMD_EUSAGE;
            file = v;
        } else if ((argv[i][0] == '-' && argv[i][1]) || id) {
            return cmd_unknown(cmd, argv[i]);
        } else {
            id = argv[i];
        }
    }
    int rc = cmd_need_id(cmd, id);
    if (rc) return rc;
    if (!file || !*file) return cmd_usage(cmd, "missing -o FILE.svg (or -o - for stdout)");
    char *path = cmd_session_path(id, "/snapshot.svg");
    net_response r;
    rc = path ? cmd_call(c, "GET", path, NULL, NULL, NULL, &r, NULL) : CMD_ESERVER;
    free(path);
    if (rc) return rc;
    if (strcmp(file, "-") == 0) {
        fwrite(r.body, 1, r.len, stdout);
    } else {
        FILE *f = fopen(file, "wb");
        if (!f || fwrite(r.body, 1, r.len, f) != r.len || fclose(f) != 0) {
            cmd_errorf("cannot write %s: %s", file, strerror(errno));
            if (f) remove(file);
            net_response_free(&r);
            return CMD_ESERVER;
        }
        fprintf(c->json ? stderr : stdout, "wrote %s (%zu bytes)\n", file, r.len);
    }
    net_response_free(&r);
    return CMD_OK;
}

static int cmd_delete(cmd_ctx *c, int argc, char **argv)
{
    const char *id;
    int rc = cmd_one_id(argc, argv, &id);
    if (rc) return rc;
    char *path = cmd_session_path(id, "");
    net_response r;
    rc = path ? cmd_call(c, "DELETE", path, NULL, NULL, NULL, &r, NULL) : CMD_ESERVER;
    free(path);
    if (rc) return rc;
    if (c->json && r.len)
        cmd_print_raw(&r);
    else if (!c->json)
        printf("deleted session %s\n", id);
    net_response_free(&r);
    return CMD_OK;
}

/* ---- run: the paper's experiment table ---- */

/* x rounded to 12 significant digits (removes the error of a + k*d). */
static double cmd_round12(double x)
{
    char buf[32];
    snprintf(buf, sizeof buf, "%.12g", x);
    return strtod(buf, NULL);
}

/* Parse "0,0.1,0.2" or "0,0.1,...,0.9" (an arithmetic progression) into *ts. */
static int cmd_parse_times(const char *s, double **ts, size_t *n)
{
    *ts = NULL;
    *n = 0;
    size_t cap = 0;
    const char *p = s;
    bool ellipsis = false;
    while (*p) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char item[64];
        if (len == 0 || len >= sizeof item) goto bad;
        memcpy(item, p, len);
        item[len] = '\0';
        if (strcmp(item, "...") == 0) {
            if (ellipsis || *n < 2) goto bad;
            ellipsis = true;
        } else {
            double t;
            if (cmd_parse_real(item, &t) || t < 0) goto bad;
            if (ellipsis) {
                double a = (*ts)[*n - 2], d = (*ts)[*n - 1] - a;
                if (!(d > 0)) goto bad;
                size_t steps = (size_t)floor((t - a) / d + 1e-9);
                if (steps > 100000) goto bad;
                for (size_t k = 2; k <= steps; k++) {
                    if (*n == cap) {
                        cap = cap ? 2 * cap : 16;
                        double *q = realloc(*ts, cap * sizeof *q);
                        if (!q) goto bad;
                        *ts = q;
                    }
                    double x = a + (double)k * d; /* 3*0.1 -> 0.3, not 0.30000000000000004 */
                    (*ts)[(*n)++] = x > 0 ? cmd_round12(x) : x;
                }
                ellipsis = false;
                if (fabs((*ts)[*n - 1] - t) < 1e-9 * (1 + t)) {
                    (*ts)[*n - 1] = t;
                    p = end ? end + 1 : p + len;
                    if (end && !*p) goto bad;
                    continue;
                }
            }
            if (*n == cap) {
                cap = cap ? 2 * cap : 16;
                double *q = realloc(*ts, cap * sizeof *q);
                if (!q) goto bad;
                *ts = q;
            }
            (*ts)[(*n)++] = t;
        }
        p = end ? end + 1 : p + len;
        if (end && !*p) goto bad;
    }
    if (ellipsis || *n == 0) goto bad;
    for (size_t i = 1; i < *n; i++)
        if ((*ts)[i] < (*ts)[i - 1]) goto bad;
    return 0;
bad:
    free(*ts);
    *ts = NULL;
    *n = 0;
    return -1;
}

static int cmd_run(cmd_ctx *c, int argc, char **argv)
{
    static const char *const extra[] = {"--times=", "--csv",      "--normalized",
                                        "--keep",   "--session=", NULL};
    const char *cmd = argv[0];
    cmd_spec s;
    int rc = cmd_parse_spec(argc, argv, extra, &s);
    const char *times = "0,0.1,...,0.9", *existing = NULL;
    bool csv = false, normalized = false, keep = false;
    for (int i = 0; !rc && i < s.nargs; i++) {
        const char *a = s.args[i], *eq = strchr(a, '=');
        size_t n = eq ? (size_t)(eq - a) : strlen(a);
        const char *v = eq ? eq + 1 : (i + 1 < s.nargs ? s.args[i + 1] : "");
        if (strncmp(a, "--times", n) == 0 && n == 7) {
            times = v;
            i += !eq;
        } else if (strncmp(a, "--session", n) == 0 && n == 9) {
            existing = v;
            i += !eq;
        } else if (eq) {
            rc = cmd_usage(cmd, "%.*s takes no value", (int)n, a);
        } else if (strcmp(a, "--csv") == 0) {
            csv = true;
        } else if (strcmp(a, "--normalized") == 0) {
            normalized = true;
        } else if (strcmp(a, "--keep") == 0) {
            keep = true;
        }
    }
    double *ts = NULL;
    size_t nt = 0;
    if (!rc && cmd_parse_times(times, &ts, &nt))
        rc = cmd_usage(cmd, "--times expects increasing times like 0,0.1,...,0.9, not '%s'", times);
    if (!rc && existing && !*existing) rc = cmd_usage(cmd, "--session needs a session ID");
    if (!rc && existing && s.given)
        rc = cmd_usage(cmd, "--session runs an existing session; it takes no create options");

    json_t *session = NULL, *rows = json_array();
    char *path = NULL, *id = NULL;
    if (!rc) {
        if (existing) {
            path = cmd_session_path(existing, "");
            rc = path ? cmd_get(c, path, false, &session) : CMD_ESERVER;
        } else {
            rc = cmd_create_session(c, cmd, &s, false, &session);
        }
    }
    if (!rc) {
        const char *sid = json_string_value(json_object_get(session, "id"));
        id = sid ? strdup(sid) : NULL;
        if (!path && id) path = cmd_session_path(id, "");
        if (!id || !path) rc = CMD_ESERVER;
    }
    char *hpath = NULL, *gpath = NULL;
    if (!rc) {
        hpath = cmd_session_path(id, "/histogram");
        gpath = cmd_session_path(id, "/gel");
        if (!hpath || !gpath) rc = CMD_ESERVER;
    }
    tbl t = {0};
    if (!rc && tbl_init(&t, 9)) rc = CMD_ESERVER;
    if (!rc) {
        const char *pre = normalized ? "p" : "u";
        tbl_cell(&t, "t");
        tbl_cell(&t, "cells");
        tbl_cell(&t, "gel");
        for (int k = 3; k <= 8; k++)
            tbl_cell(&t, "%s%d", pre, k);
        for (size_t k = 0; k < 9; k++)
            tbl_right(&t, k);
    }
    for (size_t i = 0; !rc && i < nt; i++) {
        double now = cmd_num(json_object_get(session, "time"), 0);
        if (ts[i] > now) {
            json_t *body = json_pack("{s:f}", "until_time", ts[i]);
            json_t *res = NULL;
            rc = body ? cmd_step_wait(c, path, body, &res, NULL) : CMD_ESERVER;
            json_decref(body);
            if (!rc) {
                const char *stop = cmd_step_stop(res);
                if (strcmp(stop, "cancelled") == 0 || strcmp(stop, "failed") == 0) {
                    cmd_errorf("the step to t=%g ended: %s", ts[i], stop);
                    rc = CMD_ESERVER;
                } else if (strcmp(stop, "numeric") == 0) {
                    cmd_errorf("warning: the model cannot continue past t=%g",
                               cmd_num(json_object_get(res, "time"), 0));
                }
                json_decref(session);
                session = res;
            }
        }
        json_t *h = NULL, *g = NULL;
        if (!rc) rc = cmd_get(c, hpath, false, &h);
        if (!rc) rc = cmd_get(c, gpath, false, &g);
        if (!rc) {
            const json_t *counts = json_object_get(h, "counts");
            double cells = cmd_num(json_object_get(h, "cells"), 0);
            double n0 = cmd_num(json_object_get(h, "initial_cells"), 0);
            double denom = normalized ? cells : n0;
            char cs[64];
            cmd_fmt(cs, sizeof cs, json_object_get(h, "cells"));
            tbl_cell(&t, "%.4f", cmd_num(json_object_get(h, "time"), 0));
            tbl_cell(&t, "%s", cs);
            tbl_cell(&t, "%.6f", cmd_num(json_object_get(g, "gel_fraction"), 0));
            for (int k = 3; k <= 8; k++) {
                char key[8];
                snprintf(key, sizeof key, "%d", k);
                double cnt = cmd_num(json_object_get(counts, key), 0);
                tbl_cell(&t, "%.6f", denom > 0 ? cnt / denom : 0.0);
            }
            json_array_append_new(rows, json_pack("{s:f,s:O,s:O}", "requested_time", ts[i],
                                                  "histogram", h, "gel", g));
        }
        json_decref(h);
        json_decref(g);
    }
    /* print what we have, even after an interruption */
    if (id && (rc == CMD_OK || rc == CMD_EINTR)) {
        if (c->json) {
            json_t *doc = json_pack("{s:s,s:O}", "session", id, "rows", rows);
            if (doc) json_dumpf(doc, stdout, JSON_INDENT(2));
            putchar('\n');
            json_decref(doc);
        } else if (tbl_print(&t, stdout, csv) && rc == CMD_OK) {
            rc = CMD_ESERVER;
        }
    }
    if (id && !existing) {
        if (keep) {
            fprintf(stderr, "foamctl: kept session %s\n", id);
        } else {
            net_response r;
            if (net_request(c->http, "DELETE", path, NULL, 10, NULL, NULL, &r) == NET_OK)
                net_response_free(&r);
        }
    }
    tbl_free(&t);
    free(hpath);
    free(gpath);
    free(path);
    free(id);
    free(ts);
    json_decref(rows);
    json_decref(session);
    cmd_spec_free(&s);
    return rc;
}

/* ---- table ---- */

#define CMD_CREATE_OPTS                                                                            \
    "  MODEL, --model M      meanfield (default), network, kinetic (see 'foamctl presets')\n"      \
    "  PRESET, --preset P    initial foam, e.g. hex or custom (default: the first)\n"              \
    "  --cells N             number of initial cells (1e6 is accepted)\n"                          \
    "  --seed S              random seed\n"                                                        \
    "  --NAME VALUE          a model option, typed from the server's list: e.g.\n"                 \
    "                        --domain torus, --geometry (or --no-geometry),\n"                     \
    "                        --histogram 5:10,6:80, --equations gel\n"                             \
    "  --set NAME=JSON       send an option verbatim (JSON value, else a string)\n"

/* cmd_ensemble.c: ensembles and a session's series */
int cmd_ensemble(cmd_ctx *c, int argc, char **argv);
int cmd_series(cmd_ctx *c, int argc, char **argv);

static const cmd_def cmd_defs[] = {
    {"health", "", "check that the server answers", "Prints the server's status and version.\n",
     cmd_health},
    {"presets", "[MODEL]", "list models, their presets and options",
     "Lists every model the server offers (or only MODEL) with its presets and options.\n",
     cmd_presets},
    {"create", "[MODEL [PRESET]] [OPTIONS]", "create a session",
     CMD_CREATE_OPTS "  -q, --quiet           print only the new session's ID\n", cmd_create},
    {"list", "", "list sessions", "Lists your sessions, one per line.\n", cmd_list},
    {"show", "ID", "show a session", "Prints the session's state, options and diagnostics.\n",
     cmd_show},
    {"step", "ID (K | --until-time T | --time DT) [--no-wait]", "advance a session",
     "  K                     perform K ruptures\n"
     "  --until-time T        step until the time t = ruptures/N reaches T\n"
     "  --time DT             step for a time span DT\n"
     "  --no-wait             start the step and return at once (poll with 'show')\n"
     "Long steps draw a progress bar on a terminal; Ctrl-C cancels the step (exit 130).\n"
     "With --json: the step's answer (with performed and stop), or for a step the server\n"
     "runs as an operation (202), the session as it was when the operation ended.\n",
     cmd_step},
    {"cancel", "ID", "cancel a running step", "Asks the server to stop the session's step.\n",
     cmd_cancel},
    {"hist", "ID", "print the n-gon histogram",
     "Prints count, fraction (count/cells) and count/N of every side number present.\n", cmd_hist},
    {"gel", "ID", "print the gel measures", "Prints gel fraction, max sides and total sides.\n",
     cmd_gel},
    {"snapshot", "ID -o FILE.svg", "save a picture of the foam",
     "  -o, --output FILE     write the SVG to FILE ('-' for stdout)\n"
     "Only sessions with geometry (e.g. network --geometry) have pictures.\n",
     cmd_snapshot},
    {"delete", "ID", "delete a session", "Deletes the session and frees its memory.\n", cmd_delete},
    {"run", "[MODEL [PRESET]] [OPTIONS] [--times LIST] [--csv] [--normalized]",
     "create a session, step it through times and tabulate it",
     "Prints one row per time: t, cells, gel fraction and the 3..8-gon fractions.\n" CMD_CREATE_OPTS
     "  --times LIST          times, e.g. 0,0.5,1 or 0,0.1,...,0.9 (the default)\n"
     "  --normalized          fractions p_n = count/cells (default: u_n = count/N,\n"
     "                        the sub-probabilities of the paper)\n"
     "  --csv                 comma-separated output\n"
     "  --keep                keep the session afterwards (default: delete it)\n"
     "  --session ID          tabulate an existing session instead of creating one\n"
     "With --json: {\"session\": ID, \"rows\": [{\"requested_time\", \"histogram\", \"gel\"}]}\n"
     "holding the server's histogram and gel answers.\n",
     cmd_run},
    {"ensemble", "MODEL PRESET --times LIST [--cells N] [--replicas R] [--seed S] [OPTIONS]",
     "run an ensemble and print mean +- standard error per time",
     "Runs R replicas on the server (Ctrl-C cancels) and prints, per time, mean +- SE of\n"
     "cells, gel fraction and p_3..p_K.\n"
     "  --times LIST          T1,T2,... or FROM:TO:EVERY (e.g. 0:0.9:0.01)\n"
     "  --cells N, --replicas R, --seed S, --K K   the spec's fields (K default 12)\n"
     "  --set NAME=JSON       a model option, sent verbatim (JSON value, else a string)\n"
     "  --paths               keep every replica's values (printed with --json)\n"
     "  --csv                 the server's CSV (one row per time, mean and SE columns)\n"
     "  --keep                keep the ensemble on the server (default: delete it)\n",
     cmd_ensemble},
    {"series", "ID [--csv]", "print a session's recorded time series",
     "Prints the points recorded so far (start recording with \"record\" at create or\n"
     "POST /v1/sessions/ID/record): time, t, cells, gel fraction, p_3..p_K.\n"
     "  --csv                 the server's CSV\n",
     cmd_series},
    {NULL, NULL, NULL, NULL, NULL},
};

const cmd_def *cmd_table(void)
{
    return cmd_defs;
}

const cmd_def *cmd_find(const char *name)
{
    for (const cmd_def *d = cmd_defs; d->name; d++)
        if (strcmp(d->name, name) == 0) return d;
    return NULL;
}

void cmd_print_help(const cmd_def *cmd, FILE *f)
{
    fprintf(f, "Usage: foamctl [GLOBAL OPTIONS] %s%s%s\n%c%s.\n\n%s", cmd->name,
            *cmd->synopsis ? " " : "", cmd->synopsis, toupper((unsigned char)cmd->summary[0]),
            cmd->summary + 1, cmd->help);
    fprintf(f, "\nGlobal options: --server URL, --token T, --json (see 'foamctl help').\n");
}

/* options.c -- the create request of 'create' and 'run'; see options.h. The fixed options are
 * parsed here; a model's own options are typed by the schema the server publishes at
 * GET /v1/models, so a new model option needs no client change. */
#include "options.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api.h"
#include "cli.h"

void opt_spec_free(opt_spec *s)
{
    json_decref(s->body);
    free(s->mopts);
    free(s->args);
}

/* Parse "5:10,6:80" (or '=' for ':') or a JSON object into an object of side -> count. */
static json_t *opt_parse_histogram(const char *s)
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
static json_t *opt_parse_any(const char *s)
{
    json_t *v = json_loads(s, JSON_DECODE_ANY, NULL);
    return v ? v : json_string(s);
}

/* A --set NAME=@FILE value: the JSON document in FILE (a foam to import, say). NULL +
 * message if it cannot be read or parsed. */
static json_t *opt_load_file(const char *cmd, const char *path)
{
    json_error_t e;
    json_t *v = json_load_file(path, JSON_DECODE_ANY, &e);
    if (!v) cli_usage(cmd, "--set: cannot read JSON from '%s': %s (line %d)", path, e.text, e.line);
    return v;
}

/* A yes/no option: --NAME, --NAME=yes|no|true|false|on|off|1|0, or --no-NAME. */
static json_t *opt_convert_bool(const char *cmd, const opt_model *o)
{
    if (o->negated) {
        if (o->value) {
            cli_usage(cmd, "--no-%.*s takes no value", (int)o->namelen, o->name);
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
    cli_usage(cmd, "--%.*s expects true or false, not '%s'", (int)o->namelen, o->name, o->value);
    return NULL;
}

/* A string option, checked against its choices when the schema lists some. */
static json_t *opt_convert_choice(const char *cmd, const opt_model *o, const json_t *spec)
{
    const json_t *ch = json_object_get(spec, "choices"), *x;
    if (!json_is_array(ch) || json_array_size(ch) == 0) return json_string(o->value);
    size_t i;
    json_array_foreach(ch, i, x)
    {
        if (json_is_string(x) && strcmp(json_string_value(x), o->value) == 0)
            return json_string(o->value);
    }
    char list[256] = "";
    json_array_foreach(ch, i, x)
    {
        size_t l = strlen(list);
        snprintf(list + l, sizeof list - l, "%s%s", i ? ", " : "",
                 json_is_string(x) ? json_string_value(x) : "?");
    }
    cli_usage(cmd, "--%.*s must be one of %s, not '%s'", (int)o->namelen, o->name, list, o->value);
    return NULL;
}

/* Convert opt by the option spec's type (from GET /v1/models). NULL + message on error. */
static json_t *opt_convert(const char *cmd, const opt_model *o, const json_t *spec)
{
    const char *type = json_string_value(json_object_get(spec, "type"));
    if (!type) type = "";
    if (strcmp(type, "bool") == 0 || strcmp(type, "boolean") == 0) return opt_convert_bool(cmd, o);
    if (o->negated) {
        cli_usage(cmd, "--%.*s is not a yes/no option; give it a value", (int)o->namelen, o->name);
        return NULL;
    }
    if (!o->value) {
        cli_usage(cmd, "option --%.*s needs a value", (int)o->namelen, o->name);
        return NULL;
    }
    if (strcmp(type, "int") == 0 || strcmp(type, "integer") == 0) {
        char *end;
        errno = 0;
        long long v = strtoll(o->value, &end, 10);
        if (*o->value && !*end && !errno) return json_integer(v);
        cli_usage(cmd, "--%.*s expects an integer, not '%s'", (int)o->namelen, o->name, o->value);
        return NULL;
    }
    if (strcmp(type, "real") == 0 || strcmp(type, "number") == 0 || strcmp(type, "double") == 0) {
        double d;
        if (cli_parse_real(o->value, &d) == 0) return json_real(d);
        cli_usage(cmd, "--%.*s expects a number, not '%s'", (int)o->namelen, o->name, o->value);
        return NULL;
    }
    if (strcmp(type, "histogram") == 0) {
        json_t *h = opt_parse_histogram(o->value);
        if (h) return h;
        cli_usage(cmd, "--%.*s expects side:count pairs like 5:10,6:80, not '%s'", (int)o->namelen,
                  o->name, o->value);
        return NULL;
    }
    if (strcmp(type, "string") == 0 || strcmp(type, "choice") == 0)
        return opt_convert_choice(cmd, o, spec);
    return opt_parse_any(o->value); /* a type this client doesn't know: best effort */
}

/* True if option name equals the n bytes of flag, '-' in flag matching '_' in name. */
static bool opt_same_name(const char *name, const char *flag, size_t n)
{
    if (strlen(name) != n) return false;
    for (size_t i = 0; i < n; i++)
        if (name[i] != flag[i] && !(name[i] == '_' && flag[i] == '-')) return false;
    return true;
}

/* Fetch the schema of s->model and add s->mopts to s->body. */
static int opt_resolve(cmd_ctx *c, const char *cmd, opt_spec *s)
{
    json_t *models;
    int rc = api_get(c, "/v1/models", false, &models);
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
        rc = cli_usage(cmd, "unknown model '%s' (this server has: %s)", s->model, known);
        goto out;
    }
    if (!s->preset) { /* the model's first preset */
        const char *p = json_string_value(json_array_get(json_object_get(m, "presets"), 0));
        if (p) json_object_set_new(s->body, "preset", json_string(p));
    }
    const json_t *opts = json_object_get(m, "options");
    for (size_t k = 0; k < s->nmopts; k++) {
        const opt_model *o = &s->mopts[k];
        const json_t *spec = NULL;
        json_array_foreach(opts, i, x)
        {
            const char *name = json_string_value(json_object_get(x, "name"));
            if (name && opt_same_name(name, o->name, o->namelen)) spec = x;
        }
        if (!spec) {
            char list[256] = "";
            json_array_foreach(opts, i, x)
            {
                size_t l = strlen(list);
                const char *name = json_string_value(json_object_get(x, "name"));
                snprintf(list + l, sizeof list - l, "%s--%s", l ? ", " : "", name ? name : "?");
            }
            rc = cli_usage(cmd, "unknown option '--%s%.*s' for model %s (its options: %s)",
                           o->negated ? "no-" : "", (int)o->namelen, o->name, s->model,
                           *list ? list : "none");
            goto out;
        }
        json_t *v = opt_convert(cmd, o, spec);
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

/* If a is one of the caller's extra options, move it (and its value) to s->args and return
 * 1; 0 if it isn't one; -1 if its value is missing (printed). */
static int opt_take_extra(const char *cmd, int argc, char **argv, int *i, const char *a,
                          const char *const *extra, opt_spec *s)
{
    for (size_t k = 0; extra && extra[k]; k++) {
        size_t n = strlen(extra[k]);
        bool takes = extra[k][n - 1] == '=';
        if (takes) n--;
        if (strncmp(a, extra[k], n) != 0 || (a[n] != '\0' && a[n] != '=')) continue;
        s->args[s->nargs++] = a;
        if (takes && a[n] == '\0') {
            if (*i + 1 >= argc) {
                cli_usage(cmd, "option %.*s needs a value", (int)n, a);
                return -1;
            }
            s->args[s->nargs++] = argv[++*i];
        }
        return 1;
    }
    return 0;
}

/* If argv[*i] is a fixed create option (--model, --preset, --cells, --seed, --set), apply it
 * to s and return 1; 0 if it isn't one; -1 on a bad value (printed). */
static int opt_fixed(const char *cmd, int argc, char **argv, int *i, opt_spec *s)
{
    const char *v;
    uint64_t n;
    int r;
    if ((r = cli_opt(cmd, argc, argv, i, "--model", &v))) {
        if (r > 0) s->model = v;
    } else if ((r = cli_opt(cmd, argc, argv, i, "--preset", &v))) {
        if (r > 0) s->preset = v;
    } else if ((r = cli_opt(cmd, argc, argv, i, "--cells", &v))) {
        if (r < 0) return r;
        if (cli_parse_u64(v, &n) || n == 0) {
            cli_usage(cmd, "--cells expects a positive integer, not '%s'", v);
            return -1;
        }
        json_object_set_new(s->body, "cells", json_integer((json_int_t)n));
    } else if ((r = cli_opt(cmd, argc, argv, i, "--seed", &v))) {
        if (r < 0) return r;
        if (cli_parse_u64(v, &n) || n > INT64_MAX) {
            cli_usage(cmd, "--seed expects a nonnegative integer, not '%s'", v);
            return -1;
        }
        json_object_set_new(s->body, "seed", json_integer((json_int_t)n));
    } else if ((r = cli_opt(cmd, argc, argv, i, "--set", &v))) {
        if (r < 0) return r;
        const char *eq = strchr(v, '=');
        if (!eq || eq == v) {
            cli_usage(cmd, "--set expects NAME=VALUE, not '%s'", v);
            return -1;
        }
        char key[128];
        snprintf(key, sizeof key, "%.*s", (int)(eq - v), v);
        json_t *val = eq[1] == '@' ? opt_load_file(cmd, eq + 2) : opt_parse_any(eq + 1);
        if (!val) return -1;
        json_object_set_new(s->body, key, val);
    }
    return r;
}

/* Record argv[*i] (a, "--" already checked) as a model option: --NAME, --NAME=V, --NAME V
 * or --no-NAME; opt_convert later decides by the option's type. */
static void opt_add_model(int argc, char **argv, int *i, const char *a, opt_spec *s)
{
    opt_model *o = &s->mopts[s->nmopts++];
    const char *name = a + 2;
    const char *eq = strchr(name, '=');
    o->namelen = eq ? (size_t)(eq - name) : strlen(name);
    o->name = name;
    if (eq) o->value = eq + 1;
    if (strncmp(name, "no-", 3) == 0 && o->namelen > 3) {
        o->negated = true;
        o->name += 3;
        o->namelen -= 3;
    } else if (!eq && *i + 1 < argc && strncmp(argv[*i + 1], "--", 2) != 0) {
        o->value = argv[++*i];
    }
}

int opt_parse_spec(int argc, char **argv, const char *const *extra, opt_spec *s)
{
    const char *cmd = argv[0];
    memset(s, 0, sizeof *s);
    s->body = json_object();
    s->mopts = calloc((size_t)argc, sizeof *s->mopts);
    s->args = calloc((size_t)argc + 1, sizeof *s->args);
    if (!s->body || !s->mopts || !s->args) {
        cli_error("out of memory");
        return CMD_ESERVER;
    }
    int npos = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int r;
        if (a[0] != '-' && npos < 2) { /* MODEL, then PRESET */
            if (npos++ == 0)
                s->model = a;
            else
                s->preset = a;
            continue;
        }
        if (strcmp(a, "-q") == 0) a = "--quiet"; /* only create knows it (via extra) */
        if (strncmp(a, "--", 2) != 0 || a[2] == '\0') return cli_unknown(cmd, argv[i]);
        if ((r = opt_take_extra(cmd, argc, argv, &i, a, extra, s)) ||
            (r = opt_fixed(cmd, argc, argv, &i, s))) {
            if (r < 0) return CMD_EUSAGE;
        } else {
            opt_add_model(argc, argv, &i, a, s);
        }
    }
    s->given = npos > 0 || json_object_size(s->body) > 0 || s->model || s->preset || s->nmopts;
    if (!s->model) s->model = "meanfield";
    json_object_set_new(s->body, "model", json_string(s->model));
    if (s->preset) json_object_set_new(s->body, "preset", json_string(s->preset));
    return CMD_OK;
}

int opt_create_session(cmd_ctx *c, const char *cmd, opt_spec *s, bool raw, json_t **out)
{
    *out = NULL;
    if (s->nmopts || !s->preset) {
        int rc = opt_resolve(c, cmd, s);
        if (rc) return rc;
    }
    net_response r;
    int rc = api_call(c, "POST", "/v1/sessions", s->body, NULL, NULL, &r, out);
    if (rc) return rc;
    if (raw) api_print_raw(&r);
    net_response_free(&r);
    if (!*out || !json_is_string(json_object_get(*out, "id"))) {
        json_decref(*out);
        *out = NULL;
        cli_error("unexpected answer from the server (no session id)");
        return CMD_ESERVER;
    }
    return CMD_OK;
}

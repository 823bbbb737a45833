/* provenance.c -- the provenance object of a result; see provenance.h. The models ship with
 * foamd and change only with its version, so a model's version is foamd's. To reproduce:
 * create a session from "spec" with "seed" set to the seed reported, step it the same way. */
#include "provenance.h"

#include <stdlib.h>
#include <string.h>

#include "sha256.h"

json_t *prov_make(const model_class *cls, const json_t *spec, uint64_t seed)
{
    char *canon = json_dumps(spec, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17));
    if (!canon) return NULL;
    char hex[65];
    sha256_hex(canon, strlen(canon), hex);
    free(canon);
    return json_pack("{s:s,s:s,s:s,s:I,s:O,s:s}", "foamd_version", FOAM_VERSION, "model", cls->name,
                     "model_version", FOAM_VERSION, "seed", (json_int_t)seed, "spec", spec,
                     "spec_sha256", hex);
}

/* The canonical text of j (as spec_sha256 hashes a spec), malloc'd, or NULL. */
static char *canonical(const json_t *j)
{
    return json_dumps(j, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17) | JSON_ENCODE_ANY);
}

json_t *prov_brief(const model_class *cls, const json_t *obj)
{
    if (!json_is_object(obj)) return NULL;
    json_t *out = NULL;
    for (size_t i = 0; i < cls->noptions; i++) {
        const model_option_spec *o = &cls->options[i];
        const json_t *v = o->type == MODEL_OPT_FOAM ? json_object_get(obj, o->name) : NULL;
        if (!v) continue;
        char *text = canonical(v);
        if (!out) out = json_deep_copy(obj);
        if (!text || !out) {
            free(text);
            json_decref(out);
            return NULL;
        }
        char hex[65];
        size_t len = strlen(text);
        sha256_hex(text, len, hex);
        free(text);
        json_object_set_new(out, o->name,
                            json_pack("{s:s,s:I}", "sha256", hex, "bytes", (json_int_t)len));
    }
    return out;
}

json_t *prov_brief_spec(const model_class *cls, const json_t *prov)
{
    json_t *spec = prov_brief(cls, json_object_get(prov, "spec"));
    if (!spec) return NULL;
    json_t *out = json_deep_copy(prov);
    if (!out || json_object_set_new(out, "spec", spec)) {
        json_decref(out);
        return NULL;
    }
    return out;
}

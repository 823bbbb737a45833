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

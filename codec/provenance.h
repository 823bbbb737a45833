/* provenance.h -- what a result needs to be reproduced: foamd's version, the model's name and
 * version, the seed, the create request exactly as received and a SHA-256 of it. Built once
 * when a session is created and carried on every answer about it, so a result pasted into a
 * paper names everything needed to compute it again. */
#ifndef FOAMD_PROVENANCE_H
#define FOAMD_PROVENANCE_H

#include <stdint.h>

#include <jansson.h>

#include "model.h"

/* The provenance object of a result of cls created from spec (the request body, not
 * consumed) with seed (the one used: given, or chosen by the daemon). spec_sha256 hashes the
 * spec's canonical JSON: compact, keys sorted, reals to 17 significant digits. NULL when
 * memory runs out. */
json_t *prov_make(const model_class *cls, const json_t *spec, uint64_t seed);

/* Large inputs (options of type foam: a whole imported foam, megabytes) are kept once, in
 * a session's options, and shown only when asked for; elsewhere they are referred to by
 * {"sha256": the SHA-256 of their canonical JSON (as spec_sha256), "bytes": its length}.
 * prov_brief: a copy of obj (options or a create request) with each such member replaced so,
 * or NULL if it has none (or memory ran out: the caller keeps obj). prov_brief_spec: the
 * same for the spec of a provenance object (its spec_sha256 still names the whole spec). */
json_t *prov_brief(const model_class *cls, const json_t *obj);
json_t *prov_brief_spec(const model_class *cls, const json_t *prov);

#endif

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

#endif

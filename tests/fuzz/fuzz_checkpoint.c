/* fuzz_checkpoint.c -- libFuzzer harness for model_load: any bytes are refused with a
 * message or loaded into an instance that then steps, reports and saves again (and that
 * save loads back to the same bytes). A blob from the store is trusted only this far; the
 * checksum is made right first (load_resealed), so that damage reaches the loaders' checks.
 * Build as fuzz_request.c says; run: build-fuzz/fuzz_checkpoint tests/fuzz/corpus/checkpoint */
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

/* A format 1 or 2 blob is resealed (its last 8 bytes made the checksum of the rest) before it is
 * loaded: else nearly every mutation stops at the checksum and the loaders' own checks, which
 * are what stands between a damaged store and the models, are never reached. */
static int load_resealed(const uint8_t *data, size_t size, model **m, model_error *err)
{
    bool v1 = size >= 16 && data[8] == 1;
    if (size < 16 || (data[8] != MODEL_CKPT_VERSION && !v1) || data[9] || data[10] || data[11])
        return model_load(data, size, m, err);
    uint8_t *copy = malloc(size);
    if (!copy) return MODEL_ENOMEM;
    memcpy(copy, data, size);
    uint64_t h = 0xcbf29ce484222325ULL; /* format 1: FNV-1a 64 */
    if (v1)
        for (size_t i = 0; i < size - 8; i++)
            h = (h ^ copy[i]) * 0x100000001b3ULL;
    else
        h = model_checksum(copy, size - 8);
    for (int i = 0; i < 8; i++)
        copy[size - 8 + i] = (uint8_t)(h >> (8 * i));
    int rc = model_load(copy, size, m, err);
    free(copy);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    model *m = NULL;
    model_error err = {0};
    if (load_resealed(data, size, &m, &err) != MODEL_OK) return 0;
    model_summary sum;
    model_get_summary(m, &sum);
    model_hist h = {0};
    model_get_histogram(m, &h, &err);
    model_hist_free(&h);
    model_buf a = {0}, b = {0};
    if (model_save(m, &a, &err) == MODEL_OK) {
        model *m2 = NULL;
        if (model_load(a.data, a.len, &m2, &err) != MODEL_OK) abort(); /* its own save */
        if (model_save(m2, &b, &err) != MODEL_OK || a.len != b.len ||
            memcmp(a.data, b.data, a.len) != 0)
            abort();
        model_free(m2);
    }
    model_buf_free(&a);
    model_buf_free(&b);
    model_step_req q = {.ruptures = 64, .until_time = -1};
    model_step_result res = {0};
    model_step(m, &q, &res, &err);
    model_free(m);
    return 0;
}

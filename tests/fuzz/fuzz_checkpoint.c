/* fuzz_checkpoint.c -- libFuzzer harness for model_load: any bytes are refused with a
 * message or loaded into an instance that then steps, reports and saves again (and that
 * save loads back to the same bytes). A blob from the store is trusted only this far.
 * Build as fuzz_request.c says; run: build-fuzz/fuzz_checkpoint tests/fuzz/corpus/checkpoint */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    model *m = NULL;
    model_error err = {0};
    if (model_load(data, size, &m, &err) != MODEL_OK) return 0;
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

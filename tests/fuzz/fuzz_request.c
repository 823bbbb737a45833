/* fuzz_request.c -- libFuzzer harness for the create-request path: a body's JSON parsing,
 * its model options read by each class's option table (jm_params), the core's checks
 * (model_params_check) and, for requests small enough to build quickly, the model's own
 * create, a short step and its queries. Every input must be refused with a message or
 * served; never a crash, a leak or undefined behaviour.
 * Build: cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DFOAM_FUZZ=ON
 *        -DFOAM_SANITIZE=address,undefined; run: build-fuzz/fuzz_request tests/fuzz/corpus/request
 */
#include <jansson.h>
#include <stdint.h>
#include <string.h>

#include "jsonmodel.h"
#include "model.h"
#include "rng.h"

#define FUZZ_CELLS_MAX 2000      /* larger requests are checked, not built */
#define FUZZ_BYTES_MAX (4 << 20) /* nor are those whose estimate exceeds this */

static const char *const common[] = {"model", "preset", "cells", "seed", NULL};

static void exercise(const model_class *cls, json_t *body)
{
    jm_params_buf pb;
    char err[256];
    if (jm_params(cls, body, common, &pb, err, sizeof err) == 0) {
        json_t *jp = json_object_get(body, "preset");
        uint64_t cells = 0, seed = 0;
        pb.p.preset = json_is_string(jp) ? json_string_value(jp) : cls->presets[0];
        if (jm_get_uint(json_object_get(body, "cells"), UINT64_MAX >> 1, &cells)) cells = 100;
        if (jm_get_uint(json_object_get(body, "seed"), RNG_SEED_MAX, &seed)) seed = 1;
        pb.p.cells = cells;
        pb.p.seed = seed;
        model_error me = {0};
        model *m = NULL;
        if (model_params_check(cls, &pb.p, &me) == MODEL_OK && cells <= FUZZ_CELLS_MAX &&
            model_mem_estimate(cls, &pb.p) <= FUZZ_BYTES_MAX &&
            model_create(cls, &pb.p, &m, &me) == MODEL_OK) {
            model_summary sum;
            model_get_summary(m, &sum);
            if (sum.initial_cells <= FUZZ_CELLS_MAX) {
                /* at most half the cells: a kinetic step to the last cell does not end (the
                 * open finding tests/fuzz/findings/kinetic-step-past-all-cells.json) */
                uint64_t k = sum.initial_cells / 2 < 50 ? sum.initial_cells / 2 : 50;
                model_step_req q = {.ruptures = k, .until_time = -1};
                model_step_result res = {0};
                model_step(m, &q, &res, &me);
                model_hist h = {0};
                model_get_histogram(m, &h, &me);
                model_hist_free(&h);
            }
            model_free(m);
        }
    }
    jm_params_free(&pb);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    json_error_t je;
    json_t *body = json_loadb((const char *)data, size, JSON_REJECT_DUPLICATES, &je);
    if (!json_is_object(body)) {
        json_decref(body);
        return 0;
    }
    const model_class *named = model_find(json_string_value(json_object_get(body, "model")));
    const model_class *const *v = model_classes();
    for (size_t i = 0; v[i]; i++) /* the named class, or every class when none is */
        if (!named || v[i] == named) exercise(v[i], body);
    json_decref(body);
    return 0;
}

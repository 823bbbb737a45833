/* meanfield.h -- the mean-field chain on n-gon counts: class and test-facing accessors. */
#ifndef FOAM_MEANFIELD_H
#define FOAM_MEANFIELD_H

#include "model.h"

#define MF_CELLS_MAX 1000000000000ULL   /* hard model limit on N (the server's is lower) */
#define MF_SIDES_MAX 100000000000000ULL /* hard limit on total sides of a custom start */

typedef struct meanfield meanfield;
extern const model_class meanfield_class;

size_t mf_mem_estimate(const model_params *p);
void mf_free(model *m);
int mf_step(model *m, const model_step_req *req, model_step_result *res, model_error *err);
/* L_n of a mean-field instance. This function can't fail. */
uint64_t mf_count(const model *m, uint64_t n);
/* max{n : L_n > 0} (0 if no cells). This function can't fail. */
uint64_t mf_max_sides(const model *m);
/* One rupture reporting its reactants (nu1, nu2, s1, s2); literal = the paper's (3,3)
 * rejection loop instead of the exact conditional draw. MODEL_EINVAL if absorbing,
 * MODEL_ENOMEM on allocation failure (state unchanged). For tests and benchmarks. */
int mf_rupture_traced(model *m, uint64_t trace[4], bool literal);

#endif

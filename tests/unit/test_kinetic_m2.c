/* test_kinetic_m2.c -- the second-moment identity of the kinetic equations: sum n^2 du_n/dt
 * from the right-hand side against the paper's closed equation of the second moment m2
 * (docs/models.md §4), whose u3^2 term must be +126 u3^2 (the paper prints -126). */
#include <gsl/gsl_errno.h>
#include <stdlib.h>

#include "kinetic.h"
#include "test.h"

/* Closed form of dm2/dt with sign s on the u3^2 term. */
static double foam2nd(double m1, double m2, double u3, double s)
{
    double p3 = 3 * u3 / m1;
    return (2 * m2 * m2 - 16 * m1 * m2 + 16 * m1 * m1 + s * 126 * u3 * u3) /
               (m1 * m1 * (1 - p3 * p3)) -
           (4 * m2 - 2 * m1 - 30 * u3) / (m1 - 3 * u3);
}

int main(void)
{
    gsl_set_error_handler_off();
    model_option_value o[2] = {
        {.name = "equations", .type = MODEL_OPT_STRING, .u.s = "paper"},
        {.name = "n_max", .type = MODEL_OPT_INT, .u.i = 1024},
    };
    model_params p = {.preset = "hex", .cells = 1000000, .opts = o, .nopts = 2};
    model *m = NULL;
    model_error err;
    CHECKF(model_create(&kinetic_class, &p, &m, &err) == MODEL_OK, "%s", err.msg);
    if (!m) return TEST_DONE();
    double times[] = {0.1, 0.3, 0.5, 0.6};
    for (int k = 0; k < 4; k++) {
        model_step_req q = {.ruptures = UINT64_MAX, .until_time = times[k]};
        model_step_result r;
        CHECK(model_step(m, &q, &r, &err) == MODEL_OK && r.stop == MODEL_STOP_TIME);
        size_t dim = kin_width(m);
        CHECK(kin_dim(m) == dim); /* a request that ended where it asked reports at full width */
        const double *y = kin_state(m);
        double *f = malloc(dim * sizeof *f);
        CHECK(kin_eval(m, y, f, NULL) == KIN_REGULAR);
        double m1 = 0, m2 = 0, dm2 = 0;
        for (size_t n = 3; n <= dim; n++) { /* y[n - 1] = u_n */
            m1 += (double)n * y[n - 1];
            m2 += (double)(n * n) * y[n - 1];
            dm2 += (double)(n * n) * f[n - 1];
        }
        double u3 = y[2], plus = foam2nd(m1, m2, u3, +1), minus = foam2nd(m1, m2, u3, -1);
        printf("t = %.1f: sum n^2 du_n = %.9f, +126 form %.9f, paper's -126 form %.9f\n", times[k],
               dm2, plus, minus);
        CHECK_NEAR(dm2, plus, 1e-6 * fabs(plus));
        if (times[k] >= 0.3) /* the paper's sign is off by far more than the identity's error */
            CHECK(fabs(dm2 - minus) > 100 * fabs(dm2 - plus) + 1e-9);
        free(f);
    }
    model_free(m);
    return TEST_DONE();
}

/* test_kinetic_cancel.c -- a kinetic step stops on req->cancel: at once when the flag is
 * already set (no solver step, no right-hand side), within a bounded time when another thread
 * sets it during a long step, and the instance stays valid: stepping on after a cancel gives
 * what an uncancelled run gives (bit for bit for the one-step methods, whose trajectory a
 * cancelled step never touches). */
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "kinetic.h"
#include "kinetic_test.h"
#include "model.h"
#include "test.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Step m toward until_time t (or every rupture) with the given flag. */
static model_stop step_flag(model *m, double t, atomic_bool *flag, uint64_t *performed)
{
    model_step_req rq = {.ruptures = UINT64_MAX, .until_time = t, .cancel = flag};
    model_step_result r;
    model_error e = {0};
    CHECKF(model_step(m, &rq, &r, &e) == MODEL_OK, "step: %s", e.msg);
    if (performed) *performed = r.performed;
    return r.stop;
}

/* Ruptures follow the reported time: t = ruptures / N at a request's end, else the ruptures
 * are the whole ruptures that fit in t. */
static void check_ruptures_follow_time(const model *m)
{
    model_summary s;
    model_get_summary(m, &s);
    CHECKF((double)s.ruptures == floor(s.time * 1e6) || (double)s.ruptures / 1e6 == s.time,
           "ruptures %llu at t = %.17g", (unsigned long long)s.ruptures, s.time);
}

/* The flag set before the step: nothing is done, twice; then the same instance, uncancelled,
 * ends where a never-cancelled one does. */
static void check_cancel_before(const char *stepper)
{
    spec sp = {.stepper = stepper, .nmax = 64, .rtol = 1e-8, .atol = 1e-12};
    model *a = mk(&sp), *b = mk(&sp);
    if (!a || !b) return;
    atomic_bool flag = true;
    for (int i = 0; i < 2; i++) {
        uint64_t done = 1;
        CHECK(step_flag(a, 0.5, &flag, &done) == MODEL_STOP_CANCELLED);
        CHECK(done == 0 && dg(a, "t") == 0);
        CHECKF(dg(a, "steps") == 0 && dg(a, "rhs_evals") == 0, "%s: %g steps, %g evaluations",
               stepper, dg(a, "steps"), dg(a, "rhs_evals"));
        CHECK(strstr(ds(a, "stop_reason"), "cancelled") != NULL);
        CHECK(strcmp(ds(a, "status"), "ok") == 0);
    }
    atomic_store(&flag, false);
    CHECK(step_flag(a, 0.5, &flag, NULL) == MODEL_STOP_TIME);
    CHECK(go(b, 0.5) == MODEL_STOP_TIME);
    CHECKF(same_state(a, b), "%s: cancelled then stepped differs", stepper);
    model_free(a);
    model_free(b);
}

typedef struct {
    atomic_bool *flag;
    double delay, set_at;
} canceller;

/* pthreads, not C11 threads: ThreadSanitizer does not see glibc's thrd_create */
static void *cancel_later(void *arg)
{
    canceller *c = arg;
    nanosleep(&(struct timespec){.tv_sec = (time_t)c->delay,
                                 .tv_nsec = (long)((c->delay - floor(c->delay)) * 1e9)},
              NULL);
    c->set_at = now();
    atomic_store(c->flag, true);
    return NULL;
}

/* A step of minutes (n_max 65536 past gelation) stops soon after another thread sets the
 * flag, at a consistent, sane state from which it can step on. */
static void check_cancel_long(const char *stepper)
{
    model *m = mk(&(spec){.stepper = stepper, .nmax = 65536, .rtol = 1e-8, .atol = 1e-12});
    if (!m) return;
    atomic_bool flag = false;
    canceller c = {.flag = &flag, .delay = 0.3};
    pthread_t th;
    CHECK(pthread_create(&th, NULL, cancel_later, &c) == 0);
    uint64_t done = 0;
    model_stop st = step_flag(m, 0.9, &flag, &done);
    double returned = now();
    pthread_join(th, NULL);
    CHECK(st == MODEL_STOP_CANCELLED);
    /* one right-hand side at this size takes milliseconds; 2 s is a sanity bound only */
    CHECKF(returned - c.set_at < 2.0, "returned %.3f s after the flag", returned - c.set_at);
    CHECK(dg(m, "t") < 0.9);
    model_summary s;
    model_get_summary(m, &s);
    CHECK(s.ruptures == done);
    check_ruptures_follow_time(m);
    check_sane(m);
    atomic_store(&flag, false);
    model_step_req rq = {.ruptures = 1000, .until_time = -1, .cancel = &flag};
    model_step_result r;
    CHECK(model_step(m, &rq, &r, NULL) == MODEL_OK && r.stop == MODEL_STOP_DONE &&
          r.performed == 1000);
    check_sane(m);
    model_free(m);
}

/* A flag set at a random moment of a shorter step (it may land in a right-hand side, between
 * steps or after the end): stepping on to the same end gives the uncancelled result. */
static void check_cancel_anywhere(const char *stepper, int64_t nmax, double delay)
{
    spec sp = {.stepper = stepper, .nmax = nmax, .rtol = 1e-8, .atol = 1e-12};
    model *a = mk(&sp), *b = mk(&sp);
    if (!a || !b) return;
    atomic_bool flag = false;
    canceller c = {.flag = &flag, .delay = delay};
    pthread_t th;
    CHECK(pthread_create(&th, NULL, cancel_later, &c) == 0);
    model_stop st = step_flag(a, 0.6, &flag, NULL);
    pthread_join(th, NULL);
    CHECK(st == MODEL_STOP_CANCELLED || st == MODEL_STOP_TIME);
    check_ruptures_follow_time(a);
    check_sane(a);
    atomic_store(&flag, false);
    CHECK(step_flag(a, 0.6, &flag, NULL) == MODEL_STOP_TIME);
    CHECK(go(b, 0.6) == MODEL_STOP_TIME);
    if (strcmp(stepper, "msbdf") == 0 || strcmp(stepper, "cvode") == 0) {
        /* a multistep history restarts after a cancel inside a step: equal to the tolerance */
        double worst = 0;
        for (int n = 3; n <= 30; n++)
            worst = fmax(worst, fabs(kin_u(a, n) - kin_u(b, n)));
        CHECKF(worst < 1e-6, "%s: cancelled then stepped differs by %.3g", stepper, worst);
    } else {
        CHECKF(same_state(a, b), "%s n_max %lld: cancelled then stepped differs", stepper,
               (long long)nmax);
    }
    model_free(a);
    model_free(b);
}

int main(void)
{
    gsl_set_error_handler_off();
    check_cancel_before("rk8pd");
    check_cancel_before("msadams");
    check_cancel_before("msbdf");
    check_cancel_before("cvode");
    check_cancel_long("rk8pd");
    check_cancel_long("cvode");
    for (int i = 0; i < 4; i++)
        check_cancel_anywhere("rk8pd", 4096, 0.002 + 0.01 * i);
    check_cancel_anywhere("msbdf", 256, 0.005);
    check_cancel_anywhere("cvode", 4096, 0.01);
    return TEST_DONE();
}

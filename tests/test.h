/* test.h -- a tiny assertion harness shared by the test programs (exit status = failures). The
 * tally is one per program (tests/test.c), so helpers in other files count in it too. */
#ifndef FOAM_TEST_H
#define FOAM_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

extern int test_failures_;
extern int test_checks_;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        test_checks_++;                                                                            \
        if (!(cond)) {                                                                             \
            test_failures_++;                                                                      \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);               \
        }                                                                                          \
    } while (0)

#define CHECKF(cond, ...)                                                                          \
    do {                                                                                           \
        test_checks_++;                                                                            \
        if (!(cond)) {                                                                             \
            test_failures_++;                                                                      \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                                      \
    CHECKF(fabs((double)(a) - (double)(b)) <= (tol), "%.12g vs %.12g (tol %.3g)", (double)(a),     \
           (double)(b), (double)(tol))

/* Print the tally and return the process exit status. */
#define TEST_DONE()                                                                                \
    (printf("%d checks, %d failed\n", test_checks_, test_failures_), test_failures_ ? 1 : 0)

#endif

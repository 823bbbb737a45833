/* test.c -- the one tally of checks and failures of a test program (test.h's macros). */
#include "test.h"

int test_failures_;
int test_checks_;

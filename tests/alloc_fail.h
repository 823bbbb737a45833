/* alloc_fail.h -- the allocation-failure wrappers the allocation tests link with.
 *
 * A test program linked with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,
 * --wrap=aligned_alloc,--wrap=posix_memalign,--wrap=free (CMakeLists.txt: foam_alloc_fail)
 * routes every allocation of the code it links through alloc_fail.c, which counts the blocks
 * alive and makes the k-th allocation from the moment it is armed fail. The counters are
 * atomic, so a server running in the test's process may allocate from its own threads.
 * realloc(p, 0) that frees p counts as a free. */
#ifndef FOAM_TEST_ALLOC_FAIL_H
#define FOAM_TEST_ALLOC_FAIL_H

#include <stdbool.h>

/* From now on, let k allocations succeed and fail the next one (k >= 0); clears the count of
 * injected failures and of allocations seen. */
void alloc_fail_arm(long k);
/* No allocation fails from now on. Returns how many were still to succeed before the failure
 * (-1 if none was armed), for alloc_fail_rearm. */
long alloc_fail_disarm(void);
/* Arm again what alloc_fail_disarm returned, without clearing the counts. */
void alloc_fail_rearm(long saved);
/* Failures injected since the last alloc_fail_arm. */
long alloc_fail_injected(void);
/* Allocations seen since the last alloc_fail_arm or alloc_fail_count_from_now. */
long alloc_fail_seen(void);
void alloc_fail_count_from_now(void);
/* Blocks allocated through the wrappers and not yet freed. */
long alloc_fail_live(void);

#endif

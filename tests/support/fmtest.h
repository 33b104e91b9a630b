/* fmtest.h: what every test needs besides cmocka */
#ifndef FM_TEST_H
#define FM_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "flexmill.h"

/* |a - b| <= rel * max(|a|, |b|, floor); cmocka has no double check and its
 * float check casts to float */
#define assert_close(a, b, rel, floor)                                      \
    fm_test_close((a), (b), (rel), (floor), #a, #b, __FILE__, __LINE__)
void fm_test_close(double a, double b, double rel, double floor,
                   const char *ea, const char *eb, const char *file, int line);

/* absolute path of a file in the source tree (models/x.yaml ...), from the
 * FM_SOURCE_DIR environment variable that CTest sets; static buffer */
const char *fm_test_src(const char *rel);
/* a fresh empty temporary directory for this test (static buffer) */
const char *fm_test_tmpdir(void);

/* deterministic uniform random numbers in [lo, hi) (xorshift) */
double fm_test_rand(uint64_t *state, double lo, double hi);

#endif

/* fmtest.c: helpers for the cmocka tests */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void fm_test_close(double a, double b, double rel, double floor,
                   const char *ea, const char *eb, const char *file, int line)
{
    double scale = fmax(fmax(fabs(a), fabs(b)), floor);
    if (!(fabs(a - b) <= rel * scale)) { // also catches NaN
        print_error("%s:%d: %s = %.17g and %s = %.17g differ by %.3g "
                    "(allowed %.3g)\n", file, line, ea, a, eb, b,
                    fabs(a - b), rel * scale);
        _fail(file, line);
    }
}

const char *fm_test_src(const char *rel)
{
    static char buf[4096];
    const char *dir = getenv("FM_SOURCE_DIR");
    snprintf(buf, sizeof buf, "%s/%s", dir ? dir : ".", rel);
    return buf;
}

const char *fm_test_tmpdir(void)
{
    static char buf[256];
    snprintf(buf, sizeof buf, "/tmp/fmtestXXXXXX");
    if (!mkdtemp(buf)) {
        print_error("cannot create a temporary directory\n");
        fail();
    }
    return buf;
}

double fm_test_rand(uint64_t *s, double lo, double hi)
{
    uint64_t x = *s ? *s : 0x9e3779b97f4a7c15ull;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    *s = x;
    return lo + (hi - lo) * ((x >> 11) * (1.0 / 9007199254740992.0));
}

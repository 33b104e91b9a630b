/* clock.c: wall time for progress reports and benchmarks */
#include <time.h>

#include "base/clock.h"

// CLOCK_MONOTONIC: immune to wall-clock changes during a benchmark
double fm_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

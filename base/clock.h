/* clock.h: wall time for progress reports and benchmarks */
#ifndef FM_CLOCK_H
#define FM_CLOCK_H

#ifdef __cplusplus
extern "C" {
#endif

/* seconds on a monotonic clock */
double fm_now(void);

#ifdef __cplusplus
}
#endif

#endif

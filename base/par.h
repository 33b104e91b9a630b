/* par.h: a parallel loop over independent jobs, on POSIX threads. */
#ifndef FM_BASE_PAR_H
#define FM_BASE_PAR_H

#ifdef __cplusplus
extern "C" {
#endif

/* fn(ctx, i) for every i in [0, n), on up to `threads` threads (the
 * calling one among them; at most 64).  Jobs are handed out in order as
 * threads free up; each must write only its own results, so that the
 * outcome does not depend on the thread count.  A thread that cannot be
 * started leaves its share to the others. */
void fm_par_for(int threads, int n, void (*fn)(void *ctx, int i), void *ctx);

#ifdef __cplusplus
}
#endif

#endif

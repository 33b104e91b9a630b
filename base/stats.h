/* stats.h: running statistics of a stream of samples (force components,
 * dexel deviations, TCP errors): one accumulator for every summary the
 * stages write.  Inline: it runs once per step or per dexel end. */
#ifndef FM_STATS_H
#define FM_STATS_H

#include <math.h>

typedef struct fm_acc {
    long n;
    double sum, sq;           /* sum and sum of squares        */
    double min, max, max_abs; /* extremes (valid when n > 0)   */
} fm_acc;

/* one sample into the sums */
static inline void fm_acc_add(fm_acc *a, double v)
{
    if (a->n == 0 || v < a->min)
        a->min = v;
    if (a->n == 0 || v > a->max)
        a->max = v;
    if (fabs(v) > a->max_abs)
        a->max_abs = fabs(v);
    a->sum += v;
    a->sq += v * v;
    a->n++;
}

/* mean and root mean square, 0 without samples */
static inline double fm_acc_mean(const fm_acc *a)
{
    return a->n ? a->sum / a->n : 0;
}

static inline double fm_acc_rms(const fm_acc *a)
{
    return a->n ? sqrt(a->sq / a->n) : 0;
}

#endif

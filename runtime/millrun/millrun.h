/* millrun.h: a job milled by an ideally stiff machine (the tool follows
 * the path exactly), and the ideal workpiece it is compared with.  The
 * robot simulation (sim/) replaces this driver; both read jobs through
 * job/job.h.
 */
#ifndef FM_MILLRUN_H
#define FM_MILLRUN_H

#include "job/job.h"

typedef struct fm_axis_stats {
    double mean, rms, min, max;
} fm_axis_stats;

typedef struct fm_run {
    fm_stock *stock;   /* machined workpiece (owned)       */
    fm_stock *ideal;   /* block minus nominal swept volume */
    long steps;
    double dt, duration;
    double vol_block, vol_removed, vol_ideal_removed; /* m^3 */
    double expected;   /* a_p a_e L of a single straight pass, or NaN */
    double ap, ae, len;
    fm_axis_stats force[3];     /* over every step */
    fm_axis_stats force_cut[3]; /* over the steps with an engaged tooth */
    long steps_cut;
    double t_first_cut, t_last_cut;
    double secs_mill, secs_ideal;
} fm_run;

/* called once per step (forces.csv); may be NULL */
typedef void (*fm_run_step_fn)(void *ctx, double t, double phi,
                               const fm_mill_out *o);

/* mill j into r (fm_run_free releases it); progress (may be NULL) hears
 * of the steps as stage "mill".  FM_OK, or FM_FAIL / FM_BADINPUT and err */
int fm_job_run(const fm_job *j, fm_run *r, fm_run_step_fn fn, void *ctx,
               const fm_progress *progress, fm_error *err);
void fm_run_free(fm_run *r);

#endif

/* millrun.c: a job milled by an ideally stiff machine (the tool follows
 * the path plus the optional offset exactly), and the ideal workpiece */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "base/stats.h"
#include "job/job.h"
#include "millrun/millrun.h"

//---- statistics ----

// mean, rms, min, max of the samples
static fm_axis_stats acc_done(const fm_acc *a)
{
    fm_axis_stats s = {0, 0, 0, 0};
    if (a->n > 0) {
        s.mean = fm_acc_mean(a);
        s.rms = fm_acc_rms(a);
        s.min = a->min;
        s.max = a->max;
    }
    return s;
}

//---- geometry of the nominal path ----

// length of [a0, a1] inside [b0, b1]
static double overlap(double a0, double a1, double b0, double b1)
{
    double lo = fmax(a0, b0), hi = fmin(a1, b1);
    return hi > lo ? hi - lo : 0;
}

// a_p a_e L when the path cuts with one straight move along a stock axis
// at constant height that crosses the whole block; NaN otherwise
static void expected_volume(const fm_job *j, fm_run *r)
{
    r->expected = r->ap = r->ae = r->len = NAN;
    const double *from = j->path.start, *a = NULL, *b = NULL;
    int cuts = 0;
    for (int i = 0; i < j->path.n; i++) {
        if (!j->path.move[i].rapid) {
            a = from;
            b = j->path.move[i].to;
            cuts++;
        }
        from = j->path.move[i].to;
    }
    if (cuts != 1 || a[2] != b[2])
        return;
    int k = a[0] != b[0] ? 0 : 1, p = 1 - k;
    if (a[p] != b[p])
        return;
    double R = j->mill.tool.diameter / 2;
    const double *lo = j->stock_lo, *hi = j->stock_hi;
    if (fmin(a[k], b[k]) > lo[k] - R || fmax(a[k], b[k]) < hi[k] + R)
        return;
    r->ap = overlap(a[2], a[2] + j->mill.tool.flute_len, lo[2], hi[2]);
    r->ae = overlap(a[p] - R, a[p] + R, lo[p], hi[p]);
    r->len = hi[k] - lo[k];
    r->expected = r->ap * r->ae * r->len;
}

//---- the run ----

// the ideal workpiece, then the pass step by step on the real one
int fm_job_run(const fm_job *j, fm_run *r, fm_run_step_fn fn, void *ctx,
               const fm_progress *progress, fm_error *err)
{
    memset(r, 0, sizeof *r);
    double t0 = fm_now();
    r->stock = fm_stock_block(j->stock_lo, j->stock_hi, j->spacing, err);
    if (!r->stock)
        return fm_error_code(err);
    r->ideal = fm_stock_copy(r->stock);
    if (!r->ideal) {
        fm_error_set(err, FM_FAIL, "out of memory for the ideal workpiece");
        return FM_FAIL;
    }
    r->vol_block = fm_stock_volume(r->stock);
    fm_job_cut_ideal(j, r->ideal);
    r->vol_ideal_removed = r->vol_block - fm_stock_volume(r->ideal);
    expected_volume(j, r);
    double t1 = fm_now();
    r->secs_ideal = t1 - t0;

    double omega = fm_job_omega(j);
    r->dt = j->step / omega;
    r->duration = fm_path_duration(&j->path);
    if (!(r->duration / r->dt < 1e9)) {
        fm_error_set(err, FM_BADINPUT, "%s: the path takes %.3g s, more "
                     "than 10^9 time steps", j->file, r->duration);
        return FM_BADINPUT;
    }
    r->steps = (long)floor(r->duration / r->dt) + 1;
    fm_mill *m = fm_mill_new(&j->mill, r->stock, err);
    if (!m)
        return fm_error_code(err);
    fm_path_cursor cur;
    fm_path_cursor_init(&cur, &j->path);
    fm_acc all[3] = {{0}}, cut[3] = {{0}};
    long report = r->steps / 50 + 1;
    for (long i = 0; i < r->steps; i++) {
        double t = i * r->dt, phi = i * j->step, x[3], pose[12];
        fm_path_at(&cur, t, x);
        for (int k = 0; k < 3; k++)
            x[k] += j->offset[k];
        fm_job_pose(x, pose);
        fm_mill_out o;
        if (fm_mill_step(m, pose, phi, &o)) {
            fm_mill_free(m);
            fm_error_set(err, FM_FAIL, "out of memory while milling (step "
                         "%ld of %ld)", i + 1, r->steps);
            return FM_FAIL;
        }
        for (int k = 0; k < 3; k++)
            fm_acc_add(&all[k], o.force[k]);
        if (o.engaged) {
            for (int k = 0; k < 3; k++)
                fm_acc_add(&cut[k], o.force[k]);
            if (!r->steps_cut)
                r->t_first_cut = t;
            r->t_last_cut = t;
            r->steps_cut++;
        }
        if (fn)
            fn(ctx, t, phi, &o);
        if (i % report == 0 || i == r->steps - 1)
            fm_progress_report(progress, "mill", i + 1, r->steps);
    }
    int finished = fm_mill_finish(m);
    fm_mill_free(m);
    for (int k = 0; k < 3; k++) {
        r->force[k] = acc_done(&all[k]);
        r->force_cut[k] = acc_done(&cut[k]);
    }
    r->vol_removed = r->vol_block - fm_stock_volume(r->stock);
    r->secs_mill = fm_now() - t1;
    if (finished || !fm_stock_ok(r->stock) || !fm_stock_ok(r->ideal)) {
        fm_error_set(err, FM_FAIL, "out of memory while cutting the stock");
        return FM_FAIL;
    }
    return FM_OK;
}

// release the workpieces of a run
void fm_run_free(fm_run *r)
{
    fm_stock_free(r->stock);
    fm_stock_free(r->ideal);
    r->stock = r->ideal = NULL;
}

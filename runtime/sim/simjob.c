/* simjob.c: the robot sections of a job file (docs/job-format.md).
 *
 *   robot:      {model, pose, task, backend, params}
 *   controller: {drive, kp, kd, period}
 *   integrator: {rtol, atol_q, atol_v, accel, equilibrium}
 *
 * Units as the rest of the job: mm, deg, mm/s^2; gains in 1/s^2 and 1/s,
 * the sample period in ms.  Every value is checked where it is read, with
 * its file:line:col.
 */
#include <math.h>
#include <string.h>

#include "base/yamlin.h"
#include "sim/simjob.h"

static const char *const robot_keys[] = {"model", "pose", "task", "backend",
                                         "params", NULL};
static const char *const ctrl_keys[] = {"drive", "kp", "kd", "period", NULL};
static const char *const integ_keys[] = {"rtol", "atol_q", "atol_v",
                                         "accel", "equilibrium", NULL};
static const char *const extra[] = {"robot", "controller", "integrator",
                                    "compensation", NULL};

// task: a list of component names
static int read_task(fm_ydoc *d, yaml_node_t *n, fm_simjob *sj,
                     fm_error *err)
{
    static const char *const comp[] = {"x", "y", "z", "rx", "ry", "rz",
                                       NULL};
    if (!fm_yis_seq(n) || fm_yseq_len(n) < 1 || fm_yseq_len(n) > 6)
        return fm_yerr(d, n, err, "task: a list of 1 to 6 of x, y, z, rx, "
                       "ry, rz");
    sj->task.n = fm_yseq_len(n);
    for (int i = 0; i < sj->task.n; i++) {
        yaml_node_t *c = fm_yseq_at(d, n, i);
        if (fm_yenum(d, c, comp, &sj->task.row[i], err))
            return FM_BADINPUT;
        for (int j = 0; j < i; j++)
            if (sj->task.row[j] == sj->task.row[i])
                return fm_yerr(d, c, err, "task: '%s' twice",
                               comp[sj->task.row[i]]);
    }
    sj->task_given = 1;
    return FM_OK;
}

// a gain: one number >= 0 for every DOF, or a list of them
static int read_gain(fm_ydoc *d, yaml_node_t *n, double *g, int *count,
                     fm_error *err)
{
    int len = fm_yis_seq(n) ? fm_yseq_len(n) : 1;
    if (len < 1 || len > FM_SIM_MAXACT)
        return fm_yerr(d, n, err, "a gain: a number or a list of 1 to %d",
                       FM_SIM_MAXACT);
    if (*count && *count != len)
        return fm_yerr(d, n, err, "kp and kd must have the same length");
    for (int i = 0; i < len; i++) {
        yaml_node_t *v = fm_yis_seq(n) ? fm_yseq_at(d, n, i) : n;
        if (fm_ynum_range(d, v, 0, 1e12, &g[i], err))
            return FM_BADINPUT;
    }
    *count = len;
    return FM_OK;
}

static int read_robot(fm_ydoc *d, yaml_node_t *n, fm_simjob *sj,
                      fm_error *err)
{
    char rel[1024];
    yaml_node_t *v;
    if (fm_ymap_check(d, n, robot_keys, err) ||
        !(v = fm_ymap_need(d, n, "model", err)) ||
        fm_ystr(d, v, rel, sizeof rel, err))
        return FM_BADINPUT;
    if (fm_ypath_rel(d, rel, sj->model_file, sizeof sj->model_file))
        return fm_yerr(d, v, err, "model path too long");
    if ((v = fm_ymap_get(d, n, "pose")) &&
        fm_yident(d, v, sj->pose, sizeof sj->pose, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "task")) && read_task(d, v, sj, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "backend"))) {
        static const char *const b[] = {"tcc", "cc", NULL};
        int k;
        if (fm_yenum(d, v, b, &k, err))
            return FM_BADINPUT;
        sj->backend = k ? FM_BACKEND_CC : FM_BACKEND_TCC;
    }
    if ((v = fm_ymap_get(d, n, "params"))) {
        if (!fm_yis_map(v))
            return fm_yerr(d, v, err, "params: a mapping NAME: value");
        int len = fm_ymap_len(v);
        if (len > FM_SIM_MAXPARAM)
            return fm_yerr(d, v, err, "params: at most %d", FM_SIM_MAXPARAM);
        for (int i = 0; i < len; i++) {
            yaml_node_t *key = fm_ymap_key_at(d, v, i);
            if (fm_yident(d, key, sj->param_name[i], FM_NAME_MAX, err) ||
                fm_ynum(d, fm_ymap_val_at(d, v, i), &sj->param_value[i],
                        err))
                return FM_BADINPUT;
            sj->param_line[i] = fm_yline(key);
            sj->param_col[i] = fm_ycol(key);
        }
        sj->nparam = len;
    }
    return FM_OK;
}

static int read_ctrl(fm_ydoc *d, yaml_node_t *n, fm_simjob *sj,
                     fm_error *err)
{
    static const char *const drives[] = {"computed-torque", "prescribed",
                                         NULL};
    yaml_node_t *v;
    int k;
    if (fm_ymap_check(d, n, ctrl_keys, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "drive"))) {
        if (fm_yenum(d, v, drives, &k, err))
            return FM_BADINPUT;
        sj->drive = k ? FM_DRIVE_PRESCRIBED : FM_DRIVE_TORQUE;
    }
    if (sj->drive == FM_DRIVE_TORQUE) {
        int count = 0;
        if (!(v = fm_ymap_need(d, n, "kp", err)) ||
            read_gain(d, v, sj->kp, &count, err) ||
            !(v = fm_ymap_need(d, n, "kd", err)) ||
            read_gain(d, v, sj->kd, &count, err))
            return FM_BADINPUT;
        sj->ngain = count;
    }
    if ((v = fm_ymap_get(d, n, "period"))) {
        if (fm_ynum_range(d, v, 0, 1000, &sj->period, err))
            return FM_BADINPUT;
        sj->period *= 1e-3;
    }
    return FM_OK;
}

static int read_integ(fm_ydoc *d, yaml_node_t *n, fm_simjob *sj,
                      fm_error *err)
{
    yaml_node_t *v;
    if (fm_ymap_check(d, n, integ_keys, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "rtol")) &&
        fm_ynum_range(d, v, 1e-14, 1e-2, &sj->rtol, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "atol_q")) &&
        fm_ynum_range(d, v, 1e-16, 1e-3, &sj->atol_q, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "atol_v")) &&
        fm_ynum_range(d, v, 1e-16, 1, &sj->atol_v, err))
        return FM_BADINPUT;
    if ((v = fm_ymap_get(d, n, "accel"))) {
        if (fm_ynum_range(d, v, 1, 1e7, &sj->accel, err))
            return FM_BADINPUT;
        sj->accel *= 1e-3;
    }
    if ((v = fm_ymap_get(d, n, "equilibrium")) &&
        fm_ybool(d, v, &sj->equilibrium, err))
        return FM_BADINPUT;
    return FM_OK;
}

int fm_simjob_load(fm_simjob *sj, const char *file, fm_error *err)
{
    memset(sj, 0, sizeof *sj);
    sj->backend = FM_BACKEND_CC;
    sj->drive = FM_DRIVE_TORQUE;
    // measured on the TX200 pass: against 1e-6 / 1e-10 / 1e-7 the
    // deviation is the same to 4 digits, for 2x fewer IDA steps
    sj->rtol = 1e-5;
    sj->atol_q = 1e-9;
    sj->atol_v = 1e-6;
    sj->accel = 2.0; // 2000 mm/s^2: about 0.2 g
    sj->equilibrium = 1;
    int rc = fm_job_load(&sj->job, file, extra, err);
    if (rc != FM_OK)
        return rc;
    fm_ydoc d;
    if ((rc = fm_ydoc_load(&d, file, err)) != FM_OK) {
        fm_job_free(&sj->job);
        return rc;
    }
    yaml_node_t *root = fm_ydoc_root(&d), *n;
    rc = FM_OK;
    if (!(n = fm_ymap_need(&d, root, "robot", err)) ||
        read_robot(&d, n, sj, err))
        rc = FM_BADINPUT;
    else if (!(n = fm_ymap_need(&d, root, "controller", err)) ||
             read_ctrl(&d, n, sj, err))
        rc = FM_BADINPUT;
    else if ((n = fm_ymap_get(&d, root, "integrator")) &&
             read_integ(&d, n, sj, err))
        rc = FM_BADINPUT;
    fm_ydoc_free(&d);
    if (rc != FM_OK)
        fm_job_free(&sj->job);
    return rc;
}

void fm_simjob_free(fm_simjob *sj)
{
    fm_job_free(&sj->job);
}

/* run.c: one simulated pass of a robot milling job, and its machining
 * error (the virtual machining run of paper Fig. 1, which the
 * compensation repeats).
 *
 * The nodes come from the job's path (feeds, acceleration ramps; traj/)
 * at the orientation of the job's named pose, or from the caller.  The
 * error of a step is the simulated TCP minus the target; "in matter"
 * means a tooth cut at that step, and the wall normal is the horizontal
 * direction, square to the feed, on whose side the ideal workpiece keeps
 * material: the machined wall.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "base/se3.h"
#include "base/stats.h"
#include "sim/simjob.h"

// max |v|, RMS and mean of the samples
static fm_stat acc_done(const fm_acc *a)
{
    fm_stat s = {a->max_abs, fm_acc_rms(a), fm_acc_mean(a), a->n};
    return s;
}

// parameters: the model's defaults, then the job's overrides
static int set_params(fm_simrun *r, fm_error *err)
{
    const fm_model *m = r->model;
    r->param = malloc((m->nparam + 1) * sizeof *r->param);
    if (!r->param) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    memcpy(r->param, m->param_default, m->nparam * sizeof *r->param);
    for (int i = 0; i < r->sj->nparam; i++) {
        int k = fm_model_param(m, r->sj->param_name[i]);
        if (k < 0) {
            fm_error_at(err, r->sj->job.file, r->sj->param_line[i],
                        r->sj->param_col[i], "model '%s' has no parameter "
                        "'%s'", m->name, r->sj->param_name[i]);
            return FM_BADINPUT;
        }
        r->param[k] = r->sj->param_value[i];
    }
    return FM_OK;
}

// the pose of the pass: IK start and TCP orientation; its tool axis must
// be the stock's z (the milling model cuts along the stock's z)
static int pose_of_pass(fm_simrun *r, fm_error *err)
{
    const fm_model *m = r->model;
    const fm_simjob *sj = r->sj;
    int k = sj->pose[0] ? fm_model_pose(m, sj->pose) : (m->npose ? 0 : -1);
    if (sj->pose[0] && k < 0) {
        fm_error_set(err, FM_BADINPUT, "%s: robot.pose: model '%s' has no "
                     "pose '%s'", sj->job.file, m->name, sj->pose);
        return FM_BADINPUT;
    }
    for (int i = 0; i < m->nact; i++)
        r->q_pose[i] = k >= 0 ? m->pose_q[k * m->nact + i] : 0;
    double pose[12], *w = malloc((m->rigid.nwork + 1) * sizeof *w);
    if (!w) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    m->rigid.fn[FM_TCP_POSE](r->q_pose, NULL, r->param, pose, w);
    free(w);
    memcpy(r->R_tcp, pose + 3, sizeof r->R_tcp);
    double Rpl[9];
    fm_so3_from_rpy(sj->job.placement + 3, Rpl);
    // TCP z (towards the tip) against the stock's -z
    double c = -(pose[5] * Rpl[2] + pose[8] * Rpl[5] + pose[11] * Rpl[8]);
    if (!(c > cos(1.0 * M_PI / 180))) {
        fm_error_set(err, FM_BADINPUT, "%s: the tool axis of pose '%s' is "
                     "%.1f deg from the stock's z axis: the milling model "
                     "cuts along the stock's z (turn the stock with "
                     "stock.placement)", sj->job.file,
                     k >= 0 ? m->pose_name[k] : "q = 0",
                     acos(fmax(-1, fmin(1, c))) * 180 / M_PI);
        return FM_BADINPUT;
    }
    return FM_OK;
}

int fm_simrun_init(fm_simrun *r, const fm_simjob *sj, const fm_model *m,
                   const fm_traj *traj, fm_error *err)
{
    memset(r, 0, sizeof *r);
    r->sj = sj;
    r->model = m;
    const fm_job *j = &sj->job;
    int rc;
    if ((rc = set_params(r, err)) || (rc = pose_of_pass(r, err)))
        goto fail;
    if (!sj->task_given && m->nact != 6) {
        fm_error_set(err, FM_BADINPUT, "%s: robot.task is required for a "
                     "robot with %d actuated DOFs (e.g. task: [x, y])",
                     j->file, m->nact);
        rc = FM_BADINPUT;
        goto fail;
    }
    if (sj->drive == FM_DRIVE_TORQUE && sj->ngain != 1 &&
        sj->ngain != m->nact) {
        fm_error_set(err, FM_BADINPUT, "%s: controller gains: %d values for "
                     "%d actuated DOFs", j->file, sj->ngain, m->nact);
        rc = FM_BADINPUT;
        goto fail;
    }
    double Rpl[9], Rtool[9];
    fm_so3_from_rpy(j->placement + 3, Rpl);
    fm_so3_tmul(Rpl, r->R_tcp, Rtool);
    if ((rc = fm_traj_from_path(&r->ideal_path, &j->path, j->placement, Rtool,
                                sj->accel, err)) != FM_OK ||
        (rc = fm_traj_copy(&r->traj, traj ? traj : &r->ideal_path, err)) != FM_OK)
        goto fail;
    r->t_end = r->traj.node[r->traj.n - 1].t;
    r->stock = fm_stock_block(j->stock_lo, j->stock_hi, j->spacing, err);
    if (!r->stock || !(r->ideal = fm_stock_copy(r->stock))) {
        fm_error_set(err, FM_FAIL, "out of memory (workpiece)");
        rc = FM_FAIL;
        goto fail;
    }
    fm_job_cut_ideal(j, r->ideal);
    r->restart_every = FM_SIMRUN_RESTART;
    return FM_OK;
fail:
    fm_simrun_free(r);
    return rc;
}

int fm_simrun_init_like(fm_simrun *r, const fm_simrun *proto,
                        const fm_traj *traj, fm_error *err)
{
    memset(r, 0, sizeof *r);
    const fm_model *m = proto->model;
    r->sj = proto->sj;
    r->model = m;
    memcpy(r->R_tcp, proto->R_tcp, sizeof r->R_tcp);
    memcpy(r->q_pose, proto->q_pose, sizeof r->q_pose);
    int rc = FM_FAIL;
    r->param = malloc((m->nparam + 1) * sizeof *r->param);
    if (!r->param) {
        fm_error_set(err, FM_FAIL, "out of memory");
        goto fail;
    }
    memcpy(r->param, proto->param, m->nparam * sizeof *r->param);
    if ((rc = fm_traj_copy(&r->ideal_path, &proto->ideal_path, err)) ||
        (rc = fm_traj_copy(&r->traj, traj ? traj : &proto->traj, err)))
        goto fail;
    r->t_end = r->traj.node[r->traj.n - 1].t;
    r->restart_every = proto->restart_every;
    // copy-on-write: the untouched block and the ideal workpiece are
    // shared until this run cuts (0.1 ms instead of cutting the ideal)
    if (!(r->stock = fm_stock_copy(proto->stock)) ||
        !(r->ideal = fm_stock_copy(proto->ideal))) {
        fm_error_set(err, FM_FAIL, "out of memory (workpiece)");
        rc = FM_FAIL;
        goto fail;
    }
    return FM_OK;
fail:
    fm_simrun_free(r);
    return rc;
}

void fm_simrun_free(fm_simrun *r)
{
    free(r->param);
    fm_traj_free(&r->traj);
    fm_traj_free(&r->ideal_path);
    fm_stock_free(r->stock);
    fm_stock_free(r->ideal);
    for (int i = 0; r->ckpt && i < r->nckpt_at; i++)
        fm_sim_free(r->ckpt[i]);
    free(r->ckpt);
    memset(r, 0, sizeof *r);
}

// the target: a sample of the nodes
static void target(void *ctx, double t, fm_target *x)
{
    fm_traj_sample(ctx, t, x);
}

// the ideal tool at a step, in the stock frame, and whether it is in
// matter; then the unit wall normal (base frame): square to the feed and
// to the tool axis, towards the side where the ideal workpiece keeps
// material; zero when neither side or both do (entry, slotting, rest)
static void ideal_step(const fm_simrun *r, const double Rpl[9],
                       const fm_traj_pt *x0, fm_simrun_step *st)
{
    const fm_job *j = &r->sj->job;
    double f[3], p[3], d[3], side[3], x[3], *nrm = st->normal;
    memset(nrm, 0, 3 * sizeof *nrm);
    for (int i = 0; i < 3; i++)
        d[i] = x0->p[i] - j->placement[i];
    fm_so3_tapply(Rpl, d, p);
    st->in_matter = fm_job_in_matter(j, p);
    fm_so3_tapply(Rpl, x0->pd, f);
    double fl = hypot(f[0], f[1]);
    if (!st->in_matter || fl <= 0)
        return;
    side[0] = -f[1] / fl, side[1] = f[0] / fl, side[2] = 0;
    double reach = j->mill.tool.diameter / 2 + 2 * j->spacing;
    int in[2];
    for (int s = 0; s < 2; s++) {
        double sg = s ? -1 : 1;
        for (int i = 0; i < 3; i++)
            x[i] = p[i] + sg * reach * side[i];
        x[2] += 0.5 * j->spacing; // just above the tip: inside the cut
        in[s] = fm_stock_inside(r->ideal, x);
    }
    if (in[0] == in[1])
        return;
    if (in[1])
        side[0] = -side[0], side[1] = -side[1];
    fm_so3_apply(Rpl, side, nrm);
}

// the simulation's configuration for run r
static void sim_cfg(const fm_simrun *r, double *kp, double *kd,
                    fm_sim_cfg *c)
{
    const fm_simjob *sj = r->sj;
    const fm_job *j = &sj->job;
    const fm_model *m = r->model;
    for (int i = 0; i < m->nact; i++) {
        kp[i] = sj->kp[sj->ngain > 1 ? i : 0];
        kd[i] = sj->kd[sj->ngain > 1 ? i : 0];
    }
    fm_sim_cfg_defaults(c);
    c->model = m;
    c->param = r->param;
    c->target = target;
    c->target_ctx = (void *)&r->traj;
    if (sj->task_given)
        c->task = sj->task;
    else
        c->task = (fm_task){6, {0, 1, 2, 3, 4, 5}};
    c->drive = sj->drive;
    c->kp = kp;
    c->kd = kd;
    c->period = sj->period;
    c->q_guess = r->q_pose;
    c->equilibrium = sj->equilibrium;
    c->omega = fm_job_omega(j);
    c->dt = fm_job_dt(j);
    c->t0 = r->traj.node[0].t;
    c->rtol = sj->rtol;
    c->atol_q = sj->atol_q;
    c->atol_v = sj->atol_v;
    c->mill_cfg = &j->mill;
    c->stock = r->stock;
    c->restart_every = r->restart_every;
    memcpy(c->placement, j->placement, sizeof c->placement);
}

// the steps of s from its current one to the end of the pass (or to the
// step after which *stop is set), each measured against the ideal path
// and handed to fn; checkpoints where r asks for them
static int run_steps(fm_simrun *r, fm_sim *s, fm_simrun_fn fn, void *ctx,
                     const fm_progress *progress, fm_error *err)
{
    const fm_job *j = &r->sj->job;
    double Rpl[9];
    fm_so3_from_rpy(j->placement + 3, Rpl);
    double dt = fm_job_dt(j);
    long nsteps = (long)ceil((r->t_end - r->traj.node[0].t) / dt - 1e-9);
    long report = nsteps / 100 + 1, k0 = fm_sim_steps(s);
    fm_acc an = {0}, a3 = {0};
    fm_sim_out o;
    int rc = FM_OK, next = 0;
    fm_sim_current(s, &o);
    fm_simrun_step st = {.o = &o};
    while (next < r->nckpt_at && r->ckpt_at[next] < k0)
        next++;
    for (long k = k0; k <= nsteps; k++) {
        if (k > k0 && (rc = fm_sim_step(s, &o, err)) != FM_OK)
            break;
        if (next < r->nckpt_at && r->ckpt_at[next] == k) {
            if (!(r->ckpt[next] = fm_sim_clone(s, err))) {
                rc = FM_FAIL;
                break;
            }
            next++;
        }
        fm_traj_pt x0;
        fm_traj_sample(&r->ideal_path, o.t, &x0);
        ideal_step(r, Rpl, &x0, &st);
        memcpy(st.ideal, x0.p, sizeof st.ideal);
        for (int i = 0; i < 3; i++)
            st.dev[i] = o.tcp[i] - x0.p[i];
        st.dev_n = fm_v3_dot(st.dev, st.normal);
        if (st.in_matter) {
            // along the normal only where there is a wall: a step with
            // none (entry, exit, slotting) has no normal deviation, and
            // zeros would bias the RMS and mean low
            if (st.normal[0] != 0 || st.normal[1] != 0 || st.normal[2] != 0)
                fm_acc_add(&an, st.dev_n);
            fm_acc_add(&a3, fm_v3_norm(st.dev));
            r->steps_cut++;
        }
        for (int i = 0; i < r->model->nact; i++)
            if (fabs(o.u[i]) > r->u_peak[i]) {
                r->u_peak[i] = fabs(o.u[i]);
                r->t_u_peak[i] = o.t;
            }
        st.k = k;
        if (fn)
            fn(ctx, r, &st);
        r->steps++;
        if (k % report == 0 || k == nsteps)
            fm_progress_report(progress, "simulate", k, nsteps);
        if (r->stop && *r->stop)
            break;
    }
    fm_sim_finish(s);
    fm_sim_get_stats(s, &r->st);
    r->dev_n = acc_done(&an);
    r->dev_3d = acc_done(&a3);
    return rc;
}

int fm_simrun_run(fm_simrun *r, fm_simrun_fn fn, void *ctx,
                  const fm_progress *progress, fm_error *err)
{
    double t0 = fm_now();
    double kp[FM_SIM_MAXACT], kd[FM_SIM_MAXACT];
    fm_sim_cfg c;
    sim_cfg(r, kp, kd, &c);
    if (r->nckpt_at > 0) {
        r->ckpt = calloc(r->nckpt_at, sizeof *r->ckpt);
        if (!r->ckpt) {
            fm_error_set(err, FM_FAIL, "out of memory (checkpoints)");
            return FM_FAIL;
        }
    }
    fm_sim *s = fm_sim_new(&c, err);
    if (!s)
        return err->code ? err->code : FM_FAIL;
    int rc = run_steps(r, s, fn, ctx, progress, err);
    fm_sim_free(s);
    r->secs = fm_now() - t0;
    return rc;
}

int fm_simrun_resume(fm_simrun *r, const fm_sim *ck, fm_simrun_fn fn,
                     void *ctx, fm_error *err)
{
    double t0 = fm_now();
    fm_sim *s = fm_sim_clone(ck, err);
    if (!s)
        return FM_FAIL;
    fm_sim_set_target(s, target, &r->traj);
    int rc = run_steps(r, s, fn, ctx, NULL, err);
    // the workpiece the resumed run cut replaces r's untouched copy
    fm_stock *cut = rc == FM_OK ? fm_stock_copy(fm_sim_stock(s)) : NULL;
    if (cut) {
        fm_stock_free(r->stock);
        r->stock = cut;
    }
    fm_sim_free(s);
    r->secs = fm_now() - t0;
    return rc;
}

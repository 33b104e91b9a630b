/* simjob.h: a milling job run by a robot (docs/job-format.md, sections
 * robot:, controller:, integrator:), and the whole simulated pass.
 *
 * fm_simjob is what the file says (checked as strictly as the milling
 * sections); fm_simrun is one simulation of it: the model it names, the
 * nodes of its path, the workpiece, and the statistics of the machining
 * error.  The compensation runs many fm_simrun on modified nodes.
 */
#ifndef FM_SIMJOB_H
#define FM_SIMJOB_H

#include "job/job.h"
#include "sim/sim.h"
#include "traj/traj.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FM_SIM_MAXPARAM 64

typedef struct fm_simjob {
    fm_job job;                    /* the milling sections              */
    char model_file[1024];
    char pose[FM_NAME_MAX];        /* named pose: IK start, orientation */
    fm_task task;
    int task_given;
    enum fm_backend backend;
    enum fm_drive drive;
    double kp[FM_SIM_MAXACT], kd[FM_SIM_MAXACT];
    int ngain;                     /* 1 (one value for all) or nact     */
    double period;                 /* s                                 */
    double rtol, atol_q, atol_v;
    double accel;                  /* feed ramp, m/s^2                  */
    int equilibrium;
    int nparam;                    /* parameter overrides               */
    char param_name[FM_SIM_MAXPARAM][FM_NAME_MAX];
    double param_value[FM_SIM_MAXPARAM];
    int param_line[FM_SIM_MAXPARAM], param_col[FM_SIM_MAXPARAM];
} fm_simjob;

int fm_simjob_load(fm_simjob *sj, const char *file, fm_error *err);
void fm_simjob_free(fm_simjob *sj);

/* statistics of one quantity over the steps in matter */
typedef struct fm_stat {
    double max, rms, mean;
    long n;
} fm_stat;

/* Every run restarts IDA every FM_SIMRUN_RESTART accepted steps (15 ms at
 * 1 deg and 11250 rpm), so that any run can be resumed from a checkpoint
 * and every replay of the same nodes (simulate --nodes, the compensation's
 * runs and outputs) gives the same bits.  It costs about 2% of a run. */
#define FM_SIMRUN_RESTART 1000

typedef struct fm_simrun {
    const fm_simjob *sj;      /* borrowed                               */
    const fm_model *model;    /* borrowed                               */
    double *param;            /* nparam: defaults + job/CLI overrides   */
    fm_traj traj;             /* the path sent to the robot (owned)     */
    fm_traj ideal_path;       /* the job's path: the error's reference  */
    fm_stock *stock, *ideal;  /* machined and ideal workpieces (owned)  */
    double R_tcp[9];          /* TCP orientation of the pass, base frame */
    double q_pose[FM_SIM_MAXACT];
    double t_end;             /* end of the trajectory, s               */
    /* machining error of the steps in matter: along the wall normal
     * (positive: into the wall) and in 3D, m */
    fm_stat dev_n, dev_3d;
    /* per actuated joint: the largest |motor torque| of the steps run and
     * its time (N.m or N, s), for the model's effort limits */
    double u_peak[FM_SIM_MAXACT], t_u_peak[FM_SIM_MAXACT];
    long steps, steps_cut;
    double secs;
    fm_sim_stats st;
    /* checkpoints: IDA restarts every restart_every steps (fm_sim_cfg;
     * FM_SIMRUN_RESTART unless changed before the run), and a copy of the
     * simulation (fm_sim_clone) is kept at each of the nckpt_at step
     * indices ckpt_at (ascending, multiples of restart_every; borrowed,
     * set before the run) into ckpt[] (owned) */
    long restart_every;
    const long *ckpt_at;
    int nckpt_at;
    fm_sim **ckpt;
    /* may be set before the run: the run ends after the step at which
     * *stop becomes nonzero (the step callback sets it) */
    const int *stop;
} fm_simrun;

/* one accepted step as the error sees it */
typedef struct fm_simrun_step {
    const fm_sim_out *o;  /* the simulation's step                      */
    double ideal[3];      /* the job's path at t (base frame)           */
    double dev[3];        /* simulated TCP minus ideal, m               */
    double normal[3];     /* the wall normal, or 0 (base frame)         */
    double dev_n;         /* dev along the normal: > 0 into the wall     */
    int in_matter;        /* the ideal tool overlaps the block (gamma)  */
    long k;               /* the step's index (0: the start)            */
} fm_simrun_step;

/* per accepted step (timeseries.csv, the compensation's records) */
typedef void (*fm_simrun_fn)(void *ctx, const fm_simrun *r,
                             const fm_simrun_step *st);

/* prepare a run of sj on model m: parameters (defaults, then the job's
 * overrides), nodes, workpieces; traj (may be NULL) replaces the nodes
 * built from the job's path as the path sent to the robot (the
 * compensation's nodes); the error is always measured against the job's
 * own path */
int fm_simrun_init(fm_simrun *r, const fm_simjob *sj, const fm_model *m,
                   const fm_traj *traj, fm_error *err);
/* a run like proto (a run prepared by fm_simrun_init and not yet run):
 * its job, model and parameters, traj (NULL: proto's nodes) as the nodes,
 * and copy-on-write copies of its untouched workpieces, so that repeated
 * runs (the compensation) skip building the block and cutting the ideal
 * workpiece.  proto must outlive r and stay unrun; several threads may
 * copy it at once */
int fm_simrun_init_like(fm_simrun *r, const fm_simrun *proto,
                        const fm_traj *traj, fm_error *err);
/* simulate the whole pass; fn may be NULL */
int fm_simrun_run(fm_simrun *r, fm_simrun_fn fn, void *ctx,
                  const fm_progress *progress, fm_error *err);
/* continue from checkpoint ck (of a run like r, whose nodes agree with
 * r's up to the checkpoint's time) with r's nodes: fn sees the
 * checkpoint's step again, then the later ones, to the end (or r->stop).
 * r's statistics then cover those steps only, and r->stock becomes the
 * workpiece the run cut.  ck is not changed
 * (several threads may resume from it). */
int fm_simrun_resume(fm_simrun *r, const fm_sim *ck, fm_simrun_fn fn,
                     void *ctx, fm_error *err);
void fm_simrun_free(fm_simrun *r);

#ifdef __cplusplus
}
#endif

#endif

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

#define FM_SIM_MAXACT 48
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
    long steps, steps_cut;
    double secs;
    fm_sim_stats st;
} fm_simrun;

/* one accepted step as the error sees it */
typedef struct fm_simrun_step {
    const fm_sim_out *o;  /* the simulation's step                      */
    double ideal[3];      /* the job's path at t (base frame)           */
    double dev[3];        /* simulated TCP minus ideal, m               */
    double normal[3];     /* the wall normal, or 0 (base frame)         */
    double dev_n;         /* dev along the normal: > 0 into the wall     */
    int in_matter;        /* the ideal tool overlaps the block (gamma)  */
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
/* simulate the whole pass; fn may be NULL */
int fm_simrun_run(fm_simrun *r, fm_simrun_fn fn, void *ctx,
                  const fm_progress *progress, fm_error *err);
void fm_simrun_free(fm_simrun *r);

#ifdef __cplusplus
}
#endif

#endif

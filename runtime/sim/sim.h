/* sim.h: the coupled simulation, the digital twin of paper Fig. 1.
 *
 * The flexible robot (fm_model.flex) is driven by the inverse-dynamics
 * controller built on the rigid model (ctrl/), fed by second-order inverse
 * kinematics of a Cartesian target, and mills a dexel workpiece (mill/):
 *   M(q) qdd + h = F_gravity + F_spring + B u + J_tcp^T W_cut.
 * SUNDIALS' IDA integrates the residual form of these equations (M is only
 * multiplied, never inverted), with a linear solver that knows their
 * structure: its Newton matrix reduces to the SPD system
 * (cj^2 M + cj D + K) x = b, factored once and reused over many steps.
 * The cutting wrench is evaluated at every accepted step (one step of
 * spindle rotation, default 1 degree) at the actual deflected TCP pose, and
 * held over the next step; the workpiece is cut only at accepted steps.
 * docs/simulation.md has the equations, the choices and their figures.
 *
 * Model/data split: fm_sim_cfg and everything it points to are constant
 * during a run (borrowed); fm_sim is the mutable state of one run, one per
 * thread.
 */
#ifndef FM_SIM_H
#define FM_SIM_H

#include "ctrl/ctrl.h"
#include "flexmill.h"
#include "mill/mill.h"

#ifdef __cplusplus
extern "C" {
#endif

/* how the actuated DOFs move */
enum fm_drive {
    FM_DRIVE_TORQUE,    /* computed torque on the rigid model (the paper) */
    FM_DRIVE_PRESCRIBED /* kinematically: q_a = the IK target exactly     */
};

/* the Cartesian target at time t (base frame) */
typedef void (*fm_target_fn)(void *ctx, double t, fm_target *x);

/* actuated DOFs a simulation takes at most */
#define FM_SIM_MAXACT 48

typedef struct fm_sim_cfg {
    const fm_model *model;
    const double *param;     /* nparam                                     */
    fm_target_fn target;
    void *target_ctx;
    fm_task task;
    enum fm_drive drive;
    const double *kp, *kd;   /* nact: FM_DRIVE_TORQUE gains (1/s^2, 1/s)    */
    double period;           /* controller sample period, s; 0: continuous */
    const double *q_guess;   /* nact: initial guess of the IK (a pose)     */
    int rigid_plant;         /* 1: the plant is the rigid model (checks)   */
    int equilibrium;         /* 1: start at static equilibrium             */
    int eq_wrench;           /* 1: ... with ext_wrench applied; 0: without,
                                so that the wrench is a step at t0         */
    double t0, dt;           /* start time; accepted step, s               */
    double rtol, atol_q, atol_v; /* IDA tolerances                         */
    double ext_wrench[6];    /* constant wrench on the TCP, base frame     */
    /* milling: NULL mill_cfg, no cutting */
    const fm_mill_cfg *mill_cfg;
    fm_stock *stock;         /* cut by the run (borrowed, mutable)          */
    double placement[6];     /* stock frame in the base frame: m, rad rpy  */
    double omega;            /* spindle speed, rad/s                       */
    /* restart IDA (IDAReInit, fresh Newton matrices) after every
     * restart_every accepted steps; 0: never.  A run is then a chain of
     * independent pieces, so that a checkpoint taken at a restart
     * (fm_sim_clone) continues exactly as the run itself does */
    long restart_every;
} fm_sim_cfg;

/* fill the defaults: torque drive, continuous control, rtol 1e-5, atol
 * 1e-9 m (rad) and 1e-6 m/s (rad/s), equilibrium start */
void fm_sim_cfg_defaults(fm_sim_cfg *c);

/* one accepted step */
typedef struct fm_sim_out {
    double t, phi;         /* time, spindle angle                        */
    fm_target target;      /* the Cartesian target                       */
    double tcp[12];        /* simulated TCP pose (FM_TCP_POSE layout)    */
    const double *q, *qd;  /* ndof of the plant (valid until next step)  */
    const double *qt;      /* nact: IK joint targets                     */
    const double *u;       /* nact: motor torques                        */
    double wrench[6];      /* cutting force and moment on the tool at the
                              TCP, base frame                            */
    int engaged;           /* teeth cutting                              */
} fm_sim_out;

typedef struct fm_sim_stats {
    long steps, ida_steps, res_evals, lsetups, lsolves, newton_iters;
    long err_fails, conv_fails, ik_calls;
    double secs_total, secs_dyn, secs_ls, secs_mill, secs_ik;
} fm_sim_stats;

typedef struct fm_sim fm_sim;

/* NULL and err when the configuration is bad or the start fails (IK of
 * the first target, equilibrium) */
fm_sim *fm_sim_new(const fm_sim_cfg *cfg, fm_error *err);
void fm_sim_free(fm_sim *s);

/* the state at the start (t0), before any step */
void fm_sim_current(fm_sim *s, fm_sim_out *out);
/* advance one accepted step dt; a failing integration reports the time,
 * the reason and the last state */
int fm_sim_step(fm_sim *s, fm_sim_out *out, fm_error *err);
/* finish the cut (material still pending) */
void fm_sim_finish(fm_sim *s);

void fm_sim_get_stats(const fm_sim *s, fm_sim_stats *st);

/* A checkpoint: a copy of s, which must stand at a restart (the last step
 * was a multiple of cfg.restart_every), that continues bit for bit as s
 * does.  It owns a copy-on-write copy of the workpiece (fm_sim_stock).
 * The parameters and the target context stay borrowed from s's cfg.
 * NULL and err on failure (out of memory, or not at a restart). */
fm_sim *fm_sim_clone(const fm_sim *s, fm_error *err);
/* replace the target (another set of nodes from the checkpoint on; the
 * path before it must be the same) */
void fm_sim_set_target(fm_sim *s, fm_target_fn fn, void *ctx);
/* accepted steps so far; whether the last one was a restart */
long fm_sim_steps(const fm_sim *s);
int fm_sim_at_restart(const fm_sim *s);
/* the state y = [q_f ; v_f] over the free DOFs (*len = 2 nf entries) */
const double *fm_sim_state(const fm_sim *s, int *len);
/* the workpiece the run cuts */
fm_stock *fm_sim_stock(const fm_sim *s);
/* the plant's DOF count, and whether it is the rigid model */
int fm_sim_ndof(const fm_sim *s);


#ifdef __cplusplus
}
#endif

#endif

/* ctrl.h: what the robot controller believes and does.
 *
 * Both pieces run on the RIGID model only (fm_model.rigid: the actuated
 * DOFs, flexibility frozen at zero), as a real controller does: it knows
 * nothing of the springs it is driving.
 *  - Second-order inverse kinematics: joint targets q_t, qd_t, qdd_t from a
 *    Cartesian target (p, v, a; R, w, dw) by Newton iterations on the
 *    generated TCP pose and Jacobian, then qd = J^-1 v and
 *    qdd = J^-1 (a - Jdot qd).
 *  - The inverse-dynamics (computed-torque) law
 *      u = M_r(q_a) (qdd_t + Kd (qd_t - qd_a) + Kp (q_t - q_a)) + h_r - F_g,r
 *    on the measured motor-side positions q_a, qd_a.
 * The task may be a subset of the six TCP components (a planar arm
 * controls x and y): the rows of J taken are listed in fm_task, and their
 * number must equal the number of actuated DOFs.
 */
#ifndef FM_CTRL_H
#define FM_CTRL_H

#include "flexmill.h"
#include "traj/traj.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the TCP components a robot controls: rows of the 6-vector
 * (vx vy vz wx wy wz, as FM_J_TCP) */
typedef struct fm_task {
    int n;
    int row[6];
} fm_task;

/* a Cartesian target is a trajectory sample (traj/traj.h): p, pd, pdd;
 * R, w, wd in the base frame */
typedef fm_traj_pt fm_target;

/* inverse kinematics of the rigid model; its own scratch space, one per
 * thread.  q holds the last solution: the warm start of the next call. */
typedef struct fm_ik {
    const fm_model *m;
    fm_task task;
    const double *p;   /* parameters (borrowed) */
    double *q;         /* nact: last solution */
    double *qd, *qdd;  /* nact: its rates (the next call's predictor)  */
    double t;          /* its time; the rates are valid if have_rates  */
    int have_rates;
    double *buf;       /* pose, J, Jdqd, LU, work */
    size_t nbuf;
    int *piv;
    double tol;        /* position error that ends Newton, m (rad)   */
    int maxit;
    double rcond_min;  /* below: near-singular, an error              */
    double anorm;      /* 1-norm of the last task Jacobian            */
    long newton;       /* iterations so far (statistics)              */
    long checks;       /* fm_ik_check calls so far                    */
} fm_ik;

/* p: the parameter vector (borrowed, nparam); q0: the initial guess (nact,
 * e.g. a named pose) */
int fm_ik_init(fm_ik *ik, const fm_model *m, const fm_task *task,
               const double *p, const double *q0, fm_error *err);
void fm_ik_free(fm_ik *ik);
/* the state of src (same model and task) into dst, both initialised:
 * dst then continues exactly as src would */
void fm_ik_copy(fm_ik *dst, const fm_ik *src);

/* joint targets for a Cartesian target at time t (t only labels errors):
 * unreachable targets (no convergence) and singular Jacobians are errors
 * naming t; fm_ik_check adds near-singularity and joint limits */
int fm_ik_solve(fm_ik *ik, const fm_target *x, double t, double *q,
                double *qd, double *qdd, fm_error *err);

/* the checks of the last solution (qd: its joint rates), cheap enough for
 * every accepted step but not for every residual: the joint position and
 * velocity limits at every call, the condition of the task Jacobian (its
 * LU is kept) at the first and then every FM_IK_COND_EVERY-th call;
 * errors (FM_BADINPUT: the path asks what the robot cannot do) name t */
int fm_ik_check(fm_ik *ik, const double *qd, double t, fm_error *err);

/* the condition estimate (LAPACK dgecon) costs as much as the rest of a
 * step's IK; a path approaching a singularity also trips the velocity
 * check, so a few steps' delay (0.24 ms at 1 deg and 11250 rpm) is safe */
#define FM_IK_COND_EVERY 16

/* the joint rate (rad/s or m/s) fm_ik_check refuses when the model gives
 * no velocity limit: far beyond any robot drive */
#define FM_IK_QD_GUARD 50.0

/* the orientation error log(R_t R^T) as a rotation vector (base frame) and
 * the position error, into e[6] = [p_t - p ; rot] */
void fm_ik_error(const double *pose, const fm_target *x, double e[6]);

//---- computed torque ----

typedef struct fm_ctrl {
    const fm_model *m;
    const double *p;   /* parameters (borrowed) */
    double *kp, *kd;   /* nact gains: 1/s^2 and 1/s                  */
    double *buf;       /* the kernels' work array                   */
} fm_ctrl;

int fm_ctrl_init(fm_ctrl *c, const fm_model *m, const double *p,
                 const double *kp, const double *kd, fm_error *err);
void fm_ctrl_free(fm_ctrl *c);

/* the motor torques u (nact, apart from the inputs) for targets q_t,
 * qd_t, qdd_t and measured q_a, qd_a (rigid DOF order); Mr (may be NULL)
 * receives M_r(q_a) */
void fm_ctrl_torque(fm_ctrl *c, const double *qt, const double *qdt,
                    const double *qddt, const double *qa, const double *qda,
                    double *u, double *Mr);

#ifdef __cplusplus
}
#endif

#endif

/* flexmill.h: the public API of flexmill.
 *
 * Data flow: a robot topology (YAML or imported URDF) goes through the
 * generator (generator/), which emits specialised C for the dynamics
 * (generated/); the runtime (runtime/) compiles that C in-process, then
 * simulates, mills and compensates.
 *
 * Conventions, as in MuJoCo:
 *  - fm_model is constant once loaded: sizes, names, parameters' defaults
 *    and the compiled kernels.  Several threads may share one model.
 *  - fm_data is the mutable state and scratch space of one evaluation or
 *    simulation; own one per thread.
 *  - Every failure is reported through fm_error; nothing prints or exits.
 */
#ifndef FLEXMILL_H
#define FLEXMILL_H

#include <stddef.h>

#define FM_VERSION "0.1.0"
#include "base/base.h"

#ifdef __cplusplus
extern "C" {
#endif

/*---- model ----*/

enum fm_backend {
    FM_BACKEND_TCC, /* in-memory compile with libtcc: instant, no compiler */
    FM_BACKEND_CC   /* system compiler, cached shared object: fastest     */
};

typedef struct fm_load_opts {
    enum fm_backend backend;
    const char *cache_dir; /* FM_BACKEND_CC; NULL: $XDG_CACHE_HOME/flexmill
                              or ~/.cache/flexmill */
    const fm_progress *progress; /* hears of FM_BACKEND_CC builds; NULL:
                                    silent (borrowed) */
} fm_load_opts;

typedef struct fm_model {
    char name[FM_NAME_MAX];
    int ndof;                       /* flexible model                    */
    int nact;                       /* actuated DOFs = rigid model's ndof */
    int nparam;
    char (*dof_name)[FM_NAME_MAX];  /* ndof                              */
    int *dof_actuated;              /* ndof: 1 actuated, 0 unactuated    */
    int *act_dof;                   /* nact: flexible index of rigid DOF i */
    int *dof_flex;                  /* ndof: enum fm_flex of each DOF    */
    /* ndof each: joint limits from the model file (rad or m, rad/s or
     * m/s, N.m or N); -INFINITY, INFINITY where a DOF has none (always
     * for the unactuated ones).  Data for the simulation: the kernels
     * ignore them */
    double *q_lo, *q_hi, *qd_max, *tau_max;
    char (*param_name)[FM_NAME_MAX];/* nparam                            */
    double *param_default;          /* nparam                            */
    /* what the topology knew beyond the kernels */
    int npose;
    char (*pose_name)[FM_NAME_MAX]; /* npose                             */
    double *pose_q;                 /* npose*nact: pose i's actuated q,
                                       rigid DOF order, row i            */
    char tcp_body[FM_NAME_MAX];     /* body carrying the TCP; "": base  */
    double tcp_xyz[3], tcp_rpy[3];  /* TCP frame in that body's frame;
                                       rpy fixed-axis roll, pitch, yaw   */
    double gravity[3];              /* m/s^2, base frame                 */
    fm_kernels flex;                /* all DOFs                          */
    fm_kernels rigid;               /* unactuated DOFs frozen at zero    */
    enum fm_backend backend;
    void *code[2];                  /* owned compiled code (flex, rigid) */
} fm_model;

/* Read a YAML model, generate its flexible and rigid code in-process and
 * compile it.  Returns NULL and fills err on failure. */
fm_model *fm_model_load(const char *yaml_path, const fm_load_opts *opts,
                        fm_error *err);
void fm_model_free(fm_model *m);

/* index of a parameter by name, or -1 */
int fm_model_param(const fm_model *m, const char *name);
/* index of a named pose, or -1 */
int fm_model_pose(const fm_model *m, const char *name);

/* the DOF count of a variant (ndof flexible, nact rigid), and the flexible
 * index of a variant's DOF i (rigid DOF i is the i-th actuated DOF) */
int fm_model_nq(const fm_model *m, int rigid);
int fm_model_dof(const fm_model *m, int rigid, int i);

/*---- data ----*/

/* The mutable state and scratch space of one thread, sized for both
 * variants of one model.  The flexible model (the plant) and the rigid one
 * (what the controller believes) have separate states, because they run
 * side by side: q, qd hold all ndof values of the flexible model; qr, qdr
 * the nact actuated ones, in rigid DOF order, of the rigid model. */
typedef struct fm_data {
    double *q, *qd;                /* ndof: flexible state                */
    double *qr, *qdr;              /* nact: rigid state                   */
    double *p;                     /* nparam, initialised to the defaults */
    double *work;                  /* the larger nwork of the two variants */
    double *out[FM_NQUANT];        /* one buffer per quantity             */
    double *mass_h;                /* fused [M | h]: ndof*ndof + ndof     */
} fm_data;

/* NULL and err (FM_FAIL) when out of memory */
fm_data *fm_data_new(const fm_model *m, fm_error *err);
void fm_data_free(fm_data *d);

/* evaluate quantity k of the flexible (rigid = 0) or rigid (rigid = 1)
 * model at its state in d (q, qd or qr, qdr) and d->p into d->out[k];
 * returns d->out[k] */
const double *fm_data_eval(const fm_model *m, fm_data *d, int rigid,
                           enum fm_quantity k);
/* the same at the given state (the variant's DOF count each; qd may be
 * NULL for quantities that do not use it), read in place, not copied */
const double *fm_data_eval_at(const fm_model *m, fm_data *d, int rigid,
                              enum fm_quantity k, const double *q,
                              const double *qd);
/* M and h in one call into d->mass_h = [M (n*n) | h (n)], n the variant's
 * DOF count: at d's state, or at the given one */
const double *fm_data_mass_h(const fm_model *m, fm_data *d, int rigid);
const double *fm_data_mass_h_at(const fm_model *m, fm_data *d, int rigid,
                                const double *q, const double *qd);

#ifdef __cplusplus
}
#endif

#endif

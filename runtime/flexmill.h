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
    int verbose;           /* progress on stderr */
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
    char (*param_name)[FM_NAME_MAX];/* nparam                            */
    double *param_default;          /* nparam                            */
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

/*---- data ----*/

/* The mutable state and scratch space of one thread, sized for both
 * variants of one model.  q and qd hold the variant being evaluated: all
 * ndof values for the flexible model, the nact actuated ones (in rigid
 * DOF order) for the rigid model. */
typedef struct fm_data {
    double *q, *qd;                /* ndof                                */
    double *p;                     /* nparam, initialised to the defaults */
    double *work;                  /* the larger nwork of the two variants */
    double *out[FM_NQUANT];        /* one buffer per quantity             */
} fm_data;

fm_data *fm_data_new(const fm_model *m);
void fm_data_free(fm_data *d);

/* evaluate quantity k of the flexible (rigid = 0) or rigid (rigid = 1)
 * model at d->q, d->qd, d->p into d->out[k]; returns d->out[k] */
const double *fm_data_eval(const fm_model *m, fm_data *d, int rigid,
                           enum fm_quantity k);

#ifdef __cplusplus
}
#endif

#endif

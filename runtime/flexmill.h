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
#define FM_NAME_MAX 64

/*---- errors ----*/

/* exit codes shared by every subcommand */
enum { FM_OK = 0, FM_FAIL = 1, FM_BADINPUT = 2 };

/* the first error wins; msg reads "file:line:col: what is wrong" whenever
 * the error has a place in an input file */
typedef struct fm_error {
    int code; /* FM_OK, FM_FAIL or FM_BADINPUT */
    char msg[1024];
} fm_error;

void fm_error_set(fm_error *e, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void fm_error_at(fm_error *e, const char *file, int line, int col,
                 const char *fmt, ...) __attribute__((format(printf, 5, 6)));

/*---- generated kernels ----*/

/* The quantities the generator emits, one C function each.  All share one
 * signature so that loaders, tests and benchmarks treat them alike:
 *   void PREFIX_NAME(const double *q, const double *qd, const double *p,
 *                    double *out, double *w);
 * q, qd: generalized positions and velocities (ndof); p: runtime
 * parameters (nparam); out: the result (size below); w: caller-provided
 * work array of nwork doubles.  Arguments a quantity does not use are
 * ignored and may be NULL.  Sign convention: M(q) qdd + h(q,qd) = F. */
enum fm_quantity {
    FM_MASS,      /* M, ndof*ndof row-major, symmetric                    */
    FM_H,         /* h(q,qd): Coriolis, centrifugal, gyroscopic (eq. 3)   */
    FM_F_GRAVITY, /* F_gravity(q) = -dV/dq (eq. 4)                       */
    FM_F_SPRING,  /* F_spring(q,qd) = -(k q + d qd) on unactuated DOFs    */
    FM_TCP_POSE,  /* 12: TCP position p[3], then rotation R[9] row-major  */
    FM_J_TCP,     /* 6*ndof row-major; rows vx vy vz wx wy wz, base frame */
    FM_JDQD_TCP,  /* 6: Jdot(q,qd) qd at the TCP                          */
    FM_COM,       /* 3*nbody: centre of mass of each body with mass       */
    FM_NQUANT
};

/* function-name suffix of each quantity ("mass", "h", ...) */
extern const char *const fm_quantity_name[FM_NQUANT];

typedef void (*fm_kernel)(const double *q, const double *qd, const double *p,
                          double *out, double *w);

/* operation counts of one generated function */
typedef struct fm_ops {
    long add;  /* additions and subtractions */
    long mul;  /* multiplications and negations */
    long div;
    long trig; /* sin and cos */
    long other;
} fm_ops;

/* one compiled variant of a model (flexible or rigid).  mass_h is
 * PREFIX_mass_h: M and h in one call, out = [M (ndof*ndof) | h (ndof)],
 * the same values as fn[FM_MASS] and fn[FM_H] for less work, because the
 * kinematics and the sin/cos they share are computed once (what a
 * simulator wants at every step) */
typedef struct fm_kernels {
    int ndof;
    int nbody; /* bodies with mass: rows of FM_COM */
    int nwork; /* doubles of work array that any kernel needs, mass_h too */
    int nout[FM_NQUANT];
    fm_kernel fn[FM_NQUANT];
    fm_ops ops[FM_NQUANT];
    fm_kernel mass_h;
    fm_ops mass_h_ops;
} fm_kernels;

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

#endif

/* base.h: the contracts below every stage.
 *
 * The error report every function fills, the exit codes, and the names and
 * signature of the generated kernels: what the generator promises and the
 * runtime relies on.  Every library of flexmill links the base layer
 * (base/); nothing here knows about robots, milling or files.
 */
#ifndef FM_BASE_H
#define FM_BASE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FM_NAME_MAX 64

/*---- errors ----*/

/* exit codes shared by every subcommand */
enum { FM_OK = 0, FM_FAIL = 1, FM_BADINPUT = 2 };

/* Return codes: every function of the library API that can fail returns
 * FM_OK (0), FM_FAIL (out of memory, a failing system call or compiler) or
 * FM_BADINPUT (malformed or inconsistent input), never -1, and fills the
 * fm_error it was given; functions returning a pointer return NULL instead.
 *
 * An fm_error holds the first failure of one operation: the first error
 * wins (it is the cause, later ones follow from it), so an error that is
 * already set is never overwritten.  Start each operation with a zeroed
 * fm_error ({0}) or call fm_error_reset to reuse one.  msg reads
 * "file:line:col: what is wrong" whenever the error has a place in an input
 * file.  One fm_error per thread: it is not shared. */
typedef struct fm_error {
    int code; /* FM_OK, FM_FAIL or FM_BADINPUT */
    char msg[1024];
} fm_error;

void fm_error_set(fm_error *e, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void fm_error_at(fm_error *e, const char *file, int line, int col,
                 const char *fmt, ...) __attribute__((format(printf, 5, 6)));
/* make e reusable for the next operation (an fm_error holds the first
 * failure of one operation; reset it before reusing it) */
void fm_error_reset(fm_error *e);
/* the code to return after a callee failed with e: e->code, or FM_FAIL
 * if nothing was recorded (e may be NULL) */
int fm_error_code(const fm_error *e);

/* the text of errno value errnum, thread-safe (strerror_r, GNU or XSI):
 * buf or a static string; FM_STRERROR gives it a buffer that lives to the
 * end of the enclosing block, for use in a message */
const char *fm_strerror(int errnum, char *buf, size_t size);
#define FM_STRERROR(errnum) fm_strerror((errnum), (char[160]){0}, 160)

/*---- progress ----*/

/* The library never prints: long operations (milling a job, compiling a
 * model, simulating, compensating) report progress through this callback,
 * called from the thread that runs the operation, and front-ends show it.
 * stage names what runs ("mill", "compiling X.c with cc"); done of total
 * units so far.  total > 1: a count of steps, done = total at the end;
 * total = 1: a one-off stage, reported at done = 0 (start) and 1 (end);
 * total = 0: a note, reported once. */
typedef void (*fm_progress_fn)(void *ctx, const char *stage, double done,
                               double total);

/* a callback and its context; fn NULL: no report */
typedef struct fm_progress {
    fm_progress_fn fn;
    void *ctx;
} fm_progress;

/* call p->fn if there is one (p may be NULL) */
static inline void fm_progress_report(const fm_progress *p, const char *stage,
                                      double done, double total)
{
    if (p && p->fn)
        p->fn(p->ctx, stage, done, total);
}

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
    /* PREFIX_tcp_pose_J: out = [tcp_pose (12) | J_tcp (6 ndof)], what they
     * share computed once (a simulator's accepted step wants both) */
    fm_kernel tcp_pose_J;
    fm_ops tcp_pose_J_ops;
    /* PREFIX_inverse: tau = M qdd + h - F_gravity in O(n) by Newton-Euler,
     * qdd in out on entry and tau on return (what a residual-form
     * integrator and a computed-torque controller need) */
    fm_kernel inverse;
    fm_ops inverse_ops;
    /* PREFIX_forward: qdd = M^-1 (tau - h + F_gravity) in O(n) by the
     * articulated-body algorithm, tau in out on entry and qdd on return;
     * NULL for a model with mimic joints or a DOF that moves no mass */
    fm_kernel forward;
    fm_ops forward_ops;
} fm_kernels;

#ifdef __cplusplus
}
#endif

#endif

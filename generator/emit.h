/* emit.h: expressions to readable C, through the files in templates/.
 *
 * One function per quantity.  Each is split into static chunks of at most
 * max_stmts statements, because gcc's register allocation is superlinear
 * on one huge basic block; temporaries that cross chunks live in the
 * caller's work array, which also bounds the stack.  Only <math.h> is
 * needed by the output.
 *
 * M, when fm_dyn has its composite-rigid-body form (crb_*), is S and F in
 * straight lines, then a loop over the ancestor pairs (emit_file.c): the
 * products are all alike, and expanded they are most of the code.
 *
 * One more function, PREFIX_mass_h, computes out = [M | h] from one plan
 * over the expressions of both (S and F, then the loop, for the crb
 * form): hash-consed subexpressions they share, sin/cos and rotations
 * first, are computed once.  It is not an fm_quantity, whose entries are
 * one quantity each.  PREFIX_tcp_pose_J does the same for the TCP pose
 * and its Jacobian, out = [tcp_pose | J_tcp].
 *
 * And PREFIX_inverse, the inverse dynamics tau = M(q) qdd + h(q,qd) -
 * F_gravity(q) by Newton-Euler (O(n), M never formed): qdd arrives in
 * out, which the function overwrites with tau.  The simulation's
 * residual and the controller need exactly this.  And PREFIX_forward,
 * qdd = M^-1 (tau - h + F_gravity) by the articulated-body algorithm
 * (O(n), M neither formed nor factored; tau in out on entry), for
 * explicit integrators; not for models with mimic joints.
 */
#ifndef FM_EMIT_H
#define FM_EMIT_H

#include "generator/dyn.h"

/* the kernels beyond the quantities, in the order they are emitted
 * (header comment above; docs/generated-code.md) */
enum fm_extra {
    FM_X_MASS_H,     /* [M | h] in one call                             */
    FM_X_TCP_POSE_J, /* [tcp_pose | J_tcp] in one call                  */
    FM_X_INVERSE,    /* M qdd + h - F_gravity, qdd in out               */
    FM_X_FORWARD,    /* M^-1 (tau - h + F_gravity), tau in out          */
    FM_NEXTRA
};
extern const char *const fm_extra_name[FM_NEXTRA]; /* "mass_h", ...    */

typedef struct fm_code_extra {
    int present;     /* emitted: inverse and forward need fm_dyn's inv and
                        fwd (forward: none with mimic joints or a singular
                        M), the others are always there               */
    int nout, nstmt, nchunk;
    fm_ops ops;
} fm_code_extra;

typedef struct fm_code {
    char prefix[FM_NAME_MAX + 8]; /* function prefix: model or model_rigid */
    char *c_src;                  /* owned, NUL-terminated                 */
    char *h_src;                  /* owned                                 */
    int ndof, nbody, nwork;
    int nout[FM_NQUANT];
    fm_ops ops[FM_NQUANT];
    int nstmt[FM_NQUANT];         /* statements emitted per function       */
    int nchunk[FM_NQUANT];        /* static chunks per function            */
    fm_code_extra extra[FM_NEXTRA]; /* the kernels beyond the quantities */
} fm_code;

typedef struct fm_emit_opts {
    int max_stmts;                /* per chunk; 0 = default (200)           */
    int expanded;                 /* M entry by entry even where fm_dyn has
                                     its loop form (crb_*): libtcc runs
                                     straight-line code faster than loops */
} fm_emit_opts;

/* print, as C statements like the generated code, everything one output
 * entry depends on, then the entry itself (`flexmill inspect`) */
int fm_emit_entry(const fm_dyn *d, enum fm_quantity q, int index, FILE *f);

/* the C of every kernel of d; t (may be NULL) names the DOFs and
 * parameters in the comments; opts may be NULL (the defaults) */
int fm_emit(const fm_topo *t, const fm_dyn *d, const char *prefix,
            const fm_emit_opts *opts, fm_code *out, fm_error *err);
void fm_code_free(fm_code *c);

/* the whole generator: topology -> code for the flexible (rigid = 0) or
 * the rigid (rigid = 1) model; prefix is t->name or t->name + "_rigid" */
int fm_generate(const fm_topo *t, int rigid, const fm_emit_opts *opts,
                fm_code *out, fm_error *err);

#endif

/* dyn.h: the symbolic formulations: a topology in, one expression per
 * output entry of every generated quantity out.
 *
 * Built with recursive formulations in the world (base) frame, never by
 * expanding closed forms: kinematics body by body, composite rigid bodies
 * for M (O(n*depth)), Newton-Euler with qdd = 0 for h (O(n)), subtree sums
 * for gravity (O(n)), the acceleration recursion for Jdot*qd, and
 * Newton-Euler with qdd and gravity for the inverse dynamics (O(n)), the
 * articulated-body algorithm for the forward dynamics (O(n)).
 */
#ifndef FM_DYN_H
#define FM_DYN_H

#include "generator/expr.h"
#include "generator/topo.h"

typedef struct fm_dyn {
    fm_expool *pool;            /* owned; all expressions below live here */
    int ndof;
    int nbody;                  /* bodies with mass (rows of FM_COM)      */
    int nout[FM_NQUANT];
    fm_ex *out[FM_NQUANT];      /* out[k][i]: entry i of quantity k; the
                                   layouts are those of enum fm_quantity */
    /* M in its structured (composite rigid body) form, which the emitter
     * prints as a loop: M_ij = M_ji = crb_S[6i..6i+5] . crb_F[6j..6j+5]
     * (angular parts first, summed as (a0 f0 + a1 f1 + a2 f2) + (l0 g0 +
     * l1 g1 + l2 g2)) for every ancestor i of j, i = j included, and 0
     * elsewhere; crb_arm[j] is then added to M_jj when it is not 0.  The
     * same values, entry by entry, are out[FM_MASS].  NULL: no such form */
    fm_ex *crb_S, *crb_F;       /* 6 per DOF                              */
    int *crb_parent;            /* DOF -> parent DOF, -1 for a root       */
    double *crb_arm;            /* DOF -> armature                        */
    /* the inverse dynamics M qdd + h - F_gravity, ndof entries, by
     * Newton-Euler with qdd (FM_EX_QDD) and gravity as a base acceleration:
     * the same values as the sum of the quantities, in O(n) */
    fm_ex *inv;
    /* the forward dynamics M^-1 (tau - h + F_gravity), ndof entries, by the
     * articulated-body algorithm, tau as FM_EX_QDD; NULL for a model with
     * mimic joints or a DOF that moves no mass */
    fm_ex *fwd;
} fm_dyn;

/* variables: q = FM_EX_Q 0..ndof-1, qd = FM_EX_QD, parameters = FM_EX_P in
 * the order of t->param */
int fm_dyn_build(const fm_topo *t, fm_dyn *d, fm_error *err);
void fm_dyn_free(fm_dyn *d);

#endif

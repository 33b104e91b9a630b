/* dyn.h: the symbolic formulations: a topology in, one expression per
 * output entry of every generated quantity out.
 *
 * Built with recursive formulations in the world (base) frame, never by
 * expanding closed forms: kinematics body by body, composite rigid bodies
 * for M (O(n*depth)), Newton-Euler with qdd = 0 for h (O(n)), subtree sums
 * for gravity (O(n)), the acceleration recursion for Jdot*qd.
 */
#ifndef FM_DYN_H
#define FM_DYN_H

#include "expr.h"
#include "topo.h"

typedef struct fm_dyn {
    fm_expool *pool;            /* owned; all expressions below live here */
    int ndof;
    int nbody;                  /* bodies with mass (rows of FM_COM)      */
    int nout[FM_NQUANT];
    fm_ex *out[FM_NQUANT];      /* out[k][i]: entry i of quantity k; the
                                   layouts are those of enum fm_quantity */
} fm_dyn;

/* variables: q = FM_EX_Q 0..ndof-1, qd = FM_EX_QD, parameters = FM_EX_P in
 * the order of t->param */
int fm_dyn_build(const fm_topo *t, fm_dyn *d, fm_error *err);
void fm_dyn_free(fm_dyn *d);

#endif

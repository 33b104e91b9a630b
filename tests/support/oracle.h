/* oracle.h: a plain numeric reference for the generated quantities.
 *
 * Straight from the definitions, in double, O(n^3), with no shared code
 * with the generator: forward kinematics by 4x4 products, body Jacobians,
 * M by eq. (2), h by eq. (3) with an analytic Jdot, gravity by eq. (4),
 * the TCP pose, J and Jdot*qd.  Layouts are those of enum fm_quantity.
 */
#ifndef FM_ORACLE_H
#define FM_ORACLE_H

#include "generator/topo.h"

typedef struct fm_oracle {
    int ndof, nbody;              /* nbody: bodies with mass (FM_COM rows) */
    int nout[FM_NQUANT];
    double *out[FM_NQUANT];       /* owned, filled by fm_oracle_eval      */
    double (*T)[16];              /* world pose of every body, row-major  */
    double tcp[16];               /* world pose of the TCP                */
} fm_oracle;

/* size the outputs for t; 0 on success */
int fm_oracle_init(fm_oracle *o, const fm_topo *t);
/* every quantity at (q, qd, p); p NULL means the parameters' defaults */
void fm_oracle_eval(fm_oracle *o, const fm_topo *t, const double *q,
                    const double *qd, const double *p);
void fm_oracle_free(fm_oracle *o);

#endif

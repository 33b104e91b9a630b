/* expr.h: the symbolic engine, an expression DAG with hash-consing.
 *
 * Every node lives in a pool and is named by an index (fm_ex).  Building a
 * node that already exists returns the existing index, so identical
 * subexpressions are one node from the start, and equality of expressions
 * is equality of indices.  Constructors fold constants, prune 0 and +-1 and
 * order commutative operands canonically, so the DAG never holds x*1,
 * x+0, 0*x, -(-x) or 2*3.
 */
#ifndef FM_EXPR_H
#define FM_EXPR_H

#include <stdint.h>
#include <stdio.h>
#include "base/base.h"

typedef int32_t fm_ex;

enum fm_exop {
    FM_EX_CONST,
    FM_EX_Q,    /* generalized position q[i]     */
    FM_EX_QD,   /* velocity qd[i]                */
    FM_EX_QDD,  /* acceleration qdd[i] (for d/dt) */
    FM_EX_P,    /* runtime parameter p[i]        */
    FM_EX_ADD,
    FM_EX_MUL,
    FM_EX_NEG,
    FM_EX_DIV,
    FM_EX_SIN,
    FM_EX_COS,
    FM_EX_SQRT
};

typedef struct fm_exnode {
    enum fm_exop op;
    fm_ex a, b;        /* operands (b = -1 for unary)     */
    int32_t var;       /* variable index for Q/QD/QDD/P   */
    double value;      /* FM_EX_CONST                     */
} fm_exnode;

typedef struct fm_expool fm_expool;

fm_expool *fm_ex_pool_new(void);
void fm_ex_pool_free(fm_expool *x);
/* NULL, or why the pool failed (out of memory, or an impossible variable):
 * failure is sticky, every constructor then returns node 0, and the pool's
 * expressions mean nothing; check once after building */
const char *fm_ex_pool_error(const fm_expool *x);
int fm_ex_count(const fm_expool *x);                 /* nodes in the pool */
const fm_exnode *fm_ex_node(const fm_expool *x, fm_ex e);

/* leaves */
fm_ex fm_ex_const(fm_expool *x, double v);
fm_ex fm_ex_var(fm_expool *x, enum fm_exop kind, int index); /* Q, QD, QDD, P */

/* constructors (fold, prune, canonical order, hash-cons) */
fm_ex fm_ex_add(fm_expool *x, fm_ex a, fm_ex b);
fm_ex fm_ex_sub(fm_expool *x, fm_ex a, fm_ex b);
fm_ex fm_ex_mul(fm_expool *x, fm_ex a, fm_ex b);
fm_ex fm_ex_div(fm_expool *x, fm_ex a, fm_ex b);
fm_ex fm_ex_neg(fm_expool *x, fm_ex a);
fm_ex fm_ex_sin(fm_expool *x, fm_ex a);
fm_ex fm_ex_cos(fm_expool *x, fm_ex a);
fm_ex fm_ex_sqrt(fm_expool *x, fm_ex a);

/* queries */
int fm_ex_is_const(const fm_expool *x, fm_ex e, double *v);
int fm_ex_is_zero(const fm_expool *x, fm_ex e);

/* calculus: partial derivative by one variable, and the total time
 * derivative d/dt through q (dq/dt = qd) and qd (dqd/dt = qdd) */
fm_ex fm_ex_diff(fm_expool *x, fm_ex e, enum fm_exop kind, int index);
fm_ex fm_ex_dt(fm_expool *x, fm_ex e);

/* substitute a constant for every variable of one kind and index
 * (used to freeze DOFs) */
fm_ex fm_ex_subst(fm_expool *x, fm_ex e, enum fm_exop kind, int index, double v);

/* numeric value, for tests and inspection; NULL arrays read as zero */
double fm_ex_eval(const fm_expool *x, fm_ex e, const double *q,
                  const double *qd, const double *qdd, const double *p);

/* evaluate many expressions sharing one memo (whole-model checks) */
void fm_ex_eval_many(const fm_expool *x, const fm_ex *e, int n,
                     const double *q, const double *qd, const double *qdd,
                     const double *p, double *out);

/* name hint for the emitter ("R2_11", "OM3_z"); the first hint wins.
 * Hints must be valid C identifiers made by the generator, never by input */
void fm_ex_hint(fm_expool *x, fm_ex e, const char *hint);
const char *fm_ex_hint_of(const fm_expool *x, fm_ex e); /* NULL if none */

/* infix, fully expanded, for `flexmill inspect` (small expressions) */
void fm_ex_print(const fm_expool *x, fm_ex e, FILE *f);

#endif

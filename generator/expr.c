/* expr.c: the expression pool: hash-consed nodes, folding constructors,
 * calculus and evaluation.
 *
 * Invariant: the operands of a node always have smaller indices than the
 * node itself (a node can only be built from existing ones).  Everything
 * that walks a DAG relies on it: a backward sweep over indices marks what
 * an expression needs, a forward sweep evaluates it, so nothing recurses
 * over the depth of an expression, which reaches thousands on long chains.
 *
 * Canonical forms kept by the constructors, so that equal expressions get
 * equal indices as often as cheaply possible:
 *  - ADD/MUL: a constant operand comes first, otherwise a <= b by index;
 *  - negations float up: MUL, DIV never hold a NEG operand or a negative
 *    constant, ADD never holds two NEG operands, so -x*y and x*(-y) meet;
 *  - constants are folded, chains c1*(c2*x) and c1+(c2+x) collapse;
 *  - -0.0 is stored as 0.0, so a constant's bits identify it.
 *
 * Failure is sticky: when memory runs out (or a caller asks for an
 * impossible variable) the pool records why, and from then on every
 * constructor returns node 0 without allocating.  The DAG stays well
 * formed, so the formulations run to their end unchanged, and the API
 * boundary (fm_dyn_build, the emitter) checks fm_ex_pool_error once.  Node
 * 0 always exists by then: the node array is allocated with the pool, and
 * failures need a node to be built (or make one, fail_with).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/num.h"
#include "generator/expr.h"

struct fm_expool {
    fm_exnode *node;
    int n, cap;
    int32_t *table;     /* open addressing: node index or -1; size tcap   */
    int tcap;           /* power of two, at least 2*n                     */
    int32_t *hint;      /* cap: offset of the hint in hints[], or -1      */
    char *hints;
    size_t nhints, caphints;
    /* scratch of the DAG maps (diff, dt, subst): per-node stamp and result,
     * valid for the current generation only, so nothing is cleared */
    uint32_t *stamp;
    fm_ex *memo;
    int scap;
    uint32_t gen;
    fm_ex *stack, *list;
    int stackcap, listcap;
    const char *error;  /* why the pool failed (static text), or NULL     */
};

//---- pool ----

// a new empty pool; NULL when out of memory
fm_expool *fm_ex_pool_new(void)
{
    fm_expool *x = calloc(1, sizeof *x);
    if (!x)
        return NULL;
    x->tcap = 1024;
    x->cap = 1024;
    x->table = malloc(x->tcap * sizeof *x->table);
    x->node = malloc(x->cap * sizeof *x->node);
    x->hint = malloc(x->cap * sizeof *x->hint);
    if (!x->table || !x->node || !x->hint) {
        fm_ex_pool_free(x);
        return NULL;
    }
    memset(x->table, 0xff, x->tcap * sizeof *x->table);
    return x;
}

// release a pool and everything in it
void fm_ex_pool_free(fm_expool *x)
{
    if (!x)
        return;
    free(x->node);
    free(x->table);
    free(x->hint);
    free(x->hints);
    free(x->stamp);
    free(x->memo);
    free(x->stack);
    free(x->list);
    free(x);
}

// nodes in the pool
int fm_ex_count(const fm_expool *x)
{
    return x->n;
}

// the node behind an index, NULL if out of range
const fm_exnode *fm_ex_node(const fm_expool *x, fm_ex e)
{
    return (e >= 0 && e < x->n) ? &x->node[e] : NULL;
}

// why the pool failed, or NULL
const char *fm_ex_pool_error(const fm_expool *x)
{
    return x->error;
}

// record the first failure; the node to return in place of a result
static fm_ex fail_with(fm_expool *x, const char *why)
{
    if (!x->error)
        x->error = why;
    if (x->n == 0) { // node 0 must exist: the array was allocated with x
        x->node[0] = (fm_exnode){FM_EX_CONST, -1, -1, -1, 0};
        x->hint[0] = -1;
        x->n = 1;
    }
    return 0;
}

static const char oom[] = "out of memory (expression pool)";

// realloc that records exhaustion in x and keeps p on failure; NULL then.
// Threading an out-of-memory state through every constructor would make
// the formulations unreadable: the failure is sticky instead
static void *xrealloc(fm_expool *x, void *p, size_t size)
{
    void *q = realloc(p, size ? size : 1);
    if (!q)
        fail_with(x, oom);
    return q;
}

//---- hash-consing ----

// bits of a double, for hashing and exact comparison
static uint64_t dbits(double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

// hash of a node's identity (op, operands, variable, constant bits)
static uint32_t node_hash(enum fm_exop op, fm_ex a, fm_ex b, int32_t var,
                          double value)
{
    uint64_t h = 0x9e3779b97f4a7c15ull * (uint64_t)(op + 1);
    h ^= (uint64_t)(uint32_t)a * 0xff51afd7ed558ccdull;
    h = (h << 31) | (h >> 33);
    h ^= (uint64_t)(uint32_t)b * 0xc4ceb9fe1a85ec53ull;
    h = (h << 29) | (h >> 35);
    h ^= (uint64_t)(uint32_t)var * 0x94d049bb133111ebull;
    h ^= dbits(value);
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    return (uint32_t)h;
}

// double the table and reinsert every node; on failure the old table
// stays (half full at most: intern never probes forever)
static void table_grow(fm_expool *x)
{
    int cap = x->tcap * 2;
    int32_t *t = xrealloc(x, NULL, cap * sizeof *t);
    if (!t)
        return;
    memset(t, 0xff, cap * sizeof *t);
    for (int i = 0; i < x->n; i++) {
        const fm_exnode *d = &x->node[i];
        uint32_t h = node_hash(d->op, d->a, d->b, d->var, d->value);
        int k = h & (cap - 1);
        while (t[k] >= 0)
            k = (k + 1) & (cap - 1);
        t[k] = i;
    }
    free(x->table);
    x->table = t;
    x->tcap = cap;
}

// the index of node (op, a, b, var, value), created if new
static fm_ex intern(fm_expool *x, enum fm_exop op, fm_ex a, fm_ex b,
                    int32_t var, double value)
{
    if (x->error)
        return 0;
    uint32_t h = node_hash(op, a, b, var, value);
    uint64_t vb = dbits(value);
    int k = h & (x->tcap - 1);
    for (; x->table[k] >= 0; k = (k + 1) & (x->tcap - 1)) {
        const fm_exnode *d = &x->node[x->table[k]];
        if (d->op == op && d->a == a && d->b == b && d->var == var &&
            dbits(d->value) == vb)
            return x->table[k];
    }
    if (x->n == x->cap) {
        int cap = 2 * x->cap;
        fm_exnode *node = xrealloc(x, x->node, cap * sizeof *x->node);
        if (node)
            x->node = node;
        int32_t *hint = node ? xrealloc(x, x->hint, cap * sizeof *x->hint)
                             : NULL;
        if (hint)
            x->hint = hint;
        if (!node || !hint || cap < 0)
            return fail_with(x, oom);
        x->cap = cap;
    }
    fm_ex e = x->n++;
    x->node[e] = (fm_exnode){op, a, b, var, value};
    x->hint[e] = -1;
    x->table[k] = e;
    if (2 * x->n > x->tcap)
        table_grow(x);
    return e;
}

//---- leaves ----

// the constant v
fm_ex fm_ex_const(fm_expool *x, double v)
{
    if (v == 0)
        v = 0; // -0.0 and 0.0 are one constant
    return intern(x, FM_EX_CONST, -1, -1, -1, v);
}

// the variable q[i], qd[i], qdd[i] or p[i]
fm_ex fm_ex_var(fm_expool *x, enum fm_exop kind, int index)
{
    if (kind < FM_EX_Q || kind > FM_EX_P || index < 0) // a generator bug
        return fail_with(x, "internal error: a variable of no kind or with "
                         "a negative index (fm_ex_var)");
    return intern(x, kind, -1, -1, index, 0);
}

//---- queries ----

// 1 and its value if e is a constant
int fm_ex_is_const(const fm_expool *x, fm_ex e, double *v)
{
    if (e < 0 || e >= x->n || x->node[e].op != FM_EX_CONST)
        return 0;
    if (v)
        *v = x->node[e].value;
    return 1;
}

// 1 if e is the constant 0
int fm_ex_is_zero(const fm_expool *x, fm_ex e)
{
    double v;
    return fm_ex_is_const(x, e, &v) && v == 0;
}

// the operator of e
static enum fm_exop op_of(const fm_expool *x, fm_ex e)
{
    return x->node[e].op;
}

//---- constructors ----

// -a
fm_ex fm_ex_neg(fm_expool *x, fm_ex a)
{
    const fm_exnode *d = &x->node[a];
    if (d->op == FM_EX_CONST)
        return fm_ex_const(x, -d->value);
    if (d->op == FM_EX_NEG)
        return d->a;
    return intern(x, FM_EX_NEG, a, -1, -1, 0);
}

// e as c * y with c a constant (1 when there is none; a negation flips it)
static fm_ex split_coef(const fm_expool *x, fm_ex e, double *c)
{
    double sign = 1;
    if (x->node[e].op == FM_EX_NEG) {
        sign = -1;
        e = x->node[e].a;
    }
    const fm_exnode *d = &x->node[e];
    if (d->op == FM_EX_MUL && x->node[d->a].op == FM_EX_CONST) {
        *c = sign * x->node[d->a].value;
        return d->b;
    }
    *c = sign;
    return e;
}

// 1 if {u, v} = {sin(t)^2, cos(t)^2} for one t
static int sin_cos_squares(const fm_expool *x, fm_ex u, fm_ex v)
{
    const fm_exnode *du = &x->node[u], *dv = &x->node[v];
    if (du->op != FM_EX_MUL || dv->op != FM_EX_MUL || du->a != du->b ||
        dv->a != dv->b)
        return 0;
    const fm_exnode *fu = &x->node[du->a], *fv = &x->node[dv->a];
    return fu->a == fv->a &&
           ((fu->op == FM_EX_SIN && fv->op == FM_EX_COS) ||
            (fu->op == FM_EX_COS && fv->op == FM_EX_SIN));
}

// a + b
fm_ex fm_ex_add(fm_expool *x, fm_ex a, fm_ex b)
{
    double ca, cb;
    int ka = fm_ex_is_const(x, a, &ca), kb = fm_ex_is_const(x, b, &cb);
    if (ka && kb)
        return fm_ex_const(x, ca + cb);
    if (kb) { // the constant first
        fm_ex t = a; a = b; b = t;
        ca = cb;
        ka = 1;
    }
    if (ka) {
        if (ca == 0)
            return b;
        // c1 + (c2 + y) -> (c1 + c2) + y
        fm_exnode d = x->node[b]; // a copy: constructors move the array
        double c2;
        if (d.op == FM_EX_ADD && fm_ex_is_const(x, d.a, &c2))
            return fm_ex_add(x, fm_ex_const(x, ca + c2), d.b);
        return intern(x, FM_EX_ADD, a, b, -1, 0);
    }
    // like terms: c1 y + c2 y -> (c1 + c2) y, which covers y + y and y - y
    double c1, c2;
    fm_ex y1 = split_coef(x, a, &c1), y2 = split_coef(x, b, &c2);
    if (y1 == y2)
        return fm_ex_mul(x, fm_ex_const(x, c1 + c2), y1);
    // c sin(u)^2 + c cos(u)^2 -> c: world-frame inertias are full of them
    if (c1 == c2 && sin_cos_squares(x, y1, y2))
        return fm_ex_const(x, c1);
    enum fm_exop oa = op_of(x, a), ob = op_of(x, b);
    if (oa == FM_EX_NEG && ob == FM_EX_NEG)
        return fm_ex_neg(x, fm_ex_add(x, x->node[a].a, x->node[b].a));
    // a constant term floats out: (c + y) + z -> c + (y + z)
    if (oa == FM_EX_ADD && op_of(x, x->node[a].a) == FM_EX_CONST)
        return fm_ex_add(x, x->node[a].a, fm_ex_add(x, x->node[a].b, b));
    if (ob == FM_EX_ADD && op_of(x, x->node[b].a) == FM_EX_CONST)
        return fm_ex_add(x, x->node[b].a, fm_ex_add(x, a, x->node[b].b));
    if (a > b) {
        fm_ex t = a; a = b; b = t;
    }
    return intern(x, FM_EX_ADD, a, b, -1, 0);
}

// a - b, stored as a + (-b)
fm_ex fm_ex_sub(fm_expool *x, fm_ex a, fm_ex b)
{
    return fm_ex_add(x, a, fm_ex_neg(x, b));
}

// a * b
fm_ex fm_ex_mul(fm_expool *x, fm_ex a, fm_ex b)
{
    // negations float up first, so that what remains is sign-free
    if (op_of(x, a) == FM_EX_NEG)
        return fm_ex_neg(x, fm_ex_mul(x, x->node[a].a, b));
    if (op_of(x, b) == FM_EX_NEG)
        return fm_ex_neg(x, fm_ex_mul(x, a, x->node[b].a));
    double ca, cb;
    int ka = fm_ex_is_const(x, a, &ca), kb = fm_ex_is_const(x, b, &cb);
    if (ka && kb)
        return fm_ex_const(x, ca * cb);
    if (kb) {
        fm_ex t = a; a = b; b = t;
        ca = cb;
        ka = 1;
    }
    if (ka) {
        if (ca == 0)
            return a; // 0*x: x is finite in any model that makes sense
        if (ca < 0)
            return fm_ex_neg(x, fm_ex_mul(x, fm_ex_const(x, -ca), b));
        if (ca == 1)
            return b;
        // c1 * (c2 * y) -> (c1 c2) * y
        fm_exnode d = x->node[b];
        double c2;
        if (d.op == FM_EX_MUL && fm_ex_is_const(x, d.a, &c2))
            return fm_ex_mul(x, fm_ex_const(x, ca * c2), d.b);
        return intern(x, FM_EX_MUL, a, b, -1, 0);
    }
    // a constant factor floats out: (c y) z -> c (y z)
    if (op_of(x, a) == FM_EX_MUL && op_of(x, x->node[a].a) == FM_EX_CONST)
        return fm_ex_mul(x, x->node[a].a, fm_ex_mul(x, x->node[a].b, b));
    if (op_of(x, b) == FM_EX_MUL && op_of(x, x->node[b].a) == FM_EX_CONST)
        return fm_ex_mul(x, x->node[b].a, fm_ex_mul(x, a, x->node[b].b));
    if (a > b) {
        fm_ex t = a; a = b; b = t;
    }
    return intern(x, FM_EX_MUL, a, b, -1, 0);
}

// 1 if v is +-2^k, whose reciprocal is exact
static int pow2(double v)
{
    int e;
    double m = frexp(v, &e);
    return v != 0 && isfinite(v) && fabs(m) == 0.5;
}

// a / b
fm_ex fm_ex_div(fm_expool *x, fm_ex a, fm_ex b)
{
    if (op_of(x, a) == FM_EX_NEG)
        return fm_ex_neg(x, fm_ex_div(x, x->node[a].a, b));
    if (op_of(x, b) == FM_EX_NEG)
        return fm_ex_neg(x, fm_ex_div(x, a, x->node[b].a));
    double ca, cb;
    int ka = fm_ex_is_const(x, a, &ca), kb = fm_ex_is_const(x, b, &cb);
    if (ka && kb && cb != 0)
        return fm_ex_const(x, ca / cb);
    if (ka && ca == 0)
        return a;
    if (kb) {
        if (cb < 0)
            return fm_ex_neg(x, fm_ex_div(x, a, fm_ex_const(x, -cb)));
        if (cb == 1)
            return a;
        // exact reciprocal: a multiplication, which folds with others
        if (pow2(cb))
            return fm_ex_mul(x, fm_ex_const(x, 1 / cb), a);
    }
    if (a == b)
        return fm_ex_const(x, 1);
    return intern(x, FM_EX_DIV, a, b, -1, 0);
}

// sin(a)
fm_ex fm_ex_sin(fm_expool *x, fm_ex a)
{
    double c;
    if (fm_ex_is_const(x, a, &c))
        return fm_ex_const(x, sin(c));
    if (op_of(x, a) == FM_EX_NEG)
        return fm_ex_neg(x, fm_ex_sin(x, x->node[a].a));
    return intern(x, FM_EX_SIN, a, -1, -1, 0);
}

// cos(a)
fm_ex fm_ex_cos(fm_expool *x, fm_ex a)
{
    double c;
    if (fm_ex_is_const(x, a, &c))
        return fm_ex_const(x, cos(c));
    if (op_of(x, a) == FM_EX_NEG)
        return fm_ex_cos(x, x->node[a].a);
    return intern(x, FM_EX_COS, a, -1, -1, 0);
}

// sqrt(a)
fm_ex fm_ex_sqrt(fm_expool *x, fm_ex a)
{
    double c;
    if (fm_ex_is_const(x, a, &c) && c >= 0)
        return fm_ex_const(x, sqrt(c));
    return intern(x, FM_EX_SQRT, a, -1, -1, 0);
}

//---- DAG maps: diff, dt, subst ----

// make the scratch arrays cover every node that exists now; FM_FAIL (and
// the pool failed) when out of memory
static int scratch_fit(fm_expool *x)
{
    if (x->scap < x->n) {
        int cap = x->cap;
        uint32_t *stamp = xrealloc(x, x->stamp, cap * sizeof *x->stamp);
        if (!stamp)
            return FM_FAIL;
        x->stamp = stamp;
        fm_ex *memo = xrealloc(x, x->memo, cap * sizeof *x->memo);
        if (!memo)
            return FM_FAIL;
        x->memo = memo;
        memset(x->stamp + x->scap, 0, (cap - x->scap) * sizeof *x->stamp);
        x->scap = cap;
    }
    if (++x->gen == 0) { // wrapped: old stamps could look current
        memset(x->stamp, 0, x->scap * sizeof *x->stamp);
        x->gen = 1;
    }
    return FM_OK;
}

// push onto a growable index array; FM_FAIL (and the pool failed) when out
// of memory
static int push(fm_expool *x, fm_ex **v, int *n, int *cap, fm_ex e)
{
    if (*n == *cap) {
        int c = *cap ? 2 * *cap : 256;
        fm_ex *w = xrealloc(x, *v, c * sizeof **v);
        if (!w)
            return FM_FAIL;
        *v = w;
        *cap = c;
    }
    (*v)[(*n)++] = e;
    return FM_OK;
}

// qsort order of indices
static int cmp_ex(const void *a, const void *b)
{
    fm_ex u = *(const fm_ex *)a, v = *(const fm_ex *)b;
    return (u > v) - (u < v);
}

// the nodes e depends on (itself included), in increasing index order, so
// that operands come before their users; cost is the size of that set;
// -1 when out of memory (the pool failed)
static int collect(fm_expool *x, fm_ex e)
{
    int nlist = 0, nstack = 0;
    if (scratch_fit(x))
        return -1;
    x->stamp[e] = x->gen;
    if (push(x, &x->stack, &nstack, &x->stackcap, e))
        return -1;
    while (nstack > 0) {
        fm_ex i = x->stack[--nstack];
        if (push(x, &x->list, &nlist, &x->listcap, i))
            return -1;
        fm_ex ops[2] = {x->node[i].a, x->node[i].b};
        for (int k = 0; k < 2; k++)
            if (ops[k] >= 0 && x->stamp[ops[k]] != x->gen) {
                x->stamp[ops[k]] = x->gen;
                if (push(x, &x->stack, &nstack, &x->stackcap, ops[k]))
                    return -1;
            }
    }
    qsort(x->list, nlist, sizeof *x->list, cmp_ex);
    return nlist;
}

enum map_kind { MAP_DIFF, MAP_DT, MAP_SUBST };

typedef struct map_spec {
    enum map_kind kind;
    enum fm_exop var_kind; /* DIFF, SUBST: the variable */
    int index;
    double value;          /* SUBST */
} map_spec;

// the image of a leaf under the map
static fm_ex map_leaf(fm_expool *x, const map_spec *m, fm_ex e)
{
    const fm_exnode d = x->node[e];
    int hit = d.op == m->var_kind && d.var == m->index;
    switch (m->kind) {
    case MAP_DIFF:
        return fm_ex_const(x, hit ? 1 : 0);
    case MAP_SUBST:
        return hit ? fm_ex_const(x, m->value) : e;
    case MAP_DT:
        if (d.op == FM_EX_Q)
            return fm_ex_var(x, FM_EX_QD, d.var);
        if (d.op == FM_EX_QD)
            return fm_ex_var(x, FM_EX_QDD, d.var);
        return fm_ex_const(x, 0);
    }
    return e;
}

// the derivative of node e, given the derivatives of its operands (da, db)
static fm_ex chain_rule(fm_expool *x, fm_ex e, fm_ex da, fm_ex db)
{
    const fm_exnode d = x->node[e];
    switch (d.op) {
    case FM_EX_ADD:
        return fm_ex_add(x, da, db);
    case FM_EX_MUL:
        return fm_ex_add(x, fm_ex_mul(x, da, d.b), fm_ex_mul(x, d.a, db));
    case FM_EX_NEG:
        return fm_ex_neg(x, da);
    case FM_EX_DIV: // (a/b)' = (a' - (a/b) b') / b, reusing the quotient
        return fm_ex_div(x, fm_ex_sub(x, da, fm_ex_mul(x, e, db)), d.b);
    case FM_EX_SIN:
        return fm_ex_mul(x, fm_ex_cos(x, d.a), da);
    case FM_EX_COS:
        return fm_ex_neg(x, fm_ex_mul(x, fm_ex_sin(x, d.a), da));
    case FM_EX_SQRT:
        return fm_ex_mul(x, fm_ex_const(x, 0.5), fm_ex_div(x, da, e));
    default:
        return fm_ex_const(x, 0);
    }
}

// node e rebuilt through the constructors on new operands
static fm_ex rebuild(fm_expool *x, fm_ex e, fm_ex a, fm_ex b)
{
    const fm_exnode d = x->node[e];
    switch (d.op) {
    case FM_EX_ADD: return fm_ex_add(x, a, b);
    case FM_EX_MUL: return fm_ex_mul(x, a, b);
    case FM_EX_NEG: return fm_ex_neg(x, a);
    case FM_EX_DIV: return fm_ex_div(x, a, b);
    case FM_EX_SIN: return fm_ex_sin(x, a);
    case FM_EX_COS: return fm_ex_cos(x, a);
    case FM_EX_SQRT: return fm_ex_sqrt(x, a);
    default: return e;
    }
}

// apply a map to e, each shared node once (memo over the collected set)
static fm_ex map_apply(fm_expool *x, fm_ex e, const map_spec *m)
{
    if (e < 0 || e >= x->n || x->error)
        return x->error ? 0 : e;
    int n = collect(x, e);
    if (n < 0)
        return 0; // the pool failed
    // the list and memo stay valid: new nodes get indices above e and the
    // scratch arrays are only indexed by collected nodes
    for (int k = 0; k < n; k++) {
        fm_ex i = x->list[k];
        const fm_exnode d = x->node[i];
        fm_ex r;
        if (d.a < 0) {
            r = map_leaf(x, m, i);
        } else {
            fm_ex ma = x->memo[d.a], mb = d.b >= 0 ? x->memo[d.b] : -1;
            if (m->kind == MAP_SUBST)
                r = (ma == d.a && mb == d.b) ? i : rebuild(x, i, ma, mb);
            else
                r = chain_rule(x, i, ma, mb);
        }
        x->memo[i] = r;
    }
    return x->memo[e];
}

// de/dv for one variable v
fm_ex fm_ex_diff(fm_expool *x, fm_ex e, enum fm_exop kind, int index)
{
    map_spec m = {MAP_DIFF, kind, index, 0};
    return map_apply(x, e, &m);
}

// de/dt along q' = qd, qd' = qdd
fm_ex fm_ex_dt(fm_expool *x, fm_ex e)
{
    // one pass with dq/dt = qd, dqd/dt = qdd seeded at the leaves: the same
    // result as summing partials times rates, without n passes
    map_spec m = {MAP_DT, FM_EX_CONST, -1, 0};
    return map_apply(x, e, &m);
}

// e with one variable replaced by the constant v
fm_ex fm_ex_subst(fm_expool *x, fm_ex e, enum fm_exop kind, int index, double v)
{
    map_spec m = {MAP_SUBST, kind, index, v};
    return map_apply(x, e, &m);
}

//---- evaluation ----

// value of a leaf; NULL arrays read as zero
static double leaf_value(const fm_exnode *d, const double *q, const double *qd,
                         const double *qdd, const double *p)
{
    const double *v = NULL;
    switch (d->op) {
    case FM_EX_CONST: return d->value;
    case FM_EX_Q: v = q; break;
    case FM_EX_QD: v = qd; break;
    case FM_EX_QDD: v = qdd; break;
    case FM_EX_P: v = p; break;
    default: return 0;
    }
    return v ? v[d->var] : 0;
}

// values of n expressions at one state, sharing the work
void fm_ex_eval_many(const fm_expool *x, const fm_ex *e, int n,
                     const double *q, const double *qd, const double *qdd,
                     const double *p, double *out)
{
    fm_ex top = -1;
    for (int k = 0; k < n; k++)
        if (e[k] > top && e[k] < x->n)
            top = e[k];
    if (top < 0) {
        for (int k = 0; k < n; k++)
            out[k] = NAN;
        return;
    }
    double *val = malloc((top + 1) * sizeof *val);
    unsigned char *need = calloc(top + 1, 1);
    if (!val || !need) { // out of memory: no value
        for (int k = 0; k < n; k++)
            out[k] = NAN;
        free(val);
        free(need);
        return;
    }
    for (int k = 0; k < n; k++)
        if (e[k] >= 0 && e[k] <= top)
            need[e[k]] = 1;
    // operands have smaller indices: one backward sweep marks, one
    // forward sweep evaluates
    for (fm_ex i = top; i >= 0; i--)
        if (need[i]) {
            if (x->node[i].a >= 0)
                need[x->node[i].a] = 1;
            if (x->node[i].b >= 0)
                need[x->node[i].b] = 1;
        }
    for (fm_ex i = 0; i <= top; i++) {
        if (!need[i])
            continue;
        const fm_exnode *d = &x->node[i];
        double a = d->a >= 0 ? val[d->a] : 0, b = d->b >= 0 ? val[d->b] : 0;
        switch (d->op) {
        case FM_EX_ADD: val[i] = a + b; break;
        case FM_EX_MUL: val[i] = a * b; break;
        case FM_EX_NEG: val[i] = -a; break;
        case FM_EX_DIV: val[i] = a / b; break;
        case FM_EX_SIN: val[i] = sin(a); break;
        case FM_EX_COS: val[i] = cos(a); break;
        case FM_EX_SQRT: val[i] = sqrt(a); break;
        default: val[i] = leaf_value(d, q, qd, qdd, p); break;
        }
    }
    for (int k = 0; k < n; k++)
        out[k] = (e[k] >= 0 && e[k] <= top) ? val[e[k]] : NAN;
    free(val);
    free(need);
}

// value of e at one state
double fm_ex_eval(const fm_expool *x, fm_ex e, const double *q,
                  const double *qd, const double *qdd, const double *p)
{
    double v;
    fm_ex_eval_many(x, &e, 1, q, qd, qdd, p, &v);
    return v;
}

//---- hints ----

// attach a name hint to e (the first one stays)
void fm_ex_hint(fm_expool *x, fm_ex e, const char *hint)
{
    if (e < 0 || e >= x->n || x->hint[e] >= 0 || !hint || !*hint)
        return;
    size_t len = strlen(hint) + 1;
    if (x->nhints + len > x->caphints) {
        size_t cap = x->caphints ? 2 * x->caphints : 4096;
        while (cap < x->nhints + len)
            cap *= 2;
        char *h = xrealloc(x, x->hints, cap);
        if (!h)
            return;
        x->hints = h;
        x->caphints = cap;
    }
    memcpy(x->hints + x->nhints, hint, len);
    x->hint[e] = (int32_t)x->nhints;
    x->nhints += len;
}

// valid until the next fm_ex_hint on this pool
const char *fm_ex_hint_of(const fm_expool *x, fm_ex e)
{
    if (e < 0 || e >= x->n || x->hint[e] < 0)
        return NULL;
    return x->hints + x->hint[e];
}

//---- printing ----

// binding strength of a node's top operator, for parentheses
static int prec(const fm_exnode *d)
{
    switch (d->op) {
    case FM_EX_ADD: return 1;
    case FM_EX_MUL: case FM_EX_DIV: return 2;
    case FM_EX_NEG: return 3;
    default: return 4;
    }
}

typedef struct printer {
    const fm_expool *x;
    FILE *f;
    long budget; /* nodes left to print: expansion of a DAG can explode */
} printer;

// print e, in parentheses if it binds less tightly than min
static void print_node(printer *pr, fm_ex e, int min, int depth)
{
    const fm_exnode *d = &pr->x->node[e];
    FILE *f = pr->f;
    if (--pr->budget < 0 || depth > 2000) {
        if (pr->budget == -1 || depth == 2001)
            fputs("...", f);
        return;
    }
    int p = prec(d);
    int paren = p < min || (d->op == FM_EX_CONST && d->value < 0 && min > 1);
    if (paren)
        fputc('(', f);
    switch (d->op) {
    case FM_EX_CONST: fprintf(f, "%.17g", d->value); break;
    case FM_EX_Q: fprintf(f, "q[%d]", d->var); break;
    case FM_EX_QD: fprintf(f, "qd[%d]", d->var); break;
    case FM_EX_QDD: fprintf(f, "qdd[%d]", d->var); break;
    case FM_EX_P: fprintf(f, "p[%d]", d->var); break;
    case FM_EX_ADD: {
        // a + (-b) reads a - b
        fm_ex a = d->a, b = d->b;
        if (pr->x->node[a].op == FM_EX_NEG && pr->x->node[b].op != FM_EX_NEG) {
            fm_ex t = a; a = b; b = t;
        }
        print_node(pr, a, 1, depth + 1);
        if (pr->x->node[b].op == FM_EX_NEG) {
            fputs(" - ", f);
            print_node(pr, pr->x->node[b].a, 2, depth + 1);
        } else {
            fputs(" + ", f);
            print_node(pr, b, 1, depth + 1);
        }
        break;
    }
    case FM_EX_MUL:
        print_node(pr, d->a, 2, depth + 1);
        fputc('*', f);
        print_node(pr, d->b, 3, depth + 1);
        break;
    case FM_EX_DIV:
        print_node(pr, d->a, 2, depth + 1);
        fputc('/', f);
        print_node(pr, d->b, 3, depth + 1);
        break;
    case FM_EX_NEG:
        fputc('-', f);
        print_node(pr, d->a, 3, depth + 1);
        break;
    case FM_EX_SIN: case FM_EX_COS: case FM_EX_SQRT:
        fputs(d->op == FM_EX_SIN ? "sin(" : d->op == FM_EX_COS ? "cos(" : "sqrt(",
              f);
        print_node(pr, d->a, 0, depth + 1);
        fputc(')', f);
        break;
    }
    if (paren)
        fputc(')', f);
}

// e as infix text, fully expanded, bounded in size
void fm_ex_print(const fm_expool *x, fm_ex e, FILE *f)
{
    if (e < 0 || e >= x->n) {
        fputs("(invalid)", f);
        return;
    }
    printer pr = {x, f, 100000};
    locale_t loc = fm_locale_c(); // constants print with '.'
    print_node(&pr, e, 0, 0);
    fm_locale_restore(loc);
}

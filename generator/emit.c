/* emit.c: expressions to readable C through templates/model.{c,h}.in.
 *
 * One function per quantity, planned in four passes over the nodes that
 * its outputs need (operands always have smaller indices, so every pass is
 * a sweep, never a recursion over depth):
 *  1. uses: how many times each node is referenced, looking through NEG
 *     (a negation is never a statement: it prints as "-x" or "a - x");
 *  2. materialize: a node used twice or more, or whose inlined text would
 *     grow beyond INLINE_MAX operators, becomes a named statement; the
 *     rest is inlined into its single user, so statements read like a
 *     derivation;
 *  3. schedule: statements in depth-first post-order from each output in
 *     turn, so that a temporary is defined close to its uses and few
 *     values cross chunk boundaries;
 *  4. chunks and slots: every max_stmts statements start a new static
 *     function; a value used in a later chunk lives in w[slot], and a
 *     slot is reused once its value is dead.  A chunk reading such a
 *     value twice or more loads it once into a local of its name.
 * Printing counts the operators it writes, so the op counts are those of
 * the emitted code.  The printed arithmetic is the DAG's, operand for
 * operand (a + (-b) prints a - b, which IEEE gives the same result), so
 * compiled kernels reproduce fm_ex_eval bit for bit (without contraction).
 *
 * Out of memory is sticky, as in the expression pool: an allocation that
 * fails sets plan.oom, the pass that needed it stops, and emit_plan_build
 * reports the failure once through fm_error.
 */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/ident.h"
#include "base/num.h"
#include "generator/emit.h"
#include "generator/emit_int.h"

enum { PREC_TOP, PREC_ADD, PREC_MUL, PREC_RIGHT, PREC_ATOM };

enum { INLINE_MAX = 12 };                 /* operators per inlined text */

//---- helpers ----

// calloc that records exhaustion in the plan; NULL then
static void *plan_calloc(plan *p, size_t n, size_t size)
{
    void *q = calloc(n ? n : 1, size);
    if (!q)
        p->oom = 1;
    return q;
}

void *emit_calloc(size_t n, size_t size, fm_error *err)
{
    void *q = calloc(n ? n : 1, size);
    if (!q)
        fm_error_set(err, FM_FAIL, "out of memory (emitter)");
    return q;
}

// 1 for constants and variables
static int is_leaf(enum fm_exop op)
{
    return op <= FM_EX_P;
}

// look through a negation: the node whose value is printed
static fm_ex resolve(const fm_expool *x, fm_ex e)
{
    const fm_exnode *d = fm_ex_node(x, e);
    return d->op == FM_EX_NEG ? d->a : e;
}

// release a plan
void emit_plan_free(plan *p)
{
    if (!p)
        return;
    free(p->need);
    free(p->mat);
    free(p->uses);
    free(p->size);
    free(p->st);
    free(p->slot);
    free(p->last);
    free(p->partner);
    free(p->local);
    free(p->cstamp);
    free(p->cnt);
    free(p->seen);
    free(p->s);
    free(p);
}

//---- passes 1-2: uses and materialization ----

// mark what the outputs need and count references; FM_OK, or FM_BADINPUT
// on qdd where the function does not take it
static int plan_uses(plan *p, const fm_ex *ex, int n, int take_qdd)
{
    const fm_expool *x = p->x;
    for (int k = 0; k < n; k++)
        p->need[ex[k]] = 1;
    for (fm_ex i = p->top - 1; i >= 0; i--) {
        if (!p->need[i])
            continue;
        const fm_exnode *d = fm_ex_node(x, i);
        if (d->op == FM_EX_QDD && !take_qdd)
            return FM_BADINPUT; // kernels take no accelerations
        if (d->a >= 0)
            p->need[d->a] = 1;
        if (d->b >= 0)
            p->need[d->b] = 1;
        if (d->op == FM_EX_NEG || is_leaf(d->op))
            continue;
        p->uses[resolve(x, d->a)]++;
        if (d->b >= 0)
            p->uses[resolve(x, d->b)]++;
    }
    for (int k = 0; k < n; k++)
        p->uses[resolve(x, ex[k])]++;
    return FM_OK;
}

// operators an operand adds to its user's text when inlined
static int inline_size(const plan *p, fm_ex o)
{
    fm_ex r = resolve(p->x, o);
    int neg = r != o;
    if (is_leaf(fm_ex_node(p->x, r)->op) || p->mat[r])
        return neg;
    return neg + p->size[r];
}

// decide which nodes get a statement (mat) and the inline sizes
static void plan_materialize(plan *p)
{
    for (fm_ex i = 0; i < p->top; i++) {
        const fm_exnode *d = fm_ex_node(p->x, i);
        if (!p->need[i] || is_leaf(d->op) || d->op == FM_EX_NEG)
            continue;
        int s = 1 + inline_size(p, d->a) + (d->b >= 0 ? inline_size(p, d->b) : 0);
        p->size[i] = s;
        p->mat[i] = p->uses[i] >= 2 || s > INLINE_MAX;
    }
}

//---- pass 3: schedule ----

// partner[] links sin(x) and cos(x) when a function needs both
static void plan_partners(plan *p)
{
    int32_t *sin_of = plan_calloc(p, p->top, sizeof *sin_of);
    if (!sin_of)
        return;
    for (int i = 0; i < p->top; i++)
        sin_of[i] = -1;
    for (fm_ex i = 0; i < p->top; i++)
        if (p->need[i] && fm_ex_node(p->x, i)->op == FM_EX_SIN)
            sin_of[fm_ex_node(p->x, i)->a] = i;
    for (fm_ex i = 0; i < p->top; i++) {
        const fm_exnode *d = fm_ex_node(p->x, i);
        if (p->need[i] && d->op == FM_EX_COS && sin_of[d->a] >= 0) {
            p->partner[i] = sin_of[d->a];
            p->partner[sin_of[d->a]] = i;
        }
    }
    free(sin_of);
}

// append a statement
static void add_stmt(plan *p, fm_ex node, int out)
{
    if (p->ns == p->nstmt_cap) {
        int cap = p->nstmt_cap ? 2 * p->nstmt_cap : 256;
        stmt *s = realloc(p->s, cap * sizeof *p->s);
        if (!s) {
            p->oom = 1;
            return;
        }
        p->s = s;
        p->nstmt_cap = cap;
    }
    stmt *s = &p->s[p->ns];
    memset(s, 0, sizeof *s);
    s->node = node;
    s->out = out;
    if (out < 0)
        p->st[node] = p->ns;
    p->ns++;
}

// statements for everything root needs, in depth-first post-order; an
// explicit stack holds e to enter and ~e to finish
static void schedule_from(plan *p, fm_ex root, int32_t **stack, int *cap)
{
    const fm_expool *x = p->x;
    int n = 0;
    (*stack)[n++] = root;
    while (n > 0) {
        int32_t v = (*stack)[--n];
        if (v < 0) {
            if (p->mat[~v] && p->st[~v] < 0) {
                add_stmt(p, ~v, -1);
                // cos(x) right after sin(x): one sincos call for gcc
                fm_ex pt = p->partner[~v];
                if (pt >= 0 && p->mat[pt] && p->st[pt] == -1 &&
                    is_leaf(fm_ex_node(x, fm_ex_node(x, pt)->a)->op))
                    add_stmt(p, pt, -1);
            }
            continue;
        }
        fm_ex r = resolve(x, v);
        const fm_exnode *d = fm_ex_node(x, r);
        if (is_leaf(d->op) || (p->mat[r] && p->st[r] != -1))
            continue; // scheduled (>= 0) or being entered (-2)
        if (p->mat[r])
            p->st[r] = -2;
        if (n + 3 > *cap) {
            int32_t *st = realloc(*stack, 2 * *cap * sizeof **stack);
            if (!st) {
                p->oom = 1;
                return;
            }
            *stack = st;
            *cap *= 2;
        }
        (*stack)[n++] = ~r;
        if (d->b >= 0)
            (*stack)[n++] = d->b;
        (*stack)[n++] = d->a;
    }
}

//---- pass 4: chunks and work slots ----

// last[] of every materialized node referenced in the text of e
static void note_refs(plan *p, fm_ex e, int chunk)
{
    fm_ex r = resolve(p->x, e);
    const fm_exnode *d = fm_ex_node(p->x, r);
    if (is_leaf(d->op))
        return;
    if (p->mat[r]) {
        if (chunk > p->last[r])
            p->last[r] = chunk;
        return;
    }
    note_refs(p, d->a, chunk); // depth bounded by INLINE_MAX
    if (d->b >= 0)
        note_refs(p, d->b, chunk);
}

// chunk of every statement, and a w slot for each value used in a later chunk
static void plan_slots(plan *p, int max_stmts)
{
    p->max_stmts = max_stmts;
    p->nchunk = p->ns ? (p->ns - 1) / max_stmts + 1 : 0;
    for (int j = 0; j < p->ns; j++) {
        stmt *s = &p->s[j];
        s->chunk = j / max_stmts;
        if (s->out >= 0) {
            note_refs(p, s->node, s->chunk);
        } else {
            const fm_exnode *d = fm_ex_node(p->x, s->node);
            note_refs(p, d->a, s->chunk);
            if (d->b >= 0)
                note_refs(p, d->b, s->chunk);
        }
    }
    // holders (used after their chunk) bucketed by the chunk of last use
    int nhold = 0;
    int *start = plan_calloc(p, p->nchunk + 1, sizeof *start);
    if (!start)
        return;
    for (int j = 0; j < p->ns; j++) {
        stmt *s = &p->s[j];
        if (s->out < 0 && p->last[s->node] > s->chunk) {
            start[p->last[s->node]]++;
            nhold++;
        }
    }
    for (int c = 0, acc = 0; c <= p->nchunk; c++) {
        int k = start[c];
        start[c] = acc;
        acc += k;
    }
    fm_ex *bucket = plan_calloc(p, nhold, sizeof *bucket);
    int *fill = plan_calloc(p, p->nchunk + 1, sizeof *fill);
    int *freel = plan_calloc(p, nhold, sizeof *freel), nfree = 0;
    if (p->oom)
        goto done;
    for (int j = 0; j < p->ns; j++) {
        stmt *s = &p->s[j];
        if (s->out < 0 && p->last[s->node] > s->chunk) {
            int c = p->last[s->node];
            bucket[start[c] + fill[c]++] = s->node;
        }
    }
    // free slots as a stack: deterministic, O(1) per value
    int j = 0;
    for (int c = 0; c < p->nchunk; c++) {
        for (; j < p->ns && p->s[j].chunk == c; j++) {
            stmt *s = &p->s[j];
            if (s->out < 0 && p->last[s->node] > c)
                p->slot[s->node] = nfree ? freel[--nfree] : p->nwork++;
        }
        for (int k = start[c]; k < start[c] + fill[c]; k++)
            freel[nfree++] = p->slot[bucket[k]];
    }
done:
    free(start);
    free(bucket);
    free(fill);
    free(freel);
}

//---- names ----

// 1 if a formulation's hint can be a local of the generated code: a short
// identifier starting with a letter, none of the reserved words
// (base/ident.c), and no prefix of <math.h>'s macros
static int name_ok(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || n >= 40 || !((s[0] >= 'a' && s[0] <= 'z') ||
                               (s[0] >= 'A' && s[0] <= 'Z')))
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!(c == '_' || (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') ||
              (c >= 'A' && c <= 'Z')))
            return 0;
    }
    if (s[0] == 't' && strspn(s + 1, "0123456789") == n - 1)
        return 0; // the emitter's own names
    if (!strncmp(s, "M_", 2) || !strncmp(s, "FP_", 3) || !strncmp(s, "MATH_", 5))
        return 0;
    return !fm_ident_reserved(s);
}

typedef struct named {
    const char *name;
    int j;
} named;

// qsort order: by name, then by statement
static int cmp_named(const void *a, const void *b)
{
    const named *u = a, *v = b;
    int c = strcmp(u->name, v->name);
    return c ? c : (u->j > v->j) - (u->j < v->j);
}

// a unique local name for each temporary: its hint, S3/C3 for the sine
// and cosine of q[3], otherwise t1, t2, ... in statement order
static void plan_names(plan *p)
{
    const fm_expool *x = p->x;
    named *idx = plan_calloc(p, p->ns, sizeof *idx);
    if (!idx)
        return;
    int n = 0;
    for (int j = 0; j < p->ns; j++) {
        stmt *s = &p->s[j];
        if (s->out >= 0)
            continue;
        const char *h = fm_ex_hint_of(x, s->node);
        const fm_exnode *d = fm_ex_node(x, s->node);
        if ((d->op == FM_EX_SIN || d->op == FM_EX_COS) &&
            fm_ex_node(x, d->a)->op == FM_EX_Q) // the ROBOTRAN convention
            snprintf(s->name, sizeof s->name, "%c%d",
                     d->op == FM_EX_SIN ? 'S' : 'C', fm_ex_node(x, d->a)->var);
        else if (h && name_ok(h))
            snprintf(s->name, sizeof s->name, "%s", h);
        if (s->name[0])
            idx[n++] = (named){s->name, j};
    }
    // sorted by (name, statement): only the first of equal names keeps it
    qsort(idx, n, sizeof *idx, cmp_named);
    for (int k = 1; k < n; k++)
        if (!strcmp(idx[k].name, idx[k - 1].name))
            p->s[idx[k].j].dup = 1;
    for (int j = 0, t = 1; j < p->ns; j++) {
        stmt *s = &p->s[j];
        if (s->out < 0 && (!s->name[0] || s->dup))
            snprintf(s->name, sizeof s->name, "t%d", t++);
    }
    free(idx);
}

//---- printing ----

// the shortest of %.15g, %.16g, %.17g that reads back exactly
static void put_double(plan *p, FILE *f, double v, int paren)
{
    char buf[FM_FMT_DOUBLE_SIZE];
    if (!isfinite(v)) {
        p->bad = 1; // C has no literal for it: fm_emit fails
        fputs("0", f);
        return;
    }
    fprintf(f, paren && v < 0 ? "(%s)" : "%s", fm_fmt_double(buf, v));
}

static void put_op(plan *p, FILE *f, fm_ex r, int min);

// the text of e where its value is used, parenthesised below min
static void put_expr(plan *p, FILE *f, fm_ex e, int min)
{
    fm_ex r = resolve(p->x, e);
    if (r != e) { // -(a*b) prints -a*b: IEEE negation commutes with * and /
        p->ops.mul++;
        fputs(min >= PREC_MUL ? "(-" : "-", f);
        put_expr(p, f, r, PREC_MUL);
        if (min >= PREC_MUL)
            fputc(')', f);
        return;
    }
    const fm_exnode *d = fm_ex_node(p->x, r);
    switch (d->op) {
    case FM_EX_CONST:
        put_double(p, f, d->value, min > PREC_TOP);
        return;
    case FM_EX_Q:
        p->used |= USE_Q;
        fprintf(f, "q[%d]", d->var);
        return;
    case FM_EX_QD:
        p->used |= USE_QD;
        fprintf(f, "qd[%d]", d->var);
        return;
    case FM_EX_P:
        p->used |= USE_P;
        fprintf(f, "p[%d]", d->var);
        return;
    case FM_EX_QDD:
        p->used |= USE_QDD;
        fprintf(f, "%s[%d]", p->in_name, d->var);
        return;
    default:
        break;
    }
    if (!p->mat[r]) {
        put_op(p, f, r, min);
    } else if (p->slot[r] >= 0 && p->local[r] != p->cur) {
        p->used |= USE_W;
        fprintf(f, "w[%d]", p->slot[r]);
    } else {
        fputs(p->s[p->st[r]].name, f);
    }
}

// the operator of node r applied to its operands' texts
static void put_op(plan *p, FILE *f, fm_ex r, int min)
{
    const fm_expool *x = p->x;
    const fm_exnode *d = fm_ex_node(x, r);
    fm_ex a = d->a, b = d->b;
    double c;
    switch (d->op) {
    case FM_EX_ADD: {
        int na = resolve(x, a) != a, nb = resolve(x, b) != b;
        if (min > PREC_ADD)
            fputc('(', f);
        p->ops.add++;
        if (na != nb) { // a + (-b) is a - b, exactly
            fm_ex pos = na ? b : a, neg = na ? a : b;
            put_expr(p, f, pos, PREC_ADD);
            fputs(" - ", f);
            put_expr(p, f, resolve(x, neg), PREC_MUL);
        } else if (!na && fm_ex_is_const(x, a, &c) && c < 0) {
            put_expr(p, f, b, PREC_ADD);
            fputs(" - ", f);
            put_double(p, f, -c, 0);
        } else {
            put_expr(p, f, a, PREC_ADD);
            fputs(" + ", f);
            put_expr(p, f, b, PREC_MUL); // keeps the DAG's association
        }
        if (min > PREC_ADD)
            fputc(')', f);
        return;
    }
    case FM_EX_MUL:
    case FM_EX_DIV:
        if (min > PREC_MUL)
            fputc('(', f);
        if (d->op == FM_EX_MUL)
            p->ops.mul++;
        else
            p->ops.div++;
        put_expr(p, f, a, PREC_MUL);
        fputc(d->op == FM_EX_MUL ? '*' : '/', f);
        put_expr(p, f, b, PREC_RIGHT);
        if (min > PREC_MUL)
            fputc(')', f);
        return;
    case FM_EX_SIN:
    case FM_EX_COS:
    case FM_EX_SQRT:
        if (d->op == FM_EX_SQRT)
            p->ops.other++;
        else
            p->ops.trig++;
        fputs(d->op == FM_EX_SIN ? "sin(" : d->op == FM_EX_COS ? "cos(" : "sqrt(",
              f);
        put_expr(p, f, a, PREC_TOP);
        fputc(')', f);
        return;
    default: // leaves and NEG never come here
        put_expr(p, f, r, min);
        return;
    }
}

// one statement; label names an output entry (NULL: "out[i]")
void emit_put_stmt(plan *p, FILE *f, const stmt *s, const char *indent,
                   const char *label)
{
    fputs(indent, f);
    if (s->out >= 0) {
        if (label) {
            p->used |= USE_OUT;
            fputs(label, f);
        } else if (p->out_map && p->out_map[s->out] < 0) {
            p->used |= USE_OUT;
            fprintf(f, "out[%d]", ~p->out_map[s->out]);
        } else if (p->out_w >= 0) {
            p->used |= USE_W;
            fprintf(f, "w[%d]", p->out_w + (p->out_map ? p->out_map[s->out]
                                                         : s->out));
        } else {
            p->used |= USE_OUT;
            fprintf(f, "out[%d]", p->out_map ? p->out_map[s->out] : s->out);
        }
        fputs(" = ", f);
        put_expr(p, f, s->node, PREC_TOP);
        fputs(";\n", f);
        return;
    }
    fm_ex r = s->node;
    int slot = p->slot[r];
    // a value for later chunks that this one uses too: a local and a copy
    int keep = slot >= 0 && p->cstamp[r] == p->cur && p->cnt[r] > 0;
    if (slot >= 0 && !keep) {
        p->used |= USE_W;
        fprintf(f, "w[%d] = ", slot);
    } else {
        fprintf(f, "const double %s = ", s->name);
    }
    put_op(p, f, r, PREC_TOP);
    if (keep) {
        p->used |= USE_W;
        fprintf(f, ";\n%sw[%d] = %s;\n", indent, slot, s->name);
        p->local[r] = p->cur;
    } else if (slot >= 0 && name_ok(s->name)) {
        fprintf(f, "; /* %s */\n", s->name); // a meaningful name: keep it
    } else {
        fputs(";\n", f);
    }
}

// references to statements in the text of e, counted for chunk c; the
// nodes first seen in c go onto p->seen
static void count_refs(plan *p, fm_ex e, int c)
{
    fm_ex r = resolve(p->x, e);
    const fm_exnode *d = fm_ex_node(p->x, r);
    if (is_leaf(d->op))
        return;
    if (p->mat[r]) {
        if (p->cstamp[r] != c) {
            p->cstamp[r] = c;
            p->cnt[r] = 0;
            p->seen[p->nseen++] = r;
        }
        p->cnt[r]++;
        return;
    }
    count_refs(p, d->a, c);
    if (d->b >= 0)
        count_refs(p, d->b, c);
}

void emit_chunk_begin(plan *p, FILE *f, int c, const char *indent)
{
    p->cur = c;
    p->nseen = 0;
    for (int j = c * p->max_stmts; j < p->ns && p->s[j].chunk == c; j++) {
        const stmt *s = &p->s[j];
        if (s->out >= 0) {
            count_refs(p, s->node, c);
        } else {
            const fm_exnode *d = fm_ex_node(p->x, s->node);
            count_refs(p, d->a, c);
            if (d->b >= 0)
                count_refs(p, d->b, c);
        }
    }
    // a value from an earlier chunk used twice here is loaded once into
    // its named local: tcc spends three instructions on each w[k] and one
    // on a local, and the text reads R4_12 instead of w[2]
    for (int k = 0; k < p->nseen; k++) {
        fm_ex r = p->seen[k];
        if (p->slot[r] < 0 || p->s[p->st[r]].chunk >= c || p->cnt[r] < 2)
            continue;
        p->used |= USE_W;
        fprintf(f, "%sconst double %s = w[%d];\n", indent, p->s[p->st[r]].name,
                p->slot[r]);
        p->local[r] = c;
    }
}

//---- plan ----

// all four passes for the outputs ex[0..n-1]
plan *emit_plan_build(const fm_expool *x, const fm_ex *ex, int n,
                      int max_stmts, int take_qdd, const char *what,
                      fm_error *err)
{
    if (fm_ex_pool_error(x)) {
        fm_error_set(err, FM_FAIL, "emit: %s", fm_ex_pool_error(x));
        return NULL;
    }
    plan *p = emit_calloc(1, sizeof *p, err);
    if (!p)
        return NULL;
    p->x = x;
    p->out_w = -1;
    p->qdd_w = -1;
    p->in_name = "qdd";
    for (int k = 0; k < n; k++) {
        if (ex[k] < 0 || ex[k] >= fm_ex_count(x)) {
            fm_error_set(err, FM_FAIL, "emit: %s[%d] is not an expression",
                         what, k);
            free(p);
            return NULL;
        }
        if (ex[k] + 1 > p->top)
            p->top = ex[k] + 1;
    }
    int top = p->top;
    p->need = plan_calloc(p, top, 1);
    p->mat = plan_calloc(p, top, 1);
    p->uses = plan_calloc(p, top, sizeof *p->uses);
    p->size = plan_calloc(p, top, sizeof *p->size);
    p->st = plan_calloc(p, top, sizeof *p->st);
    p->slot = plan_calloc(p, top, sizeof *p->slot);
    p->last = plan_calloc(p, top, sizeof *p->last);
    p->partner = plan_calloc(p, top, sizeof *p->partner);
    p->local = plan_calloc(p, top, sizeof *p->local);
    p->cstamp = plan_calloc(p, top, sizeof *p->cstamp);
    p->cnt = plan_calloc(p, top, sizeof *p->cnt);
    p->seen = plan_calloc(p, top, sizeof *p->seen);
    if (p->oom)
        goto oom;
    for (int i = 0; i < top; i++)
        p->st[i] = p->slot[i] = p->last[i] = p->partner[i] = p->local[i] =
            p->cstamp[i] = -1;
    if (plan_uses(p, ex, n, take_qdd)) {
        fm_error_set(err, FM_FAIL, "emit: %s depends on accelerations qdd, "
                     "which kernels do not take", what);
        emit_plan_free(p);
        return NULL;
    }
    plan_materialize(p);
    plan_partners(p);
    int cap = 1024;
    int32_t *stack = plan_calloc(p, cap, sizeof *stack);
    for (int k = 0; k < n && !p->oom; k++) {
        schedule_from(p, ex[k], &stack, &cap);
        add_stmt(p, ex[k], k);
    }
    free(stack);
    if (!p->oom)
        plan_slots(p, max_stmts);
    if (!p->oom)
        plan_names(p);
    if (take_qdd)
        p->qdd_w = p->nwork;
    if (!p->oom)
        return p;
oom:
    fm_error_set(err, FM_FAIL, "emit: out of memory planning %s", what);
    emit_plan_free(p);
    return NULL;
}

// "mass[3][5]", "tcp_pose[4]": an entry in the layout of its quantity
static void entry_label(char *buf, size_t size, enum fm_quantity q, int i,
                        int ndof)
{
    int cols = q == FM_MASS || q == FM_J_TCP ? ndof : q == FM_COM ? 3 : 0;
    if (cols > 0)
        snprintf(buf, size, "%s[%d][%d]", fm_quantity_name[q], i / cols,
                 i % cols);
    else
        snprintf(buf, size, "%s[%d]", fm_quantity_name[q], i);
}

// the statements of one output entry, for `flexmill inspect`
int fm_emit_entry(const fm_dyn *d, enum fm_quantity q, int index, FILE *f)
{
    if ((int)q < 0 || q >= FM_NQUANT || index < 0 || index >= d->nout[q])
        return FM_BADINPUT;
    fm_error err = {0};
    plan *p = emit_plan_build(d->pool, &d->out[q][index], 1, INT_MAX, 0,
                         fm_quantity_name[q], &err);
    if (!p)
        return FM_FAIL;
    char label[FM_NAME_MAX + 32];
    entry_label(label, sizeof label, q, index, d->ndof);
    for (int j = 0; j < p->ns; j++)
        emit_put_stmt(p, f, &p->s[j], "", p->s[j].out >= 0 ? label : NULL);
    emit_plan_free(p);
    return FM_OK;
}


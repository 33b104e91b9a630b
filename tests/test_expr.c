/* test_expr.c: the expression pool: hash-consing, pruning, folding,
 * calculus against finite differences, substitution, evaluation */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "generator/expr.h"

#define NQ 3

//---- helpers ----

// a random nested expression of q[0..2], qd[0..2], p[0] and constants,
// built so that it is smooth and finite near the origin
static fm_ex rand_expr(fm_expool *x, uint64_t *s, int depth)
{
    int r = (int)fm_test_rand(s, 0, depth > 0 ? 10 : 3);
    switch (r) {
    case 0: return fm_ex_var(x, FM_EX_Q, (int)fm_test_rand(s, 0, NQ));
    case 1: return fm_ex_var(x, FM_EX_QD, (int)fm_test_rand(s, 0, NQ));
    case 2:
        return fm_test_rand(s, 0, 1) < 0.3 ? fm_ex_var(x, FM_EX_P, 0)
                                           : fm_ex_const(x, fm_test_rand(s, -2, 2));
    }
    fm_ex a = rand_expr(x, s, depth - 1), b = rand_expr(x, s, depth - 1);
    switch (r) {
    case 3: return fm_ex_add(x, a, b);
    case 4: return fm_ex_sub(x, a, b);
    case 5: return fm_ex_mul(x, a, b);
    case 6: // denominator bounded away from zero
        return fm_ex_div(x, a, fm_ex_add(x, fm_ex_const(x, 1.5),
                                         fm_ex_mul(x, b, b)));
    case 7: return fm_ex_sin(x, a);
    case 8: return fm_ex_cos(x, fm_ex_neg(x, a));
    default:
        return fm_ex_sqrt(x, fm_ex_add(x, fm_ex_const(x, 1), fm_ex_mul(x, a, a)));
    }
}

static void rand_state(uint64_t *s, double *q, double *qd, double *qdd,
                       double *p)
{
    for (int i = 0; i < NQ; i++) {
        q[i] = fm_test_rand(s, -1, 1);
        qd[i] = fm_test_rand(s, -1, 1);
        qdd[i] = fm_test_rand(s, -1, 1);
    }
    p[0] = fm_test_rand(s, 0.5, 2);
}

static int is_const_value(fm_expool *x, fm_ex e, double v)
{
    double c;
    return fm_ex_is_const(x, e, &c) && c == v;
}

//---- hash-consing and canonical order ----

static void test_hashcons(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex q0 = fm_ex_var(x, FM_EX_Q, 0), q1 = fm_ex_var(x, FM_EX_Q, 1);
    fm_ex qd0 = fm_ex_var(x, FM_EX_QD, 0);
    assert_true(q0 != q1 && q0 != qd0);
    assert_int_equal(fm_ex_var(x, FM_EX_Q, 0), q0);
    fm_ex e1 = fm_ex_mul(x, fm_ex_sin(x, q0), fm_ex_add(x, q1, qd0));
    int n = fm_ex_count(x);
    fm_ex e2 = fm_ex_mul(x, fm_ex_sin(x, q0), fm_ex_add(x, q1, qd0));
    assert_int_equal(e1, e2);
    assert_int_equal(fm_ex_count(x), n); // nothing new was built
    assert_int_equal(fm_ex_const(x, 2.5), fm_ex_const(x, 2.5));
    assert_int_equal(fm_ex_const(x, -0.0), fm_ex_const(x, 0.0));
    assert_true(fm_ex_const(x, 1.0) != fm_ex_const(x, nextafter(1.0, 2.0)));
    // operands always precede their node
    for (int i = 0; i < fm_ex_count(x); i++) {
        const fm_exnode *d = fm_ex_node(x, i);
        assert_true(d->a < i && d->b < i);
    }
    assert_null(fm_ex_node(x, fm_ex_count(x)));
    fm_ex_pool_free(x);
}

static void test_commutative(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex a = fm_ex_sin(x, fm_ex_var(x, FM_EX_Q, 0));
    fm_ex b = fm_ex_var(x, FM_EX_QD, 2);
    fm_ex c = fm_ex_const(x, 3.25);
    assert_int_equal(fm_ex_add(x, a, b), fm_ex_add(x, b, a));
    assert_int_equal(fm_ex_mul(x, a, b), fm_ex_mul(x, b, a));
    assert_int_equal(fm_ex_add(x, a, c), fm_ex_add(x, c, a));
    assert_int_equal(fm_ex_mul(x, a, c), fm_ex_mul(x, c, a));
    // negations meet: (-a) b = a (-b) = -(a b)
    fm_ex ab = fm_ex_mul(x, a, b);
    assert_int_equal(fm_ex_mul(x, fm_ex_neg(x, a), b), fm_ex_neg(x, ab));
    assert_int_equal(fm_ex_mul(x, a, fm_ex_neg(x, b)), fm_ex_neg(x, ab));
    assert_int_equal(fm_ex_mul(x, fm_ex_neg(x, a), fm_ex_neg(x, b)), ab);
    assert_int_equal(fm_ex_mul(x, fm_ex_const(x, -3.25), a),
                     fm_ex_neg(x, fm_ex_mul(x, c, a)));
    assert_int_equal(fm_ex_add(x, fm_ex_neg(x, a), fm_ex_neg(x, b)),
                     fm_ex_neg(x, fm_ex_add(x, a, b)));
    assert_int_equal(fm_ex_div(x, fm_ex_neg(x, a), b),
                     fm_ex_neg(x, fm_ex_div(x, a, b)));
    fm_ex_pool_free(x);
}

//---- pruning and folding ----

static void test_prune(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex v = fm_ex_cos(x, fm_ex_var(x, FM_EX_Q, 1));
    fm_ex zero = fm_ex_const(x, 0), one = fm_ex_const(x, 1);
    fm_ex mone = fm_ex_const(x, -1);
    assert_int_equal(fm_ex_add(x, v, zero), v);
    assert_int_equal(fm_ex_add(x, zero, v), v);
    assert_int_equal(fm_ex_sub(x, v, zero), v);
    assert_int_equal(fm_ex_mul(x, v, one), v);
    assert_int_equal(fm_ex_mul(x, one, v), v);
    assert_int_equal(fm_ex_mul(x, v, zero), zero);
    assert_int_equal(fm_ex_mul(x, zero, v), zero);
    fm_ex nv = fm_ex_mul(x, v, mone);
    assert_int_equal(fm_ex_node(x, nv)->op, FM_EX_NEG);
    assert_int_equal(nv, fm_ex_neg(x, v));
    assert_int_equal(fm_ex_neg(x, fm_ex_neg(x, v)), v);
    assert_int_equal(fm_ex_div(x, zero, v), zero);
    assert_int_equal(fm_ex_div(x, v, one), v);
    assert_int_equal(fm_ex_div(x, v, mone), nv);
    assert_int_equal(fm_ex_div(x, v, v), one);
    assert_int_equal(fm_ex_sub(x, v, v), zero);
    assert_int_equal(fm_ex_add(x, v, nv), zero);
    assert_int_equal(fm_ex_sin(x, zero), zero);
    assert_int_equal(fm_ex_cos(x, zero), one);
    assert_int_equal(fm_ex_sqrt(x, zero), zero);
    assert_int_equal(fm_ex_neg(x, zero), zero);
    // even and odd functions
    fm_ex q = fm_ex_var(x, FM_EX_Q, 2);
    assert_int_equal(fm_ex_cos(x, fm_ex_neg(x, q)), fm_ex_cos(x, q));
    assert_int_equal(fm_ex_sin(x, fm_ex_neg(x, q)),
                     fm_ex_neg(x, fm_ex_sin(x, q)));
    assert_true(fm_ex_is_zero(x, zero));
    assert_false(fm_ex_is_zero(x, one));
    assert_false(fm_ex_is_zero(x, v));
    assert_false(fm_ex_is_const(x, v, NULL));
    fm_ex_pool_free(x);
}

static void test_fold(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex q = fm_ex_var(x, FM_EX_Q, 0), r = fm_ex_var(x, FM_EX_P, 1);
    fm_ex c2 = fm_ex_const(x, 2), c3 = fm_ex_const(x, 3);
    assert_true(is_const_value(x, fm_ex_mul(x, c2, c3), 6));
    assert_true(is_const_value(x, fm_ex_add(x, c2, c3), 5));
    assert_true(is_const_value(x, fm_ex_sub(x, c2, c3), -1));
    assert_true(is_const_value(x, fm_ex_div(x, c3, c2), 1.5));
    assert_true(is_const_value(x, fm_ex_sqrt(x, fm_ex_const(x, 4)), 2));
    assert_true(is_const_value(x, fm_ex_sin(x, c2), sin(2.0)));
    assert_true(is_const_value(x, fm_ex_cos(x, c3), cos(3.0)));
    fm_ex six_q = fm_ex_mul(x, fm_ex_const(x, 6), q);
    assert_int_equal(fm_ex_mul(x, c2, fm_ex_mul(x, c3, q)), six_q);
    assert_int_equal(fm_ex_mul(x, fm_ex_mul(x, q, c3), c2), six_q);
    fm_ex q5 = fm_ex_add(x, fm_ex_const(x, 5), q);
    assert_int_equal(fm_ex_add(x, fm_ex_add(x, q, c2), c3), q5);
    assert_int_equal(fm_ex_add(x, c2, fm_ex_add(x, c3, q)), q5);
    // constants float out of sums and products
    assert_int_equal(fm_ex_add(x, fm_ex_add(x, c2, q), fm_ex_add(x, c3, r)),
                     fm_ex_add(x, fm_ex_const(x, 5), fm_ex_add(x, q, r)));
    assert_int_equal(fm_ex_mul(x, fm_ex_mul(x, c2, q), fm_ex_mul(x, c3, r)),
                     fm_ex_mul(x, fm_ex_const(x, 6), fm_ex_mul(x, q, r)));
    assert_int_equal(fm_ex_add(x, q, q), fm_ex_mul(x, c2, q));
    // like terms collect, also through negation
    fm_ex five_q = fm_ex_mul(x, fm_ex_const(x, 5), q);
    assert_int_equal(fm_ex_add(x, fm_ex_mul(x, c2, q), fm_ex_mul(x, c3, q)),
                     five_q);
    assert_int_equal(fm_ex_add(x, q, fm_ex_mul(x, fm_ex_const(x, 4), q)),
                     five_q);
    assert_int_equal(fm_ex_sub(x, fm_ex_mul(x, fm_ex_const(x, 8), q),
                               fm_ex_mul(x, c3, q)), five_q);
    assert_true(fm_ex_is_zero(x, fm_ex_sub(x, five_q, five_q)));
    // c sin^2 + c cos^2 = c, for the same argument only
    fm_ex s = fm_ex_sin(x, q), co = fm_ex_cos(x, q), cr = fm_ex_cos(x, r);
    fm_ex s2 = fm_ex_mul(x, s, s), co2 = fm_ex_mul(x, co, co);
    assert_true(is_const_value(x, fm_ex_add(x, s2, co2), 1));
    assert_true(is_const_value(x, fm_ex_add(x, fm_ex_mul(x, c3, co2),
                                            fm_ex_mul(x, c3, s2)), 3));
    assert_false(fm_ex_is_const(x, fm_ex_add(x, fm_ex_mul(x, c2, co2),
                                             fm_ex_mul(x, c3, s2)), NULL));
    assert_false(fm_ex_is_const(x, fm_ex_add(x, s2, fm_ex_mul(x, cr, cr)),
                                NULL));
    // exact reciprocals become products, others stay divisions
    assert_int_equal(fm_ex_div(x, q, fm_ex_const(x, 4)),
                     fm_ex_mul(x, fm_ex_const(x, 0.25), q));
    assert_int_equal(fm_ex_node(x, fm_ex_div(x, q, c3))->op, FM_EX_DIV);
    fm_ex_pool_free(x);
}

//---- calculus ----

static void test_diff_fd(void **state)
{
    (void)state;
    uint64_t s = 12345;
    fm_expool *x = fm_ex_pool_new();
    for (int trial = 0; trial < 200; trial++) {
        fm_ex e = rand_expr(x, &s, 5);
        double q[NQ], qd[NQ], qdd[NQ], p[1];
        rand_state(&s, q, qd, qdd, p);
        for (int kind = 0; kind < 3; kind++) {
            enum fm_exop op = kind == 0 ? FM_EX_Q : kind == 1 ? FM_EX_QD
                                                              : FM_EX_P;
            int idx = kind == 2 ? 0 : (int)fm_test_rand(&s, 0, NQ);
            double *v = kind == 0 ? q : kind == 1 ? qd : p;
            fm_ex de = fm_ex_diff(x, e, op, idx);
            double h = 1e-5, save = v[idx];
            v[idx] = save + h;
            double fp = fm_ex_eval(x, e, q, qd, qdd, p);
            v[idx] = save - h;
            double fm = fm_ex_eval(x, e, q, qd, qdd, p);
            v[idx] = save;
            double fd = (fp - fm) / (2 * h);
            double an = fm_ex_eval(x, de, q, qd, qdd, p);
            assert_close(an, fd, 1e-6, 1e-6);
        }
    }
    // derivative by a variable absent from the expression is zero
    fm_ex e = fm_ex_sin(x, fm_ex_var(x, FM_EX_Q, 0));
    assert_true(fm_ex_is_zero(x, fm_ex_diff(x, e, FM_EX_Q, 1)));
    assert_true(fm_ex_is_zero(x, fm_ex_diff(x, e, FM_EX_QD, 0)));
    assert_int_equal(fm_ex_diff(x, e, FM_EX_Q, 0),
                     fm_ex_cos(x, fm_ex_var(x, FM_EX_Q, 0)));
    fm_ex_pool_free(x);
}

static void test_dt_fd(void **state)
{
    (void)state;
    uint64_t s = 777;
    fm_expool *x = fm_ex_pool_new();
    for (int trial = 0; trial < 200; trial++) {
        fm_ex e = rand_expr(x, &s, 5);
        fm_ex de = fm_ex_dt(x, e);
        double q0[NQ], qd0[NQ], qdd[NQ], p[1];
        rand_state(&s, q0, qd0, qdd, p);
        // along q(t) = q0 + qd0 t + qdd t^2/2, qd(t) = qd0 + qdd t
        double h = 1e-5, f[2];
        for (int k = 0; k < 2; k++) {
            double t = k ? -h : h, q[NQ], qd[NQ];
            for (int i = 0; i < NQ; i++) {
                q[i] = q0[i] + qd0[i] * t + 0.5 * qdd[i] * t * t;
                qd[i] = qd0[i] + qdd[i] * t;
            }
            f[k] = fm_ex_eval(x, e, q, qd, qdd, p);
        }
        double fd = (f[0] - f[1]) / (2 * h);
        assert_close(fm_ex_eval(x, de, q0, qd0, qdd, p), fd, 1e-6, 1e-6);
    }
    // d/dt sin(q0) = cos(q0) qd0 exactly
    fm_ex q0 = fm_ex_var(x, FM_EX_Q, 0), qd0 = fm_ex_var(x, FM_EX_QD, 0);
    assert_int_equal(fm_ex_dt(x, fm_ex_sin(x, q0)),
                     fm_ex_mul(x, fm_ex_cos(x, q0), qd0));
    assert_int_equal(fm_ex_dt(x, qd0), fm_ex_var(x, FM_EX_QDD, 0));
    assert_true(fm_ex_is_zero(x, fm_ex_dt(x, fm_ex_var(x, FM_EX_P, 0))));
    fm_ex_pool_free(x);
}

static void test_subst(void **state)
{
    (void)state;
    uint64_t s = 99;
    fm_expool *x = fm_ex_pool_new();
    for (int trial = 0; trial < 100; trial++) {
        fm_ex e = rand_expr(x, &s, 5);
        double q[NQ], qd[NQ], qdd[NQ], p[1];
        rand_state(&s, q, qd, qdd, p);
        int idx = (int)fm_test_rand(&s, 0, NQ);
        double v = fm_test_rand(&s, -1, 1);
        fm_ex es = fm_ex_subst(x, e, FM_EX_Q, idx, v);
        double qs[NQ];
        memcpy(qs, q, sizeof qs);
        qs[idx] = v;
        assert_close(fm_ex_eval(x, es, q, qd, qdd, p),
                     fm_ex_eval(x, e, qs, qd, qdd, p), 1e-12, 1e-12);
        // the substituted expression no longer depends on q[idx]
        assert_true(fm_ex_is_zero(x, fm_ex_diff(x, es, FM_EX_Q, idx)));
    }
    // freezing at zero prunes through the constructors
    fm_ex q0 = fm_ex_var(x, FM_EX_Q, 0), q1 = fm_ex_var(x, FM_EX_Q, 1);
    fm_ex e = fm_ex_add(x, fm_ex_mul(x, fm_ex_sin(x, q0), q1),
                        fm_ex_cos(x, q0));
    assert_true(is_const_value(x, fm_ex_subst(x, e, FM_EX_Q, 0, 0), 1));
    // untouched expressions keep their index
    assert_int_equal(fm_ex_subst(x, e, FM_EX_Q, 2, 0.5), e);
    fm_ex_pool_free(x);
}

//---- evaluation ----

static void test_eval_many(void **state)
{
    (void)state;
    uint64_t s = 4242;
    fm_expool *x = fm_ex_pool_new();
    enum { N = 50 };
    fm_ex e[N];
    for (int i = 0; i < N; i++)
        e[i] = rand_expr(x, &s, 6);
    double q[NQ], qd[NQ], qdd[NQ], p[1], out[N];
    rand_state(&s, q, qd, qdd, p);
    fm_ex_eval_many(x, e, N, q, qd, qdd, p, out);
    for (int i = 0; i < N; i++)
        assert_true(out[i] == fm_ex_eval(x, e[i], q, qd, qdd, p));
    // a hand-checked value, and NULL arrays as zero
    fm_ex a = fm_ex_add(x, fm_ex_mul(x, fm_ex_var(x, FM_EX_Q, 1),
                                     fm_ex_var(x, FM_EX_P, 0)),
                        fm_ex_div(x, fm_ex_const(x, 1),
                                  fm_ex_var(x, FM_EX_QD, 2)));
    double qq[3] = {0, 3, 0}, vv[3] = {0, 0, 4}, pp[1] = {0.5};
    assert_true(fm_ex_eval(x, a, qq, vv, NULL, pp) == 1.75);
    assert_true(fm_ex_eval(x, fm_ex_cos(x, fm_ex_var(x, FM_EX_Q, 0)), NULL,
                           NULL, NULL, NULL) == 1.0);
    fm_ex_pool_free(x);
}

// a 10^5-deep chain: nothing may recurse over the depth
static void test_deep(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex q = fm_ex_var(x, FM_EX_Q, 0), one = fm_ex_const(x, 1);
    fm_ex e = one;
    int n = 100000;
    for (int i = 0; i < n; i++) // Horner: e = 1 + q + ... + q^n
        e = fm_ex_add(x, fm_ex_mul(x, e, q), one);
    double qv = 0.5;
    double want = (1 - pow(qv, n + 1)) / (1 - qv);
    assert_close(fm_ex_eval(x, e, &qv, NULL, NULL, NULL), want, 1e-12, 0);
    fm_ex de = fm_ex_diff(x, e, FM_EX_Q, 0);
    double dwant = (1 - (n + 1) * pow(qv, n) + n * pow(qv, n + 1)) /
                   ((1 - qv) * (1 - qv));
    assert_close(fm_ex_eval(x, de, &qv, NULL, NULL, NULL), dwant, 1e-12, 0);
    fm_ex es = fm_ex_subst(x, e, FM_EX_Q, 0, 0.0);
    assert_true(is_const_value(x, es, 1));
    FILE *f = fopen("/dev/null", "w");
    assert_non_null(f);
    fm_ex_print(x, e, f); // bounded: prints a prefix and "..."
    fclose(f);
    fm_ex_pool_free(x);
}

//---- hints and printing ----

static void test_hint(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex a = fm_ex_sin(x, fm_ex_var(x, FM_EX_Q, 0));
    assert_null(fm_ex_hint_of(x, a));
    char buf[16] = "S0";
    fm_ex_hint(x, a, buf);
    strcpy(buf, "XX"); // the pool keeps its own copy
    fm_ex_hint(x, a, "other"); // the first hint wins
    assert_string_equal(fm_ex_hint_of(x, a), "S0");
    for (int i = 0; i < 5000; i++) { // grow the hint storage
        char h[32];
        snprintf(h, sizeof h, "t%d", i);
        fm_ex_hint(x, fm_ex_const(x, i + 0.5), h);
    }
    assert_string_equal(fm_ex_hint_of(x, fm_ex_const(x, 4321.5)), "t4321");
    assert_string_equal(fm_ex_hint_of(x, a), "S0");
    fm_ex_pool_free(x);
}

// e printed into a string
static char *print_str(fm_expool *x, fm_ex e)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    fm_ex_print(x, e, f);
    fclose(f);
    return buf;
}

static void test_print(void **state)
{
    (void)state;
    fm_expool *x = fm_ex_pool_new();
    fm_ex q0 = fm_ex_var(x, FM_EX_Q, 0), q1 = fm_ex_var(x, FM_EX_Q, 1);
    fm_ex p0 = fm_ex_var(x, FM_EX_P, 0);
    struct { fm_ex e; const char *want; } cases[] = {
        {fm_ex_sub(x, q0, q1), "q[0] - q[1]"},
        {fm_ex_sub(x, q1, q0), "q[1] - q[0]"},
        {fm_ex_mul(x, fm_ex_add(x, q0, q1), p0), "p[0]*(q[0] + q[1])"},
        {fm_ex_neg(x, fm_ex_mul(x, q0, q1)), "-(q[0]*q[1])"},
        {fm_ex_div(x, q0, fm_ex_mul(x, q1, p0)), "q[0]/(q[1]*p[0])"},
        {fm_ex_mul(x, fm_ex_const(x, 0.1), fm_ex_sin(x, q0)),
         "0.10000000000000001*sin(q[0])"},
        {fm_ex_sub(x, q0, fm_ex_sub(x, q1, p0)), "q[0] - (q[1] - p[0])"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *s = print_str(x, cases[i].e);
        assert_string_equal(s, cases[i].want);
        free(s);
    }
    fm_ex_pool_free(x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hashcons),   cmocka_unit_test(test_commutative),
        cmocka_unit_test(test_prune),      cmocka_unit_test(test_fold),
        cmocka_unit_test(test_diff_fd),    cmocka_unit_test(test_dt_fd),
        cmocka_unit_test(test_subst),      cmocka_unit_test(test_eval_many),
        cmocka_unit_test(test_deep),       cmocka_unit_test(test_hint),
        cmocka_unit_test(test_print),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

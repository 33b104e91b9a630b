/* test_emit.c: the emitter on hand-built expression sets, compiled with
 * libtcc in the test and compared with fm_ex_eval */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libtcc.h>

#include "generator/emit.h"

#define NDOF 3
#define NPARAM 2

//---- a hand-built fm_dyn ----

// a random smooth expression of q, qd and p (no accelerations)
static fm_ex rand_expr(fm_expool *x, uint64_t *s, int depth)
{
    int r = (int)fm_test_rand(s, 0, depth > 0 ? 10 : 3);
    switch (r) {
    case 0: return fm_ex_var(x, FM_EX_Q, (int)fm_test_rand(s, 0, NDOF));
    case 1: return fm_ex_var(x, FM_EX_QD, (int)fm_test_rand(s, 0, NDOF));
    case 2:
        return fm_test_rand(s, 0, 1) < 0.3
                   ? fm_ex_var(x, FM_EX_P, (int)fm_test_rand(s, 0, NPARAM))
                   : fm_ex_const(x, fm_test_rand(s, -2, 2));
    }
    fm_ex a = rand_expr(x, s, depth - 1), b = rand_expr(x, s, depth - 1);
    switch (r) {
    case 3: return fm_ex_add(x, a, b);
    case 4: return fm_ex_sub(x, a, b);
    case 5: return fm_ex_mul(x, a, b);
    case 6:
        return fm_ex_div(x, a, fm_ex_add(x, fm_ex_const(x, 1.5),
                                         fm_ex_mul(x, b, b)));
    case 7: return fm_ex_sin(x, a);
    case 8: return fm_ex_cos(x, a);
    default:
        return fm_ex_sqrt(x, fm_ex_add(x, fm_ex_const(x, 1), fm_ex_mul(x, a, a)));
    }
}

// every quantity filled with random expressions that share subexpressions
// (a common pool of terms), M symmetric, some entries zero or negated
static void build_dyn(fm_dyn *d, uint64_t seed)
{
    memset(d, 0, sizeof *d);
    d->pool = fm_ex_pool_new();
    d->ndof = NDOF;
    d->nbody = 2;
    fm_expool *x = d->pool;
    uint64_t s = seed;
    fm_ex common[8];
    for (int i = 0; i < 8; i++)
        common[i] = rand_expr(x, &s, 4);
    fm_ex_hint(x, common[0], "R1_11");
    fm_ex_hint(x, common[1], "R1_11"); // a duplicate hint must not clash
    fm_ex_hint(x, common[2], "t1");    // nor one that looks like ours
    fm_ex_hint(x, common[3], "M_PI");  // nor a macro of <math.h>
    fm_ex_hint(x, common[4], "double"); // nor a keyword
    int sizes[FM_NQUANT] = {NDOF * NDOF, NDOF, NDOF, NDOF, 12, 6 * NDOF, 6,
                            3 * 2};
    for (int k = 0; k < FM_NQUANT; k++) {
        d->nout[k] = sizes[k];
        d->out[k] = calloc(sizes[k], sizeof(fm_ex));
        for (int i = 0; i < sizes[k]; i++) {
            int pick = (int)fm_test_rand(&s, 0, 10);
            fm_ex e;
            if (pick == 0)
                e = fm_ex_const(x, 0);
            else if (pick == 1)
                e = fm_ex_neg(x, common[(int)fm_test_rand(&s, 0, 8)]);
            else
                e = fm_ex_add(x, fm_ex_mul(x, common[(int)fm_test_rand(&s, 0, 8)],
                                           rand_expr(x, &s, 3)),
                              common[(int)fm_test_rand(&s, 0, 8)]);
            d->out[k][i] = e;
        }
    }
    for (int i = 0; i < NDOF; i++)
        for (int j = 0; j < i; j++)
            d->out[FM_MASS][i * NDOF + j] = d->out[FM_MASS][j * NDOF + i];
    // the inverse dynamics reads qdd too: linear in it, as tau is
    d->inv = calloc(NDOF, sizeof(fm_ex));
    for (int i = 0; i < NDOF; i++) {
        fm_ex e = common[(int)fm_test_rand(&s, 0, 8)];
        for (int j = 0; j < NDOF; j++)
            e = fm_ex_add(x, e, fm_ex_mul(x, fm_ex_var(x, FM_EX_QDD, j),
                                          rand_expr(x, &s, 3)));
        d->inv[i] = e;
    }
}

//---- libtcc ----

static void tcc_err(void *opaque, const char *msg)
{
    (void)opaque;
    print_error("tcc: %s\n", msg);
}

// compile src in memory and look up prefix_<quantity>; fails the test on
// any diagnostic
static TCCState *compile(const char *src, const char *prefix,
                         fm_kernel fn[FM_NQUANT])
{
    TCCState *s = tcc_new();
    assert_non_null(s);
    tcc_set_error_func(s, NULL, tcc_err);
    tcc_set_lib_path(s, FM_TCC_LIB_DIR);
    tcc_set_options(s, "-Werror");
    tcc_add_sysinclude_path(s, FM_TCC_LIB_DIR "/include");
    tcc_add_sysinclude_path(s, "/usr/include");
    tcc_add_sysinclude_path(s, "/usr/include/x86_64-linux-gnu");
    tcc_set_output_type(s, TCC_OUTPUT_MEMORY);
    assert_int_equal(tcc_compile_string(s, src), 0);
    tcc_add_symbol(s, "sin", (const void *)sin);
    tcc_add_symbol(s, "cos", (const void *)cos);
    tcc_add_symbol(s, "sqrt", (const void *)sqrt);
    assert_true(tcc_relocate(s, TCC_RELOCATE_AUTO) >= 0);
    for (int k = 0; k < FM_NQUANT; k++) {
        char name[128];
        snprintf(name, sizeof name, "%s_%s", prefix, fm_quantity_name[k]);
        void *p = tcc_get_symbol(s, name);
        assert_non_null(p);
        memcpy(&fn[k], &p, sizeof p);
    }
    return s;
}

// the inverse dynamics kernel of a compiled build_dyn
static fm_kernel inverse_of(TCCState *s, const char *prefix)
{
    char name[128];
    snprintf(name, sizeof name, "%s_inverse", prefix);
    void *p = tcc_get_symbol(s, name);
    assert_non_null(p);
    fm_kernel k;
    memcpy(&k, &p, sizeof p);
    return k;
}

// every kernel at one state, into out[k] (k-th block of 64 doubles)
static void run_all(const fm_code *c, fm_kernel fn[FM_NQUANT], const double *q,
                    const double *qd, const double *p, double out[][64])
{
    double *w = calloc(c->nwork + 1, sizeof *w);
    for (int k = 0; k < FM_NQUANT; k++) {
        for (int i = 0; i < 64; i++)
            out[k][i] = NAN; // every entry must be written
        fn[k](q, qd, p, out[k], w);
    }
    free(w);
}

//---- tests ----

// compiled kernels give exactly what fm_ex_eval gives
static void check_against_eval(int max_stmts)
{
    fm_dyn d;
    build_dyn(&d, 2024);
    fm_code c;
    fm_error err = {0};
    fm_emit_opts opts = {.max_stmts = max_stmts};
    assert_int_equal(fm_emit(NULL, &d, "tm", &opts, &c, &err), 0);
    assert_non_null(strstr(c.c_src, "generated by flexmill - do not edit"));
    assert_non_null(strstr(c.h_src, "#define tm_NDOF 3"));
    assert_null(strstr(c.c_src, "#include \"")); // self-contained
    fm_kernel fn[FM_NQUANT];
    TCCState *s = compile(c.c_src, "tm", fn);
    uint64_t rs = 5;
    for (int trial = 0; trial < 20; trial++) {
        double q[NDOF], qd[NDOF], p[NPARAM], got[FM_NQUANT][64];
        for (int i = 0; i < NDOF; i++) {
            q[i] = fm_test_rand(&rs, -2, 2);
            qd[i] = fm_test_rand(&rs, -2, 2);
        }
        for (int i = 0; i < NPARAM; i++)
            p[i] = fm_test_rand(&rs, 0.5, 3);
        run_all(&c, fn, q, qd, p, got);
        for (int k = 0; k < FM_NQUANT; k++) {
            double want[64];
            fm_ex_eval_many(d.pool, d.out[k], d.nout[k], q, qd, NULL, p, want);
            for (int i = 0; i < d.nout[k]; i++)
                assert_true(got[k][i] == want[i]); // the same arithmetic
            assert_true(isnan(got[k][d.nout[k]])); // and nothing beyond
        }
        // the inverse dynamics: qdd in out, tau back in out, stale w
        double qdd[NDOF], tau[NDOF + 1], want[NDOF];
        double *w = malloc((c.nwork + 1) * sizeof *w);
        assert_non_null(w);
        for (int i = 0; i <= c.nwork; i++)
            w[i] = NAN;
        for (int i = 0; i < NDOF; i++)
            tau[i] = qdd[i] = fm_test_rand(&rs, -5, 5);
        tau[NDOF] = NAN;
        inverse_of(s, "tm")(q, qd, p, tau, w);
        fm_ex_eval_many(d.pool, d.inv, NDOF, q, qd, qdd, p, want);
        for (int i = 0; i < NDOF; i++)
            assert_true(tau[i] == want[i]);
        assert_true(isnan(tau[NDOF]));
        free(w);
    }
    tcc_delete(s);
    fm_code_free(&c);
    fm_dyn_free(&d);
}

static void test_compile_eval(void **state)
{
    (void)state;
    check_against_eval(0);
}

// tiny chunks: many static functions, values carried in w[]
static void test_chunks(void **state)
{
    (void)state;
    check_against_eval(3);
    fm_dyn d;
    build_dyn(&d, 2024);
    fm_code c1, c3;
    fm_error err = {0};
    fm_emit_opts o3 = {.max_stmts = 3};
    assert_int_equal(fm_emit(NULL, &d, "tm", NULL, &c1, &err), 0);
    assert_int_equal(fm_emit(NULL, &d, "tm", &o3, &c3, &err), 0);
    assert_int_equal(c1.nchunk[FM_MASS], 1);
    assert_true(c3.nchunk[FM_MASS] > 3);
    assert_true(c3.nwork > 0);
    assert_non_null(strstr(c3.c_src, "tm_mass_1(q, qd, p, out, w);"));
    assert_null(strstr(c1.c_src, "w["));           // one chunk: no work array
    assert_non_null(strstr(c3.c_src, " = w["));    // a value loaded by name
    assert_int_equal(c1.nwork, 0);
    // chunking moves statements around but emits the same operations
    for (int k = 0; k < FM_NQUANT; k++) {
        assert_int_equal(c1.nstmt[k], c3.nstmt[k]);
        assert_int_equal(c1.ops[k].add, c3.ops[k].add);
        assert_int_equal(c1.ops[k].mul, c3.ops[k].mul);
        assert_int_equal(c1.ops[k].trig, c3.ops[k].trig);
    }
    fm_code_free(&c1);
    fm_code_free(&c3);
    fm_dyn_free(&d);
}

// every chunk size gives the same numbers, down to one statement a chunk
static void test_chunk_sizes(void **state)
{
    (void)state;
    int sizes[] = {1, 2, 5, 17, 64};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++)
        check_against_eval(sizes[i]);
}

// same input, same bytes: also from a second pool built the same way
static void test_deterministic(void **state)
{
    (void)state;
    fm_dyn d1, d2;
    build_dyn(&d1, 77);
    build_dyn(&d2, 77);
    fm_code a, b, c;
    fm_error err = {0};
    fm_emit_opts o = {.max_stmts = 7};
    assert_int_equal(fm_emit(NULL, &d1, "tm", &o, &a, &err), 0);
    assert_int_equal(fm_emit(NULL, &d1, "tm", &o, &b, &err), 0);
    assert_int_equal(fm_emit(NULL, &d2, "tm", &o, &c, &err), 0);
    assert_string_equal(a.c_src, b.c_src);
    assert_string_equal(a.h_src, b.h_src);
    assert_string_equal(a.c_src, c.c_src);
    assert_string_equal(a.h_src, c.h_src);
    fm_code_free(&a);
    fm_code_free(&b);
    fm_code_free(&c);
    fm_dyn_free(&d1);
    fm_dyn_free(&d2);
}

// a case counted by hand, and its text
static void test_op_counts(void **state)
{
    (void)state;
    fm_dyn d;
    memset(&d, 0, sizeof d);
    d.pool = fm_ex_pool_new();
    d.ndof = 2;
    fm_expool *x = d.pool;
    fm_ex q0 = fm_ex_var(x, FM_EX_Q, 0), q1 = fm_ex_var(x, FM_EX_Q, 1);
    fm_ex qd1 = fm_ex_var(x, FM_EX_QD, 1), p0 = fm_ex_var(x, FM_EX_P, 0);
    fm_ex a = fm_ex_mul(x, q0, q1); // used three times: one statement
    fm_ex_hint(x, a, "Q01");
    fm_ex g[3] = {
        fm_ex_add(x, a, fm_ex_sin(x, q0)),                         // 1 add, 1 trig
        fm_ex_sub(x, fm_ex_mul(x, a, p0), fm_ex_div(x, qd1, q1)), // add mul div
        fm_ex_neg(x, a),                                          // 1 mul
    };
    d.nout[FM_F_GRAVITY] = 3;
    d.out[FM_F_GRAVITY] = g;
    fm_code c;
    fm_error err = {0};
    assert_int_equal(fm_emit(NULL, &d, "hc", NULL, &c, &err), 0);
    fm_ops o = c.ops[FM_F_GRAVITY];
    assert_int_equal(o.add, 2);
    assert_int_equal(o.mul, 3); // q0*q1, p0*Q01, -Q01
    assert_int_equal(o.div, 1);
    assert_int_equal(o.trig, 1);
    assert_int_equal(o.other, 0);
    assert_int_equal(c.nstmt[FM_F_GRAVITY], 4);
    assert_non_null(strstr(c.c_src, "const double Q01 = q[0]*q[1];"));
    assert_non_null(strstr(c.c_src, "out[0] = Q01 + sin(q[0]);"));
    assert_non_null(strstr(c.c_src, "out[1] = p[0]*Q01 - qd[1]/q[1];"));
    assert_non_null(strstr(c.c_src, "out[2] = -Q01;"));
    for (int k = 0; k < FM_NQUANT; k++)
        if (k != FM_F_GRAVITY)
            assert_int_equal(c.nstmt[k], 0);
    // the entry view: its dependencies, then the entry
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_int_equal(fm_emit_entry(&d, FM_F_GRAVITY, 1, f), 0);
    assert_int_equal(fm_emit_entry(&d, FM_F_GRAVITY, 3, f), FM_BADINPUT);
    fclose(f);
    // Q01 has one use in this entry alone: inlined, association kept
    assert_string_equal(buf, "F_gravity[1] = p[0]*(q[0]*q[1]) - qd[1]/q[1];\n");
    free(buf);
    fm_code_free(&c);
    fm_ex_pool_free(d.pool);
}

// kernels take no accelerations: an output needing qdd is refused
static void test_qdd_refused(void **state)
{
    (void)state;
    fm_dyn d;
    memset(&d, 0, sizeof d);
    d.pool = fm_ex_pool_new();
    d.ndof = 1;
    fm_ex e = fm_ex_mul(d.pool, fm_ex_var(d.pool, FM_EX_QDD, 0),
                        fm_ex_var(d.pool, FM_EX_Q, 0));
    d.nout[FM_H] = 1;
    d.out[FM_H] = &e;
    fm_code c;
    fm_error err = {0};
    assert_int_not_equal(fm_emit(NULL, &d, "bad", NULL, &c, &err), 0);
    assert_non_null(strstr(err.msg, "qdd"));
    assert_null(c.c_src);
    fm_error err2 = {0};
    assert_int_not_equal(fm_emit(NULL, &d, "not valid", NULL, &c, &err2), 0);
    fm_ex_pool_free(d.pool);
}

// a 20000-deep chain: bounded statements, chunks chained through w[]
static void test_deep_chain(void **state)
{
    (void)state;
    fm_dyn d;
    memset(&d, 0, sizeof d);
    d.pool = fm_ex_pool_new();
    d.ndof = 1;
    fm_expool *x = d.pool;
    fm_ex q = fm_ex_var(x, FM_EX_Q, 0), e = fm_ex_const(x, 1);
    for (int i = 0; i < 20000; i++) // e = 1 + q e, Horner
        e = fm_ex_add(x, fm_ex_mul(x, e, q), fm_ex_const(x, 1));
    d.nout[FM_COM] = 1;
    d.out[FM_COM] = &e;
    fm_code c;
    fm_error err = {0};
    assert_int_equal(fm_emit(NULL, &d, "deep", NULL, &c, &err), 0);
    assert_true(c.nchunk[FM_COM] > 1);
    assert_true(c.nwork <= 2); // each chunk hands one value to the next
    assert_int_equal(c.ops[FM_COM].add, 20000);
    assert_int_equal(c.ops[FM_COM].mul, 19999); // 1*q is q
    fm_kernel fn[FM_NQUANT];
    TCCState *s = compile(c.c_src, "deep", fn);
    double qv = 0.5, w[4], out = 0;
    fn[FM_COM](&qv, NULL, NULL, &out, w);
    assert_true(out == fm_ex_eval(x, e, &qv, NULL, NULL, NULL));
    tcc_delete(s);
    fm_code_free(&c);
    fm_ex_pool_free(d.pool);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_compile_eval),  cmocka_unit_test(test_chunks),
        cmocka_unit_test(test_chunk_sizes),
        cmocka_unit_test(test_deterministic), cmocka_unit_test(test_op_counts),
        cmocka_unit_test(test_qdd_refused),   cmocka_unit_test(test_deep_chain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

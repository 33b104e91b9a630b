/* test_massloop.c: M emitted as a loop over the composite-rigid-body
 * products (fm_dyn's crb_* form) computes what out[FM_MASS] says, entry
 * by entry: compiled with libtcc (no contraction), to rounding, with the
 * structural zeros of a tree exact and the armatures; and the expanded
 * form (fm_emit_opts.expanded, what the tcc backend runs) agrees too. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libtcc.h>

#include "generator/dyn.h"
#include "generator/emit.h"
#include "topo_build.h"

//---- libtcc ----

static void tcc_err(void *opaque, const char *msg)
{
    (void)opaque;
    print_error("tcc: %s\n", msg);
}

// compile src in memory and return prefix_mass; fails on any diagnostic
static TCCState *compile_mass(const char *src, const char *prefix,
                              fm_kernel *fn)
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
    char name[128];
    snprintf(name, sizeof name, "%s_mass", prefix);
    void *p = tcc_get_symbol(s, name);
    assert_non_null(p);
    memcpy(fn, &p, sizeof p);
    return s;
}

// the C source with its own header inlined in place of the #include
static char *joined(const fm_code *c)
{
    char inc[128];
    snprintf(inc, sizeof inc, "#include \"%s.h\"", c->prefix);
    const char *at = strstr(c->c_src, inc);
    size_t nc = strlen(c->c_src), nh = strlen(c->h_src);
    char *s = calloc(nc + nh + 2, 1);
    assert_non_null(s);
    if (!at) {
        memcpy(s, c->c_src, nc);
        return s;
    }
    memcpy(s, c->c_src, at - c->c_src);
    strcat(s, c->h_src);
    strcat(s, "\n");
    strcat(s, at + strlen(inc));
    return s;
}

//---- checks ----

// M of t from the loop form and the expanded form, against fm_ex_eval at
// random states; returns the number of structural zeros seen
static int check_model(fm_topo *t, int expect_loop)
{
    fm_dyn d;
    fm_error err = {0};
    assert_int_equal(fm_dyn_build(t, &d, &err), 0);
    assert_non_null(d.crb_S);
    int n = d.ndof, zeros = 0;
    fm_code cl, ce;
    // several chunks: S and F cross them in w
    fm_emit_opts o = {.max_stmts = 50}, oe = {.max_stmts = 50, .expanded = 1};
    assert_int_equal(fm_emit(t, &d, t->name, &o, &cl, &err), 0);
    assert_int_equal(fm_emit(t, &d, t->name, &oe, &ce, &err), 0);
    assert_int_equal(strstr(cl.c_src, "M_ij = M_ji") != NULL, expect_loop);
    assert_null(strstr(ce.c_src, "M_ij = M_ji"));
    char *sl = joined(&cl), *se = joined(&ce);
    fm_kernel fl, fe;
    TCCState *tl = compile_mass(sl, t->name, &fl);
    TCCState *te = compile_mass(se, t->name, &fe);
    double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
    double *p = calloc(t->nparam + 1, sizeof *p);
    double *ml = calloc(n * n + 1, sizeof *ml), *me = calloc(n * n + 1, sizeof *me);
    double *want = calloc(n * n, sizeof *want);
    double *wl = calloc(cl.nwork + 1, sizeof *wl), *we = calloc(ce.nwork + 1, sizeof *we);
    for (int i = 0; i < t->nparam; i++)
        p[i] = t->param[i].value;
    uint64_t rs = 17;
    for (int trial = 0; trial < 10; trial++) {
        for (int i = 0; i < n; i++)
            q[i] = fm_test_rand(&rs, -3, 3);
        for (int i = 0; i <= n * n; i++)
            ml[i] = me[i] = NAN; // every entry must be written, none beyond
        fl(q, qd, p, ml, wl);
        fe(q, qd, p, me, we);
        fm_ex_eval_many(d.pool, d.out[FM_MASS], n * n, q, qd, NULL, p, want);
        // the loop sums in the order of the expressions, but the pool
        // folds products of constants as it builds them: equal to rounding
        double nrm = 0;
        for (int i = 0; i < n * n; i++)
            nrm = fmax(nrm, fabs(want[i]));
        for (int i = 0; i < n * n; i++) {
            assert_close(ml[i], want[i], 1e-14, 1e-14 * nrm);
            assert_close(me[i], want[i], 1e-14, 1e-14 * nrm);
            if (want[i] == 0) { // structural zeros stay exact
                assert_true(ml[i] == 0);
                assert_true(me[i] == 0);
            }
            zeros += trial == 0 && want[i] == 0;
        }
        assert_true(isnan(ml[n * n]));
        assert_true(isnan(me[n * n]));
    }
    free(q);
    free(qd);
    free(p);
    free(ml);
    free(me);
    free(want);
    free(wl);
    free(we);
    free(sl);
    free(se);
    tcc_delete(tl);
    tcc_delete(te);
    fm_code_free(&cl);
    fm_code_free(&ce);
    fm_dyn_free(&d);
    return zeros;
}

// a skewed serial chain with armatures: the vectorizable loop
static void test_chain(void **state)
{
    (void)state;
    fm_topo t;
    fm_tb_chain(&t, 11, FM_TB_SKEW); // 11: blocks of 4 and a remainder
    for (int b = 0; b < t.nbody; b++)
        if (t.body[b].joint != FM_JOINT_FIXED)
            t.body[b].armature = 0.01 * (b + 1);
    assert_int_equal(check_model(&t, 1), 0);
    fm_topo_free(&t);
}

// a tree: the parent-table loop leaves the pairs on different branches 0
static void test_tree(void **state)
{
    (void)state;
    fm_topo t;
    fm_tb_tree(&t);
    assert_true(check_model(&t, 1) > 0);
    fm_topo_free(&t);
}

// the tool-mass system: prismatic DOFs (S with a zero angular part)
static void test_tool_mass(void **state)
{
    (void)state;
    fm_topo t;
    fm_tb_tool_mass(&t, 30, 20);
    check_model(&t, 1);
    fm_topo_free(&t);
}

// the loop's op count: 11 flops per ancestor pair, over the expanded form
static void test_ops(void **state)
{
    (void)state;
    fm_topo t;
    fm_tb_chain(&t, 8, FM_TB_SKEW);
    fm_dyn d;
    fm_error err = {0};
    assert_int_equal(fm_dyn_build(&t, &d, &err), 0);
    fm_code c;
    assert_int_equal(fm_emit(&t, &d, t.name, NULL, &c, &err), 0);
    // the products alone: 36 pairs of 6 mul and 5 add
    assert_true(c.ops[FM_MASS].mul >= 36 * 6);
    assert_true(c.ops[FM_MASS].add >= 36 * 5);
    char line[64];
    snprintf(line, sizeof line, "%ld add, %ld mul", c.ops[FM_MASS].add,
             c.ops[FM_MASS].mul);
    assert_non_null(strstr(c.c_src, line)); // the comment says the same
    fm_code_free(&c);
    fm_dyn_free(&d);
    fm_topo_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chain),
        cmocka_unit_test(test_tree),
        cmocka_unit_test(test_tool_mass),
        cmocka_unit_test(test_ops),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_opcount.c: the cost of the generated M and h grows as the method
 * says (O(n^2) and O(n) on a serial chain), measured on the expression DAG.
 *
 * Counts the operations of every node one quantity's entries reach, as the
 * emitter writes them (one statement per node, shared nodes once): M and h
 * are separate functions, so what they share is counted in each.  Prints
 * the table and the fitted exponents.
 */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "generator/dyn.h"
#include "topo_build.h"

typedef struct opc {
    long add, mul, neg, div, trig;
} opc;

// operations of the nodes reachable from the entries of quantity k
static opc count_ops(const fm_dyn *d, enum fm_quantity k)
{
    const fm_expool *x = d->pool;
    int nn = fm_ex_count(x);
    unsigned char *need = calloc(nn + 1, 1);
    for (int i = 0; i < d->nout[k]; i++)
        need[d->out[k][i]] = 1;
    // operands have smaller indices than their node: one backward sweep
    opc c = {0};
    for (int e = nn - 1; e >= 0; e--) {
        if (!need[e])
            continue;
        const fm_exnode *n = fm_ex_node(x, e);
        if (n->a >= 0)
            need[n->a] = 1;
        if (n->b >= 0)
            need[n->b] = 1;
        switch (n->op) {
        case FM_EX_ADD: c.add++; break;
        case FM_EX_MUL: c.mul++; break;
        case FM_EX_NEG: c.neg++; break;
        case FM_EX_DIV: c.div++; break;
        case FM_EX_SIN: case FM_EX_COS: c.trig++; break;
        default: break;
        }
    }
    free(need);
    return c;
}

static long flops(opc c)
{
    return c.add + c.mul + c.div;
}

// least-squares slope of log y against log x
static double slope(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        double lx = log(x[i]), ly = log(y[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static void run_chains(enum fm_tb_chain kind, double *eM, double *eh,
                       long *at40)
{
    static const int sizes[] = {6, 12, 24, 40, 80};
    enum { NS = sizeof sizes / sizeof sizes[0] };
    double xs[NS], yM[NS], yh[NS];
    printf("%s chain: n, M (add mul neg), h (add mul neg), flops M, h, M+h, "
           "sin/cos\n", kind == FM_TB_DH ? "DH" : "skewed");
    for (int s = 0; s < NS; s++) {
        fm_topo t;
        fm_dyn d;
        fm_error err = {0};
        fm_tb_chain(&t, sizes[s], kind);
        assert_int_equal(fm_dyn_build(&t, &d, &err), 0);
        opc m = count_ops(&d, FM_MASS), h = count_ops(&d, FM_H);
        xs[s] = sizes[s];
        yM[s] = flops(m);
        yh[s] = flops(h);
        if (sizes[s] == 40)
            *at40 = flops(m) + flops(h);
        printf("  %3d  M %6ld %6ld %4ld  h %6ld %6ld %4ld  flops %7ld %7ld "
               "%7ld  trig %ld\n", sizes[s], m.add, m.mul, m.neg, h.add, h.mul,
               h.neg, flops(m), flops(h), flops(m) + flops(h), h.trig);
        fm_dyn_free(&d);
        fm_topo_free(&t);
    }
    *eM = slope(xs, yM, NS);
    *eh = slope(xs, yh, NS);
    printf("  fitted exponents: M %.3f, h %.3f\n", *eM, *eh);
}

static void test_exponents(void **state)
{
    (void)state;
    double eM, eh;
    long f40;
    run_chains(FM_TB_DH, &eM, &eh, &f40);
    assert_true(eM < 2.1);
    assert_true(eh < 1.2);
    // the method's growth, not a lucky constant: M really is quadratic
    assert_true(eM > 1.5);
    // the 40-DOF budget (design notes: ~20k; 21.8k measured): a guard
    // against a formulation change that silently costs more
    assert_true(f40 < 24000);
    run_chains(FM_TB_SKEW, &eM, &eh, &f40);
    assert_true(eM < 2.1);
    assert_true(eh < 1.2);
}

// flops of M and h of one model's flexible and rigid variants
static void count_model(const char *rel)
{
    fm_topo t, rig;
    fm_dyn d;
    fm_error err = {0};
    int rc = fm_topo_read_yaml(fm_test_src(rel), &t, &err);
    if (rc)
        print_error("%s\n", err.msg);
    assert_int_equal(rc, 0);
    assert_int_equal(fm_topo_rigid(&t, &rig, &err), 0);
    for (int r = 0; r < 2; r++) {
        assert_int_equal(fm_dyn_build(r ? &rig : &t, &d, &err), 0);
        opc m = count_ops(&d, FM_MASS), h = count_ops(&d, FM_H);
        printf("%s%s (%d DOF): flops M %ld, h %ld, M+h %ld\n", rel,
               r ? " rigid" : "", d.ndof, flops(m), flops(h),
               flops(m) + flops(h));
        // the same bound as the chains: at most ~quadratic, with room
        assert_true(flops(m) < 20L * d.ndof * d.ndof + 200L * d.ndof);
        assert_true(flops(h) < 400L * d.ndof);
        fm_dyn_free(&d);
    }
    fm_topo_free(&rig);
    fm_topo_free(&t);
}

// the shipped robots (a missing model is a failure, not a skip)
static void test_shipped(void **state)
{
    (void)state;
    count_model("models/tx200.yaml");
    count_model("models/chain40.yaml");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exponents),
        cmocka_unit_test(test_shipped),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_generated.c: the committed generated/NAME.c, as a user links them.
 *
 * CMake compiles every generated file with the system compiler (the
 * build's flags and -pedantic) into this executable; gentable.h lists
 * their kernels.  For every model in models/, both variants:
 *  - the file exists and its sizes are the model's;
 *  - every kernel (the eight quantities and the fused mass_h) writes all
 *    of its outputs and nothing beyond, and agrees to 1e-12 of the
 *    quantity's norm with what the runtime makes of the same model today
 *    (fm_model_build: generated in memory, expanded M, compiled by libtcc);
 *  - every quantity agrees with the independent oracle (eqs. 2-4 straight
 *    from the definitions, tests/support/oracle.c) to 1e-10.  This is the
 *    check of gcc's loop form of M on chain40 and tx200, whose cc build
 *    test_load leaves out for time.
 * cli_gen_up_to_date checks the files are current, byte for byte; this
 * checks that the bytes compute the dynamics.
 */
#include "fmtest.h"

#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "generator/topo.h"
#include "gentable.h"
#include "load/load.h"
#include "oracle.h"

// the row of generated file `prefix`, or NULL
static const fm_gen_file *find_file(const char *prefix, int *used)
{
    for (int i = 0; i < fm_gen_nfiles; i++)
        if (!strcmp(fm_gen_files[i].prefix, prefix)) {
            used[i] = 1;
            return &fm_gen_files[i];
        }
    return NULL;
}

// the kernel named name in a row
static const fm_gen_kernel *kernel(const fm_gen_file *g, const char *name)
{
    for (int i = 0; i < FM_GEN_NKERNEL; i++)
        if (!strcmp(g->k[i].name, name))
            return &g->k[i];
    print_error("%s: no kernel %s in the table\n", g->prefix, name);
    fail();
    return NULL;
}

static double norm2(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

static double max_abs(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s = fmax(s, fabs(v[i]));
    return s;
}

// call a linked kernel into out (n values, poisoned, one guard beyond)
static void call(const fm_gen_file *g, const fm_gen_kernel *k,
                 const double *q, const double *qd, const double *p,
                 double *out, double *w)
{
    for (int i = 0; i <= k->nout; i++)
        out[i] = NAN;
    for (int i = 0; i <= g->nwork; i++)
        w[i] = NAN; // its content on entry must not matter
    k->fn(q, qd, p, out, w);
    for (int i = 0; i < k->nout; i++)
        if (!isfinite(out[i])) {
            print_error("%s_%s: out[%d] = %g not written\n", g->prefix,
                        k->name, i, out[i]);
            fail();
        }
    assert_true(isnan(out[k->nout])); // nothing beyond
}

// a and b agree entry by entry to within tol
static void agree(const char *what, const char *name, const double *a,
                  const double *b, int n, double tol)
{
    for (int i = 0; i < n; i++)
        if (!(fabs(a[i] - b[i]) <= tol)) { // also catches NaN
            print_error("%s, %s[%d]: %.17g against %.17g (allowed %g)\n",
                        what, name, i, a[i], b[i], tol);
            fail();
        }
}

// one variant of one model: the linked file against libtcc and the oracle
static void check_variant(const fm_model *m, const fm_topo *t, int rigid,
                          int *used)
{
    char prefix[FM_NAME_MAX + 8];
    snprintf(prefix, sizeof prefix, "%s%s", m->name, rigid ? "_rigid" : "");
    const fm_gen_file *g = find_file(prefix, used);
    if (!g) {
        print_error("generated/%s.c is missing (run scripts/regen.sh)\n",
                    prefix);
        fail();
    }
    const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
    int n = fm_model_nq(m, rigid);
    assert_int_equal(g->ndof, n);
    assert_int_equal(g->nparam, m->nparam);
    assert_int_equal(g->nbody, kn->nbody);
    // (nwork differs: the runtime's tcc code has larger chunks)
    for (int k = 0; k < FM_NQUANT; k++)
        assert_int_equal(kernel(g, fm_quantity_name[k])->nout, kn->nout[k]);
    assert_int_equal(kernel(g, "mass_h")->nout, n * n + n);

    fm_oracle o;
    assert_int_equal(fm_oracle_init(&o, t), 0);
    assert_int_equal(o.ndof, n);
    fm_error err = {0};
    fm_data *d = fm_data_new(m, &err);
    assert_non_null(d);
    double *q = calloc(n + 1, sizeof *q), *qd = calloc(n + 1, sizeof *qd);
    double *p = calloc(m->nparam + 1, sizeof *p);
    int nmax = n * n + n;
    for (int k = 0; k < FM_NQUANT; k++)
        nmax = kn->nout[k] > nmax ? kn->nout[k] : nmax;
    double *out = calloc(nmax + 1, sizeof *out);
    double *w = calloc(g->nwork + 1, sizeof *w);
    uint64_t rs = 4242 + (uint64_t)n;
    for (int st = 0; st < 3; st++) {
        // the defaults first, then other parameters; flexible DOFs small
        for (int i = 0; i < n; i++) {
            int dof = fm_model_dof(m, rigid, i);
            q[i] = fm_test_rand(&rs, -3, 3) * (m->dof_actuated[dof] ? 1 : 0.02);
            qd[i] = fm_test_rand(&rs, -1.5, 1.5);
        }
        for (int i = 0; i < m->nparam; i++)
            p[i] = m->param_default[i] * (st ? fm_test_rand(&rs, 0.5, 2) : 1);
        memcpy(d->p, p, m->nparam * sizeof *p);
        fm_oracle_eval(&o, t, q, qd, p);
        for (int k = 0; k < FM_NQUANT; k++) {
            const fm_gen_kernel *gk = kernel(g, fm_quantity_name[k]);
            call(g, gk, q, qd, p, out, w);
            const double *ref = fm_data_eval_at(m, d, rigid, k, q, qd);
            // to rounding: gcc and tcc, loop and expanded M (1e-14 for
            // a quantity that is zero, with round-off in one of them)
            agree(prefix, gk->name, out, ref, gk->nout,
                  1e-12 * norm2(ref, gk->nout) + 1e-14);
            // the oracle, as test_dyn does: relative to the quantity's
            // size, with a floor for quantities that are zero exactly
            assert_int_equal(o.nout[k], gk->nout);
            agree(prefix, gk->name, out, o.out[k], gk->nout,
                  1e-10 * fmax(max_abs(o.out[k], gk->nout), 1e-4));
        }
        // the fused kernel: [M | h] of the runtime's separate kernels
        const fm_gen_kernel *mh = kernel(g, "mass_h");
        call(g, mh, q, qd, p, out, w);
        const double *M = fm_data_eval_at(m, d, rigid, FM_MASS, q, qd);
        agree(prefix, "mass_h (M)", out, M, n * n,
              1e-12 * norm2(M, n * n) + 1e-14);
        const double *h = fm_data_eval_at(m, d, rigid, FM_H, q, qd);
        agree(prefix, "mass_h (h)", out + n * n, h, n,
              1e-12 * norm2(h, n) + 1e-14);
    }
    free(q);
    free(qd);
    free(p);
    free(out);
    free(w);
    fm_data_free(d);
    fm_oracle_free(&o);
}

// every model in models/ has both files, and every file has its model
static void test_generated_files(void **state)
{
    (void)state;
    glob_t gl;
    char pat[4096];
    snprintf(pat, sizeof pat, "%s", fm_test_src("models/*.yaml"));
    assert_int_equal(glob(pat, 0, NULL, &gl), 0);
    assert_true(gl.gl_pathc >= 4);
    assert_true(fm_gen_nfiles >= 8);
    int *used = calloc(fm_gen_nfiles, sizeof *used);
    for (size_t i = 0; i < gl.gl_pathc; i++) {
        fm_topo t, r;
        fm_error err = {0};
        if (fm_topo_read_yaml(gl.gl_pathv[i], &t, &err))
            print_error("%s\n", err.msg);
        assert_int_equal(err.code, FM_OK);
        assert_int_equal(fm_topo_rigid(&t, &r, &err), 0);
        fm_load_opts lo = {.backend = FM_BACKEND_TCC};
        fm_model *m = fm_model_build(&t, &lo, NULL, &err);
        if (!m)
            print_error("%s: %s\n", gl.gl_pathv[i], err.msg);
        assert_non_null(m);
        check_variant(m, &t, 0, used);
        check_variant(m, &r, 1, used);
        printf("%s: generated/%s.c and %s_rigid.c agree\n", gl.gl_pathv[i],
               m->name, m->name);
        fm_model_free(m);
        fm_topo_free(&r);
        fm_topo_free(&t);
    }
    for (int i = 0; i < fm_gen_nfiles; i++)
        if (!used[i]) {
            print_error("generated/%s.c has no model in models/\n",
                        fm_gen_files[i].prefix);
            fail();
        }
    free(used);
    globfree(&gl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_generated_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

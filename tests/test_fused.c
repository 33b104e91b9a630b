/* test_fused.c: PREFIX_mass_h, M and h fused into one kernel, gives what
 * PREFIX_mass and PREFIX_h give, and PREFIX_tcp_pose_J what PREFIX_tcp_pose
 * and PREFIX_J_tcp give, on every shipped model, both variants,
 * at random states: bit for bit where one compiler compiles both from the
 * same DAG without contraction (tcc), to 1e-14 of the quantity's largest
 * entry under gcc -march=native (which may fuse a*b+c differently in two
 * functions) */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "generator/emit.h"
#include "fmtest.h"
#include "load/load.h"
#include "generator/topo.h"

enum { NSTATE = 6 };

typedef struct kset {
    int ndof, nwork;
    fm_kernel mass, h, mass_h;
} kset;

// random state: revolute/actuated DOFs over several turns' worth of
// angles, deflections small, velocities of either sign
static void random_state(uint64_t *rs, int n, double *q, double *qd)
{
    for (int i = 0; i < n; i++) {
        q[i] = fm_test_rand(rs, -3.5, 3.5);
        qd[i] = fm_test_rand(rs, -2, 2);
    }
}

// largest |x[i]|, at least tiny (a quantity may be all zero)
static double max_abs(const double *x, int n)
{
    double m = 1e-300;
    for (int i = 0; i < n; i++)
        if (fabs(x[i]) > m)
            m = fabs(x[i]);
    return m;
}

// mass_h against mass then h at NSTATE states; exact: bit for bit, else
// within rel of each quantity's largest entry
static void check_kernels(const kset *k, const double *p, int exact,
                          double rel, const char *what)
{
    int n = k->ndof, nm = n * n;
    double *q = calloc(n + 1, sizeof *q), *qd = calloc(n + 1, sizeof *qd);
    double *ref = calloc(nm + n + 1, sizeof *ref);
    double *fused = calloc(nm + n + 1, sizeof *fused);
    double *w = calloc(k->nwork + 1, sizeof *w);
    assert_true(q && qd && ref && fused && w);
    assert_non_null(k->mass_h);
    uint64_t rs = 0x5eed0000u + (uint64_t)n;
    for (int s = 0; s < NSTATE; s++) {
        random_state(&rs, n, q, qd);
        k->mass(q, qd, p, ref, w);
        k->h(q, qd, p, ref + nm, w);
        // stale values in w and out must not leak into the result
        for (int i = 0; i < k->nwork; i++)
            w[i] = NAN;
        for (int i = 0; i < nm + n; i++)
            fused[i] = NAN;
        k->mass_h(q, qd, p, fused, w);
        double sm = max_abs(ref, nm), sh = max_abs(ref + nm, n);
        for (int i = 0; i < nm + n; i++) {
            if (exact) {
                if (memcmp(&ref[i], &fused[i], sizeof ref[i])) {
                    fprintf(stderr, "%s: state %d, out[%d]: mass/h %.17g, "
                            "mass_h %.17g\n", what, s, i, ref[i], fused[i]);
                    fail();
                }
            } else {
                assert_close(ref[i], fused[i], rel, i < nm ? sm : sh);
            }
        }
    }
    free(q);
    free(qd);
    free(ref);
    free(fused);
    free(w);
}

// tcp_pose_J against tcp_pose then J_tcp, as check_kernels
static void check_tcp(const fm_kernels *k, const double *p, int exact,
                      double rel, const char *what)
{
    int n = k->ndof, nj = 6 * n, nt = 12 + nj;
    double *q = calloc(n + 1, sizeof *q), *ref = calloc(nt, sizeof *ref);
    double *fused = calloc(nt, sizeof *fused);
    double *w = calloc(k->nwork + 1, sizeof *w);
    assert_true(q && ref && fused && w);
    assert_non_null(k->tcp_pose_J);
    uint64_t rs = 0x7c90000u + (uint64_t)n;
    for (int s = 0; s < NSTATE; s++) {
        for (int i = 0; i < n; i++)
            q[i] = fm_test_rand(&rs, -3.5, 3.5);
        k->fn[FM_TCP_POSE](q, NULL, p, ref, w);
        k->fn[FM_J_TCP](q, NULL, p, ref + 12, w);
        for (int i = 0; i < k->nwork; i++)
            w[i] = NAN;
        for (int i = 0; i < nt; i++)
            fused[i] = NAN;
        k->tcp_pose_J(q, NULL, p, fused, w);
        double sp = max_abs(ref, 12), sj = max_abs(ref + 12, nj);
        for (int i = 0; i < nt; i++) {
            if (exact && memcmp(&ref[i], &fused[i], sizeof ref[i])) {
                fprintf(stderr, "%s: state %d, out[%d]: tcp_pose/J_tcp "
                        "%.17g, tcp_pose_J %.17g\n", what, s, i, ref[i],
                        fused[i]);
                fail();
            } else if (!exact) {
                assert_close(ref[i], fused[i], rel, i < 12 ? sp : sj);
            }
        }
    }
    free(q), free(ref), free(fused), free(w);
}

// the kernels of one variant of a loaded model
static kset model_kset(const fm_model *m, int rigid)
{
    const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
    kset k = {kn->ndof, kn->nwork, kn->fn[FM_MASS], kn->fn[FM_H], kn->mass_h};
    return k;
}

// every shipped models/*.yaml, in a stable order; returns the count
static int shipped_models(char paths[][2048], int max)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", fm_test_src("models"));
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len > 5 && !strcmp(e->d_name + len - 5, ".yaml") && n < max)
            snprintf(paths[n++], 2048, "%s/%s", dir, e->d_name);
    }
    closedir(d);
    for (int i = 1; i < n; i++) // insertion sort: a handful of names
        for (int j = i; j > 0 && strcmp(paths[j - 1], paths[j]) > 0; j--) {
            char t[2048];
            memcpy(t, paths[j], sizeof t);
            memcpy(paths[j], paths[j - 1], sizeof t);
            memcpy(paths[j - 1], t, sizeof t);
        }
    return n;
}

//---- tests ----

// the loaded models (tcc: M expanded entry by entry), both variants
static void test_models_tcc(void **state)
{
    (void)state;
    char paths[16][2048];
    int n = shipped_models(paths, 16);
    assert_true(n >= 4);
    for (int i = 0; i < n; i++) {
        fm_error err = {0};
        fm_load_opts o = {FM_BACKEND_TCC, NULL, 0};
        fm_model *m = fm_model_load(paths[i], &o, &err);
        if (!m)
            fprintf(stderr, "%s: %s\n", paths[i], err.msg);
        assert_non_null(m);
        for (int rigid = 0; rigid < 2; rigid++) {
            kset k = model_kset(m, rigid);
            check_kernels(&k, m->param_default, 1, 0, paths[i]);
            check_tcp(rigid ? &m->rigid : &m->flex, m->param_default, 1, 0,
                      paths[i]);
        }
        fm_model_free(m);
    }
}

// the code gcc gets (M as the S . F loop), compiled by tcc so that every
// model is cheap to check: the fused loop form, serial and branched
static void test_models_loop_form(void **state)
{
    (void)state;
    char paths[16][2048];
    int n = shipped_models(paths, 16);
    for (int i = 0; i < n; i++) {
        fm_topo t;
        memset(&t, 0, sizeof t);
        fm_error err = {0};
        assert_int_equal(fm_topo_read_yaml(paths[i], &t, &err), FM_OK);
        double *p = calloc(t.nparam + 1, sizeof *p);
        for (int j = 0; j < t.nparam; j++)
            p[j] = t.param[j].value;
        for (int rigid = 0; rigid < 2; rigid++) {
            fm_code c;
            assert_int_equal(fm_generate(&t, rigid, NULL, &c, &err), FM_OK);
            assert_non_null(strstr(c.c_src, "_mass_h("));
            char *src = fm_code_source(&c, &err);
            assert_non_null(src);
            fm_kernel fn[FM_NQUANT];
            void *code = NULL;
            if (fm_compile_tcc(src, c.prefix, fn, &code, &err))
                fprintf(stderr, "%s: %s\n", paths[i], err.msg);
            assert_non_null(code);
            char name[FM_NAME_MAX + 32];
            snprintf(name, sizeof name, "%s_mass_h", c.prefix);
            kset k = {c.ndof, c.nwork, fn[FM_MASS], fn[FM_H],
                      fm_compiled_kernel(FM_BACKEND_TCC, code, name)};
            check_kernels(&k, p, 1, 0, name);
            // sin/cos once: what both kernels call, the fused one calls
            // once (it needs no other), so strictly fewer where both do
            long tm = c.ops[FM_MASS].trig, th = c.ops[FM_H].trig;
            assert_true(c.extra[FM_X_MASS_H].ops.trig >= (tm > th ? tm : th));
            assert_true(c.extra[FM_X_MASS_H].ops.trig <= tm + th);
            if (tm > 0 && th > 0)
                assert_true(c.extra[FM_X_MASS_H].ops.trig < tm + th);
            fm_compiled_free(FM_BACKEND_TCC, code);
            free(src);
            fm_code_free(&c);
        }
        free(p);
        fm_topo_free(&t);
    }
}

// one gcc build of a small model, through the cache of a fresh directory
static void test_small_cc(void **state)
{
    (void)state;
    fm_error err = {0};
    fm_load_opts o = {FM_BACKEND_CC, fm_test_tmpdir(), 0};
    fm_model *m = fm_model_load(fm_test_src("models/planar2r_flex.yaml"), &o,
                                &err);
    if (!m)
        fprintf(stderr, "cc: %s\n", err.msg);
    assert_non_null(m);
    for (int rigid = 0; rigid < 2; rigid++) {
        kset k = model_kset(m, rigid);
        check_kernels(&k, m->param_default, 0, 1e-14, "planar2r_flex (cc)");
        check_tcp(rigid ? &m->rigid : &m->flex, m->param_default, 0, 1e-14,
                  "planar2r_flex (cc)");
    }
    fm_model_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_models_tcc),
        cmocka_unit_test(test_models_loop_form),
        cmocka_unit_test(test_small_cc),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

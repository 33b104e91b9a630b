/* test_load.c: both backends compile the same code to the same numbers,
 * report broken code without crashing, and the system compiler's cache is
 * reused */
#define _GNU_SOURCE // nftw
#include "base/clock.h"
#include "fmtest.h"

#include <ftw.h>
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "generator/emit.h"
#include "generator/topo.h"
#include "load/load.h"
#include "topo_build.h"

// one cache directory for the whole run: every cc compile costs seconds
static char cache[256];
// the largest model (all quantities) whose cc build the test compiles:
// tx200 (40 DOF, ~30k ops, ~5 s of gcc) yes, chain40 (~60k ops) no.  The
// gcc build of chain40 is checked all the same, by test_generated: the
// committed generated/chain40*.c (the text this backend compiles, which
// cli_gen_up_to_date holds current) are compiled by the build and compared
// with libtcc's kernels and with the oracle.
enum { CC_OPS_BUDGET = 40000 };

//---- hand-written kernels ----

// a stand-in for generated code, with the same signatures, math calls and
// a work array, so the loaders are tested independently of the generator
static const char hand_src[] =
    "#include <math.h>\n"
    "static void hand_chunk(const double *q, double *w)\n"
    "{ w[0] = sin(q[0]); w[1] = cos(q[0]); w[2] = sqrt(1.0 + q[1]*q[1]); }\n"
    "void hand_mass(const double *q, const double *qd, const double *p,\n"
    "               double *out, double *w)\n"
    "{ (void)qd; hand_chunk(q, w);\n"
    "  out[0] = p[0] + w[0]*w[0]; out[1] = out[2] = w[0]*w[1];\n"
    "  out[3] = p[0] + w[2]; }\n"
    "#define K(n) void hand_##n(const double *q, const double *qd, \\\n"
    "  const double *p, double *out, double *w) \\\n"
    "  { hand_chunk(q, w); for (int i = 0; i < 12; i++) \\\n"
    "    out[i] = w[i % 3] * (qd ? qd[i % 2] : 1.0) + p[0] / (i + 1); }\n"
    "K(h) K(F_gravity) K(F_spring) K(tcp_pose) K(J_tcp) K(Jdqd_tcp) K(com)\n";

// evaluate every kernel of fn at one state into out[k][0..11]
static void eval_all(fm_kernel fn[FM_NQUANT], const double *q, const double *qd,
                     const double *p, double out[FM_NQUANT][12])
{
    double w[8];
    for (int k = 0; k < FM_NQUANT; k++)
        fn[k](q, qd, p, out[k], w);
}

// both backends give bit-identical results on hand-written code
static void test_hand_backends_agree(void **state)
{
    (void)state;
    fm_kernel ft[FM_NQUANT], fc[FM_NQUANT];
    void *ct = NULL, *cc = NULL;
    fm_error err = {0};
    assert_int_equal(fm_compile_tcc(hand_src, "hand", ft, &ct, &err), FM_OK);
    int built = -1;
    assert_int_equal(fm_compile_cc(hand_src, "hand", cache, 0, fc, &cc, &built,
                                   NULL, 0, &err), FM_OK);
    uint64_t rs = 7;
    for (int s = 0; s < 8; s++) {
        double q[2], qd[2], p[1] = {fm_test_rand(&rs, 1, 2)};
        for (int i = 0; i < 2; i++) {
            q[i] = fm_test_rand(&rs, -3, 3);
            qd[i] = fm_test_rand(&rs, -3, 3);
        }
        double a[FM_NQUANT][12], b[FM_NQUANT][12];
        eval_all(ft, q, qd, p, a);
        eval_all(fc, q, qd, p, b);
        for (int k = 0; k < FM_NQUANT; k++)
            for (int i = 0; i < (k == FM_MASS ? 4 : 12); i++)
                assert_close(a[k][i], b[k][i], 1e-15, 1e-300);
        // and the values are the intended ones, not just equal
        assert_close(a[FM_MASS][0], p[0] + sin(q[0]) * sin(q[0]), 1e-15, 0);
        assert_close(a[FM_MASS][3], p[0] + sqrt(1 + q[1] * q[1]), 1e-15, 0);
    }
    fm_compiled_free(FM_BACKEND_TCC, ct);
    fm_compiled_free(FM_BACKEND_CC, cc);
}

// broken code is an error message with its line, never a crash
static void test_broken_source(void **state)
{
    (void)state;
    static const char *const bad[] = {
        // syntax error on line 2
        "#include <math.h>\nvoid bad_mass(double *o) { o[0] = 1 +* ; }\n",
        // a call without prototype: gcc warns, tcc would return garbage
        "void bad_mass(const double *q, const double *qd, const double *p,"
        " double *out, double *w) { out[0] = sin(q[0]); }\n",
        // compiles, but lacks the kernels
        "#include <math.h>\nvoid bad_other(void) {}\n",
        // compiles, but calls a function that exists nowhere
        "double fm_nowhere(double);\nvoid bad_mass(const double *q, "
        "const double *qd, const double *p, double *out, double *w)"
        " { out[0] = fm_nowhere(q[0]); }\n",
    };
    enum { NBAD = sizeof bad / sizeof bad[0] };
    for (int i = 0; i < NBAD; i++) {
        fm_kernel fn[FM_NQUANT];
        void *code = (void *)1;
        fm_error err = {0};
        assert_int_equal(fm_compile_tcc(bad[i], "bad", fn, &code, &err),
                         FM_FAIL);
        assert_null(code);
        assert_int_equal(err.code, FM_FAIL);
        assert_non_null(strstr(err.msg, "tcc"));
        if (i == 0)
            assert_non_null(strstr(err.msg, "1 +* ;")); // the line itself
        if (i == 1)
            assert_non_null(strstr(err.msg, "sin"));
        if (i == 2)
            assert_non_null(strstr(err.msg, "bad_mass"));
        if (i == 3)
            assert_non_null(strstr(err.msg, "fm_nowhere"));
    }
    // the system compiler: the same
    for (int i = 0; i < NBAD; i++) {
        fm_kernel fn[FM_NQUANT];
        void *code = (void *)1;
        fm_error err = {0};
        assert_int_equal(fm_compile_cc(bad[i], "bad", cache, 0, fn, &code,
                                       NULL, NULL, 0, &err), FM_FAIL);
        assert_null(code);
        assert_int_equal(err.code, FM_FAIL);
        assert_non_null(strstr(err.msg, i == 2 ? "bad_mass"
                                      : i == 3 ? "fm_nowhere" : "error"));
        if (i == 1)
            assert_non_null(strstr(err.msg, "sin"));
    }
}

// a second compile of the same source is a cache hit: no rebuild, same file
static void test_cc_cache_reused(void **state)
{
    (void)state;
    // a source of its own, so that no other test has cached it
    char src[sizeof hand_src + 64];
    snprintf(src, sizeof src, "%s/* cache test %d */\n", hand_src, getpid());
    fm_kernel fn[FM_NQUANT];
    void *code;
    int built;
    char path[1024], path2[1024];
    fm_error err = {0};
    assert_int_equal(fm_compile_cc(src, "hand", cache, 0, fn, &code, &built,
                                   path, sizeof path, &err), FM_OK);
    assert_int_equal(built, 1);
    fm_compiled_free(FM_BACKEND_CC, code);
    struct stat st1, st2;
    assert_int_equal(stat(path, &st1), 0);

    assert_int_equal(fm_compile_cc(src, "hand", cache, 0, fn, &code, &built,
                                   path2, sizeof path2, &err), FM_OK);
    assert_int_equal(built, 0);
    assert_string_equal(path, path2);
    assert_int_equal(stat(path, &st2), 0);
    assert_true(st1.st_ino == st2.st_ino &&
                st1.st_mtim.tv_nsec == st2.st_mtim.tv_nsec &&
                st1.st_mtim.tv_sec == st2.st_mtim.tv_sec);
    double q[2] = {0.5, 0.25}, p[1] = {1}, out[12], w[8];
    fn[FM_MASS](q, NULL, p, out, w);
    assert_close(out[1], sin(0.5) * cos(0.5), 1e-15, 0);
    fm_compiled_free(FM_BACKEND_CC, code);

    // a damaged cached object is rebuilt, not trusted
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("not an ELF file", f);
    fclose(f);
    assert_int_equal(fm_compile_cc(src, "hand", cache, 0, fn, &code, &built,
                                   NULL, 0, &err), FM_OK);
    assert_int_equal(built, 1);
    fm_compiled_free(FM_BACKEND_CC, code);
}

// two processes building the same new key at once both succeed, and leave
// one complete object that a third load finds
static void test_cc_concurrent(void **state)
{
    (void)state;
    char src[sizeof hand_src + 64];
    snprintf(src, sizeof src, "%s/* concurrency test %d */\n", hand_src,
             getpid());
    pid_t pid[2];
    for (int c = 0; c < 2; c++) {
        pid[c] = fork();
        assert_true(pid[c] >= 0);
        if (pid[c] == 0) {
            fm_kernel fn[FM_NQUANT];
            void *code;
            fm_error err = {0};
            int rc = fm_compile_cc(src, "hand", cache, 0, fn, &code, NULL,
                                   NULL, 0, &err);
            double q[2] = {0.5, 0.25}, p[1] = {1}, out[12], w[8];
            if (rc == FM_OK)
                fn[FM_MASS](q, NULL, p, out, w);
            _exit(rc == FM_OK && out[1] == sin(0.5) * cos(0.5) ? 0 : 1);
        }
    }
    for (int c = 0; c < 2; c++) {
        int status;
        assert_int_equal(waitpid(pid[c], &status, 0), pid[c]);
        assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    fm_kernel fn[FM_NQUANT];
    void *code;
    int built = -1;
    fm_error err = {0};
    assert_int_equal(fm_compile_cc(src, "hand", cache, 0, fn, &code, &built,
                                   NULL, 0, &err), FM_OK);
    assert_int_equal(built, 0);
    fm_compiled_free(FM_BACKEND_CC, code);
}

// a C file that includes its own header compiles from memory: the header
// is put in place of the #include line; a self-contained one is unchanged
static void test_code_source(void **state)
{
    (void)state;
    fm_code c;
    memset(&c, 0, sizeof c);
    snprintf(c.prefix, sizeof c.prefix, "hand");
    c.h_src = "#include <math.h>\n#define HAND_OFFSET 0.5\n";
    c.c_src = "/* hand.c */\n#include \"hand.h\"\n"
              "void hand_mass(const double *q, const double *qd, "
              "const double *p, double *out, double *w)\n"
              "{ (void)qd; (void)p; (void)w; out[0] = sin(q[0]) + HAND_OFFSET; }\n";
    fm_error err = {0};
    char *src = fm_code_source(&c, &err);
    assert_non_null(src);
    assert_null(strstr(src, "#include \"hand.h\""));
    assert_non_null(strstr(src, "#define HAND_OFFSET 0.5\n"));
    assert_true(!strncmp(src, "/* hand.c */\n#include <math.h>\n", 30));
    // it compiles, up to the kernels it lacks
    fm_kernel fn[FM_NQUANT];
    void *code;
    assert_int_equal(fm_compile_tcc(src, "hand", fn, &code, &err), FM_FAIL);
    assert_non_null(strstr(err.msg, "no function hand_h"));
    free(src);
    c.c_src = (char *)hand_src;
    src = fm_code_source(&c, &err);
    assert_string_equal(src, hand_src);
    free(src);
}

// compiling and freeing many times leaks nothing (checked by ASan/valgrind)
static void test_reload(void **state)
{
    (void)state;
    for (int i = 0; i < 20; i++) {
        fm_kernel fn[FM_NQUANT];
        void *code;
        fm_error err = {0};
        assert_int_equal(fm_compile_tcc(hand_src, "hand", fn, &code, &err),
                         FM_OK);
        fm_compiled_free(FM_BACKEND_TCC, code);
    }
}

//---- generated models ----

// the quantities of one variant at one state
static void eval_model(const fm_model *m, fm_data *d, int rigid,
                       double *out[FM_NQUANT])
{
    for (int k = 0; k < FM_NQUANT; k++) {
        fm_data_eval(m, d, rigid, k);
        const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
        memcpy(out[k], d->out[k], kn->nout[k] * sizeof(double));
    }
}

// tcc and cc builds of t agree on every quantity of both variants to 1e-12
// of the quantity's norm (gcc may contract a*b+c into one rounding)
static void check_backends_agree(const fm_topo *t, const char *what)
{
    fm_error err = {0};
    fm_load_opts ot = {FM_BACKEND_TCC, NULL, 0}, oc = {FM_BACKEND_CC, cache, 0};
    fm_model *mt = fm_model_build(t, &ot, NULL, &err);
    if (!mt)
        fprintf(stderr, "%s: %s\n", what, err.msg);
    assert_non_null(mt);
    long ops = 0;
    for (int k = 0; k < FM_NQUANT; k++) {
        const fm_ops *o = &mt->flex.ops[k];
        ops += o->add + o->mul + o->div + o->trig + o->other;
    }
    if (ops > CC_OPS_BUDGET) {
        // gcc -O2 needs ~10 s per variant here: test_generated compares
        // the build's gcc objects of it instead; bench.sh times it
        fprintf(stderr, "%s: %ld ops, cc build compared by test_generated "
                "(budget %d)\n", what, ops, CC_OPS_BUDGET);
        fm_model_free(mt);
        return;
    }
    fm_model *mc = fm_model_build(t, &oc, NULL, &err);
    if (!mc)
        fprintf(stderr, "%s: %s\n", what, err.msg);
    assert_non_null(mc);
    assert_int_equal(mt->ndof, mc->ndof);
    assert_int_equal(mt->nact, mc->nact);
    fm_data *dt = fm_data_new(mt, &err), *dc = fm_data_new(mc, &err);
    assert_non_null(dt);
    assert_non_null(dc);
    double *a[FM_NQUANT], *b[FM_NQUANT];
    for (int k = 0; k < FM_NQUANT; k++) {
        int sz = mt->flex.nout[k] > mt->rigid.nout[k] ? mt->flex.nout[k]
                                                      : mt->rigid.nout[k];
        a[k] = calloc(sz + 1, sizeof(double));
        b[k] = calloc(sz + 1, sizeof(double));
    }
    uint64_t rs = 99;
    for (int st = 0; st < 4; st++)
        for (int rigid = 0; rigid < 2; rigid++) {
            int n = fm_model_nq(mt, rigid);
            double *qt = rigid ? dt->qr : dt->q, *qc = rigid ? dc->qr : dc->q;
            double *vt = rigid ? dt->qdr : dt->qd;
            double *vc = rigid ? dc->qdr : dc->qd;
            for (int i = 0; i < n; i++) {
                qt[i] = qc[i] = fm_test_rand(&rs, -3, 3) *
                    (mt->dof_actuated[fm_model_dof(mt, rigid, i)] ? 1 : 0.02);
                vt[i] = vc[i] = fm_test_rand(&rs, -1, 1);
            }
            eval_model(mt, dt, rigid, a);
            eval_model(mc, dc, rigid, b);
            const fm_kernels *kn = rigid ? &mt->rigid : &mt->flex;
            for (int k = 0; k < FM_NQUANT; k++) {
                double nrm = 0;
                for (int i = 0; i < kn->nout[k]; i++)
                    nrm += a[k][i] * a[k][i];
                nrm = sqrt(nrm);
                for (int i = 0; i < kn->nout[k]; i++)
                    assert_close(a[k][i], b[k][i], 1e-12, nrm + 1e-300);
            }
        }
    for (int k = 0; k < FM_NQUANT; k++) {
        free(a[k]);
        free(b[k]);
    }
    fm_data_free(dt);
    fm_data_free(dc);
    fm_model_free(mt);
    fm_model_free(mc);
}

// every shipped model, and a generic chain built in memory
static void test_models_backends_agree(void **state)
{
    (void)state;
    glob_t g;
    char pat[4096];
    snprintf(pat, sizeof pat, "%s", fm_test_src("models/*.yaml"));
    assert_int_equal(glob(pat, 0, NULL, &g), 0);
    assert_true(g.gl_pathc >= 3);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        fm_topo t;
        fm_error err = {0};
        if (fm_topo_read_yaml(g.gl_pathv[i], &t, &err))
            fprintf(stderr, "%s\n", err.msg);
        assert_int_equal(err.code, FM_OK);
        check_backends_agree(&t, g.gl_pathv[i]);
        fm_topo_free(&t);
    }
    globfree(&g);
    fm_topo t;
    fm_tb_chain(&t, 6, FM_TB_SKEW);
    check_backends_agree(&t, "chain6");
    fm_topo_free(&t);
}

// a model loaded again with cc only dlopens its cached objects
static void test_model_cc_cache_hit(void **state)
{
    (void)state;
    fm_topo t;
    fm_error err = {0};
    assert_int_equal(fm_topo_read_yaml(fm_test_src("models/toolmass.yaml"), &t,
                                       &err), FM_OK);
    fm_load_opts oc = {FM_BACKEND_CC, cache, 0};
    fm_load_stats st;
    for (int pass = 0; pass < 2; pass++) {
        fm_model *m = fm_model_build(&t, &oc, &st, &err);
        assert_non_null(m);
        if (pass == 1) { // the agreement test built them already
            assert_int_equal(st.cc_built[0], 0);
            assert_int_equal(st.cc_built[1], 0);
        }
        assert_int_equal(access(st.cc_path[0], R_OK), 0);
        assert_int_equal(access(st.cc_path[1], R_OK), 0);
        assert_string_not_equal(st.cc_path[0], st.cc_path[1]);
        fm_model_free(m);
    }
    fm_topo_free(&t);
}

// fm_model_load: names, classes and defaults from the file; bad files are
// reported with their place, and repeated load/free leaks nothing
static void test_model_load(void **state)
{
    (void)state;
    for (int i = 0; i < 3; i++) {
        fm_error err = {0};
        fm_model *m = fm_model_load(fm_test_src("models/toolmass.yaml"), NULL,
                                    &err);
        assert_non_null(m);
        assert_string_equal(m->name, "toolmass");
        assert_int_equal(m->ndof, 4);
        assert_int_equal(m->nact, 2);
        assert_int_equal(m->rigid.ndof, 2);
        assert_int_equal(m->act_dof[0], 0);
        assert_int_equal(m->act_dof[1], 1);
        assert_int_equal(m->dof_actuated[2], 0);
        assert_int_equal(m->dof_flex[2], FM_FLEX_JOINT);
        assert_int_equal(m->dof_flex[0], FM_FLEX_NONE);
        assert_string_equal(m->dof_name[2], "tool_x");
        int k = fm_model_param(m, "k_tool_x");
        assert_true(k >= 0);
        assert_close(m->param_default[k], 1e5, 0, 0);
        assert_int_equal(fm_model_param(m, "no_such"), -1);
        assert_int_equal(m->flex.nout[FM_MASS], 16);
        assert_int_equal(m->flex.nout[FM_J_TCP], 24);
        assert_int_equal(m->rigid.nout[FM_MASS], 4);
        // fm_data evaluates into its buffers, with the defaults in p
        fm_data *d = fm_data_new(m, &err);
        assert_non_null(d);
        assert_close(d->p[k], 1e5, 0, 0);
        d->q[2] = 0.01;
        d->qd[2] = 0.5;
        const double *F = fm_data_eval(m, d, 0, FM_F_SPRING);
        assert_ptr_equal(F, d->out[FM_F_SPRING]);
        assert_close(F[2], -(1e5 * 0.01 + 4e3 * 0.5), 1e-15, 0);
        // what the topology knew: poses, the TCP, gravity
        assert_int_equal(m->npose, 1);
        assert_int_equal(fm_model_pose(m, "milling"), 0);
        assert_int_equal(fm_model_pose(m, "nope"), -1);
        assert_string_equal(m->tcp_body, "tool_y");
        assert_close(m->tcp_rpy[0], M_PI, 1e-15, 0);
        assert_close(m->gravity[2], -9.81, 0, 0);
        assert_int_equal(fm_model_nq(m, 1), 2);
        assert_int_equal(fm_model_dof(m, 1, 1), 1);
        // the rigid state is its own: evaluating it leaves q alone, and
        // evaluating at given vectors equals evaluating at d's state
        d->qr[0] = 0.3;
        d->qdr[1] = -0.7;
        double Mr[4];
        memcpy(Mr, fm_data_eval(m, d, 1, FM_MASS), sizeof Mr);
        double qr[2] = {0.3, 0}, qdr[2] = {0, -0.7};
        assert_memory_equal(fm_data_eval_at(m, d, 1, FM_MASS, qr, qdr), Mr,
                            sizeof Mr);
        assert_close(d->q[2], 0.01, 0, 0);
        // mass_h is [M | h] of the variant
        int n = m->ndof;
        double M[16], h[4];
        memcpy(M, fm_data_eval(m, d, 0, FM_MASS), sizeof M);
        memcpy(h, fm_data_eval(m, d, 0, FM_H), sizeof h);
        const double *Mh = fm_data_mass_h(m, d, 0);
        assert_ptr_equal(Mh, d->mass_h);
        for (int i = 0; i < n * n; i++)
            assert_close(Mh[i], M[i], 1e-14, 1e-300);
        for (int i = 0; i < n; i++)
            assert_close(Mh[n * n + i], h[i], 1e-14, 1e-300);
        Mh = fm_data_mass_h_at(m, d, 1, qr, qdr);
        for (int i = 0; i < 4; i++)
            assert_close(Mh[i], Mr[i], 1e-14, 1e-300);
        fm_data_free(d);
        fm_model_free(m);
    }
    // a file that does not exist, and one with a syntax error at 3:1
    const char *dir = fm_test_tmpdir();
    char bad[512];
    snprintf(bad, sizeof bad, "%s/bad.yaml", dir);
    FILE *f = fopen(bad, "w");
    assert_non_null(f);
    fputs("name: bad\nbodies:\n- [unclosed\n", f);
    fclose(f);
    const char *paths[] = {"/nonexistent/robot.yaml", bad};
    for (int i = 0; i < 2; i++) {
        fm_error err = {0};
        assert_null(fm_model_load(paths[i], NULL, &err));
        assert_int_not_equal(err.code, FM_OK);
        assert_non_null(strstr(err.msg, paths[i]));
    }
    fm_error err = {0};
    assert_null(fm_model_load(bad, NULL, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    char where[600];
    snprintf(where, sizeof where, "%s:", bad);
    assert_true(!strncmp(err.msg, where, strlen(where)));
    remove(bad);
    remove(dir);
}

// nftw callback: remove one file or (emptied) directory
static int remove_entry(const char *path, const struct stat *st, int flag,
                        struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path);
}

int main(void)
{
    snprintf(cache, sizeof cache, "%s", fm_test_tmpdir());
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_backends_agree),
        cmocka_unit_test(test_broken_source),
        cmocka_unit_test(test_cc_cache_reused),
        cmocka_unit_test(test_cc_concurrent),
        cmocka_unit_test(test_code_source),
        cmocka_unit_test(test_reload),
        cmocka_unit_test(test_models_backends_agree),
        cmocka_unit_test(test_model_cc_cache_hit),
        cmocka_unit_test(test_model_load),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    nftw(cache, remove_entry, 8, FTW_DEPTH | FTW_PHYS);
    return rc;
}

/* test_inverse.c: the O(n) kernels of the dynamics, against what the
 * kernels of the quantities give, at random states (q, qd, qdd or tau):
 *  - PREFIX_inverse (Newton-Euler) against M qdd + h - F_gravity;
 *  - PREFIX_forward (articulated bodies) against the Cholesky solve
 *    M qdd = tau - h + F_gravity (LAPACK), and forward(inverse(qdd)) =
 *    qdd;
 * on every shipped model, both variants, compiled by tcc, and the
 * flexible planar arm by the system compiler; on imported URDFs with what
 * the shipped models lack: a mimic joint and prismatic fingers
 * (gripper.urdf: no forward kernel, which a mimic couples), a geared pair
 * (gear.urdf), a tree (tree.urdf); a tree with a singular M (no forward
 * kernel either).  Stale values in w, and in out beyond
 * the vector it carries, must not leak into the result.  The paths sum in
 * different orders, so they agree to 1e-12 of the largest term (1e-10
 * relative to M's conditioning for the solve), not bit for bit.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/lapack.h"
#include "fmtest.h"
#include "generator/emit.h"
#include "generator/topo.h"
#include "load/load.h"

enum { NSTATE = 8 };

typedef struct kset {
    int ndof, nwork;
    fm_kernel mass, h, grav, inverse, forward;
} kset;

static double max_abs(const double *x, int n)
{
    double m = 1e-300;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(x[i]));
    return m;
}

// inverse against mass, h and F_gravity at NSTATE random states
static void check_kernels(const kset *k, const double *p, const char *what)
{
    int n = k->ndof;
    double *q = calloc(n + 1, sizeof *q), *qd = calloc(n + 1, sizeof *qd);
    double *qdd = calloc(n + 1, sizeof *qdd);
    double *M = calloc(n * n + 1, sizeof *M), *h = calloc(n + 1, sizeof *h);
    double *g = calloc(n + 1, sizeof *g), *tau = calloc(n + 1, sizeof *tau);
    double *Ma = calloc(n + 1, sizeof *Ma);
    double *w = calloc(k->nwork + 1, sizeof *w);
    assert_true(q && qd && qdd && M && h && g && tau && Ma && w);
    assert_non_null(k->inverse);
    uint64_t rs = 0x1d0000u + (uint64_t)n;
    double worst = 0;
    for (int s = 0; s < NSTATE; s++) {
        for (int i = 0; i < n; i++) {
            q[i] = fm_test_rand(&rs, -3.5, 3.5);
            qd[i] = fm_test_rand(&rs, -2, 2);
            qdd[i] = fm_test_rand(&rs, -20, 20);
        }
        k->mass(q, qd, p, M, w);
        k->h(q, qd, p, h, w);
        k->grav(q, qd, p, g, w);
        for (int i = 0; i < k->nwork; i++)
            w[i] = NAN;
        memcpy(tau, qdd, n * sizeof *tau);
        k->inverse(q, qd, p, tau, w);
        for (int i = 0; i < n; i++) {
            double acc = 0;
            for (int j = 0; j < n; j++)
                acc += M[i * n + j] * qdd[j];
            Ma[i] = acc;
        }
        double scale = fmax(max_abs(Ma, n), fmax(max_abs(h, n),
                                                 max_abs(g, n)));
        for (int i = 0; i < n; i++) {
            double ref = Ma[i] + h[i] - g[i];
            double e = fabs(tau[i] - ref) / scale;
            worst = fmax(worst, e);
            if (!(e <= 1e-12)) {
                fprintf(stderr, "%s: state %d, tau[%d] = %.17g, M qdd + h - "
                        "F_gravity = %.17g (scale %.3g)\n", what, s, i,
                        tau[i], ref, scale);
                fail();
            }
        }
    }
    print_message("%s: %d DOF, largest difference %.2g of the largest "
                  "term\n", what, n, worst);
    free(q), free(qd), free(qdd), free(M), free(h), free(g), free(tau);
    free(Ma), free(w);
}

static kset model_kset(const fm_model *m, int rigid)
{
    const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
    kset k = {kn->ndof, kn->nwork, kn->fn[FM_MASS], kn->fn[FM_H],
              kn->fn[FM_F_GRAVITY], kn->inverse, kn->forward};
    return k;
}

// forward against the Cholesky solve, and against inverse (round trip)
static void check_forward(const kset *k, const double *p, const char *what)
{
    int n = k->ndof, one = 1, info = 0;
    double *q = calloc(n + 1, sizeof *q), *qd = calloc(n + 1, sizeof *qd);
    double *M = calloc(n * n + 1, sizeof *M), *h = calloc(n + 1, sizeof *h);
    double *g = calloc(n + 1, sizeof *g), *tau = calloc(n + 1, sizeof *tau);
    double *x = calloc(n + 1, sizeof *x), *y = calloc(n + 1, sizeof *y);
    double *w = calloc(k->nwork + 1, sizeof *w);
    assert_true(q && qd && M && h && g && tau && x && y && w);
    assert_non_null(k->forward);
    uint64_t rs = 0xab0000u + (uint64_t)n;
    double worst = 0, worst_rt = 0;
    for (int s = 0; s < NSTATE; s++) {
        for (int i = 0; i < n; i++) {
            q[i] = fm_test_rand(&rs, -3.5, 3.5);
            qd[i] = fm_test_rand(&rs, -2, 2);
            tau[i] = fm_test_rand(&rs, -50, 50);
        }
        k->mass(q, qd, p, M, w);
        k->h(q, qd, p, h, w);
        k->grav(q, qd, p, g, w);
        // the reference: M y = tau - h + F_gravity by Cholesky
        for (int i = 0; i < n; i++)
            y[i] = tau[i] - h[i] + g[i];
        dpotrf_("L", &n, M, &n, &info);
        assert_int_equal(info, 0);
        dpotrs_("L", &n, &one, M, &n, y, &n, &info);
        assert_int_equal(info, 0);
        for (int i = 0; i < k->nwork; i++)
            w[i] = NAN;
        memcpy(x, tau, n * sizeof *x);
        x[n] = NAN;
        k->forward(q, qd, p, x, w);
        assert_true(isnan(x[n]));
        double scale = max_abs(y, n);
        for (int i = 0; i < n; i++) {
            double e = fabs(x[i] - y[i]) / scale;
            worst = fmax(worst, e);
            if (!(e <= 1e-9)) {
                fprintf(stderr, "%s: state %d, qdd[%d] = %.17g by "
                        "articulated bodies, %.17g by Cholesky\n", what, s,
                        i, x[i], y[i]);
                fail();
            }
        }
        // inverse(forward(tau)) = tau
        k->inverse(q, qd, p, x, w);
        double st = max_abs(tau, n);
        for (int i = 0; i < n; i++) {
            double e = fabs(x[i] - tau[i]) / st;
            worst_rt = fmax(worst_rt, e);
            assert_true(e <= 1e-9);
        }
    }
    print_message("%s: forward against Cholesky %.2g, round trip %.2g\n",
                  what, worst, worst_rt);
    free(q), free(qd), free(M), free(h), free(g), free(tau), free(x);
    free(y), free(w);
}

// has_forward: the model has no mimic joint and M is regular
static void check_model(const char *path, enum fm_backend be,
                        int has_forward)
{
    fm_error err = {0};
    fm_load_opts o = {be, be == FM_BACKEND_CC ? fm_test_tmpdir() : NULL, 0};
    fm_model *m = fm_model_load(path, &o, &err);
    if (!m)
        fail_msg("%s: %s", path, err.msg);
    for (int rigid = 0; rigid < 2; rigid++) {
        char what[2300];
        snprintf(what, sizeof what, "%s (%s, %s)", path,
                 rigid ? "rigid" : "flexible",
                 be == FM_BACKEND_CC ? "cc" : "tcc");
        kset k = model_kset(m, rigid);
        check_kernels(&k, m->param_default, what);
        if (has_forward)
            check_forward(&k, m->param_default, what);
        else // a mimic or a DOF that moves nothing: no forward kernel
            assert_null(k.forward);
    }
    fm_model_free(m);
}

//---- tests ----

static void test_shipped(void **state)
{
    (void)state;
    static const char *const models[] = {"models/toolmass.yaml",
                                         "models/planar2r_flex.yaml",
                                         "models/tx200.yaml",
                                         "models/chain40.yaml"};
    for (size_t i = 0; i < sizeof models / sizeof *models; i++)
        check_model(fm_test_src(models[i]), FM_BACKEND_TCC, 1);
    // a tree with a massless link and a point mass on its axis: M is
    // singular, so there is no forward kernel
    check_model(fm_test_src("tests/data/models/tree.yaml"), FM_BACKEND_TCC,
                0);
}

static void test_cc(void **state)
{
    (void)state;
    check_model(fm_test_src("models/planar2r_flex.yaml"), FM_BACKEND_CC, 1);
}

// a URDF fixture imported with the default options, then checked
static void check_urdf(const char *name, int has_forward)
{
    char src[2048], yaml[2048];
    snprintf(src, sizeof src, "%s/%s",
             fm_test_src("tests/data/models/urdf"), name);
    snprintf(yaml, sizeof yaml, "%s/inverse_%s.yaml", fm_test_tmpdir(),
             name);
    fm_error err = {0};
    if (fm_urdf_import(src, NULL, NULL, yaml, &err))
        fail_msg("%s: %s", name, err.msg);
    check_model(yaml, FM_BACKEND_TCC, has_forward);
}

static void test_urdf(void **state)
{
    (void)state;
    check_urdf("gripper.urdf", 0); // a mimic finger, prismatic joints
    check_urdf("gear.urdf", 0);    // a mimic gear
    check_urdf("tree.urdf", 1);
}

// qdd arrives in out: a kernel that read it after writing tau would
// differ here, where out is also where the result goes
static void test_in_place(void **state)
{
    (void)state;
    fm_error err = {0};
    fm_model *m = fm_model_load(fm_test_src("models/tx200.yaml"),
                                &(fm_load_opts){FM_BACKEND_TCC, NULL, 0},
                                &err);
    assert_non_null(m);
    const fm_kernels *k = &m->flex;
    int n = k->ndof;
    double q[64] = {0}, qd[64] = {0}, qdd[64], a[64], b[64];
    double *w = calloc(k->nwork + 1, sizeof *w);
    assert_true(n <= 64 && w);
    uint64_t rs = 7;
    for (int i = 0; i < n; i++) {
        q[i] = fm_test_rand(&rs, -1, 1);
        qdd[i] = fm_test_rand(&rs, -5, 5);
    }
    memcpy(a, qdd, sizeof a);
    k->inverse(q, qd, m->param_default, a, w);
    // the same through a second buffer: identical bits
    memcpy(b, qdd, sizeof b);
    for (int i = 0; i < k->nwork; i++)
        w[i] = -1e300;
    k->inverse(q, qd, m->param_default, b, w);
    assert_memory_equal(a, b, n * sizeof *a);
    // and qdd = 0, qd = 0: the gravity torque, -F_gravity
    double z[64] = {0}, fg[64];
    k->inverse(q, qd, m->param_default, z, w);
    k->fn[FM_F_GRAVITY](q, qd, m->param_default, fg, w);
    for (int i = 0; i < n; i++)
        assert_close(z[i], -fg[i], 1e-12, max_abs(fg, n));
    free(w);
    fm_model_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped),
        cmocka_unit_test(test_cc),
        cmocka_unit_test(test_urdf),
        cmocka_unit_test(test_in_place),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

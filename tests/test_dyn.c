/* test_dyn.c: the symbolic formulations against closed forms, the numeric
 * oracle (eqs. 2-4 straight from the definitions) and invariants */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "generator/dyn.h"
#include "oracle.h"
#include "topo_build.h"

void dpotrf_(const char *uplo, const int *n, double *a, const int *lda,
             int *info);

#define G 9.81

//---- helpers ----

// a topology and its built dynamics
typedef struct fx {
    fm_topo t;
    fm_dyn d;
    double *p; /* parameters' defaults */
} fx;

static void fx_build(fx *f)
{
    fm_error err = {0};
    int rc = fm_dyn_build(&f->t, &f->d, &err);
    if (rc)
        print_error("%s\n", err.msg);
    assert_int_equal(rc, 0);
    f->p = calloc(f->t.nparam + 1, sizeof *f->p);
    for (int i = 0; i < f->t.nparam; i++)
        f->p[i] = f->t.param[i].value;
}

static void fx_free(fx *f)
{
    fm_dyn_free(&f->d);
    fm_topo_free(&f->t);
    free(f->p);
}

// quantity k at (q, qd, p) into out (d.nout[k] doubles)
static void ev(const fx *f, enum fm_quantity k, const double *q,
               const double *qd, const double *p, double *out)
{
    fm_ex_eval_many(f->d.pool, f->d.out[k], f->d.nout[k], q, qd, NULL,
                    p ? p : f->p, out);
}

static void rand_state(uint64_t *s, int n, double *q, double *qd)
{
    for (int i = 0; i < n; i++) {
        q[i] = fm_test_rand(s, -3, 3);
        qd[i] = fm_test_rand(s, -2, 2);
    }
}

static double max_abs(const double *v, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

//---- closed forms ----

static void test_pendulum(void **state)
{
    (void)state;
    fx f = {0};
    double m = 2.5, l = 0.7, iyy = 0.03;
    fm_tb_pendulum(&f.t, m, l, iyy);
    fx_build(&f);
    uint64_t s = 1;
    for (int it = 0; it < 10; it++) {
        double q = fm_test_rand(&s, -4, 4), qd = fm_test_rand(&s, -3, 3);
        double M, h, fg, pose[12];
        ev(&f, FM_MASS, &q, &qd, NULL, &M);
        ev(&f, FM_H, &q, &qd, NULL, &h);
        ev(&f, FM_F_GRAVITY, &q, &qd, NULL, &fg);
        ev(&f, FM_TCP_POSE, &q, &qd, NULL, pose);
        assert_close(M, m * l * l + iyy, 1e-14, 1e-14);
        assert_close(h, 0, 1e-14, 1e-14);
        assert_close(fg, -m * G * l * sin(q), 1e-13, 1e-13);
        assert_close(pose[0], -l * sin(q), 1e-14, 1e-14);
        assert_close(pose[1], 0, 1e-14, 1e-14);
        assert_close(pose[2], -l * cos(q), 1e-14, 1e-14);
    }
    fx_free(&f);
}

static void test_double_pendulum(void **state)
{
    (void)state;
    fx f = {0};
    double m1 = 1.3, l1 = 0.6, m2 = 0.8, l2 = 0.45;
    fm_tb_double_pendulum(&f.t, m1, l1, m2, l2);
    fx_build(&f);
    uint64_t s = 2;
    for (int it = 0; it < 10; it++) {
        double q[2], qd[2], M[4], h[2], fg[2];
        rand_state(&s, 2, q, qd);
        ev(&f, FM_MASS, q, qd, NULL, M);
        ev(&f, FM_H, q, qd, NULL, h);
        ev(&f, FM_F_GRAVITY, q, qd, NULL, fg);
        double c2 = cos(q[1]), s2 = sin(q[1]);
        double m11 = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2 * l1 * l2 * c2);
        double m12 = m2 * (l2 * l2 + l1 * l2 * c2), m22 = m2 * l2 * l2;
        assert_close(M[0], m11, 1e-13, 1e-13);
        assert_close(M[1], m12, 1e-13, 1e-13);
        assert_close(M[2], m12, 1e-13, 1e-13);
        assert_close(M[3], m22, 1e-13, 1e-13);
        double hh = m2 * l1 * l2 * s2;
        assert_close(h[0], -hh * (2 * qd[0] * qd[1] + qd[1] * qd[1]), 1e-12,
                     1e-12);
        assert_close(h[1], hh * qd[0] * qd[0], 1e-12, 1e-12);
        double s1 = sin(q[0]), s12 = sin(q[0] + q[1]);
        assert_close(fg[0], -(m1 + m2) * G * l1 * s1 - m2 * G * l2 * s12,
                     1e-12, 1e-12);
        assert_close(fg[1], -m2 * G * l2 * s12, 1e-12, 1e-12);
    }
    fx_free(&f);
}

static void test_tool_mass(void **state)
{
    (void)state;
    fx f = {0};
    fm_tb_tool_mass(&f.t, 30, 20);
    fx_build(&f);
    assert_int_equal(f.d.ndof, 4);
    // every DOF translates: M is constant, structurally so
    static const double Mx[16] = {250, 0, 200, 0, 0, 220, 0, 200,
                                  200, 0, 200, 0, 0, 200, 0, 200};
    for (int i = 0; i < 16; i++) {
        double v;
        assert_true(fm_ex_is_const(f.d.pool, f.d.out[FM_MASS][i], &v));
        assert_close(v, Mx[i], 1e-15, 1e-15);
    }
    uint64_t s = 3;
    double p[4] = {2e5, 3e3, 1.5e5, 5e3}; // k2 d2 k3 d3
    for (int it = 0; it < 5; it++) {
        double q[4], qd[4], h[4], fs[4], fg[4];
        rand_state(&s, 4, q, qd);
        ev(&f, FM_H, q, qd, p, h);
        ev(&f, FM_F_SPRING, q, qd, p, fs);
        ev(&f, FM_F_GRAVITY, q, qd, p, fg);
        for (int i = 0; i < 4; i++) {
            assert_close(h[i], 0, 0, 1e-300);
            assert_close(fg[i], 0, 0, 1e-300);
        }
        assert_close(fs[0], 0, 0, 1e-300);
        assert_close(fs[1], 0, 0, 1e-300);
        assert_close(fs[2], -(p[0] * q[2] + p[1] * qd[2]), 1e-15, 1e-15);
        assert_close(fs[3], -(p[2] * q[3] + p[3] * qd[3]), 1e-15, 1e-15);
    }
    fx_free(&f);
}

//---- against the oracle ----

typedef void (*maker)(fm_topo *t);
static void mk_pendulum(fm_topo *t) { fm_tb_pendulum(t, 2, 0.5, 0.01); }
static void mk_double(fm_topo *t) { fm_tb_double_pendulum(t, 1, 0.5, 2, 0.3); }
static void mk_tool(fm_topo *t) { fm_tb_tool_mass(t, 30, 20); }
static void mk_dh(fm_topo *t) { fm_tb_chain(t, 7, FM_TB_DH); }
static void mk_skew(fm_topo *t) { fm_tb_chain(t, 6, FM_TB_SKEW); }
static void mk_tree(fm_topo *t) { fm_tb_tree(t); }
static void mk_tri(fm_topo *t) { fm_tb_triaxial(t, 3, 0); }
static void mk_merged(fm_topo *t) { fm_tb_triaxial(t, 3, 1); }
// a payload as a mass parameter, on a skewed chain whose base is tilted
static void mk_payload(fm_topo *t)
{
    fm_tb_chain(t, 5, FM_TB_SKEW);
    fm_tb_mass_param(t, 4, 7.5);
    t->gravity[0] = 1.2;
    t->gravity[1] = -0.7;
}
// a chain whose first joint is tilted, gravity off any axis
static void mk_fixed_root(fm_topo *t)
{
    fm_tb_chain(t, 4, FM_TB_DH);
    fm_body *b0 = &t->body[0];
    b0->origin_rpy[0] = 0.3;
    b0->origin_rpy[2] = -0.5;
    b0->origin_xyz[0] = 0.2;
    t->gravity[0] = 2;
}

// two trees from the world: a second arm (prismatic, then revolute about
// a skewed axis) carries the TCP, so that it lives in the second root frame
static void mk_forest(fm_topo *t)
{
    static const double ax[3] = {0.3, -0.5, 0.8}, xy[3] = {1, 1, 0};
    fm_tb_tree(t);
    double o[3] = {1, 0.5, 0.2}, r[3] = {0.2, -0.1, 0.4}, c[3] = {0.1, 0, 0};
    double in[6] = {0.02, 0.03, 0.04, 0.001, -0.002, 0.003};
    int a = fm_tb_add(t, -1, FM_JOINT_PRISMATIC, o, r, xy);
    fm_tb_mass(t, a, 3, c, in);
    int b = fm_tb_add(t, a, FM_JOINT_REVOLUTE, c, NULL, ax);
    fm_tb_mass(t, b, 2, c, in);
    t->tcp_body = b;
    t->tcp_xyz[1] = 0.3;
}

static const struct {
    const char *name;
    maker make;
} models[] = {
    {"pendulum", mk_pendulum}, {"double", mk_double}, {"tool", mk_tool},
    {"dh7", mk_dh},            {"skew6", mk_skew},    {"tree", mk_tree},
    {"triaxial", mk_tri},      {"merged", mk_merged}, {"payload", mk_payload},
    {"tilted", mk_fixed_root}, {"forest", mk_forest},
};
#define NMODELS (int)(sizeof models / sizeof models[0])

static void test_oracle(void **state)
{
    (void)state;
    for (int mi = 0; mi < NMODELS; mi++) {
        fx f = {0};
        models[mi].make(&f.t);
        fx_build(&f);
        fm_oracle o;
        assert_int_equal(fm_oracle_init(&o, &f.t), 0);
        assert_int_equal(o.ndof, f.d.ndof);
        assert_int_equal(o.nbody, f.d.nbody);
        int n = f.d.ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *p = calloc(f.t.nparam + 1, sizeof *p);
        uint64_t s = 100 + mi;
        for (int it = 0; it < 4; it++) {
            rand_state(&s, n, q, qd);
            for (int i = 0; i < f.t.nparam; i++)
                p[i] = f.p[i] * fm_test_rand(&s, 0.5, 2);
            fm_oracle_eval(&o, &f.t, q, qd, p);
            for (int k = 0; k < FM_NQUANT; k++) {
                assert_int_equal(o.nout[k], f.d.nout[k]);
                double *v = calloc(o.nout[k] + 1, sizeof *v);
                ev(&f, k, q, qd, p, v);
                // relative to the size of the quantity: entries that
                // cancel to zero are compared at the same scale; a quantity
                // that is zero in exact arithmetic (h of a pendulum) is
                // round-off in the oracle
                double scale = fmax(max_abs(o.out[k], o.nout[k]), 1e-4);
                for (int i = 0; i < o.nout[k]; i++) {
                    if (!(fabs(v[i] - o.out[k][i]) <= 1e-10 * scale))
                        print_error("model %s, %s[%d]\n", models[mi].name,
                                    fm_quantity_name[k], i);
                    assert_close(v[i], o.out[k][i], 1e-10, scale);
                }
                free(v);
            }
        }
        free(q);
        free(qd);
        free(p);
        fm_oracle_free(&o);
        fx_free(&f);
    }
}

// the shipped models, read from YAML, at random states and parameters
static void test_shipped_models(void **state)
{
    (void)state;
    static const char *const files[] = {"models/tx200.yaml",
                                        "models/toolmass.yaml",
                                        "models/planar2r_flex.yaml",
                                        "models/chain40.yaml"};
    for (int mi = 0; mi < 4; mi++) {
        // a missing shipped model is a failure, not a skip
        FILE *fp = fopen(fm_test_src(files[mi]), "r");
        if (!fp)
            print_error("%s is missing\n", files[mi]);
        assert_non_null(fp);
        fclose(fp);
        for (int rigid = 0; rigid < 2; rigid++) {
            fx f = {0};
            fm_topo full;
            fm_error err = {0};
            int rc = fm_topo_read_yaml(fm_test_src(files[mi]), &full, &err);
            if (rc)
                print_error("%s\n", err.msg);
            assert_int_equal(rc, 0);
            if (rigid) {
                assert_int_equal(fm_topo_rigid(&full, &f.t, &err), 0);
                fm_topo_free(&full);
            } else {
                f.t = full;
            }
            fx_build(&f);
            fm_oracle o;
            assert_int_equal(fm_oracle_init(&o, &f.t), 0);
            int n = f.d.ndof;
            double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
            double *p = calloc(f.t.nparam + 1, sizeof *p);
            uint64_t s = 1000 + mi;
            for (int it = 0; it < 2; it++) {
                rand_state(&s, n, q, qd);
                for (int i = 0; i < f.t.nparam; i++)
                    p[i] = f.p[i] * fm_test_rand(&s, 0.5, 2);
                fm_oracle_eval(&o, &f.t, q, qd, p);
                for (int k = 0; k < FM_NQUANT; k++) {
                    double *v = calloc(o.nout[k] + 1, sizeof *v);
                    ev(&f, k, q, qd, p, v);
                    double scale = fmax(max_abs(o.out[k], o.nout[k]), 1e-4);
                    for (int i = 0; i < o.nout[k]; i++) {
                        if (!(fabs(v[i] - o.out[k][i]) <= 1e-10 * scale))
                            print_error("%s%s, %s[%d]\n", files[mi],
                                        rigid ? " (rigid)" : "",
                                        fm_quantity_name[k], i);
                        assert_close(v[i], o.out[k][i], 1e-10, scale);
                    }
                    free(v);
                }
            }
            free(q);
            free(qd);
            free(p);
            fm_oracle_free(&o);
            fx_free(&f);
        }
    }
}

//---- invariants ----

// skew symmetry of Mdot - 2C: qd' h = 1/2 qd' Mdot qd
static void test_skew(void **state)
{
    (void)state;
    for (int mi = 0; mi < NMODELS; mi++) {
        fx f = {0};
        models[mi].make(&f.t);
        fx_build(&f);
        int n = f.d.ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd),
               *qp = calloc(n, sizeof *qp), *qm = calloc(n, sizeof *qm),
               *h = calloc(n, sizeof *h), *Mp = calloc(n * n, sizeof *Mp),
               *Mm = calloc(n * n, sizeof *Mm);
        uint64_t s = 200 + mi;
        for (int it = 0; it < 3; it++) {
            rand_state(&s, n, q, qd);
            double e = 1e-6;
            for (int i = 0; i < n; i++) {
                qp[i] = q[i] + e * qd[i];
                qm[i] = q[i] - e * qd[i];
            }
            ev(&f, FM_H, q, qd, NULL, h);
            ev(&f, FM_MASS, qp, qd, NULL, Mp);
            ev(&f, FM_MASS, qm, qd, NULL, Mm);
            double lhs = 0, rhs = 0, mag = 0;
            for (int i = 0; i < n; i++) {
                lhs += qd[i] * h[i];
                for (int j = 0; j < n; j++) {
                    double md = (Mp[i * n + j] - Mm[i * n + j]) / (2 * e);
                    rhs += 0.5 * qd[i] * md * qd[j];
                    mag += fabs(0.5 * qd[i] * md * qd[j]);
                }
            }
            assert_close(lhs, rhs, 1e-6, mag + 1e-12);
        }
        free(q); free(qd); free(qp); free(qm); free(h); free(Mp); free(Mm);
        fx_free(&f);
    }
}

// R(q) as a 3x3 from a pose
static void pose_R(const double *pose, double R[9])
{
    memcpy(R, pose + 3, 9 * sizeof *R);
}

// J_tcp against finite differences of the TCP position and orientation
static void test_jacobian_fd(void **state)
{
    (void)state;
    for (int mi = 0; mi < NMODELS; mi++) {
        fx f = {0};
        models[mi].make(&f.t);
        fx_build(&f);
        int n = f.d.ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd),
               *J = calloc(6 * n, sizeof *J), *Jp = calloc(6 * n, sizeof *Jp),
               *Jm = calloc(6 * n, sizeof *Jm);
        uint64_t s = 300 + mi;
        rand_state(&s, n, q, qd);
        ev(&f, FM_J_TCP, q, qd, NULL, J);
        double scale = max_abs(J, 6 * n) + 1e-300, e = 1e-6;
        double pose[12], pp[12], pm[12], R[9];
        ev(&f, FM_TCP_POSE, q, qd, NULL, pose);
        pose_R(pose, R);
        for (int j = 0; j < n; j++) {
            double qj = q[j];
            q[j] = qj + e;
            ev(&f, FM_TCP_POSE, q, qd, NULL, pp);
            q[j] = qj - e;
            ev(&f, FM_TCP_POSE, q, qd, NULL, pm);
            q[j] = qj;
            for (int i = 0; i < 3; i++)
                assert_close(J[i * n + j], (pp[i] - pm[i]) / (2 * e), 1e-7,
                             scale);
            // omega from dR R^T, a skew matrix
            double W[9];
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++) {
                    W[3 * a + c] = 0;
                    for (int k = 0; k < 3; k++)
                        W[3 * a + c] += (pp[3 + 3 * a + k] - pm[3 + 3 * a + k]) /
                                        (2 * e) * R[3 * c + k];
                }
            assert_close(J[3 * n + j], W[7], 1e-7, scale);
            assert_close(J[4 * n + j], W[2], 1e-7, scale);
            assert_close(J[5 * n + j], W[3], 1e-7, scale);
            assert_close(W[7], -W[5], 1e-6, scale);
        }
        // Jdot qd against finite differences of J(q) qd along qd
        double jd[6], *qp = calloc(n, sizeof *qp), *qm = calloc(n, sizeof *qm);
        for (int i = 0; i < n; i++) {
            qp[i] = q[i] + e * qd[i];
            qm[i] = q[i] - e * qd[i];
        }
        ev(&f, FM_JDQD_TCP, q, qd, NULL, jd);
        ev(&f, FM_J_TCP, qp, qd, NULL, Jp);
        ev(&f, FM_J_TCP, qm, qd, NULL, Jm);
        double fd[6] = {0};
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < n; j++)
                fd[i] += (Jp[i * n + j] - Jm[i * n + j]) / (2 * e) * qd[j];
        double js = max_abs(fd, 6) + 1e-12;
        for (int i = 0; i < 6; i++)
            assert_close(jd[i], fd[i], 1e-6, js);
        free(q); free(qd); free(J); free(Jp); free(Jm); free(qp); free(qm);
        fx_free(&f);
    }
}

// potential energy V = -sum m g.c, from the COM output
static double potential(const fx *f, const double *q)
{
    double *c = calloc(3 * f->d.nbody + 1, sizeof *c), V = 0;
    ev(f, FM_COM, q, NULL, NULL, c);
    int row = 0;
    for (int i = 0; i < f->t.nbody; i++) {
        const fm_body *y = &f->t.body[i];
        if (y->mass == 0 && y->mass_param < 0)
            continue;
        double m = y->mass_param >= 0 ? f->p[y->mass_param] : y->mass;
        for (int k = 0; k < 3; k++)
            V -= m * f->t.gravity[k] * c[3 * row + k];
        row++;
    }
    free(c);
    return V;
}

static void test_gravity_potential(void **state)
{
    (void)state;
    for (int mi = 0; mi < NMODELS; mi++) {
        fx f = {0};
        models[mi].make(&f.t);
        fx_build(&f);
        int n = f.d.ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd),
               *fg = calloc(n, sizeof *fg);
        uint64_t s = 400 + mi;
        rand_state(&s, n, q, qd);
        ev(&f, FM_F_GRAVITY, q, qd, NULL, fg);
        double scale = max_abs(fg, n) + 1e-9, e = 1e-6;
        for (int j = 0; j < n; j++) {
            double qj = q[j];
            q[j] = qj + e;
            double vp = potential(&f, q);
            q[j] = qj - e;
            double vm = potential(&f, q);
            q[j] = qj;
            assert_close(fg[j], -(vp - vm) / (2 * e), 1e-7, scale);
        }
        free(q); free(qd); free(fg);
        fx_free(&f);
    }
}

static void test_mass_spd(void **state)
{
    (void)state;
    for (int mi = 0; mi < NMODELS; mi++) {
        fx f = {0};
        models[mi].make(&f.t);
        fx_build(&f);
        int n = f.d.ndof, info = 0;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd),
               *M = calloc(n * n, sizeof *M);
        uint64_t s = 500 + mi;
        for (int it = 0; it < 5; it++) {
            rand_state(&s, n, q, qd);
            ev(&f, FM_MASS, q, qd, NULL, M);
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    assert_true(M[i * n + j] == M[j * n + i]);
            dpotrf_("L", &n, M, &n, &info);
            assert_int_equal(info, 0);
        }
        free(q); free(qd); free(M);
        fx_free(&f);
    }
}

// the massless tri-axial frames at zero deflection and at rest are the
// merged chain: same M, h and gravity on the actuated DOFs
static void test_massless_frames(void **state)
{
    (void)state;
    fx a = {0}, b = {0}, r = {0};
    fm_tb_triaxial(&a.t, 3, 0);
    fm_tb_triaxial(&b.t, 3, 1);
    fm_error err = {0};
    assert_int_equal(fm_topo_rigid(&a.t, &r.t, &err), 0);
    fx_build(&a);
    fx_build(&b);
    fx_build(&r);
    int n = a.d.ndof, m = b.d.ndof;
    assert_int_equal(n, 4 * m);
    assert_int_equal(r.d.ndof, m);
    double q[12] = {0}, qd[12] = {0}, qm[3], qdm[3];
    uint64_t s = 600;
    for (int it = 0; it < 5; it++) {
        rand_state(&s, m, qm, qdm);
        memset(q, 0, sizeof q);
        memset(qd, 0, sizeof qd);
        for (int i = 0; i < m; i++) {
            q[4 * i] = qm[i];
            qd[4 * i] = qdm[i];
        }
        double Ma[144], Mb[9], Mr[9], ha[12], hb[3], ga[12], gb[3];
        ev(&a, FM_MASS, q, qd, NULL, Ma);
        ev(&b, FM_MASS, qm, qdm, NULL, Mb);
        ev(&r, FM_MASS, qm, qdm, NULL, Mr);
        ev(&a, FM_H, q, qd, NULL, ha);
        ev(&b, FM_H, qm, qdm, NULL, hb);
        ev(&a, FM_F_GRAVITY, q, qd, NULL, ga);
        ev(&b, FM_F_GRAVITY, qm, qdm, NULL, gb);
        for (int i = 0; i < m; i++) {
            for (int j = 0; j < m; j++) {
                assert_close(Ma[4 * i * n + 4 * j], Mb[i * m + j], 1e-12, 1e-12);
                assert_close(Mr[i * m + j], Mb[i * m + j], 1e-12, 1e-12);
            }
            assert_close(ha[4 * i], hb[i], 1e-12, 1e-12);
            assert_close(ga[4 * i], gb[i], 1e-12, 1e-12);
        }
    }
    // the frames share their composite inertia: M costs no more per frame
    // than one dot product per pair
    fx_free(&a);
    fx_free(&b);
    fx_free(&r);
}

// M is affine in a mass parameter: M(p3) - M(p1) = t (M(p2) - M(p1))
static void test_mass_param(void **state)
{
    (void)state;
    fx f = {0};
    mk_payload(&f.t);
    fx_build(&f);
    int n = f.d.ndof, k = f.t.nparam - 1;
    double q[5], qd[5], M1[25], M2[25], M3[25];
    uint64_t s = 700;
    rand_state(&s, n, q, qd);
    double p[8];
    memcpy(p, f.p, f.t.nparam * sizeof *p);
    p[k] = 1;
    ev(&f, FM_MASS, q, qd, p, M1);
    p[k] = 4;
    ev(&f, FM_MASS, q, qd, p, M2);
    p[k] = 11.5;
    ev(&f, FM_MASS, q, qd, p, M3);
    double t = (11.5 - 1) / (4 - 1), scale = max_abs(M3, n * n);
    int changed = 0;
    for (int i = 0; i < n * n; i++) {
        assert_close(M3[i] - M1[i], t * (M2[i] - M1[i]), 1e-12, scale);
        changed |= M2[i] != M1[i];
    }
    assert_true(changed);
    fx_free(&f);
}

// structure: zeros between branches, M free of the first joint's q
static void test_structure(void **state)
{
    (void)state;
    fx f = {0};
    fm_tb_tree(&f.t);
    fx_build(&f);
    int n = f.d.ndof; // DOFs: b1 b2 b3 | b5 b6 (branch from b2)
    assert_int_equal(n, 5);
    const fm_ex *M = f.d.out[FM_MASS];
    for (int i = 2; i < 3; i++)
        for (int j = 3; j < 5; j++) {
            assert_true(fm_ex_is_zero(f.d.pool, M[i * n + j]));
            assert_true(fm_ex_is_zero(f.d.pool, M[j * n + i]));
        }
    fx_free(&f);

    fx c = {0};
    fm_tb_chain(&c.t, 6, FM_TB_SKEW);
    fx_build(&c);
    double q[6], qd[6], Ma[36], Mb[36];
    uint64_t s = 800;
    rand_state(&s, 6, q, qd);
    ev(&c, FM_MASS, q, qd, NULL, Ma);
    q[0] += 1.234;
    ev(&c, FM_MASS, q, qd, NULL, Mb);
    for (int i = 0; i < 36; i++)
        assert_true(Ma[i] == Mb[i]);
    fx_free(&c);
}

// no DOF at all: a welded body, a TCP on it, nothing symbolic
static void test_no_dof(void **state)
{
    (void)state;
    fx f = {0};
    fm_tb_init(&f.t, "welded");
    double o[3] = {0.1, 0.2, 0.3}, r[3] = {0.5, 0, 0}, c[3] = {0, 0, 0.1};
    int b = fm_tb_add(&f.t, -1, FM_JOINT_FIXED, o, r, NULL);
    fm_tb_mass(&f.t, b, 4, c, NULL);
    f.t.tcp_body = b;
    fx_build(&f);
    assert_int_equal(f.d.ndof, 0);
    assert_int_equal(f.d.nbody, 1);
    fm_oracle or;
    assert_int_equal(fm_oracle_init(&or, &f.t), 0);
    fm_oracle_eval(&or, &f.t, NULL, NULL, NULL);
    double pose[12], com[3];
    ev(&f, FM_TCP_POSE, NULL, NULL, NULL, pose);
    ev(&f, FM_COM, NULL, NULL, NULL, com);
    for (int i = 0; i < 12; i++) {
        assert_true(fm_ex_is_const(f.d.pool, f.d.out[FM_TCP_POSE][i], NULL));
        assert_close(pose[i], or.out[FM_TCP_POSE][i], 1e-15, 1e-15);
    }
    for (int i = 0; i < 3; i++)
        assert_close(com[i], or.out[FM_COM][i], 1e-15, 1e-15);
    fm_oracle_free(&or);
    fx_free(&f);

    fx e = {0};
    fm_tb_init(&e.t, "empty");
    fx_build(&e);
    assert_int_equal(e.d.ndof, 0);
    assert_int_equal(e.d.nout[FM_COM], 0);
    fx_free(&e);
}

static void test_bad_topology(void **state)
{
    (void)state;
    fm_topo t;
    fm_dyn d;
    fm_error err = {0};
    fm_tb_chain(&t, 3, FM_TB_DH);
    t.body[1].parent = 2;
    assert_int_equal(fm_dyn_build(&t, &d, &err), FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
    assert_non_null(strstr(err.msg, "parent"));
    t.body[1].parent = 0;
    t.body[2].axis[0] = t.body[2].axis[1] = t.body[2].axis[2] = 0;
    err = (fm_error){0};
    assert_int_equal(fm_dyn_build(&t, &d, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "axis"));
    t.body[2].axis[2] = 1;
    t.body[1].inertia[4] = NAN;
    err = (fm_error){0};
    assert_int_equal(fm_dyn_build(&t, &d, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "finite"));
    t.body[1].inertia[4] = 0;
    t.body[0].mass = -1;
    err = (fm_error){0};
    assert_int_equal(fm_dyn_build(&t, &d, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "negative"));
    t.body[0].mass = 1;
    t.tcp_body = 7;
    err = (fm_error){0};
    assert_int_equal(fm_dyn_build(&t, &d, &err), FM_BADINPUT);
    fm_topo_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pendulum),
        cmocka_unit_test(test_double_pendulum),
        cmocka_unit_test(test_tool_mass),
        cmocka_unit_test(test_oracle),
        cmocka_unit_test(test_shipped_models),
        cmocka_unit_test(test_skew),
        cmocka_unit_test(test_jacobian_fd),
        cmocka_unit_test(test_gravity_potential),
        cmocka_unit_test(test_mass_spd),
        cmocka_unit_test(test_massless_frames),
        cmocka_unit_test(test_mass_param),
        cmocka_unit_test(test_structure),
        cmocka_unit_test(test_no_dof),
        cmocka_unit_test(test_bad_topology),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_invariants.c: physics that the COMPILED kernels (libtcc) of every
 * shipped model must obey at random states, independently of how they
 * were derived.
 *
 * Finite-difference tolerances.  A central difference with step h has
 * truncation error h^2/6 |f'''| and round-off about eps |f| / h
 * (eps = 2.2e-16).  With h = 1e-5 (states of order 1 rad or 0.05 m) that
 * is ~2e-11 of the quantity's scale for both, so the checks below use
 * 1e-7 of a stated scale: four orders of margin for model curvature, and
 * still far below any real error (a wrong sign or term is of order 1).
 */
#define _GNU_SOURCE // glob
#include "fmtest.h"

#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "load/load.h"
#include "generator/topo.h"
#include "topo_build.h"

// LAPACK Cholesky factorisation
void dpotrf_(const char *uplo, const int *n, double *a, const int *lda,
             int *info);

enum { NSTATE = 4, MAXMODEL = 16 };
static const double FD_H = 1e-5, FD_TOL = 1e-7;

//---- models ----

typedef struct tmodel {
    char name[64];
    fm_topo t;
    fm_model *m;
    fm_data *d;
    double *mass; /* nbody: masses of the bodies with mass, COM row order */
} tmodel;

typedef struct suite {
    tmodel mod[MAXMODEL];
    int n;
} suite;

// compile t (taken over) and the masses of its bodies in FM_COM order
static void add_model(suite *s, fm_topo *t, const char *name)
{
    tmodel *tm = &s->mod[s->n++];
    fm_error err = {0};
    snprintf(tm->name, sizeof tm->name, "%s", name);
    tm->t = *t;
    fm_load_opts opts = {FM_BACKEND_TCC, NULL, 0};
    tm->m = fm_model_build(&tm->t, &opts, NULL, &err);
    if (!tm->m)
        fprintf(stderr, "%s: %s\n", name, err.msg);
    assert_non_null(tm->m);
    tm->d = fm_data_new(tm->m, &err);
    if (!tm->d)
        fprintf(stderr, "%s: %s\n", name, err.msg);
    assert_non_null(tm->d);
    tm->mass = calloc(tm->t.nbody + 1, sizeof *tm->mass);
    int row = 0;
    for (int b = 0; b < tm->t.nbody; b++) {
        const fm_body *y = &tm->t.body[b];
        if (y->mass == 0 && y->mass_param < 0)
            continue;
        tm->mass[row++] = y->mass_param >= 0 ? tm->t.param[y->mass_param].value
                                             : y->mass;
    }
    assert_int_equal(row, tm->m->flex.nbody);
}

static int setup(void **state)
{
    suite *s = calloc(1, sizeof *s);
    *state = s;
    glob_t g;
    char pat[4096];
    snprintf(pat, sizeof pat, "%s", fm_test_src("models/*.yaml"));
    if (glob(pat, 0, NULL, &g) != 0)
        return -1;
    for (size_t i = 0; i < g.gl_pathc && s->n < MAXMODEL - 2; i++) {
        fm_topo t;
        fm_error err = {0};
        if (fm_topo_read_yaml(g.gl_pathv[i], &t, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            globfree(&g);
            return -1;
        }
        const char *base = strrchr(g.gl_pathv[i], '/');
        add_model(s, &t, base ? base + 1 : g.gl_pathv[i]);
    }
    globfree(&g);
    // in-memory topologies that the shipped models do not cover: skewed
    // axes with full inertias, and a branching tree with a prismatic DOF
    fm_topo t;
    fm_tb_chain(&t, 7, FM_TB_SKEW);
    add_model(s, &t, "chain7-skew");
    fm_tb_tree(&t);
    add_model(s, &t, "tree");
    return s->n >= 5 ? 0 : -1; // three shipped models at least
}

static int teardown(void **state)
{
    suite *s = *state;
    for (int i = 0; s && i < s->n; i++) {
        fm_data_free(s->mod[i].d);
        fm_model_free(s->mod[i].m);
        fm_topo_free(&s->mod[i].t);
        free(s->mod[i].mass);
    }
    free(s);
    return 0;
}

//---- helpers ----

// a random state of the variant: revolute actuated DOFs anywhere,
// deflections small as in service, velocities of order 1
static void random_state(const fm_model *m, int rigid, uint64_t *rs,
                         double *q, double *qd)
{
    int n = rigid ? m->nact : m->ndof;
    for (int i = 0; i < n; i++) {
        int act = m->dof_actuated[rigid ? m->act_dof[i] : i];
        q[i] = act ? fm_test_rand(rs, -3, 3) : fm_test_rand(rs, -0.05, 0.05);
        qd[i] = fm_test_rand(rs, -1, 1);
    }
}

// quantity k of the flexible model at (q, qd) into out
static void eval_at(tmodel *tm, int rigid, enum fm_quantity k, const double *q,
                    const double *qd, double *out)
{
    const fm_kernels *kn = rigid ? &tm->m->rigid : &tm->m->flex;
    kn->fn[k](q, qd, tm->d->p, out, tm->d->work);
}

static double norm(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

// x + a*dir
static void axpy(double *out, const double *x, double a, const double *dir,
                 int n)
{
    for (int i = 0; i < n; i++)
        out[i] = x[i] + a * dir[i];
}

//---- M ----

// M is symmetric and positive definite (Cholesky succeeds)
static void test_mass_spd(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        for (int rigid = 0; rigid < 2; rigid++) {
            int n = rigid ? tm->m->nact : tm->m->ndof;
            double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
            double *M = calloc(n * n, sizeof *M);
            uint64_t rs = 11 + mi;
            for (int st = 0; st < NSTATE; st++) {
                random_state(tm->m, rigid, &rs, q, qd);
                eval_at(tm, rigid, FM_MASS, q, qd, M);
                double nm = norm(M, n * n);
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < i; j++)
                        assert_close(M[i * n + j], M[j * n + i], 1e-14,
                                     1e-14 * nm);
                int info;
                dpotrf_("L", &n, M, &n, &info);
                if (info != 0)
                    fprintf(stderr, "%s%s: M not positive definite (%d)\n",
                            tm->name, rigid ? " rigid" : "", info);
                assert_int_equal(info, 0);
            }
            free(q);
            free(qd);
            free(M);
        }
    }
}

// qd' h = 1/2 qd' Mdot qd, Mdot = dM/dq . qd by central differences along
// qd; scale: ||M|| |qd|^3 (Mdot ~ M |qd| per radian)
static void test_skew_property(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        int n = tm->m->ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *qp = calloc(n, sizeof *q), *qm = calloc(n, sizeof *q);
        double *h = calloc(n, sizeof *h), *Mp = calloc(n * n, sizeof *Mp);
        double *Mm = calloc(n * n, sizeof *Mm), *M = calloc(n * n, sizeof *M);
        uint64_t rs = 23 + mi;
        for (int st = 0; st < NSTATE; st++) {
            random_state(tm->m, 0, &rs, q, qd);
            eval_at(tm, 0, FM_H, q, qd, h);
            eval_at(tm, 0, FM_MASS, q, qd, M);
            axpy(qp, q, FD_H, qd, n);
            axpy(qm, q, -FD_H, qd, n);
            eval_at(tm, 0, FM_MASS, qp, qd, Mp);
            eval_at(tm, 0, FM_MASS, qm, qd, Mm);
            double lhs = 0, rhs = 0;
            for (int i = 0; i < n; i++) {
                lhs += qd[i] * h[i];
                for (int j = 0; j < n; j++)
                    rhs += 0.5 * qd[i] * qd[j] *
                           (Mp[i * n + j] - Mm[i * n + j]) / (2 * FD_H);
            }
            double v = norm(qd, n);
            assert_close(lhs, rhs, FD_TOL, norm(M, n * n) * v * v * v);
        }
        free(q), free(qd), free(qp), free(qm), free(h);
        free(Mp), free(Mm), free(M);
    }
}

//---- TCP ----

// J_tcp against differences of the TCP pose: rows 0-2 from the position,
// rows 3-5 from Rdot R^T = [w]x; scale: max(|J|, 1)
static void test_jacobian_fd(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        int n = tm->m->ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *qp = calloc(n, sizeof *q), *qm = calloc(n, sizeof *q);
        double *J = calloc(6 * n, sizeof *J), *e = calloc(n, sizeof *e);
        uint64_t rs = 37 + mi;
        for (int st = 0; st < NSTATE; st++) {
            random_state(tm->m, 0, &rs, q, qd);
            eval_at(tm, 0, FM_J_TCP, q, qd, J);
            double scale = fmax(1, norm(J, 6 * n));
            for (int j = 0; j < n; j++) {
                double Tp[12], Tm[12], T[12];
                memset(e, 0, n * sizeof *e);
                e[j] = 1;
                axpy(qp, q, FD_H, e, n);
                axpy(qm, q, -FD_H, e, n);
                eval_at(tm, 0, FM_TCP_POSE, qp, qd, Tp);
                eval_at(tm, 0, FM_TCP_POSE, qm, qd, Tm);
                eval_at(tm, 0, FM_TCP_POSE, q, qd, T);
                for (int r = 0; r < 3; r++)
                    assert_close(J[r * n + j], (Tp[r] - Tm[r]) / (2 * FD_H),
                                 FD_TOL, scale);
                // W = Rdot R^T, R row-major at T + 3
                double W[9];
                for (int a = 0; a < 3; a++)
                    for (int b = 0; b < 3; b++) {
                        W[a * 3 + b] = 0;
                        for (int c = 0; c < 3; c++)
                            W[a * 3 + b] += (Tp[3 + a * 3 + c] -
                                             Tm[3 + a * 3 + c]) /
                                            (2 * FD_H) * T[3 + b * 3 + c];
                    }
                assert_close(J[3 * n + j], W[7], FD_TOL, scale); // W32
                assert_close(J[4 * n + j], W[2], FD_TOL, scale); // W13
                assert_close(J[5 * n + j], W[3], FD_TOL, scale); // W21
            }
        }
        free(q), free(qd), free(qp), free(qm), free(J), free(e);
    }
}

// Jdot qd = d/dt (J(q) qd) at constant qd: central difference along qd
static void test_jdqd_fd(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        int n = tm->m->ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *qp = calloc(n, sizeof *q), *qm = calloc(n, sizeof *q);
        double *Jp = calloc(6 * n, sizeof *Jp), *Jm = calloc(6 * n, sizeof *Jm);
        uint64_t rs = 41 + mi;
        for (int st = 0; st < NSTATE; st++) {
            double a[6];
            random_state(tm->m, 0, &rs, q, qd);
            eval_at(tm, 0, FM_JDQD_TCP, q, qd, a);
            axpy(qp, q, FD_H, qd, n);
            axpy(qm, q, -FD_H, qd, n);
            eval_at(tm, 0, FM_J_TCP, qp, qd, Jp);
            eval_at(tm, 0, FM_J_TCP, qm, qd, Jm);
            double v = norm(qd, n), scale = fmax(1, norm(Jp, 6 * n)) * v * v;
            for (int r = 0; r < 6; r++) {
                double fd = 0;
                for (int j = 0; j < n; j++)
                    fd += (Jp[r * n + j] - Jm[r * n + j]) / (2 * FD_H) * qd[j];
                assert_close(a[r], fd, FD_TOL, scale);
            }
        }
        free(q), free(qd), free(qp), free(qm), free(Jp), free(Jm);
    }
}

//---- rigid versus flexible ----

// at zero deflection and deflection rate the rigid model is the flexible
// model's actuated block; both are exact, so only round-off separates them
static void test_rigid_is_actuated_block(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        const fm_model *m = tm->m;
        int n = m->ndof, r = m->nact;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *qr = calloc(r + 1, sizeof *q), *qdr = calloc(r + 1, sizeof *q);
        double *a = calloc(6 * n + n * n + 12, sizeof *a);
        double *b = calloc(6 * n + n * n + 12, sizeof *b);
        uint64_t rs = 53 + mi;
        for (int st = 0; st < NSTATE; st++) {
            random_state(m, 1, &rs, qr, qdr);
            memset(q, 0, n * sizeof *q);
            memset(qd, 0, n * sizeof *qd);
            for (int i = 0; i < r; i++) {
                q[m->act_dof[i]] = qr[i];
                qd[m->act_dof[i]] = qdr[i];
            }
            static const enum fm_quantity ks[] = {FM_MASS, FM_H, FM_F_GRAVITY,
                                                  FM_TCP_POSE, FM_J_TCP};
            for (size_t kk = 0; kk < sizeof ks / sizeof ks[0]; kk++) {
                enum fm_quantity k = ks[kk];
                eval_at(tm, 0, k, q, qd, a);
                eval_at(tm, 1, k, qr, qdr, b);
                double scale = fmax(norm(a, m->flex.nout[k]), 1e-300);
                int rows = k == FM_MASS ? r : k == FM_J_TCP ? 6 : 1;
                int cols = k == FM_TCP_POSE ? 12 : r;
                for (int i = 0; i < rows; i++)
                    for (int j = 0; j < cols; j++) {
                        // flexible index of the rigid entry (i, j)
                        int fi = k == FM_MASS ? m->act_dof[i] : i;
                        int fj = k == FM_TCP_POSE ? j : m->act_dof[j];
                        int fcols = k == FM_TCP_POSE ? 12 : n;
                        assert_close(b[i * cols + j], a[fi * fcols + fj],
                                     1e-12, scale);
                    }
            }
        }
        free(q), free(qd), free(qr), free(qdr), free(a), free(b);
    }
}

//---- forces ----

// F_gravity = -dV/dq, V = -sum m_i g . c_i; scale: sum m_i |g| x 1 m
static void test_gravity_is_potential_gradient(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        int n = tm->m->ndof, nb = tm->m->flex.nbody;
        const double *g = tm->t.gravity;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *qp = calloc(n, sizeof *q), *qm = calloc(n, sizeof *q);
        double *F = calloc(n, sizeof *F), *e = calloc(n, sizeof *e);
        double *c = calloc(3 * nb + 1, sizeof *c);
        double weight = 0;
        for (int i = 0; i < nb; i++)
            weight += tm->mass[i] * norm(g, 3);
        uint64_t rs = 67 + mi;
        for (int st = 0; st < NSTATE; st++) {
            random_state(tm->m, 0, &rs, q, qd);
            eval_at(tm, 0, FM_F_GRAVITY, q, qd, F);
            for (int j = 0; j < n; j++) {
                memset(e, 0, n * sizeof *e);
                e[j] = 1;
                double V[2];
                for (int side = 0; side < 2; side++) {
                    axpy(qp, q, side ? -FD_H : FD_H, e, n);
                    eval_at(tm, 0, FM_COM, qp, qd, c);
                    V[side] = 0;
                    for (int i = 0; i < nb; i++)
                        V[side] -= tm->mass[i] * (g[0] * c[3 * i] +
                                                  g[1] * c[3 * i + 1] +
                                                  g[2] * c[3 * i + 2]);
                }
                assert_close(F[j], -(V[0] - V[1]) / (2 * FD_H), FD_TOL,
                             fmax(weight, 1));
            }
        }
        free(q), free(qd), free(qp), free(qm), free(F), free(e), free(c);
    }
}

// F_spring = -(k q + d qd) on unactuated DOFs, zero on actuated ones
static void test_spring_force(void **state)
{
    suite *s = *state;
    for (int mi = 0; mi < s->n; mi++) {
        tmodel *tm = &s->mod[mi];
        int n = tm->m->ndof;
        double *q = calloc(n, sizeof *q), *qd = calloc(n, sizeof *qd);
        double *F = calloc(n, sizeof *F);
        uint64_t rs = 71 + mi;
        for (int st = 0; st < NSTATE; st++) {
            random_state(tm->m, 0, &rs, q, qd);
            eval_at(tm, 0, FM_F_SPRING, q, qd, F);
            for (int b = 0; b < tm->t.nbody; b++) {
                const fm_body *y = &tm->t.body[b];
                int i = fm_topo_dof_of_body(&tm->t, b);
                if (i < 0)
                    continue;
                double want = 0;
                if (!y->actuated)
                    want = -(tm->d->p[y->k_param] * q[i] +
                             tm->d->p[y->d_param] * qd[i]);
                assert_close(F[i], want, 1e-14, 1e-300);
            }
        }
        free(q), free(qd), free(F);
    }
}

//---- statics ----

// toolmass: a TCP force f deflects the springs by exactly f / k, and the
// TCP by the same; at that deflection springs, gravity and f balance
static void test_toolmass_static_deflection(void **state)
{
    suite *s = *state;
    tmodel *tm = NULL;
    for (int mi = 0; mi < s->n; mi++)
        if (!strcmp(s->mod[mi].m->name, "toolmass"))
            tm = &s->mod[mi];
    assert_non_null(tm);
    const fm_model *m = tm->m;
    assert_int_equal(m->ndof, 4);
    double f[3] = {250, -120, 0}, q[4] = {0.3, -0.2, 0, 0}, qd[4] = {0};
    for (int u = 0; u < 4; u++)
        if (!m->dof_actuated[u]) {
            int b = 0;
            while (fm_topo_dof_of_body(&tm->t, b) != u)
                b++;
            const double *ax = tm->t.body[b].axis; // prismatic along x or y
            double fu = f[0] * ax[0] + f[1] * ax[1] + f[2] * ax[2];
            q[u] = fu / tm->d->p[tm->t.body[b].k_param];
        }
    double T0[12], T[12], J[24], Fs[4], Fg[4];
    double q0[4] = {q[0], q[1], 0, 0};
    eval_at(tm, 0, FM_TCP_POSE, q0, qd, T0);
    eval_at(tm, 0, FM_TCP_POSE, q, qd, T);
    eval_at(tm, 0, FM_J_TCP, q, qd, J);
    eval_at(tm, 0, FM_F_SPRING, q, qd, Fs);
    eval_at(tm, 0, FM_F_GRAVITY, q, qd, Fg);
    for (int r = 0; r < 2; r++) // 100 kN/m: 2.5 mm and 1.2 mm
        assert_close(T[r] - T0[r], f[r] / 1e5, 1e-12, 0);
    for (int u = 0; u < 4; u++) {
        if (m->dof_actuated[u])
            continue;
        double Jtf = 0;
        for (int r = 0; r < 3; r++)
            Jtf += J[r * 4 + u] * f[r];
        assert_close(Fs[u] + Fg[u], -Jtf, 1e-12, 1e-300);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mass_spd),
        cmocka_unit_test(test_skew_property),
        cmocka_unit_test(test_jacobian_fd),
        cmocka_unit_test(test_jdqd_fd),
        cmocka_unit_test(test_rigid_is_actuated_block),
        cmocka_unit_test(test_gravity_is_potential_gradient),
        cmocka_unit_test(test_spring_force),
        cmocka_unit_test(test_toolmass_static_deflection),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

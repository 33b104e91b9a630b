/* test_sim.c: acceptance of the coupled simulation (sim/, issue 7).
 *
 *  - rigid consistency: the rigid TX200 as the plant, under computed
 *    torque with no cutting, tracks a moving Cartesian target (a straight
 *    30 mm move in x, y and z at once, 50 mm/s, feed ramps, full 6-DOF
 *    pose task) within 1e-9 m and 1e-9 rad (at rtol 1e-9: see there);
 *  - static deflection: the flexible TX200 at its milling pose, motors
 *    held (prescribed drive, so no servo compliance), under 200 N along x,
 *    y and z settles to the linear compliance J_u K^-1 J_u^T F within 1%,
 *    and stays there when integrated;
 *  - tool-mass: the response of the 200 kg tool on its springs to a force
 *    step equals the damped oscillator's closed form within 0.1% of F/k;
 *  - energy: the undamped TX200, motors held at rest, swinging freely
 *    under gravity from its undeflected shape, conserves
 *    1/2 v^T M v + V_spring + V_gravity over 2 s within 10 rtol of the
 *    energy set free;
 *  - the configuration checks of fm_sim_new.
 * Models are compiled with libtcc.  Figures go to stdout (print_message).
 */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/se3.h"
#include "job/job.h"
#include "sim/sim.h"
#include "traj/traj.h"

static fm_model *tx200, *toolmass;

//---- helpers ----

static fm_model *load(const char *rel)
{
    fm_error err = {0};
    fm_model *m = fm_model_load(fm_test_src(rel),
                                &(fm_load_opts){FM_BACKEND_TCC, NULL, 0},
                                &err);
    if (!m)
        fail_msg("%s: %s", rel, err.msg);
    return m;
}

static int setup(void **state)
{
    (void)state;
    tx200 = load("models/tx200.yaml");
    toolmass = load("models/toolmass.yaml");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    fm_model_free(tx200);
    fm_model_free(toolmass);
    return 0;
}

// the model's default parameters (caller frees)
static double *defaults(const fm_model *m)
{
    double *p = malloc((m->nparam + 1) * sizeof *p);
    assert_non_null(p);
    memcpy(p, m->param_default, m->nparam * sizeof *p);
    return p;
}

// the actuated q of a named pose
static const double *pose_q(const fm_model *m, const char *name)
{
    int k = fm_model_pose(m, name);
    assert_true(k >= 0);
    return m->pose_q + k * m->nact;
}

// kernel k of a variant at q, qd (work array allocated here)
static void eval(const fm_kernels *k, enum fm_quantity what, const double *q,
                 const double *qd, const double *p, double *out)
{
    double *w = malloc((k->nwork + 1) * sizeof *w);
    assert_non_null(w);
    k->fn[what](q, qd, p, out, w);
    free(w);
}

// the diagonal spring stiffness K_jj = -dF_spring,j/dq_j (unit vectors;
// F_spring is linear) and a check that it is diagonal
static void spring_diag(const fm_model *m, const double *p, double *K)
{
    int n = m->ndof;
    double *e = calloc(n, sizeof *e), *z = calloc(n, sizeof *z);
    double *f = calloc(n, sizeof *f);
    assert_true(e && z && f);
    for (int j = 0; j < n; j++) {
        e[j] = 1;
        eval(&m->flex, FM_F_SPRING, e, z, p, f);
        for (int i = 0; i < n; i++)
            if (i != j)
                assert_true(f[i] == 0);
        K[j] = -f[j];
        e[j] = 0;
    }
    free(e), free(z), free(f);
}

// a constant Cartesian target: the rigid TCP at the actuated q
typedef struct hold {
    fm_target x;
} hold;

static void hold_target(void *ctx, double t, fm_target *x)
{
    (void)t;
    *x = ((hold *)ctx)->x;
}

static void hold_at(const fm_model *m, const double *p, const double *qa,
                    hold *h)
{
    double pose[12];
    eval(&m->rigid, FM_TCP_POSE, qa, NULL, p, pose);
    memset(h, 0, sizeof *h);
    memcpy(h->x.p, pose, sizeof h->x.p);
    memcpy(h->x.R, pose + 3, sizeof h->x.R);
}

static void traj_target(void *ctx, double t, fm_target *x)
{
    fm_traj_sample(ctx, t, x);
}

// the configuration of a run holding the motors of m at the TCP target h
static void held_cfg(fm_sim_cfg *c, const fm_model *m, const double *p,
                     const double *qa, hold *h)
{
    fm_sim_cfg_defaults(c);
    c->model = m;
    c->param = p;
    c->target = hold_target;
    c->target_ctx = h;
    c->q_guess = qa;
    c->drive = FM_DRIVE_PRESCRIBED;
    if (m->nact == 6)
        c->task = (fm_task){6, {0, 1, 2, 3, 4, 5}};
    else
        c->task = (fm_task){2, {0, 1}};
}

static fm_sim *sim_new(const fm_sim_cfg *c)
{
    fm_error err = {0};
    fm_sim *s = fm_sim_new(c, &err);
    if (!s)
        fail_msg("fm_sim_new: %s", err.msg);
    return s;
}

static void sim_step(fm_sim *s, fm_sim_out *o)
{
    fm_error err = {0};
    if (fm_sim_step(s, o, &err) != FM_OK)
        fail_msg("fm_sim_step: %s", err.msg);
}

//---- 1. rigid consistency ----

// The rigid model is the controller's own: with a perfect model computed
// torque makes e'' + kd e' + kp e = 0 from e(0) = 0, so the TCP follows
// the target to the integration error.  The target: a straight 30 mm move
// (x, y and z at once) at 50 mm/s with 2 m/s^2 ramps, from rest to rest.
static void test_rigid_tracks(void **state)
{
    (void)state;
    const fm_model *m = tx200;
    double *p = defaults(m);
    const double *qa = pose_q(m, "milling");
    double pose[12];
    eval(&m->rigid, FM_TCP_POSE, qa, NULL, p, pose);
    fm_error err = {0};
    fm_path path = {0};
    memcpy(path.start, pose, sizeof path.start);
    fm_move mv = {{pose[0] + 0.012, pose[1] + 0.025, pose[2] - 0.01}, 0.05,
                  0, 0, 0};
    assert_int_equal(fm_path_add(&path, &mv, &err), 0);
    fm_traj tr = {0};
    double place[6] = {0};
    if (fm_traj_from_path(&tr, &path, place, pose + 3, 2.0, &err))
        fail_msg("%s", err.msg);
    double t_end = tr.node[tr.n - 1].t;

    double kp[6], kd[6];
    for (int i = 0; i < 6; i++)
        kp[i] = 2500, kd[i] = 100;
    fm_sim_cfg c;
    fm_sim_cfg_defaults(&c);
    c.model = m;
    c.param = p;
    c.target = traj_target;
    c.target_ctx = &tr;
    c.task = (fm_task){6, {0, 1, 2, 3, 4, 5}};
    c.drive = FM_DRIVE_TORQUE;
    c.kp = kp;
    c.kd = kd;
    c.q_guess = qa;
    c.rigid_plant = 1;
    c.dt = 1 / (11250 * 6.0); // the jobs' step: 1 deg at 11250 rpm
    // The error is made where the feed ramps start and end (jumps of the
    // target's acceleration) and then decays at the servo's 50 rad/s: at
    // the default rtol 1e-5 it peaks at 1.6e-7 m there, against 3e-13 m
    // in the smooth motion between.  1e-9 m takes rtol 1e-9 (measured:
    // 1e-7 gives 3e-9 m, 1e-8 7e-9 m, 1e-9 9e-11 m).
    c.rtol = 1e-9;
    c.atol_q = 1e-12;
    c.atol_v = 1e-10;
    fm_sim *s = sim_new(&c);
    assert_int_equal(fm_sim_ndof(s), 6);
    fm_sim_out o;
    double ep = 0, er = 0, vmax = 0;
    long n = (long)ceil((t_end + 0.05) / c.dt);
    for (long k = 0; k < n; k++) {
        sim_step(s, &o);
        double e[6];
        fm_ik_error(o.tcp, &o.target, e);
        ep = fmax(ep, sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
        er = fmax(er, sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]));
        vmax = fmax(vmax, fm_v3_norm(o.target.pd));
    }
    fm_sim_finish(s);
    fm_sim_stats st;
    fm_sim_get_stats(s, &st);
    print_message("rigid TX200 under computed torque, 30 mm at 50 mm/s "
                  "(%.3f s, %ld steps, %ld IDA steps, rtol %g): max TCP "
                  "error %.3g m, %.3g rad\n", o.t, st.steps, st.ida_steps,
                  c.rtol, ep, er);
    assert_close(vmax, 0.05, 1e-9, 0); // the target did move at the feed
    assert_true(ep <= 1e-9);
    assert_true(er <= 1e-9);
    fm_sim_free(s);
    fm_traj_free(&tr);
    fm_path_free(&path);
    free(p);
}

//---- 2. static deflection ----

// the TCP and state of the held TX200 at equilibrium under a TCP force F
// (eq_wrench: the equilibrium includes it); q (ndof) receives the state
static void deflected(const fm_model *m, const double *p, const double F[3],
                      double tcp[12], double *q, int steps)
{
    const double *qa = pose_q(m, "milling");
    hold h;
    hold_at(m, p, qa, &h);
    fm_sim_cfg c;
    held_cfg(&c, m, p, qa, &h);
    c.equilibrium = 1;
    c.eq_wrench = 1;
    memcpy(c.ext_wrench, F, 3 * sizeof *F);
    fm_sim *s = sim_new(&c);
    fm_sim_out o, o0;
    fm_sim_current(s, &o0);
    memcpy(tcp, o0.tcp, 12 * sizeof *tcp);
    memcpy(q, o0.q, m->ndof * sizeof *q);
    // at rest it stays there: the integrated motion drifts by < 1e-9 m
    double drift = 0;
    for (int k = 0; k < steps; k++) {
        sim_step(s, &o);
        for (int i = 0; i < 3; i++)
            drift = fmax(drift, fabs(o.tcp[i] - tcp[i]));
    }
    if (!(drift <= 1e-9))
        fail_msg("the equilibrium under F = (%g, %g, %g) N drifts by %.3g m "
                 "in %d steps", F[0], F[1], F[2], drift, steps);
    fm_sim_free(s);
}

static void test_static_deflection(void **state)
{
    (void)state;
    const fm_model *m = tx200;
    int n = m->ndof;
    double *p = defaults(m);
    double *K = calloc(n, sizeof *K), *q0 = calloc(n, sizeof *q0);
    double *q = calloc(n, sizeof *q), *J = calloc(6 * n, sizeof *J);
    assert_true(K && q0 && q && J);
    spring_diag(m, p, K);
    double tcp0[12], tcp[12], F0[3] = {0, 0, 0};
    deflected(m, p, F0, tcp0, q0, 200);
    // the gravity sag is there: the equilibrium is not the rigid pose
    double sag = 0;
    for (int j = 0; j < n; j++)
        if (!m->dof_actuated[j])
            sag = fmax(sag, fabs(q0[j]));
    assert_true(sag > 1e-6);
    // J_u K^-1 J_u^T at the equilibrium without force, translation rows
    eval(&m->flex, FM_J_TCP, q0, NULL, p, J);
    double C[9] = {0};
    for (int j = 0; j < n; j++) {
        if (m->dof_actuated[j])
            continue;
        assert_true(K[j] > 0);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                C[3 * a + b] += J[a * n + j] * J[b * n + j] / K[j];
    }
    const double f = 200;
    for (int ax = 0; ax < 3; ax++) {
        double F[3] = {0, 0, 0}, d[3], dl[3];
        F[ax] = f;
        deflected(m, p, F, tcp, q, ax == 0 ? 200 : 0);
        for (int i = 0; i < 3; i++) {
            d[i] = tcp[i] - tcp0[i];
            dl[i] = C[3 * i + ax] * f;
        }
        double e[3] = {d[0] - dl[0], d[1] - dl[1], d[2] - dl[2]};
        print_message("TX200 at 'milling', motors held, 200 N along %c: "
                      "dTCP (%.4f, %.4f, %.4f) um, linear (%.4f, %.4f, "
                      "%.4f) um: stiffness %.4f N/um (linear %.4f), "
                      "error %.3g%%\n", "xyz"[ax], 1e6 * d[0], 1e6 * d[1],
                      1e6 * d[2], 1e6 * dl[0], 1e6 * dl[1], 1e6 * dl[2],
                      1e-6 * f / d[ax], 1e-6 * f / dl[ax],
                      100 * fm_v3_norm(e) / fm_v3_norm(dl));
        assert_true(fm_v3_norm(e) <= 0.01 * fm_v3_norm(dl));
        assert_true(d[ax] > 0); // it gives way along the force
    }
    free(K), free(q0), free(q), free(J), free(p);
}

//---- 3. tool-mass step ----

// x(t) = F/k (1 - e^(-zeta w t) (cos wd t + zeta/sqrt(1 - zeta^2) sin wd t))
static double oscillator(double F, double k, double d, double mass, double t)
{
    double w = sqrt(k / mass), z = d / (2 * sqrt(k * mass));
    double wd = w * sqrt(1 - z * z);
    return F / k * (1 - exp(-z * w * t) * (cos(wd * t) +
                                           z / sqrt(1 - z * z) *
                                               sin(wd * t)));
}

static void test_toolmass_step(void **state)
{
    (void)state;
    const fm_model *m = toolmass;
    int n = m->ndof;
    assert_int_equal(n, 4);
    double *p = defaults(m);
    double K[4], M[16], z[4] = {0};
    spring_diag(m, p, K);
    // the mass that moves with the tool DOFs: 200 kg on each, uncoupled
    eval(&m->flex, FM_MASS, z, NULL, p, M);
    assert_close(M[2 * 4 + 2], 200, 1e-15, 0);
    assert_close(M[3 * 4 + 3], 200, 1e-15, 0);
    assert_true(M[2 * 4 + 3] == 0);
    int id = fm_model_param(m, "d_tool_x");
    assert_true(id >= 0);
    double d = p[id];
    assert_close(d, 4e3, 1e-15, 0);
    assert_close(p[fm_model_param(m, "d_tool_y")], 4e3, 1e-15, 0);

    const double *qa = pose_q(m, "milling");
    hold h;
    hold_at(m, p, qa, &h);
    fm_sim_cfg c;
    held_cfg(&c, m, p, qa, &h);
    const double F[2] = {1000, -600};
    c.ext_wrench[0] = F[0];
    c.ext_wrench[1] = F[1];
    c.eq_wrench = 0; // the step: at rest without it, then it acts
    c.dt = 1e-4;
    fm_sim *s = sim_new(&c);
    fm_sim_out o;
    fm_sim_current(s, &o);
    assert_true(o.tcp[0] == h.x.p[0] && o.tcp[1] == h.x.p[1]);
    double emax[2] = {0, 0}, xmax = 0;
    for (int k = 0; k < 2000; k++) { // 0.2 s
        sim_step(s, &o);
        for (int a = 0; a < 2; a++) {
            double x = o.tcp[a] - h.x.p[a]; // the tool against the support
            double xe = oscillator(F[a], K[2 + a], d, M[10], o.t);
            emax[a] = fmax(emax[a], fabs(x - xe) / fabs(F[a] / K[2 + a]));
            if (a == 0)
                xmax = fmax(xmax, x);
        }
    }
    print_message("tool-mass step (%g, %g) N over %.2f s: max error %.3g "
                  "and %.3g of F/k (peak x %.4f mm, F/k %.4f mm)\n", F[0],
                  F[1], o.t, emax[0], emax[1], 1e3 * xmax,
                  1e3 * F[0] / K[2]);
    assert_close(o.t, 0.2, 1e-12, 0);
    assert_true(xmax > 1.15 * F[0] / K[2]); // the overshoot was there
    assert_true(emax[0] <= 1e-3 && emax[1] <= 1e-3);
    fm_sim_free(s);
    free(p);
}

//---- 4. energy ----

// 8-point Gauss-Legendre on [0, 1]
static const double gl_x[8] = {
    0.019855071751231856, 0.10166676129318664, 0.2372337950418355,
    0.4082826787521751,   0.5917173212478249,  0.7627662049581645,
    0.8983332387068134,   0.9801449282487681};
static const double gl_w[8] = {
    0.05061426814518813, 0.11119051722668724, 0.15685332293894363,
    0.18134189168918100, 0.18134189168918100, 0.15685332293894363,
    0.11119051722668724, 0.05061426814518813};

typedef struct energy {
    const fm_model *m;
    const double *p, *K, *qref;
    double *M, *Fg, *qs, *w;
} energy;

// V_gravity(q) - V_gravity(qref) = -int F_gravity . dq along the segment
// (F_gravity = -dV/dq, so the path does not matter)
static double v_gravity(energy *e, const double *q)
{
    int n = e->m->ndof;
    double v = 0;
    for (int g = 0; g < 8; g++) {
        for (int i = 0; i < n; i++)
            e->qs[i] = e->qref[i] + gl_x[g] * (q[i] - e->qref[i]);
        e->m->flex.fn[FM_F_GRAVITY](e->qs, NULL, e->p, e->Fg, e->w);
        double dot = 0;
        for (int i = 0; i < n; i++)
            dot += e->Fg[i] * (q[i] - e->qref[i]);
        v -= gl_w[g] * dot;
    }
    return v;
}

// 1/2 v^T M v + 1/2 sum k q^2 + V_gravity
static double total_energy(energy *e, const double *q, const double *v)
{
    int n = e->m->ndof;
    e->m->flex.fn[FM_MASS](q, NULL, e->p, e->M, e->w);
    double kin = 0, spr = 0;
    for (int i = 0; i < n; i++) {
        double r = 0;
        for (int j = 0; j < n; j++)
            r += e->M[i * n + j] * v[j];
        kin += 0.5 * v[i] * r;
        spr += 0.5 * e->K[i] * q[i] * q[i];
    }
    return kin + spr + v_gravity(e, q);
}

// the held, undamped TX200 released from its undeflected shape: returns
// the largest |E(t) - E(0)| over the energy set free, E(0) - E(equilibrium)
static double energy_drift(const fm_model *m, double rtol, double atol_v,
                           double secs, double *freed, double *ke_max)
{
    int n = m->ndof;
    double *p = defaults(m);
    for (int i = 0; i < m->nparam; i++)
        if (!strncmp(m->param_name[i], "d_", 2))
            p[i] = 0;
    double *K = calloc(n, sizeof *K), *qeq = calloc(n, sizeof *qeq);
    double *D = calloc(n, sizeof *D);
    assert_true(K && qeq && D);
    spring_diag(m, p, K);
    const double *qa = pose_q(m, "milling");
    hold h;
    hold_at(m, p, qa, &h);
    // the static equilibrium: the reference of V_gravity
    fm_sim_cfg c;
    held_cfg(&c, m, p, qa, &h);
    fm_sim *s = sim_new(&c);
    fm_sim_out o;
    fm_sim_current(s, &o);
    memcpy(qeq, o.q, n * sizeof *qeq);
    fm_sim_free(s);
    // no damping at all: F_spring(0, e_j) = 0
    {
        double *e = calloc(n, sizeof *e), *z = calloc(n, sizeof *z);
        assert_true(e && z);
        for (int j = 0; j < n; j++) {
            e[j] = 1;
            eval(&m->flex, FM_F_SPRING, z, e, p, D);
            for (int i = 0; i < n; i++)
                assert_true(D[i] == 0);
            e[j] = 0;
        }
        free(e), free(z);
    }
    energy en = {m, p, K, qeq, calloc(n * n, sizeof(double)),
                 calloc(n, sizeof(double)), calloc(n, sizeof(double)),
                 calloc(m->flex.nwork + 1, sizeof(double))};
    assert_true(en.M && en.Fg && en.qs && en.w);
    double e_eq = total_energy(&en, qeq, D); // D is zero: at rest

    c.equilibrium = 0; // undeflected: gravity sets it swinging
    c.rtol = rtol;
    c.atol_v = atol_v;
    c.dt = 1e-4;
    s = sim_new(&c);
    fm_sim_current(s, &o);
    double e0 = total_energy(&en, o.q, o.qd), drift = 0, kmax = 0;
    long steps = (long)llround(secs / c.dt);
    for (long k = 0; k < steps; k++) {
        sim_step(s, &o);
        double e = total_energy(&en, o.q, o.qd);
        drift = fmax(drift, fabs(e - e0));
        double pe = 0;
        for (int i = 0; i < n; i++)
            pe += 0.5 * K[i] * o.q[i] * o.q[i];
        kmax = fmax(kmax, e - pe - v_gravity(&en, o.q));
    }
    fm_sim_free(s);
    *freed = e0 - e_eq;
    *ke_max = kmax;
    free(en.M), free(en.Fg), free(en.qs), free(en.w);
    free(K), free(qeq), free(D), free(p);
    return drift / *freed;
}

static void test_energy(void **state)
{
    (void)state;
    // the default rtol and atol_q; atol_v 1e-8 rad/s instead of the
    // default 1e-6, which is loose for the flexible DOFs' velocities
    // (measured over 2 s: drift 1.8e-3, 180 rtol, at the default; 2.1e-6
    // at 1e-8).  The 2 s take 9 s here, 10 s under ASan;
    // FM_SIM_ENERGY_SECS shortens it (valgrind).
    fm_sim_cfg d;
    fm_sim_cfg_defaults(&d);
    const char *env = getenv("FM_SIM_ENERGY_SECS");
    double freed, kmax, secs = env ? atof(env) : 2.0;
    assert_true(secs > 0);
    double rel = energy_drift(tx200, d.rtol, 1e-8, secs, &freed, &kmax);
    print_message("undamped TX200 swinging under gravity, %.2f s at rtol "
                  "%g, atol %g rad, %g rad/s: energy set free %.4g J, peak "
                  "kinetic %.4g J, drift %.3g of it (%.2g rtol)\n", secs,
                  d.rtol, d.atol_q, 1e-8, freed, kmax, rel, rel / d.rtol);
    assert_true(freed > 0 && kmax > 0.5 * freed); // it did swing
    assert_true(rel <= 10 * d.rtol);
}

//---- configuration checks ----

static void test_bad_cfg(void **state)
{
    (void)state;
    const fm_model *m = toolmass;
    double *p = defaults(m);
    const double *qa = pose_q(m, "milling");
    hold h;
    hold_at(m, p, qa, &h);
    fm_sim_cfg c;
    fm_error err = {0};
    held_cfg(&c, m, p, qa, &h);
    c.dt = 0;
    assert_null(fm_sim_new(&c, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    // computed torque without gains, and with a negative one
    fm_error_reset(&err);
    held_cfg(&c, m, p, qa, &h);
    c.drive = FM_DRIVE_TORQUE;
    assert_null(fm_sim_new(&c, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    double kp[2] = {100, -1}, kd[2] = {20, 20};
    fm_error_reset(&err);
    c.kp = kp;
    c.kd = kd;
    assert_null(fm_sim_new(&c, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    assert_non_null(strstr(err.msg, "gains"));
    // a task of the wrong size
    fm_error_reset(&err);
    held_cfg(&c, m, p, qa, &h);
    c.task = (fm_task){3, {0, 1, 2}};
    assert_null(fm_sim_new(&c, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_cfg),
        cmocka_unit_test(test_toolmass_step),
        cmocka_unit_test(test_static_deflection),
        cmocka_unit_test(test_rigid_tracks),
        cmocka_unit_test(test_energy),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

/* test_comp.c: trajectory compensation (comp/, issue 8).
 *
 *  - eq. 9's barrier: round trips both ways, dx/dy against central
 *    differences and against 1 / (dy/dx), the logistic form that stays
 *    finite and inside [lo, hi] for any y, the paper's closed form;
 *  - the settings check: negative threshold, empty bounds, finite
 *    differences outside them, ... are FM_BADINPUT with a message, and
 *    fm_comp_run refuses them before simulating;
 *  - on a short tool-mass job (tests/data/jobs/comp_toolmass_short.yaml,
 *    libtcc) one compensation with every stage, run once by the group
 *    setup, then:
 *      never worse: each stage's cost <= its input's, a stage not kept
 *        leaves its input exactly, the counts add up;
 *      the max and RMS error in matter fall (the figures are printed);
 *      the nodes written (fm_traj_save) and read back reproduce the
 *        final stage's simulation (costs equal to 1e-12);
 *      stage 4's forward-difference gradient at the repositioned nodes
 *        (fm_comp_cost) against central differences, per variable and
 *        along a random direction;
 *  - `flexmill compensate` on the same job: path.nc read back by
 *    fm_gcode_load holds every dense sample of nodes.yaml within the
 *    stated chord tolerance, in space and in time.
 * Figures go to stdout (print_message).
 */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/clock.h"
#include "base/se3.h"
#include "comp/comp.h"
#include "job/job.h"

#define JOB "tests/data/jobs/comp_toolmass_short.yaml"

/* what the group setup computes once */
typedef struct fixture {
    fm_simjob sj;
    fm_model *m;
    double *param;
    fm_comp_cfg cfg;
    fm_traj out;
    fm_comp_result res;
    int ok;
} fixture;

static fixture fx;

/* scripts/valgrind.sh sets FM_VALGRIND: then a much smaller workload (a
 * 12 mm pass at 20 deg steps, the integrator's default tolerances) runs
 * every code path, and the accuracy checks that need the test job's
 * tight tolerances are printed, not asserted (said so on stdout) */
static int vg;

// |a - b| <= eps
#define assert_near(a, b, eps)                                              \
    do {                                                                    \
        double a_ = (a), b_ = (b), e_ = (eps);                              \
        if (!(fabs(a_ - b_) <= e_))                                         \
            fail_msg("%s = %.17g and %s = %.17g differ by %.3g (allowed "   \
                     "%.3g)", #a, a_, #b, b_, fabs(a_ - b_), e_);           \
    } while (0)

// the parameters a run of the job uses (defaults, then the job's)
static double *job_params(const fm_simjob *sj, const fm_model *m)
{
    fm_error err = {0};
    fm_simrun r;
    if (fm_simrun_init(&r, sj, m, NULL, &err))
        fail_msg("%s", err.msg);
    double *p = malloc((m->nparam + 1) * sizeof *p);
    assert_non_null(p);
    memcpy(p, r.param, m->nparam * sizeof *p);
    fm_simrun_free(&r);
    return p;
}

static int setup(void **state)
{
    (void)state;
    fm_error err = {0};
    if (fm_simjob_load(&fx.sj, fm_test_src(JOB), &err)) {
        print_error("%s\n", err.msg);
        return -1;
    }
    fx.m = fm_model_load(fx.sj.model_file,
                         &(fm_load_opts){FM_BACKEND_TCC, NULL, 0}, &err);
    if (!fx.m) {
        print_error("%s\n", err.msg);
        return -1;
    }
    fx.param = job_params(&fx.sj, fx.m);
    vg = getenv("FM_VALGRIND") != NULL;
    if (vg) {
        fx.sj.job.step = 20 * M_PI / 180;
        fx.sj.rtol = 1e-5, fx.sj.atol_q = 1e-9, fx.sj.atol_v = 1e-6;
        fx.sj.job.path.move[0].to[1] = 4e-3; // -8 to 4 mm: no exit
        print_message("FM_VALGRIND: a 12 mm pass at 20 deg steps, default "
                      "tolerances; accuracy reported, not checked\n");
    }
    // every stage, kept short: insertion forced by a zero threshold, one
    // Gauss-Newton step (one gradient, as L-BFGS's, and a line search;
    // test_gradient checks that gradient)
    fm_comp_cfg_defaults(&fx.cfg);
    fx.cfg.max_reposition = 3;
    fx.cfg.threshold = 0;
    fx.cfg.max_insert = 1;
    fx.cfg.method = FM_COMP_GAUSS_NEWTON;
    fx.cfg.max_iter = 1;
    double t0 = fm_now();
    if (fm_comp_run(&fx.sj, fx.m, fx.param, &fx.cfg, &fx.out, &fx.res, NULL,
                    &err)) {
        print_error("fm_comp_run: %s\n", err.msg);
        return -1;
    }
    print_message("compensation of %s: %ld simulations in %.1f s wall\n",
                  JOB, fx.res.sims, fm_now() - t0);
    fx.ok = 1;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    fm_traj_free(&fx.out);
    fm_comp_result_free(&fx.res);
    free(fx.param);
    fm_model_free(fx.m);
    fm_simjob_free(&fx.sj);
    return 0;
}

//---- eq. 9 ----

static void test_barrier(void **state)
{
    (void)state;
    const double lo = -0.3e-3, hi = 0.7e-3, w = hi - lo;
    // x -> y -> x over the interval, to its very edges
    const double u[] = {1e-12, 1e-9, 1e-6, 1e-3, 0.1, 0.25, 0.5, 0.75, 0.9,
                        1 - 1e-3, 1 - 1e-6, 1 - 1e-9};
    for (size_t i = 0; i < sizeof u / sizeof u[0]; i++) {
        double x = lo + u[i] * w;
        double y = fm_barrier(x, lo, hi);
        assert_true(isfinite(y));
        // rounding of x - lo and hi - x, amplified near the edges
        assert_near(fm_barrier_inv(y, lo, hi), x, 4e-16 * w);
    }
    // y -> x -> y, and the midpoint at y = 0
    assert_close(fm_barrier_inv(0, lo, hi), 0.5 * (lo + hi), 1e-15, 0);
    assert_near(fm_barrier(0.5 * (lo + hi), lo, hi), 0, 1e-15);
    for (double y = -30; y <= 30; y += 0.75) {
        double x = fm_barrier_inv(y, lo, hi);
        assert_true(x > lo && x < hi);
        // the round trip loses what x - lo or hi - x keep of x's bits
        double e = exp(-fabs(y));
        assert_near(fm_barrier(x, lo, hi), y, 4e-16 * (1 + 1 / e));
        // the paper's closed form, where e^y does not overflow
        assert_close(x, (exp(y) * hi + lo) / (1 + exp(y)), 1e-14, w);
    }
    // dx/dy: central differences, and the inverse of dy/dx
    for (double y = -12; y <= 12; y += 0.5) {
        double h = 1e-4;
        double fd = (fm_barrier_inv(y + h, lo, hi) -
                     fm_barrier_inv(y - h, lo, hi)) / (2 * h);
        double d = fm_barrier_inv_d(y, lo, hi);
        assert_true(d > 0);
        // truncation (h^2/6) x_yyy / x_y (1e-9 of d); rounding of x / 2h
        assert_near(d, fd, 1e-8 * d + 1e-15 * w / h);
        double x = fm_barrier_inv(y, lo, hi);
        double dydx = 1 / (x - lo) + 1 / (hi - x);
        assert_close(d, 1 / dydx, 1e-9 * (1 + exp(fabs(y))), 0);
    }
    // large |y|: no overflow, no NaN; x tends to the bounds, dx/dy to 0
    const double big[] = {40, 100, 700, 710, 1e4, 1e300, INFINITY};
    for (size_t i = 0; i < sizeof big / sizeof big[0]; i++) {
        for (int s = -1; s <= 1; s += 2) {
            double y = s * big[i], x = fm_barrier_inv(y, lo, hi);
            double d = fm_barrier_inv_d(y, lo, hi);
            assert_true(isfinite(x) && x >= lo && x <= hi);
            assert_true(isfinite(d) && d >= 0 && d < 1e-16 * w);
            assert_near(x, s > 0 ? hi : lo, 1e-16 * w);
        }
    }
    // monotone through the interval, and at the edges infinite
    double prev = lo;
    for (double y = -40; y <= 40; y += 0.01) {
        double x = fm_barrier_inv(y, lo, hi);
        assert_true(x >= prev);
        prev = x;
    }
    assert_true(isinf(fm_barrier(lo, lo, hi)) && fm_barrier(lo, lo, hi) < 0);
    assert_true(isinf(fm_barrier(hi, lo, hi)) && fm_barrier(hi, lo, hi) > 0);
}

//---- settings ----

static void test_cfg_check(void **state)
{
    (void)state;
    fm_comp_cfg c;
    fm_error err = {0};
    fm_comp_cfg_defaults(&c);
    assert_int_equal(fm_comp_cfg_check(&c, &err), FM_OK);
#define BAD(field, value, text)                                             \
    do {                                                                    \
        fm_comp_cfg_defaults(&c);                                           \
        c.field = value;                                                    \
        fm_error_reset(&err);                                               \
        assert_int_equal(fm_comp_cfg_check(&c, &err), FM_BADINPUT);         \
        if (!strstr(err.msg, text))                                         \
            fail_msg("%s = %g: message '%s' lacks '%s'", #field,            \
                     (double)(value), err.msg, text);                       \
    } while (0)
    BAD(threshold, -1e-6, "threshold must be >= 0");
    BAD(threshold, NAN, "threshold must be >= 0");
    BAD(bound_pos, 0, "bounds must be > 0");
    BAD(bound_vel, -1e-3, "bounds must be > 0");
    BAD(bound_pos, NAN, "bounds must be > 0");
    BAD(fd_pos, 1e-3, "finite-difference steps");  // beyond 0.5 mm bounds
    BAD(fd_vel, 0, "finite-difference steps");
    BAD(max_iter, -1, "iteration counts must be >= 0");
    BAD(max_reposition, -2, "iteration counts must be >= 0");
    BAD(stall, 1, "stall must be in [0, 1)");
    BAD(threads, -1, "margin, min_spacing and threads must be >= 0");
    BAD(min_spacing, -1e-3, "margin, min_spacing and threads must be >= 0");
    BAD(max_mirror, -1, "iteration counts must be >= 0");
    BAD(opt_nodes, -1, "iteration counts must be >= 0");
    BAD(rejoin, 1, "rejoin must be in [0, 1)");
    BAD(rejoin, NAN, "rejoin must be in [0, 1)");
    BAD(edge_weight, 0, "edge weight must be in (0, 1e6)");
#undef BAD
    // fm_comp_run refuses them before any simulation
    fm_comp_cfg_defaults(&c);
    c.bound_pos = 0;
    fm_traj out = {0};
    fm_comp_result res;
    fm_error_reset(&err);
    assert_int_equal(fm_comp_run(&fx.sj, fx.m, fx.param, &c, &out, &res,
                                 NULL, &err), FM_BADINPUT);
    assert_int_equal(res.sims, 0);
    assert_int_equal(out.n, 0);
    assert_non_null(strstr(err.msg, "bounds must be > 0"));
}

//---- one compensation ----

static void test_never_worse(void **state)
{
    (void)state;
    assert_true(fx.ok);
    const fm_comp_result *r = &fx.res;
    static const char *const names[] = {"initial", "mirror", "reposition",
                                        "insert", "optimise"};
    assert_int_equal(r->nstage, 5);
    long sims = 0;
    for (int i = 0; i < r->nstage; i++) {
        const fm_comp_stage *s = &r->stage[i];
        assert_string_equal(s->name, names[i]);
        sims += s->sims;
        print_message("  %-10s %s nodes %2d sims %3ld %5.1f s: cost %.6g "
                      "mm^2, 3D max %.1f RMS %.1f um, normal max %.1f um, "
                      "surface RMS %.1f um\n", s->name,
                      s->accepted ? "kept" : "----", s->nodes, s->sims,
                      s->secs, s->eval.cost * 1e6, s->eval.dev_3d.max * 1e6,
                      s->eval.dev_3d.rms * 1e6, s->eval.dev_n.max * 1e6,
                      s->eval.surf_rms * 1e6);
        assert_true(s->sims > 0);
        assert_true(s->eval.cost > 0 && isfinite(s->eval.cost));
        if (i == 0)
            continue;
        const fm_comp_eval *prev = &r->stage[i - 1].eval;
        // never worse; a stage not kept leaves its input exactly
        assert_true(s->eval.cost <= prev->cost);
        if (s->accepted) {
            assert_true(s->eval.cost < prev->cost);
        } else {
            assert_true(s->eval.cost == prev->cost);
            assert_true(s->eval.dev_3d.max == prev->dev_3d.max);
            assert_int_equal(s->nodes, r->stage[i - 1].nodes);
        }
    }
    assert_int_equal(sims, r->sims);
    assert_int_equal(r->nhist, r->sims);
    assert_int_equal(r->stage[0].nodes, r->nodes_initial);
    assert_int_equal(fx.out.n, r->nodes_initial + r->nodes_added);
    assert_int_equal(r->initial.n, r->nodes_initial);
    assert_true(r->repositioned.n >= r->nodes_initial);
    // every cost of the history belongs to a stage that ran by then
    for (int i = 1; i < r->nhist; i++)
        assert_true(r->hist[i].stage >= r->hist[i - 1].stage);
    // the initial path's own cost is the first simulation's
    assert_true(r->hist[0].cost == r->stage[0].eval.cost);
}

static void test_reduces_error(void **state)
{
    (void)state;
    assert_true(fx.ok);
    const fm_comp_eval *a = &fx.res.stage[0].eval;
    const fm_comp_eval *b = &fx.res.stage[fx.res.nstage - 1].eval;
    double rmax = 1 - b->dev_3d.max / a->dev_3d.max;
    double rrms = 1 - b->dev_3d.rms / a->dev_3d.rms;
    double nmax = 1 - b->dev_n.max / a->dev_n.max;
    double nrms = 1 - b->dev_n.rms / a->dev_n.rms;
    print_message("error in matter: 3D max %.1f -> %.1f um (-%.1f%%), RMS "
                  "%.1f -> %.1f um (-%.1f%%); along the normal max %.1f -> "
                  "%.1f um (-%.1f%%), RMS %.1f -> %.1f um (-%.1f%%); "
                  "surface RMS %.1f -> %.1f um\n",
                  a->dev_3d.max * 1e6, b->dev_3d.max * 1e6, 100 * rmax,
                  a->dev_3d.rms * 1e6, b->dev_3d.rms * 1e6, 100 * rrms,
                  a->dev_n.max * 1e6, b->dev_n.max * 1e6, 100 * nmax,
                  a->dev_n.rms * 1e6, b->dev_n.rms * 1e6, 100 * nrms,
                  a->surf_rms * 1e6, b->surf_rms * 1e6);
    // what this short job reaches with these few iterations (measured:
    // about 70% of the max and 78% of the RMS): a floor well below that
    assert_true(b->cost < a->cost);
    if (vg)
        return;
    assert_true(rmax > 0.5);
    assert_true(rrms > 0.6);
    assert_true(nmax > 0.4 && nrms > 0.5);
    assert_true(b->surf_rms < a->surf_rms);
}

// nodes written and read back give the very same simulation
static void test_nodes_roundtrip(void **state)
{
    (void)state;
    assert_true(fx.ok);
    fm_error err = {0};
    const char *dir = fm_test_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/nodes.yaml", dir);
    assert_int_equal(fm_traj_save(&fx.out, path, &err), FM_OK);
    fm_traj back = {0};
    if (fm_traj_load(&back, path, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(back.n, fx.out.n);
    fm_comp_eval e_mem, e_file;
    assert_int_equal(fm_comp_evaluate(&fx.sj, fx.m, fx.param, &fx.out,
                                      &e_mem, &err), FM_OK);
    assert_int_equal(fm_comp_evaluate(&fx.sj, fx.m, fx.param, &back,
                                      &e_file, &err), FM_OK);
    const fm_comp_eval *e_run = &fx.res.stage[fx.res.nstage - 1].eval;
    print_message("final nodes: cost %.17g (run), %.17g (in memory), %.17g "
                  "(read back)\n", e_run->cost, e_mem.cost, e_file.cost);
    fm_traj_free(&back);
    remove(path);
    rmdir(dir);
    // valgrind emulates the long double of the node file's unit
    // conversion as double: the nodes read back differ by an ulp, which
    // the integrator's step choice at the default tolerances amplifies to
    // a few % of the error (measured 3%)
    double rel = vg ? 0.2 : 1e-12;
    assert_close(e_file.cost, e_mem.cost, rel, 0);
    assert_close(e_file.cost, e_run->cost, rel, 0);
    assert_close(e_file.dev_3d.max, e_mem.dev_3d.max, rel, 0);
    assert_close(e_file.dev_n.rms, e_mem.dev_n.rms, rel, 0);
    assert_close(e_file.surf_rms, e_mem.surf_rms, rel, 1e-15);
    assert_true(e_mem.cost == e_run->cost); // the same nodes, bit for bit
}

//---- stage 4's gradient ----

static void test_gradient(void **state)
{
    (void)state;
    assert_true(fx.ok);
    fm_error err = {0};
    const fm_traj *base = &fx.res.repositioned; // where stage 4 starts
    int nv = 0, cap = 6 * base->n;
    double *x0 = calloc(cap, sizeof *x0), *g = calloc(cap, sizeof *g);
    assert_non_null(x0);
    assert_non_null(g);
    double t0 = fm_now(), f0;
    assert_int_equal(fm_comp_cost(&fx.sj, fx.m, fx.param, &fx.cfg, base, &nv,
                                  x0, NULL, 0, NULL, NULL, &err), FM_OK);
    assert_true(nv >= 4 && nv <= cap);
    assert_int_equal(fm_comp_cost(&fx.sj, fx.m, fx.param, &fx.cfg, base, &nv,
                                  NULL, x0, 1, &f0, g, &err), FM_OK);
    // the cost at the nodes' own values is the repositioned nodes' cost
    fm_comp_eval ev;
    assert_int_equal(fm_comp_evaluate(&fx.sj, fx.m, fx.param, base, &ev,
                                      &err), FM_OK);
    assert_close(f0, ev.cost, 1e-12, 0);

    // central differences for the variables of largest |g| and a few
    // others, with stage 4's own steps; and along a random direction
    enum { NCHECK = 5 };
    int ncheck = vg ? 1 : NCHECK; // valgrind: one, and the direction
    int pick[NCHECK], np = 0;
    for (int k = 0; k < 4; k++) { // the largest |g|, positions and speeds
        int best = -1;
        for (int j = 0; j < nv; j++) {
            int used = 0;
            for (int i = 0; i < np; i++)
                used |= pick[i] == j;
            if (!used && (best < 0 || fabs(g[j]) > fabs(g[best])))
                best = j;
        }
        pick[np++] = best;
    }
    for (int j = 1; j < nv && np < NCHECK; j += 2) { // and a velocity
        int used = 0;
        for (int i = 0; i < np; i++)
            used |= pick[i] == j;
        if (!used)
            pick[np++] = j;
    }
    assert_int_equal(np, NCHECK);
    int npt = 2 * ncheck + 2;
    double *x = calloc((size_t)npt * nv, sizeof *x), f[2 * NCHECK + 2];
    double *d = calloc(nv, sizeof *d), gd = 0, dn = 0;
    assert_non_null(x);
    assert_non_null(d);
    uint64_t rs = 12345;
    for (int j = 0; j < nv; j++) {
        // velocity steps are 10x position steps (cfg fd_vel / fd_pos)
        double h = j % 2 ? fx.cfg.fd_vel : fx.cfg.fd_pos;
        d[j] = fm_test_rand(&rs, -1, 1) * h;
        gd += g[j] * d[j];
        dn += d[j] * d[j];
    }
    for (int i = 0; i < ncheck; i++) {
        int j = pick[i];
        double h = j % 2 ? fx.cfg.fd_vel : fx.cfg.fd_pos;
        for (int s = 0; s < 2; s++) {
            double *xi = x + (size_t)(2 * i + s) * nv;
            memcpy(xi, x0, nv * sizeof *xi);
            xi[j] += s ? -h : h;
        }
    }
    for (int s = 0; s < 2; s++) {
        double *xi = x + (size_t)(2 * ncheck + s) * nv;
        for (int j = 0; j < nv; j++)
            xi[j] = x0[j] + (s ? -d[j] : d[j]);
    }
    assert_int_equal(fm_comp_cost(&fx.sj, fx.m, fx.param, &fx.cfg, base, &nv,
                                  NULL, x, npt, f, NULL, &err), FM_OK);
    double gmax = 0;
    for (int j = 0; j < nv; j++)
        gmax = fmax(gmax, fabs(g[j]));
    print_message("stage 4 gradient at the repositioned nodes: %d variables,"
                  " cost %.6g m^2, max |g| %.4g (%.1f s)\n", nv, f0, gmax,
                  fm_now() - t0);
    double gc[NCHECK], bias[NCHECK];
    for (int i = 0; i < ncheck; i++) {
        int j = pick[i];
        double h = j % 2 ? fx.cfg.fd_vel : fx.cfg.fd_pos;
        gc[i] = (f[2 * i] - f[2 * i + 1]) / (2 * h);
        // the forward difference's own error, h/2 f'', from the central
        // second difference
        bias[i] = 0.5 * (f[2 * i] - 2 * f0 + f[2 * i + 1]) / h;
        print_message("  x%-3d (%s of design node %d): forward %+.6e, "
                      "central %+.6e, h/2 f'' %+.2e\n", j, j % 2 ? "v" : "p",
                      j / 2, g[j], gc[i], bias[i]);
    }
    for (int i = 0; i < ncheck && !vg; i++) {
        int j = pick[i];
        // forward = central + h/2 f'' to O(h^2): the gradient is the
        // finite difference it claims to be, of a smooth cost
        assert_close(g[j] - bias[i], gc[i], 1e-3, 1e-4 * gmax);
        // and the forward difference's bias is small beside the gradient
        assert_close(g[j], gc[i], 0.05, 0.02 * gmax);
    }
    double dd = (f[2 * ncheck] - f[2 * ncheck + 1]) / 2;
    print_message("  along a random direction: g.d %+.6e, central %+.6e\n",
                  gd, dd);
    if (!vg)
        assert_close(gd, dd, 0.05, 1e-3 * gmax * sqrt(dn));
    free(x0), free(g), free(x), free(d);
}

//---- path.nc from the command ----

// the G-code's position at time t (moves from the G0 point, at their
// speeds, from t0)
typedef struct gpoly {
    const fm_path *p;
    double t0;
    double *tm; /* n + 1: time at the start of each move */
} gpoly;

static void poly_at(const gpoly *g, double t, double x[3], double *dist_to,
                    const double q[3])
{
    const fm_path *p = g->p;
    int lo = 1, hi = p->n - 1; // move 0 is the G0 to the start
    while (hi > lo) {
        int mid = (lo + hi + 1) / 2;
        if (g->tm[mid] <= t)
            lo = mid;
        else
            hi = mid - 1;
    }
    const double *a = p->move[lo - 1].to, *b = p->move[lo].to;
    double w = (t - g->tm[lo]) / (g->tm[lo + 1] - g->tm[lo]);
    w = fmax(0, fmin(1, w));
    for (int i = 0; i < 3; i++)
        x[i] = a[i] + w * (b[i] - a[i]);
    // distance from q to the polyline: this move and its neighbours
    double best = INFINITY;
    for (int k = lo - 1; k <= lo + 1; k++) {
        if (k < 1 || k >= p->n)
            continue;
        const double *u = p->move[k - 1].to, *v = p->move[k].to;
        double d[3], e[3], dd = 0, de = 0;
        for (int i = 0; i < 3; i++) {
            d[i] = v[i] - u[i], e[i] = q[i] - u[i];
            dd += d[i] * d[i], de += d[i] * e[i];
        }
        double s = dd > 0 ? fmax(0, fmin(1, de / dd)) : 0, r2 = 0;
        for (int i = 0; i < 3; i++)
            r2 += (e[i] - s * d[i]) * (e[i] - s * d[i]);
        best = fmin(best, sqrt(r2));
    }
    *dist_to = best;
}

/* the design values *x0 (nv of them) at the repositioned nodes under cfg,
 * the cost *f0 there and its forward-difference gradient *g (both arrays
 * the caller's to free) */
static int grad_at(const fm_comp_cfg *cfg, double **x0, double **g,
                   double *f0)
{
    fm_error err = {0};
    const fm_traj *base = &fx.res.repositioned;
    int nv = 0, cap = 7 * base->n;
    *x0 = calloc(cap, sizeof **x0), *g = calloc(cap, sizeof **g);
    assert_non_null(*x0);
    assert_non_null(*g);
    assert_int_equal(fm_comp_cost(&fx.sj, fx.m, fx.param, cfg, base, &nv,
                                  *x0, NULL, 0, NULL, NULL, &err), FM_OK);
    assert_int_equal(fm_comp_cost(&fx.sj, fx.m, fx.param, cfg, base, &nv,
                                  NULL, *x0, 1, f0, *g, &err), FM_OK);
    return nv;
}

/* variable j's forward difference g_j against full runs at x0 +- h e_j:
 * g_j - h/2 f'' equals the central difference exactly when the forward
 * run (resumed from a checkpoint) is the full run it stands for */
static void check_forward(const fm_comp_cfg *cfg, const double *x0, int nv,
                          int j, double h, double f0, double gj,
                          const char *what)
{
    fm_error err = {0};
    double f[2], *x = calloc(2 * nv, sizeof *x);
    assert_non_null(x);
    for (int s = 0; s < 2; s++) {
        memcpy(x + s * nv, x0, nv * sizeof *x);
        x[s * nv + j] += s ? -h : h;
    }
    assert_int_equal(fm_comp_cost(&fx.sj, fx.m, fx.param, cfg,
                                  &fx.res.repositioned, &nv, NULL, x, 2, f,
                                  NULL, &err), FM_OK);
    free(x);
    double gc = (f[0] - f[1]) / (2 * h);
    double bias = 0.5 * (f[0] - 2 * f0 + f[1]) / h;
    print_message("%s: forward %+.6e, central %+.6e, h/2 f'' %+.2e\n", what,
                  gj, gc, bias);
    assert_true(fabs(gc) > 0); // the variable moves the cost
    assert_close(gj - bias, gc, 1e-6, 0);
}

// node time codes as design variables (--opt-time)
static void test_time_gradient(void **state)
{
    (void)state;
    assert_true(fx.ok);
    if (vg) {
        print_message("FM_VALGRIND: time-code gradient not checked\n");
        return;
    }
    fm_comp_cfg cfg = fx.cfg;
    cfg.opt_time = 1;
    cfg.opt_nodes = 1; // the node(s) of largest error: p, v, and time
    double *x0, *g, f0;
    int nv = grad_at(&cfg, &x0, &g, &f0);
    // per design node x, y: p and v, then t (two nodes may tie)
    assert_true(nv == 5 || nv == 10);
    const fm_traj *base = &fx.res.repositioned;
    assert_true(x0[4] > base->node[0].t && x0[4] < base->node[base->n - 1].t);
    check_forward(&cfg, x0, nv, 4, cfg.fd_time, f0, g[4],
                  "time code of a design node (m^2/s)");
    free(x0), free(g);
}

// the workpiece cost (--cost workpiece): at given nodes it is eq. 11's
// dexel deviations squared, as fm_stock_compare of the same run gives
// them; its forward differences (perturbed runs resumed from checkpoints,
// run to the end, their workpieces compared) are what they claim
static void test_workpiece_cost(void **state)
{
    (void)state;
    assert_true(fx.ok);
    if (vg) {
        print_message("FM_VALGRIND: workpiece cost not checked\n");
        return;
    }
    fm_error err = {0};
    fm_comp_cfg cfg = fx.cfg;
    cfg.cost = FM_COST_WORKPIECE;
    cfg.method = FM_COMP_LBFGS;
    cfg.vel_weight = 0;
    cfg.opt_nodes = 1;
    double *x0, *g, f0;
    int nv = grad_at(&cfg, &x0, &g, &f0);
    // the same run by hand: its workpiece against the ideal one
    fm_simrun r;
    assert_int_equal(fm_simrun_init(&r, &fx.sj, fx.m, &fx.res.repositioned,
                                    &err), FM_OK);
    memcpy(r.param, fx.param, fx.m->nparam * sizeof *r.param);
    assert_int_equal(fm_simrun_run(&r, NULL, NULL, NULL, &err), FM_OK);
    fm_stock_diff d;
    assert_int_equal(fm_stock_compare(r.stock, r.ideal, &d, NULL, &err),
                     FM_OK);
    fm_simrun_free(&r);
    double want = d.all.n * d.all.rms * d.all.rms;
    print_message("workpiece cost at the repositioned nodes: %.9e m^2 "
                  "(%d dexel points, RMS %.3g um)\n", f0, d.all.n,
                  d.all.rms * 1e6);
    assert_close(f0, want, 1e-9, 0);
    check_forward(&cfg, x0, nv, 0, cfg.fd_pos, f0, g[0],
                  "workpiece cost, x of a design node (m^2/m)");
    // Gauss-Newton has no residuals for it: refused with a message
    cfg.method = FM_COMP_GAUSS_NEWTON;
    assert_int_equal(fm_comp_cfg_check(&cfg, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "use the lbfgs method"));
    free(x0), free(g);
}

static void test_gcode(void **state)
{
    (void)state;
    assert_true(fx.ok);
    const char *fm = getenv("FM_FLEXMILL");
    if (!fm) {
        print_message("FM_FLEXMILL unset: skipped\n");
        skip();
    }
    const char *dir = fm_test_tmpdir();
    char cmd[2048], path[512];
    snprintf(cmd, sizeof cmd, "'%s' compensate '%s' -o '%s' --backend tcc "
             "--stages mirror,reposition --max-reposition 2 --no-plots "
             "2>'%s/stderr'", fm, fm_test_src(JOB), dir, dir);
    if (system(cmd) != 0) {
        snprintf(path, sizeof path, "cat '%s/stderr' >&2", dir);
        (void)!system(path);
        fail_msg("%s failed", cmd);
    }
    fm_error err = {0};
    fm_traj tr = {0};
    snprintf(path, sizeof path, "%s/nodes.yaml", dir);
    if (fm_traj_load(&tr, path, &err))
        fail_msg("%s", err.msg);
    // the G-code as a job reads it, from the job's own start
    const fm_job *j = &fx.sj.job;
    fm_gcode_ctx ctx = {.rpm = j->rpm, .dir = j->mill.dir,
                        .feed_default = 0.01, .rapid = j->rapid};
    fm_path p = {{0, 0, 0}, NULL, 0, 0};
    snprintf(path, sizeof path, "%s/path.nc", dir);
    if (fm_gcode_load(&p, path, &ctx, &err))
        fail_msg("%s", err.msg);
    // the stated tolerance, from the header
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[512];
    double tol = -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "; chord tolerance %lf mm", &tol) == 1)
            break;
    fclose(f);
    assert_close(tol, 1e-3, 1e-12, 0); // the default, 1 um
    tol *= 1e-3;
    assert_true(p.n > 3);
    assert_true(p.move[0].rapid);
    for (int i = 1; i < p.n; i++)
        assert_false(p.move[i].rapid);
    // move times from the feeds, from the first node's time
    gpoly g = {&p, tr.node[0].t, calloc(p.n + 1, sizeof(double))};
    assert_non_null(g.tm);
    g.tm[1] = tr.node[0].t;
    for (int i = 1; i < p.n; i++) {
        double d[3];
        for (int k = 0; k < 3; k++)
            d[k] = p.move[i].to[k] - p.move[i - 1].to[k];
        g.tm[i + 1] = g.tm[i] + fm_v3_norm(d) / p.move[i].speed;
    }
    double t_end = tr.node[tr.n - 1].t;
    assert_close(g.tm[p.n], t_end, 1e-6, 0);
    // every sample, 7x denser than the writer's and off its grid
    double T[12], Ti[12];
    fm_se3_from_xyzrpy(j->placement, T);
    fm_se3_inv(T, Ti);
    double dt = fm_job_dt(j) / 7, worst_t = 0,
           worst_d = 0;
    long n = 0;
    for (double t = tr.node[0].t + 0.3 * dt; t < t_end; t += dt, n++) {
        fm_traj_pt x;
        fm_traj_sample(&tr, t, &x);
        double s[3], q[3], dist;
        fm_se3_apply(Ti, x.p, s);
        poly_at(&g, t, q, &dist, s);
        double e[3] = {s[0] - q[0], s[1] - q[1], s[2] - q[2]};
        worst_t = fmax(worst_t, fm_v3_norm(e));
        worst_d = fmax(worst_d, dist);
    }
    // the first G0 ends where the trajectory starts
    fm_traj_pt x0;
    fm_traj_sample(&tr, tr.node[0].t, &x0);
    double s0[3];
    fm_se3_apply(Ti, x0.p, s0);
    for (int k = 0; k < 3; k++)
        assert_near(p.move[0].to[k], s0[k], 1e-8);
    print_message("path.nc: %d moves for %ld samples; largest distance to "
                  "the polyline %.3f um, to the G-code's point at the same "
                  "time %.3f um (tolerance %.3f um)\n", p.n - 1, n,
                  worst_d * 1e6, worst_t * 1e6, tol * 1e6);
    // float slack of the time reconstruction: F has 10 digits
    assert_true(worst_d <= tol * (1 + 1e-9));
    assert_true(worst_t <= tol * (1 + 1e-6) + 1e-12);
    // and not absurdly fine: a move is far longer than a sample
    assert_true(p.n < n / 20);
    free(g.tm);
    fm_path_free(&p);
    fm_traj_free(&tr);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    (void)!system(cmd);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_barrier),
        cmocka_unit_test(test_cfg_check),
        cmocka_unit_test(test_never_worse),
        cmocka_unit_test(test_reduces_error),
        cmocka_unit_test(test_nodes_roundtrip),
        cmocka_unit_test(test_gradient),
        cmocka_unit_test(test_time_gradient),
        cmocka_unit_test(test_workpiece_cost),
        cmocka_unit_test(test_gcode),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

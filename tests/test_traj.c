/* test_traj.c: the Hermite trajectory on R^3 x SO(3): it passes through
 * its nodes with their velocities, its analytic derivatives match central
 * differences (5-axis segments of 30 to 170 deg included), the ramps of a
 * milling path are constant-acceleration parabolas, node insertion leaves
 * the curve unchanged, node files round-trip bit for bit, and bad node
 * files fail at their file:line:col. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/se3.h"
#include "job/job.h"
#include "traj/traj.h"

#define DEG (M_PI / 180)

//---- helpers ----

// |a - b| <= rel * max(|a|, |b|, floor) for 3- or 9-vectors
static void expect_vec(const double *a, const double *b, int n, double rel,
                       double floor, const char *what, double t)
{
    double d = 0, na = 0, nb = 0;
    for (int i = 0; i < n; i++) {
        d += (a[i] - b[i]) * (a[i] - b[i]);
        na += a[i] * a[i];
        nb += b[i] * b[i];
    }
    double scale = fmax(fmax(sqrt(na), sqrt(nb)), floor);
    if (!(sqrt(d) <= rel * scale))
        fail_msg("%s at t = %.17g: differ by %.3g (allowed %.3g)", what, t,
                 sqrt(d), rel * scale);
}

static void rand_vec(uint64_t *s, double lo, double hi, double v[3])
{
    for (int i = 0; i < 3; i++)
        v[i] = fm_test_rand(s, lo, hi);
}

// a rotation vector of the given angle about a random axis
static void rand_rotvec(uint64_t *s, double angle, double phi[3])
{
    double n;
    do {
        rand_vec(s, -1, 1, phi);
        n = fm_v3_norm(phi);
    } while (n < 0.1 || n > 1);
    for (int i = 0; i < 3; i++)
        phi[i] *= angle / n;
}

// n nodes 0.3 to 1.5 s apart at random positions and velocities; each
// orientation turns 30 to 170 deg from the previous one about a random
// axis (5-axis motion), with random angular velocities
static void rand_traj(uint64_t *s, int n, fm_traj *tr)
{
    fm_traj_node nd = {0};
    fm_so3_eye(nd.R);
    fm_error err = {0};
    for (int i = 0; i < n; i++) {
        if (i > 0) {
            double phi[3], E[9];
            nd.t += fm_test_rand(s, 0.3, 1.5);
            rand_rotvec(s, fm_test_rand(s, 30, 170) * DEG, phi);
            fm_so3_exp(phi, E);
            fm_so3_mul(nd.R, E, nd.R);
        }
        rand_vec(s, -0.5, 0.5, nd.p);
        rand_vec(s, -0.3, 0.3, nd.v);
        rand_vec(s, -0.4, 0.4, nd.w);
        assert_int_equal(fm_traj_add_node(tr, &nd, &err), FM_OK);
    }
}

// world angular velocity from central differences of R:
// R(t+h) R(t-h)^T = exp(2 h [w]x) to O(h^3)
static void fd_omega(const fm_traj *tr, double t, double h, double w[3])
{
    fm_traj_pt a, b;
    double M[9];
    fm_traj_sample(tr, t + h, &a);
    fm_traj_sample(tr, t - h, &b);
    fm_so3_mult(a.R, b.R, M);
    fm_so3_log(M, w);
    for (int i = 0; i < 3; i++)
        w[i] /= 2 * h;
}

// bitwise equality of two samples
static int same_pt(const fm_traj_pt *a, const fm_traj_pt *b)
{
    return !memcmp(a->p, b->p, sizeof a->p) &&
           !memcmp(a->pd, b->pd, sizeof a->pd) &&
           !memcmp(a->pdd, b->pdd, sizeof a->pdd) &&
           !memcmp(a->R, b->R, sizeof a->R) &&
           !memcmp(a->w, b->w, sizeof a->w) &&
           !memcmp(a->wd, b->wd, sizeof a->wd) && a->seg == b->seg;
}

// every sample of a and b agrees to rel, and to rel2 for the second
// derivatives (relative to O(1) magnitudes)
static void expect_same_curve(const fm_traj *a, const fm_traj *b,
                              double rel, double rel2, int nsamples)
{
    double t0 = a->node[0].t, t1 = a->node[a->n - 1].t;
    for (int k = 0; k <= nsamples; k++) {
        double t = t0 + (t1 - t0) * k / nsamples;
        fm_traj_pt x, y;
        fm_traj_sample(a, t, &x);
        fm_traj_sample(b, t, &y);
        expect_vec(x.p, y.p, 3, rel, 1, "p", t);
        expect_vec(x.pd, y.pd, 3, rel, 1, "pd", t);
        expect_vec(x.pdd, y.pdd, 3, rel2, 1, "pdd", t);
        expect_vec(x.R, y.R, 9, rel, 1, "R", t);
        expect_vec(x.w, y.w, 3, rel, 1, "w", t);
        expect_vec(x.wd, y.wd, 3, rel2, 1, "wd", t);
    }
}

static const char *write_file(const char *dir, const char *name,
                              const char *text)
{
    static char path[4][600];
    static int slot;
    char *p = path[slot++ % 4];
    snprintf(p, 600, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return p;
}

//---- interpolation ----

// at its node times the curve has the node's pose and velocities, from
// the right (s = 0) and from the left (s -> 1: the end tangents)
static void test_nodes_reproduced(void **state)
{
    (void)state;
    uint64_t s = 1;
    fm_traj tr = {0};
    rand_traj(&s, 8, &tr);
    for (int i = 0; i < tr.n; i++) {
        const fm_traj_node *nd = &tr.node[i];
        fm_traj_pt pt;
        fm_traj_sample(&tr, nd->t, &pt);
        assert_int_equal(pt.seg, i < tr.n - 1 ? i : tr.n - 2);
        expect_vec(pt.p, nd->p, 3, 1e-15, 1, "p at node", nd->t);
        expect_vec(pt.R, nd->R, 9, 1e-14, 1, "R at node", nd->t);
        expect_vec(pt.pd, nd->v, 3, 1e-14, 1, "v at node", nd->t);
        expect_vec(pt.w, nd->w, 3, 1e-14, 1, "w at node", nd->t);
        if (i == 0)
            continue;
        double t = nextafter(nd->t, -INFINITY);
        fm_traj_sample(&tr, t, &pt);
        assert_int_equal(pt.seg, i - 1);
        expect_vec(pt.p, nd->p, 3, 1e-13, 1, "p before node", t);
        expect_vec(pt.R, nd->R, 9, 1e-13, 1, "R before node", t);
        expect_vec(pt.pd, nd->v, 3, 1e-13, 1, "v before node", t);
        expect_vec(pt.w, nd->w, 3, 1e-13, 1, "w before node", t);
    }
    fm_traj_free(&tr);
}

// p, pd, pdd, R, w, wd against central differences of the samples inside
// every segment (not across a node, where pdd and wd jump)
static void check_fd(const fm_traj *tr, uint64_t *s, int per_seg)
{
    double h = 1e-6;
    for (int i = 0; i + 1 < tr->n; i++)
        for (int k = 0; k < per_seg; k++) {
            double t = tr->node[i].t +
                       fm_test_rand(s, 0.01, 0.99) * tr->seg[i].h;
            fm_traj_pt c, a, b;
            fm_traj_sample(tr, t, &c);
            fm_traj_sample(tr, t + h, &a);
            fm_traj_sample(tr, t - h, &b);
            double fd[3], w[3];
            for (int j = 0; j < 3; j++)
                fd[j] = (a.p[j] - b.p[j]) / (2 * h);
            expect_vec(c.pd, fd, 3, 1e-7, 0.1, "pd", t);
            for (int j = 0; j < 3; j++)
                fd[j] = (a.pd[j] - b.pd[j]) / (2 * h);
            expect_vec(c.pdd, fd, 3, 1e-7, 0.1, "pdd", t);
            fd_omega(tr, t, h, w);
            expect_vec(c.w, w, 3, 1e-7, 0.1, "w", t);
            for (int j = 0; j < 3; j++)
                fd[j] = (a.w[j] - b.w[j]) / (2 * h);
            expect_vec(c.wd, fd, 3, 1e-7, 0.1, "wd", t);
            assert_true(fm_so3_ortho_err(c.R) < 1e-14);
        }
}

static void test_derivatives_fd(void **state)
{
    (void)state;
    uint64_t s = 2;
    fm_traj tr = {0};
    rand_traj(&s, 12, &tr);
    check_fd(&tr, &s, 25);
    // segments that turn in their own frame (after insertions)
    fm_error err = {0};
    for (int k = 0; k < 6; k++) {
        int i = (int)fm_test_rand(&s, 0, tr.n - 1);
        double t = tr.node[i].t + fm_test_rand(&s, 0.2, 0.8) * tr.seg[i].h;
        assert_int_equal(fm_traj_insert(&tr, t, NULL, &err), FM_OK);
    }
    int framed = 0;
    for (int i = 0; i < tr.n; i++)
        framed += tr.node[i].has_frame;
    assert_true(framed > 0);
    check_fd(&tr, &s, 25);
    fm_traj_free(&tr);
}

// outside the node times the TCP rests at the end node
static void test_clamp(void **state)
{
    (void)state;
    uint64_t s = 3;
    fm_traj tr = {0};
    rand_traj(&s, 3, &tr);
    fm_traj_pt pt;
    const double zero[3] = {0, 0, 0};
    const double probes[] = {-1, 1e9, NAN};
    for (int k = 0; k < 3; k++) {
        fm_traj_sample(&tr, tr.node[0].t + probes[k], &pt);
        const fm_traj_node *nd = &tr.node[k == 1 ? tr.n - 1 : 0];
        assert_int_equal(pt.seg, k == 1 ? tr.n - 1 : -1);
        assert_memory_equal(pt.p, nd->p, sizeof pt.p);
        assert_memory_equal(pt.R, nd->R, sizeof pt.R);
        assert_memory_equal(pt.pd, zero, sizeof zero);
        assert_memory_equal(pt.pdd, zero, sizeof zero);
        assert_memory_equal(pt.w, zero, sizeof zero);
        assert_memory_equal(pt.wd, zero, sizeof zero);
    }
    fm_traj_free(&tr);
}

//---- nodes of a milling path ----

// one straight move at feed F with ramps of acceleration a, placed and
// turned: the ramps are x = a t^2 / 2 and the cruise runs at exactly F
static void test_ramp(void **state)
{
    (void)state;
    double a = 0.5, F = 0.02, L = 0.1;
    fm_path path = {{0.01, 0.02, 0.03}, NULL, 0, 0};
    fm_move m = {{0.01, 0.02 + 0.6 * L, 0.03 + 0.8 * L}, F, 0, 3, 5};
    fm_error err = {0};
    assert_int_equal(fm_path_add(&path, &m, &err), 0);
    double place[6] = {1.2, -0.3, 0.4, 0.1, -0.2, 0.7};
    double rpy_tool[3] = {M_PI, 0, 0.3}, Rt[9];
    fm_so3_from_rpy(rpy_tool, Rt);
    fm_traj tr = {0};
    assert_int_equal(fm_traj_from_path(&tr, &path, place, Rt, a, &err),
                     FM_OK);
    assert_int_equal(tr.n, 4); // start, end of ramp, end of cruise, end
    double ta = F / a, La = F * F / (2 * a);
    assert_close(tr.node[1].t, ta, 1e-15, 0);
    assert_close(tr.node[3].t, L / F + F / a, 1e-15, 0);

    // the same motion in the base frame
    double T[12], u[3] = {0, 0.6, 0.8}, ub[3], p0[3], Rb[9];
    fm_se3_from_xyzrpy(place, T);
    fm_so3_apply(T + 3, u, ub);
    fm_se3_apply(T, path.start, p0);
    fm_so3_mul(T + 3, Rt, Rb);
    double dur = tr.node[3].t;
    for (int k = 0; k <= 400; k++) {
        double t = dur * k / 400, x, v, acc; // along the move, stock frame
        if (t <= ta) {
            x = 0.5 * a * t * t, v = a * t, acc = a;
        } else if (t <= dur - ta) {
            x = La + F * (t - ta), v = F, acc = 0;
        } else {
            double r = dur - t;
            x = L - 0.5 * a * r * r, v = a * r, acc = -a;
        }
        if (fabs(t - ta) < 1e-12 || fabs(t - (dur - ta)) < 1e-12)
            continue; // acceleration jumps at the ramp ends
        fm_traj_pt pt;
        fm_traj_sample(&tr, t, &pt);
        double ex[3], ev[3], ea[3];
        for (int j = 0; j < 3; j++) {
            ex[j] = p0[j] + x * ub[j];
            ev[j] = v * ub[j];
            ea[j] = acc * ub[j];
        }
        expect_vec(pt.p, ex, 3, 1e-14, 1, "ramp position", t);
        expect_vec(pt.pd, ev, 3, 1e-12, F, "ramp velocity", t);
        expect_vec(pt.pdd, ea, 3, 1e-10, a, "ramp acceleration", t);
        if (t > ta && t < dur - ta)
            assert_close(fm_v3_norm(pt.pd), F, 1e-13, 0);
        expect_vec(pt.R, Rb, 9, 1e-15, 1, "constant orientation", t);
        assert_true(fm_v3_norm(pt.w) == 0 && fm_v3_norm(pt.wd) == 0);
    }

    // a move shorter than both ramps: triangular, peak sqrt(a L)
    fm_path_free(&path);
    path = (fm_path){{0, 0, 0}, NULL, 0, 0};
    double Ls = 0.5 * La;
    fm_move ms = {{Ls, 0, 0}, F, 0, 4, 5};
    assert_int_equal(fm_path_add(&path, &ms, &err), 0);
    double eye[9], zero6[6] = {0};
    fm_so3_eye(eye);
    assert_int_equal(fm_traj_from_path(&tr, &path, zero6, eye, a, &err),
                     FM_OK);
    assert_int_equal(tr.n, 3);
    double tv = sqrt(Ls / a);
    assert_close(tr.node[2].t, 2 * tv, 1e-15, 0);
    assert_close(tr.node[1].v[0], sqrt(a * Ls), 1e-15, 0);
    for (int k = 1; k < 100; k++) {
        double t = 2 * tv * k / 100;
        if (k == 50)
            continue;
        fm_traj_pt pt;
        fm_traj_sample(&tr, t, &pt);
        double x = t < tv ? 0.5 * a * t * t
                          : Ls - 0.5 * a * (2 * tv - t) * (2 * tv - t);
        assert_close(pt.p[0], x, 1e-13, 1e-6);
        assert_close(pt.pdd[0], t < tv ? a : -a, 1e-9, 0);
    }
    fm_traj_free(&tr);
    fm_path_free(&path);
}

// corners: the tool stops at each; zero-length moves add nothing; bad
// arguments fail and leave the output alone
static void test_corners(void **state)
{
    (void)state;
    fm_path path = {{0, 0, 0}, NULL, 0, 0};
    fm_move mv[] = {
        {{0.05, 0, 0}, 0.01, 0, 1, 1},
        {{0.05, 0, 0}, 0.01, 0, 2, 1}, // no motion
        {{0.05, 0.04, 0}, 0.02, 0, 3, 1},
        {{0, 0, 0.01}, 0.2, 1, 4, 1},  // rapid
    };
    fm_error err = {0};
    for (int i = 0; i < 4; i++)
        assert_int_equal(fm_path_add(&path, &mv[i], &err), 0);
    double eye[9], zero6[6] = {0}, a = 2;
    fm_so3_eye(eye);
    fm_traj tr = {0};
    assert_int_equal(fm_traj_from_path(&tr, &path, zero6, eye, a, &err),
                     FM_OK);
    assert_int_equal(tr.n, 1 + 3 * 3); // three moves that move, 3 nodes each
    double t = 0;
    const double *from = path.start;
    int k = 0;
    for (int i = 0; i < 4; i++) {
        double L = 0, d[3];
        for (int j = 0; j < 3; j++) {
            d[j] = mv[i].to[j] - from[j];
            L += d[j] * d[j];
        }
        L = sqrt(L);
        from = mv[i].to;
        if (L == 0)
            continue;
        double F = mv[i].speed;
        t += L / F + F / a;
        k += 3;
        // the corner node: at the move's end, at rest, at the ramp time
        assert_close(tr.node[k].t, t, 1e-14, 0);
        expect_vec(tr.node[k].p, mv[i].to, 3, 1e-15, 1, "corner", t);
        assert_true(fm_v3_norm(tr.node[k].v) == 0);
        fm_traj_pt pt;
        fm_traj_sample(&tr, tr.node[k].t, &pt);
        assert_true(fm_v3_norm(pt.pd) == 0);
        // the speed never exceeds the feed
        for (int q = 1; q < 50; q++) {
            fm_traj_sample(&tr, tr.node[k - 3].t +
                           (tr.node[k].t - tr.node[k - 3].t) * q / 50, &pt);
            assert_true(fm_v3_norm(pt.pd) <= F * (1 + 1e-12));
        }
    }
    fm_traj good = {0};
    assert_int_equal(fm_traj_copy(&good, &(fm_traj){0}, &err), FM_OK);
    assert_int_equal(fm_traj_copy(&good, &tr, &err), FM_OK);

    // failures keep the previous trajectory
    assert_int_equal(fm_traj_from_path(&tr, &path, zero6, eye, 0, &err),
                     FM_BADINPUT);
    assert_non_null(strstr(err.msg, "acceleration"));
    fm_error_reset(&err);
    double bad[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1.01};
    assert_int_equal(fm_traj_from_path(&tr, &path, zero6, bad, a, &err),
                     FM_BADINPUT);
    assert_non_null(strstr(err.msg, "not a rotation"));
    fm_error_reset(&err);
    path.move[2].speed = 0;
    assert_int_equal(fm_traj_from_path(&tr, &path, zero6, eye, a, &err),
                     FM_BADINPUT);
    assert_non_null(strstr(err.msg, "line 3, column 1"));
    fm_error_reset(&err);
    fm_path still = {{1, 2, 3}, NULL, 0, 0};
    assert_int_equal(fm_traj_from_path(&tr, &still, zero6, eye, a, &err),
                     FM_BADINPUT);
    assert_int_equal(tr.n, good.n);
    assert_memory_equal(tr.node, good.node, sizeof *tr.node * tr.n);
    fm_traj_free(&tr);
    fm_traj_free(&good);
    fm_path_free(&path);
}

// the shipped job: one pass, from rest to rest, through the placement
static void test_job_path(void **state)
{
    (void)state;
    fm_job j;
    fm_error err = {0};
    if (fm_job_load(&j, fm_test_src("jobs/face-milling.yaml"), NULL, &err))
        fail_msg("%s", err.msg);
    double Rt[9], rpy[3] = {M_PI, 0, 0}; // tool axis down -z of the stock
    fm_so3_from_rpy(rpy, Rt);
    fm_traj tr = {0};
    double a = 1.0;
    assert_int_equal(fm_traj_from_path(&tr, &j.path, j.placement, Rt, a,
                                       &err), FM_OK);
    double F = j.path.move[0].speed;
    assert_close(tr.node[tr.n - 1].t,
                 fm_path_duration(&j.path) + j.path.n * F / a, 1e-12, 0);
    double T[12], end[3];
    fm_se3_from_xyzrpy(j.placement, T);
    fm_se3_apply(T, j.path.move[j.path.n - 1].to, end);
    fm_traj_pt pt;
    fm_traj_sample(&tr, 1e9, &pt);
    expect_vec(pt.p, end, 3, 1e-15, 1, "end of pass", 1e9);
    double Rb[9];
    fm_so3_mul(T + 3, Rt, Rb);
    expect_vec(pt.R, Rb, 9, 1e-15, 1, "tool orientation", 1e9);
    fm_traj_free(&tr);
    fm_job_free(&j);
}

//---- insertion ----

static void test_insert(void **state)
{
    (void)state;
    uint64_t s = 4;
    fm_traj tr = {0}, orig = {0};
    fm_error err = {0};
    rand_traj(&s, 6, &tr);
    assert_int_equal(fm_traj_copy(&orig, &tr, &err), FM_OK);
    // inside segments, three times into one
    double when[] = {0.37, 0.62, 0.9};
    for (int k = 0; k < 3; k++)
        for (int i = 0; i + 1 < orig.n; i += 2) {
            double t = orig.node[i].t + when[k] * orig.seg[i].h;
            int at = -1;
            assert_int_equal(fm_traj_insert(&tr, t, &at, &err), FM_OK);
            assert_true(tr.node[at].t == t);
            assert_true(tr.node[at].has_frame); // 5-axis: needs the frame
        }
    assert_int_equal(tr.n, orig.n + 3 * 3);
    expect_same_curve(&orig, &tr, 1e-12, 1e-12, 2000);
    // a node 0.01 h after another: the second derivatives of a piece of
    // length h' carry the rounding of its end data (~1e-16) times 6 / h'^2,
    // ~1e-11 here; values and rates stay at rounding
    for (int i = 0; i + 1 < orig.n; i += 2)
        assert_int_equal(fm_traj_insert(&tr, orig.node[i].t + 0.63 *
                                        orig.seg[i].h, NULL, &err), FM_OK);
    expect_same_curve(&orig, &tr, 1e-12, 1e-10, 2000);
    // at an existing node: nothing to do
    int at = -1, n = tr.n;
    assert_int_equal(fm_traj_insert(&tr, orig.node[3].t, &at, &err), FM_OK);
    assert_int_equal(tr.n, n);
    assert_true(tr.node[at].t == orig.node[3].t);
    // outside: an error, nothing changes
    assert_int_equal(fm_traj_insert(&tr, orig.node[0].t, NULL, &err),
                     FM_BADINPUT);
    assert_non_null(strstr(err.msg, "outside"));
    assert_int_equal(tr.n, n);

    // a one-axis or constant orientation needs no frame
    fm_traj_free(&tr);
    fm_traj_free(&orig);
    fm_traj_node nd = {0};
    for (int i = 0; i < 4; i++) {
        double phi[3] = {0, 0, 0.7 * i};
        nd.t = i;
        fm_so3_exp(phi, nd.R);
        rand_vec(&s, -0.1, 0.1, nd.p);
        nd.w[2] = i == 2 ? 0 : 0.3 * i;
        assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_OK);
    }
    assert_int_equal(fm_traj_copy(&orig, &tr, &err), FM_OK);
    for (int k = 0; k < 3; k++) {
        assert_int_equal(fm_traj_insert(&tr, k + 0.4, &at, &err), FM_OK);
        assert_false(tr.node[at].has_frame);
    }
    expect_same_curve(&orig, &tr, 1e-12, 1e-12, 500);

    // the paper's case: a straight pass at constant orientation
    fm_traj_free(&tr);
    fm_traj_free(&orig);
    fm_path path = {{0, -0.008, -0.002}, NULL, 0, 0};
    fm_move m = {{0, 0.108, -0.002}, 2.925 / 60, 0, 1, 1};
    assert_int_equal(fm_path_add(&path, &m, &err), 0);
    double place[6] = {0.9, -0.1, 0.3, 0, 0, M_PI / 2}, Rt[9];
    double rpy[3] = {M_PI, 0, 0};
    fm_so3_from_rpy(rpy, Rt);
    assert_int_equal(fm_traj_from_path(&tr, &path, place, Rt, 0.5, &err),
                     FM_OK);
    assert_int_equal(fm_traj_copy(&orig, &tr, &err), FM_OK);
    double mid = 0.5 * tr.node[tr.n - 1].t;
    assert_int_equal(fm_traj_insert(&tr, mid, &at, &err), FM_OK);
    assert_false(tr.node[at].has_frame);
    expect_vec(tr.node[at].R, orig.node[0].R, 9, 0, 1, "inserted R", mid);
    expect_same_curve(&orig, &tr, 1e-14, 1e-14, 500);
    fm_traj_free(&tr);
    fm_traj_free(&orig);
    fm_path_free(&path);
}

//---- editing and validation ----

static void test_validation(void **state)
{
    (void)state;
    uint64_t s = 5;
    fm_traj tr = {0};
    fm_error err = {0};
    fm_traj_node nd = {0};
    fm_so3_eye(nd.R);
    assert_int_equal(fm_traj_check(&tr, &err), FM_BADINPUT);
    fm_error_reset(&err);
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_OK);
    assert_int_equal(fm_traj_check(&tr, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "at least 2 nodes"));
    fm_error_reset(&err);
    // same time, NaN, a non-rotation, a bad frame
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "is not after"));
    fm_error_reset(&err);
    nd.t = 1;
    nd.v[1] = NAN;
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "not finite"));
    fm_error_reset(&err);
    nd.v[1] = 0;
    nd.R[4] = 1 + 2e-9;
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "R is not a rotation"));
    fm_error_reset(&err);
    nd.R[4] = 1 + 4e-10; // within the tolerance
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_OK);
    nd.R[4] = 1;
    nd.t = 2;
    nd.has_frame = 1; // frame left all zero
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "frame is not a rotation"));
    fm_error_reset(&err);
    assert_int_equal(tr.n, 2);

    // set_node keeps the times ordered and the segments in step
    fm_traj_free(&tr);
    rand_traj(&s, 5, &tr);
    nd = tr.node[2];
    nd.t = tr.node[3].t;
    assert_int_equal(fm_traj_set_node(&tr, 2, &nd, &err), FM_BADINPUT);
    fm_error_reset(&err);
    assert_int_equal(fm_traj_set_node(&tr, 7, &nd, &err), FM_BADINPUT);
    fm_error_reset(&err);
    // moving node 2 changes segments 1 and 2 only, as a fresh build does
    fm_traj fresh = {0};
    nd = tr.node[2];
    nd.p[0] += 0.01;
    nd.w[1] += 0.2;
    double phi[3] = {0.2, 0.1, -0.3};
    double E[9];
    fm_so3_exp(phi, E);
    fm_so3_mul(nd.R, E, nd.R);
    assert_int_equal(fm_traj_set_node(&tr, 2, &nd, &err), FM_OK);
    for (int i = 0; i < tr.n; i++)
        assert_int_equal(fm_traj_add_node(&fresh, &tr.node[i], &err), FM_OK);
    assert_memory_equal(tr.seg, fresh.seg, sizeof *tr.seg * (tr.n - 1));
    fm_traj_free(&tr);
    fm_traj_free(&fresh);
}

//---- node files ----

static void test_yaml_roundtrip(void **state)
{
    (void)state;
    uint64_t s = 6;
    fm_traj tr = {0}, back = {0};
    fm_error err = {0};
    rand_traj(&s, 7, &tr);
    for (int k = 0; k < 3; k++) // nodes with frames too
        assert_int_equal(fm_traj_insert(&tr, tr.node[2 * k].t +
                                        0.41 * tr.seg[2 * k].h, NULL, &err),
                         FM_OK);
    const char *dir = fm_test_tmpdir();
    char path[600], path2[600];
    snprintf(path, sizeof path, "%s/nodes.yaml", dir);
    snprintf(path2, sizeof path2, "%s/again.yaml", dir);
    assert_int_equal(fm_traj_save(&tr, path, &err), FM_OK);
    if (fm_traj_load(&back, path, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(back.n, tr.n);
    for (int i = 0; i < tr.n; i++) {
        const fm_traj_node *a = &tr.node[i], *b = &back.node[i];
        assert_true(!memcmp(&a->t, &b->t, sizeof a->t));
        assert_memory_equal(a->p, b->p, sizeof a->p);
        assert_memory_equal(a->R, b->R, sizeof a->R);
        assert_memory_equal(a->v, b->v, sizeof a->v);
        assert_memory_equal(a->w, b->w, sizeof a->w);
        assert_int_equal(a->has_frame, b->has_frame);
        if (a->has_frame)
            assert_memory_equal(a->frame, b->frame, sizeof a->frame);
    }
    for (int k = 0; k <= 3000; k++) {
        double t = -0.1 + (tr.node[tr.n - 1].t + 0.2) * k / 3000;
        fm_traj_pt x, y;
        fm_traj_sample(&tr, t, &x);
        fm_traj_sample(&back, t, &y);
        if (!same_pt(&x, &y))
            fail_msg("samples at t = %.17g differ after the round trip", t);
    }
    // writing what was read gives the same file
    assert_int_equal(fm_traj_save(&back, path2, &err), FM_OK);
    char a[65536], b[65536];
    FILE *f = fopen(path, "r"), *g = fopen(path2, "r");
    size_t na = fread(a, 1, sizeof a, f), nb = fread(b, 1, sizeof b, g);
    fclose(f);
    fclose(g);
    assert_true(na == nb && na < sizeof a && !memcmp(a, b, na));
    fm_traj_free(&tr);
    fm_traj_free(&back);

    // readable values stay readable: 0.1 m is written "100"
    fm_traj_node nd = {0};
    fm_so3_eye(nd.R);
    nd.p[0] = 0.1;
    nd.v[1] = 0.05;
    nd.w[2] = M_PI / 2;
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_OK);
    nd.t = 0.25;
    assert_int_equal(fm_traj_add_node(&tr, &nd, &err), FM_OK);
    assert_int_equal(fm_traj_save(&tr, path, &err), FM_OK);
    f = fopen(path, "r");
    na = fread(a, 1, sizeof a - 1, f);
    fclose(f);
    a[na] = 0;
    assert_non_null(strstr(a, "  - t: 0.25\n    p: [100, 0, 0]\n"));
    assert_non_null(strstr(a, "    v: [0, 50, 0]\n    w: [0, 0, 90]\n"));
    fm_traj_free(&tr);

    // rpy in degrees, expressions, and absent velocities (at rest)
    const char *p = write_file(dir, "rpy.yaml",
        "nodes:\n"
        "  - {t: 0, p: [1, 2, 3], rpy: [180, 0, 90]}\n"
        "  - {t: 0.5, p: [1, 2, 3], rpy: [90, -45, 0], v: [10, 0, 0],"
        " w: [0, 0, 180/4]}\n");
    if (fm_traj_load(&tr, p, &err))
        fail_msg("%s", err.msg);
    double R0[9], R1[9], r0[3] = {M_PI, 0, M_PI / 2};
    double r1[3] = {M_PI / 2, -M_PI / 4, 0};
    fm_so3_from_rpy(r0, R0);
    fm_so3_from_rpy(r1, R1);
    expect_vec(tr.node[0].R, R0, 9, 1e-15, 1, "rpy node 0", 0);
    expect_vec(tr.node[1].R, R1, 9, 1e-15, 1, "rpy node 1", 0.5);
    assert_close(tr.node[0].p[2], 0.003, 1e-16, 0);
    assert_close(tr.node[1].v[0], 0.01, 1e-16, 0);
    assert_close(tr.node[1].w[2], M_PI / 4, 1e-15, 0);
    assert_true(fm_v3_norm(tr.node[0].v) == 0 && fm_v3_norm(tr.node[0].w) == 0);
    fm_traj_free(&tr);
}

static void test_yaml_errors(void **state)
{
    (void)state;
    static const char *const two =
        "  - t: 1\n"
        "    p: [1, 0, 0]\n"
        "    rpy: [0, 0, 0]\n";
    static const struct {
        const char *text;
        int line, col;
        const char *what;
        int more; // append a valid second node, so that only the
                  // intended error can fire (the count comes first)
    } bad[] = {
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n    rpy: [0, 0, 0]\n"
         "  - t: 0\n    p: [1, 0, 0]\n    rpy: [0, 0, 0]\n",
         5, 8, "is not after the previous node's 0 s", 0},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n"
         "    R: [1, 0, 0, 0, 1, 0, 0, 0, 2]\n", 4, 8, "not a rotation", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n"
         "    R: [1, 0, 0, 0, 1, 0, 0, 0, -1]\n", 4, 8, "det must be +1", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n"
         "    R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n    rpy: [0, 0, 0]\n", 5, 10,
         "'R' or 'rpy', not both", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n", 2, 5,
         "missing 'R' or 'rpy'", 1},
        {"nodes:\n  - p: [0, 0, 0]\n    rpy: [0, 0, 0]\n", 2, 5,
         "missing 't'", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0]\n    rpy: [0, 0, 0]\n", 3, 8,
         "a list of 3 numbers", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0, x]\n    rpy: [0, 0, 0]\n", 3, 15,
         "bad number", 1},
        {"nodes:\n  - t: nan\n    p: [0, 0, 0]\n    rpy: [0, 0, 0]\n", 2, 8,
         "bad number", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n    rpy: [0, 0, 0]\n"
         "    vel: [1, 0, 0]\n", 5, 5, "unknown key 'vel'", 1},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n    rpy: [0, 0, 0]\n"
         "    frame: [0, 0, 0, 0, 0, 0, 0, 0, 0]\n", 5, 12, "not a rotation",
         1},
        {"nodes:\n  - t: 0\n    p: [0, 0, 0]\n    rpy: [0, 0, 0]\n", 2, 3,
         "at least 2 nodes, got 1", 0},
        {"nodes: 3\n", 1, 8, "'nodes' must be a list", 0},
        {"nodes:\n  - 3\n  - 4\n", 2, 5, "node 0: expected a mapping", 0},
        {"node: []\n", 1, 1, "unknown key 'node'", 0},
        {"- t: 0\n", 1, 1, "a node file is a mapping", 0},
    };
    const char *dir = fm_test_tmpdir();
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        char text[1024];
        snprintf(text, sizeof text, "%s%s", bad[k].text,
                 bad[k].more ? two : "");
        const char *p = write_file(dir, "bad.yaml", text);
        fm_traj tr = {0};
        fm_error err = {0};
        assert_int_equal(fm_traj_load(&tr, p, &err), FM_BADINPUT);
        char head[700];
        snprintf(head, sizeof head, "%s:%d:%d: ", p, bad[k].line,
                 bad[k].col);
        if (strncmp(err.msg, head, strlen(head)) ||
            !strstr(err.msg, bad[k].what))
            fail_msg("case %zu: expected '%s...%s', got '%s'", k, head,
                     bad[k].what, err.msg);
        assert_int_equal(tr.n, 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nodes_reproduced),
        cmocka_unit_test(test_derivatives_fd),
        cmocka_unit_test(test_clamp),
        cmocka_unit_test(test_ramp),
        cmocka_unit_test(test_corners),
        cmocka_unit_test(test_job_path),
        cmocka_unit_test(test_insert),
        cmocka_unit_test(test_validation),
        cmocka_unit_test(test_yaml_roundtrip),
        cmocka_unit_test(test_yaml_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

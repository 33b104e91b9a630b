/* test_mill_vibrating.c: a tool that vibrates and tilts, as a flexible
 * robot's does, removes what its poses sweep, within the documented
 * tolerances, however fm_mill gathers the poses into chords
 * (FM_MILL_CHORD_TOL) and fm_stock_cut_path the chords into one pass over
 * the rays (the exact intervals computed only where a bound still meets
 * material).  A speed-up of the removal that loses material shows here.
 *
 *  - a vertical tool vibrating 5 um at 60 and 400 Hz in x and y: the
 *    machined wall on every x-ray against the analytic envelope of the
 *    discs along the tip path (code independent of the stock's), the
 *    floor on every z-ray, and the removed volume against a_p times the
 *    area under that envelope;
 *  - the same with the axis tilted by 1e-3 rad plus 1e-4 rad at 30 Hz:
 *    every ray end against the same poses swept one step at a time by
 *    fm_stock_cut (no chords, no batching);
 *  - fm_stock_cut_path against the same chords cut one by one: equal to
 *    1e-12 m, which the tolerances above cannot see (skipping a piece
 *    that still cuts 1 um passes them).
 */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mill/mill.h"
#include "mill/stock_impl.h"

#define MM 1e-3

// the stock (0.2 mm dexels), the tool (D10, 20 mm flutes) and the pass:
// half immersion 2 mm deep along +y at x = 0, entering and leaving the
// stock, 0.13 mm/tooth at 11250 rpm in 2 deg steps (4 under valgrind)
static const double s_lo[3] = {0, 0, -6 * MM}, s_hi[3] = {12 * MM, 6 * MM, 0};
#define SPACING (0.2 * MM)
#define RADIUS (5 * MM)
#define TIP_Z (-2 * MM)
#define Y0 (-5.5 * MM)
#define Y1 (11.5 * MM)

typedef struct vib {
    double amp;          /* m, at 60 and at 400 Hz, in x and in y */
    double tilt0, tilt;  /* constant tilt, and its amplitude at 30 Hz */
} vib;

// the pose at time t, as bench/bench_mill_vibrating.c drives it: R is a
// rotation by the tilt about the horizontal (cos 30, sin 30, 0)
static void pose_at(const vib *d, double t, double v, double p[12])
{
    const double w60 = 2 * M_PI * 60, w400 = 2 * M_PI * 400;
    p[0] = d->amp * (sin(w60 * t) + sin(w400 * t));
    p[1] = Y0 + v * t + d->amp * (sin(w60 * t + 1) + sin(w400 * t + 2));
    p[2] = TIP_Z;
    double th = d->tilt0 + d->tilt * sin(2 * M_PI * 30 * t);
    double n[3] = {cos(M_PI / 6), sin(M_PI / 6), 0};
    double c = cos(th), s = sin(th), k = 1 - c, *R = p + 3;
    R[0] = c + k * n[0] * n[0];
    R[1] = k * n[0] * n[1] - s * n[2];
    R[2] = k * n[0] * n[2] + s * n[1];
    R[3] = k * n[1] * n[0] + s * n[2];
    R[4] = c + k * n[1] * n[1];
    R[5] = k * n[1] * n[2] - s * n[0];
    R[6] = k * n[2] * n[0] - s * n[1];
    R[7] = k * n[2] * n[1] + s * n[0];
    R[8] = c + k * n[2] * n[2];
}

// the milled stock and every pose of the run (npose poses, 12 each)
typedef struct run {
    fm_stock *stock;
    double *pose;
    long npose, cuts;
} run;

static void mill(const vib *d, run *r)
{
    fm_mill_cfg cfg;
    memset(&cfg, 0, sizeof cfg);
    fm_mill_cfg_defaults(&cfg);
    cfg.tool = (fm_tool){2 * RADIUS, 30 * M_PI / 180, 20 * MM, 2};
    fm_error err = {0};
    if (fm_material_load(&cfg.mat, fm_test_src("models/materials/al6060.yaml"),
                         &err))
        fail_msg("%s", err.msg);
    // valgrind (scripts/valgrind.sh sets FM_VALGRIND) runs 4 deg steps
    const double rpm = 11250;
    double step = (getenv("FM_VALGRIND") ? 4 : 2) * M_PI / 180;
    double dt = step / (rpm * 2 * M_PI / 60);
    double v = 0.13 * MM * 2 * rpm / 60;
    r->npose = (long)floor((Y1 - Y0) / v / dt) + 1;
    r->pose = malloc(sizeof(double) * 12 * (size_t)r->npose);
    r->stock = fm_stock_block(s_lo, s_hi, SPACING, &err);
    assert_non_null(r->pose);
    assert_non_null(r->stock);
    fm_mill *m = fm_mill_new(&cfg, r->stock, &err);
    assert_non_null(m);
    for (long i = 0; i < r->npose; i++) {
        fm_mill_out o;
        pose_at(d, i * dt, v, r->pose + 12 * i);
        assert_int_equal(fm_mill_step(m, r->pose + 12 * i, i * step, &o), 0);
    }
    assert_int_equal(fm_mill_finish(m), 0);
    r->cuts = fm_mill_cuts(m);
    fm_mill_free(m);
}

static void run_free(run *r)
{
    fm_stock_free(r->stock);
    free(r->pose);
}

static const fm_ray *ray(const fm_stock *s, int a, int iu, int iv)
{
    const fm_family *f = &s->fam[a];
    return fm_fam_ray(f, (size_t)iu + (size_t)f->nu * iv);
}

//---- the analytic envelope of a translation ----

/* the largest x at height y (tip path in the plane) of the disc of radius
 * r moved from p to q: the end discs, and the side line offset by r
 * along the normal of the motion that points to +x */
static double stadium_reach(const double p[2], const double q[2], double r,
                            double y)
{
    double best = -INFINITY;
    for (int k = 0; k < 2; k++) {
        const double *c = k ? q : p;
        double h2 = r * r - (y - c[1]) * (y - c[1]);
        if (h2 >= 0)
            best = fmax(best, c[0] + sqrt(h2));
    }
    double d[2] = {q[0] - p[0], q[1] - p[1]}, l = hypot(d[0], d[1]);
    if (l > 0) {
        double n[2] = {d[1] / l, -d[0] / l};
        if (n[0] < 0)
            n[0] = -n[0], n[1] = -n[1];
        // the side line p + r n + lam d at height y
        if (d[1] != 0) {
            double lam = (y - p[1] - r * n[1]) / d[1];
            if (lam >= 0 && lam <= 1)
                best = fmax(best, p[0] + r * n[0] + lam * d[0]);
        }
    }
    return best;
}

/* the wall at height y: the furthest reach over the tip polyline */
static double wall_ref(const run *r, double y)
{
    double best = -INFINITY;
    for (long i = 0; i + 1 < r->npose; i++) {
        const double *a = r->pose + 12 * i, *b = a + 12;
        if (fabs(y - a[1]) > RADIUS + 1 * MM)
            continue;
        double p[2] = {a[0], a[1]}, q[2] = {b[0], b[1]};
        best = fmax(best, stadium_reach(p, q, RADIUS, y));
    }
    return best;
}

/* distance of the point (x, y) from the tip polyline */
static double path_dist(const run *r, double x, double y)
{
    double best = INFINITY;
    for (long i = 0; i + 1 < r->npose; i++) {
        const double *a = r->pose + 12 * i, *b = a + 12;
        if (fabs(y - a[1]) > RADIUS + 1 * MM)
            continue;
        double d[2] = {b[0] - a[0], b[1] - a[1]}, e[2] = {x - a[0], y - a[1]};
        double l2 = d[0] * d[0] + d[1] * d[1];
        double t = l2 > 0 ? fmin(1, fmax(0, (e[0] * d[0] + e[1] * d[1]) / l2))
                          : 0;
        best = fmin(best, hypot(e[0] - t * d[0], e[1] - t * d[1]));
    }
    return best;
}

// a vertical tool vibrating in x and y: the wall, the floor and the volume
// against the envelope of the discs along the poses.  The chords stand for
// the poses within FM_MILL_CHORD_TOL = 1 um (tested at each chord's middle
// pose, so 1.5 um is allowed)
static void test_translation_envelope(void **state)
{
    (void)state;
    const double tol = 1.5e-6;
    vib d = {5e-6, 0, 0};
    run r;
    mill(&d, &r);
    const fm_stock *s = r.stock;
    // the chords really are many: one removal sweeps several
    assert_true(r.cuts > r.npose / 200);
    // x-rays in the cut: material from the wall on
    double worst = 0, wmin = INFINITY, wmax = -INFINITY, vx = 0, vref = 0;
    int nwall = 0;
    for (int k = 0; k < s->n[2]; k++) {
        double z = s->c[2][k];
        for (int j = 0; j < s->n[1]; j++) {
            const fm_ray *rr = ray(s, 0, j, k);
            const double *v = fm_ray_cv(rr);
            if (z < TIP_Z) {
                // below the floor: untouched
                assert_int_equal(rr->n, 1);
                assert_true(v[0] == s_lo[0] && v[1] == s_hi[0]);
                continue;
            }
            double w = wall_ref(&r, s->c[1][j]);
            assert_true(w > 4.9 * MM && w < 5.1 * MM);
            assert_int_equal(rr->n, 1);
            worst = fmax(worst, fabs(v[0] - w));
            wmin = fmin(wmin, w);
            wmax = fmax(wmax, w);
            vx += v[0] - s_lo[0];
            vref += w - s_lo[0];
            nwall++;
        }
    }
    print_message("wall: %d x-rays within %.3g um of the envelope (which "
                  "ranges over %.3g um)\n", nwall, worst * 1e6,
                  (wmax - wmin) * 1e6);
    assert_true(nwall > 200);
    assert_true(worst <= tol);
    // the vibration shows on the wall: the test would see a lost chord
    assert_true(wmax - wmin > 4e-6);
    // z-rays: the floor is exactly the tip's height inside the swept
    // discs, the top face outside them
    int nin = 0, nout = 0;
    for (int j = 0; j < s->n[1]; j++) {
        for (int i = 0; i < s->n[0]; i++) {
            double dist = path_dist(&r, s->c[0][i], s->c[1][j]);
            const fm_ray *rr = ray(s, 2, i, j);
            const double *v = fm_ray_cv(rr);
            assert_int_equal(rr->n, 1);
            if (dist < RADIUS - tol) {
                assert_true(fabs(v[1] - TIP_Z) <= 1e-12);
                nin++;
            } else if (dist > RADIUS + tol) {
                assert_true(v[1] == s_hi[2]);
                nout++;
            }
        }
    }
    assert_true(nin > 500 && nout > 500);
    // the removed volume: a_p times the area under the wall (x-rays, per
    // ray within the tolerance above), and the stock's own estimate (the
    // mean of three families, two of which see the wall only at the
    // lattice: within a quarter spacing over the wall's area)
    double cell = s->d[1] * s->d[2], ap = -TIP_Z;
    double area = 0, dy = 1e-5;
    for (double y = s_lo[1] + dy / 2; y < s_hi[1]; y += dy)
        area += wall_ref(&r, y) * dy;
    double removed = (s_hi[0] - s_lo[0]) * (s_hi[1] - s_lo[1]) *
                         (s_hi[2] - s_lo[2]) -
                     fm_stock_volume(s);
    print_message("removed %.6f mm^3, a_p x area under the envelope %.6f "
                  "mm^3, x-rays %.6f (envelope at the rays %.6f)\n",
                  removed * 1e9, ap * area * 1e9, vx * cell * 1e9,
                  vref * cell * 1e9);
    assert_true(fabs(vx - vref) <= nwall * tol);
    assert_true(fabs(removed - ap * area) <=
                0.25 * SPACING * ap * (s_hi[1] - s_lo[1]));
    run_free(&r);
}

// the tool tilted as well (a constant 1e-3 rad and 1e-4 rad at 30 Hz):
// every ray end against the poses swept one step at a time, without
// chords or batching; the chords allow 1.5 um as above, the axis pieces
// FM_CUT_ROT_TOL = 1 um at the rims
static void test_tilting_steps(void **state)
{
    (void)state;
    vib d = {5e-6, 1e-3, 1e-4};
    run r;
    mill(&d, &r);
    fm_error err = {0};
    fm_stock *ref = fm_stock_block(s_lo, s_hi, SPACING, &err);
    assert_non_null(ref);
    fm_cyl a = {{0}, {0}, RADIUS, 20 * MM};
    for (long i = 0; i < r.npose; i++) {
        const double *p = r.pose + 12 * i;
        fm_cyl b = {{p[0], p[1], p[2]}, {p[5], p[8], p[11]}, RADIUS,
                    20 * MM};
        fm_stock_cut(ref, i ? &a : &b, &b);
        a = b;
    }
    fm_stock_diff df;
    assert_int_equal(fm_stock_compare(r.stock, ref, &df, NULL, &err), 0);
    double v0 = (s_hi[0] - s_lo[0]) * (s_hi[1] - s_lo[1]) *
                (s_hi[2] - s_lo[2]);
    double vm = v0 - fm_stock_volume(r.stock), vr = v0 - fm_stock_volume(ref);
    print_message("%ld poses in %ld chords: %d ray ends within %.3g um of "
                  "the step-by-step sweep (mean %.3g um), %d %d %d rays of "
                  "other topology; removed %.6f mm^3, step by step %.6f\n",
                  r.npose, r.cuts, df.all.n, df.all.max_abs * 1e6,
                  df.all.mean * 1e6, df.topo[0], df.topo[1], df.topo[2],
                  vm * 1e9, vr * 1e9);
    assert_true(r.cuts > r.npose / 200);
    assert_true(df.all.n > 5000);
    assert_true(df.all.max_abs <= 2.5e-6);
    // a grazing ray may keep a sliver in one and not the other, no more
    assert_true(df.topo[0] + df.topo[1] + df.topo[2] <= 10);
    for (int k = 0; k < 3; k++)
        assert_true(df.sum_abs[k] * SPACING * SPACING <= 1e-3 * vr);
    assert_close(vm, vr, 1e-4, 0);
    // the tilt shows on the floor: its z-rays end at several heights
    double zlo = INFINITY, zhi = -INFINITY;
    for (int j = 0; j < ref->n[1]; j++)
        for (int i = 0; i < ref->n[0]; i++) {
            const fm_ray *rr = ray(ref, 2, i, j);
            double top = fm_ray_cv(rr)[2 * rr->n - 1];
            if (top < -1 * MM) {
                zlo = fmin(zlo, top);
                zhi = fmax(zhi, top);
            }
        }
    assert_true(zhi - zlo > 2e-6);
    fm_stock_free(ref);
    run_free(&r);
}

// fm_stock_cut_path is the union of its sweeps: the same chords cut one
// by one by fm_stock_cut leave every ray end within 1e-12 m, whatever
// the batch does to skip work (bounds, the order of the pieces).  Chords
// of the tilting run (every 25th pose, as fm_mill makes them), and a path
// that also turns by up to 0.2 deg per chord (tens of axis pieces each)
static void test_path_is_union(void **state)
{
    (void)state;
    vib d = {5e-6, 1e-3, 1e-4};
    run r;
    mill(&d, &r);
    fm_error err = {0};
    for (int turn = 0; turn < 2; turn++) {
        long n = r.npose / 25;
        fm_cyl *c = malloc(sizeof *c * (size_t)n);
        assert_non_null(c);
        for (long i = 0; i < n; i++) {
            const double *p = r.pose + 12 * 25 * i;
            double th = turn ? 0.005 * sin(0.7 * (double)i) : 0;
            fm_cyl b = {{p[0], p[1], p[2]},
                        {p[5] + sin(th), p[8], p[11]},
                        RADIUS, 20 * MM};
            c[i] = b;
        }
        fm_stock *one = fm_stock_block(s_lo, s_hi, SPACING, &err);
        fm_stock *seq = fm_stock_block(s_lo, s_hi, SPACING, &err);
        assert_non_null(one);
        assert_non_null(seq);
        // the path in pieces of up to 40 chords, as fm_mill gives them
        for (long i = 0; i + 1 < n; i += 40)
            fm_stock_cut_path(one, c + i, (int)(i + 41 <= n ? 41 : n - i));
        for (long i = 0; i + 1 < n; i++)
            fm_stock_cut(seq, &c[i], &c[i + 1]);
        fm_stock_diff df;
        assert_int_equal(fm_stock_compare(one, seq, &df, NULL, &err), 0);
        print_message("%s: %ld chords in one pass and one by one: %d ray "
                      "ends within %.3g m, %d %d %d of other topology\n",
                      turn ? "turning" : "tilting", n - 1, df.all.n,
                      df.all.max_abs, df.topo[0], df.topo[1], df.topo[2]);
        for (int k = 0; k < 3; k++)
            assert_int_equal(df.topo[k], 0);
        assert_true(df.all.n > 5000);
        assert_true(df.all.max_abs <= 1e-12);
        fm_stock_free(one);
        fm_stock_free(seq);
        free(c);
    }
    run_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_translation_envelope),
        cmocka_unit_test(test_tilting_steps),
        cmocka_unit_test(test_path_is_union),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

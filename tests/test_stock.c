/* test_stock.c: the tri-dexel workpiece against analytic geometry */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mill/mesh.h"
#include "mill/stock_impl.h"

#define MM 1e-3

//---- helpers ----

/* |a - b| <= tol, printing both on failure */
#define assert_near(a, b, tol)                                              \
    near_check((a), (b), (tol), #a, #b, __FILE__, __LINE__)
static void near_check(double a, double b, double tol, const char *ea,
                       const char *eb, const char *file, int line)
{
    if (!(fabs(a - b) <= tol)) {
        print_error("%s:%d: %s = %.17g and %s = %.17g differ by %.3g "
                    "(allowed %.3g)\n", file, line, ea, a, eb, b,
                    fabs(a - b), tol);
        _fail(file, line);
    }
}

static fm_stock *block(double x, double y, double z, double h)
{
    double lo[3] = {0, 0, 0}, hi[3] = {x, y, z};
    fm_error err = {0};
    fm_stock *s = fm_stock_block(lo, hi, h, &err);
    assert_non_null(s);
    return s;
}

/* a vertical flat-end cutter of radius r with its tip at p */
static fm_cyl vcyl(double x, double y, double z, double r)
{
    fm_cyl c = {{x, y, z}, {0, 0, 1}, r, 50 * MM};
    return c;
}

static const fm_ray *ray(const fm_stock *s, int a, int iu, int iv)
{
    const fm_family *f = &s->fam[a];
    return fm_fam_ray(f, (size_t)iu + (size_t)f->nu * iv);
}

/* the exact distance from p to the solid cylinder c moved by lam D */
static double cyl_dist(const fm_cyl *c, const double D[3], double lam,
                       const double p[3])
{
    double q[3], t = 0, w2 = 0;
    for (int k = 0; k < 3; k++)
        w2 += c->axis[k] * c->axis[k];
    for (int k = 0; k < 3; k++) {
        q[k] = p[k] - c->tip[k] - lam * D[k];
        t += q[k] * c->axis[k] / sqrt(w2);
    }
    double rho2 = 0;
    for (int k = 0; k < 3; k++) {
        double e = q[k] - t * c->axis[k] / sqrt(w2);
        rho2 += e * e;
    }
    double dt = t < 0 ? -t : t > c->len ? t - c->len : 0;
    double dr = sqrt(rho2) > c->r ? sqrt(rho2) - c->r : 0;
    return sqrt(dt * dt + dr * dr);
}

/* distance from p to the swept solid: convex in lam, so a golden-section
 * search finds the minimum to rounding */
static double sweep_dist(const fm_cyl *c, const double D[3], const double p[3])
{
    double a = 0, b = 1, g = (sqrt(5.0) - 1) / 2;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = cyl_dist(c, D, x1, p), f2 = cyl_dist(c, D, x2, p);
    for (int it = 0; it < 90; it++) {
        if (f1 <= f2) {
            b = x2, x2 = x1, f2 = f1;
            x1 = b - g * (b - a), f1 = cyl_dist(c, D, x1, p);
        } else {
            a = x1, x1 = x2, f1 = f2;
            x2 = a + g * (b - a), f2 = cyl_dist(c, D, x2, p);
        }
    }
    double f = fmin(f1, f2);
    f = fmin(f, fmin(cyl_dist(c, D, 0, p), cyl_dist(c, D, 1, p)));
    return f;
}

//---- building ----

// a block's volume is exact, also when the spacing does not divide it
static void test_block_volume(void **state)
{
    (void)state;
    fm_stock *s = block(30 * MM, 20 * MM, 10 * MM, 1 * MM);
    assert_close(fm_stock_volume(s), 30 * 20 * 10 * 1e-9, 1e-12, 0);
    assert_true(fm_stock_bytes(s) > (30 * 20 + 30 * 10 + 20 * 10) * 32);
    fm_stock_free(s);
    s = block(30.5 * MM, 20.3 * MM, 10.1 * MM, 1 * MM);
    assert_close(fm_stock_volume(s), 30.5 * 20.3 * 10.1 * 1e-9, 1e-12, 0);
    double lo[3], hi[3], h;
    fm_stock_bounds(s, lo, hi, &h);
    assert_true(h <= 1 * MM && h > 0.9 * MM);
    assert_close(hi[0], 30.5 * MM, 1e-15, 0);
    fm_stock_free(s);
}

// bad sizes give an error, never a crash
static void test_bad_sizes(void **state)
{
    (void)state;
    double lo[3] = {0, 0, 0}, hi[3] = {0.01, 0.01, 0.01};
    double flat[3] = {0.01, 0, 0.01}, inv[3] = {-1, 0.01, 0.01};
    fm_error err = {0};
    assert_null(fm_stock_block(lo, hi, 0, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    err.code = 0;
    assert_null(fm_stock_block(lo, hi, -1e-3, &err));
    assert_null(fm_stock_block(lo, hi, NAN, &err));
    assert_null(fm_stock_block(lo, flat, 1e-3, &err));
    assert_null(fm_stock_block(lo, inv, 1e-3, &err));
    double big[3] = {1e3, 1e3, 1e3};
    err.code = 0;
    assert_null(fm_stock_block(lo, big, 1e-6, &err));
    assert_int_equal(err.code, FM_BADINPUT);
    double nanv[3] = {NAN, 0.01, 0.01};
    assert_null(fm_stock_block(lo, nanv, 1e-3, &err));
    // a degenerate tool cuts nothing
    fm_stock *s = block(10 * MM, 10 * MM, 10 * MM, 1 * MM);
    fm_cyl c = vcyl(5 * MM, 5 * MM, 5 * MM, 0);
    fm_stock_cut(s, &c, &c);
    c.r = 1 * MM;
    c.axis[2] = 0;
    fm_stock_cut(s, &c, &c);
    c.axis[2] = 1;
    c.tip[0] = NAN;
    fm_stock_cut(s, &c, &c);
    assert_close(fm_stock_volume(s), 1e-6, 1e-12, 0);
    fm_stock_free(s);
}

//---- removal ----

// a slot cut by a translating cylinder removes the stadium prism
static void test_slot_volume(void **state)
{
    (void)state;
    double h = 0.1 * MM, r = 3 * MM, depth = 4 * MM, len = 20 * MM;
    fm_stock *s = block(40 * MM, 20 * MM, 10 * MM, h);
    double v0 = fm_stock_volume(s);
    fm_cyl a = vcyl(10 * MM, 10 * MM, 10 * MM - depth, r);
    fm_cyl b = vcyl(10 * MM + len, 10 * MM, 10 * MM - depth, r);
    fm_stock_cut(s, &a, &b);
    double removed = v0 - fm_stock_volume(s);
    double exact = depth * (M_PI * r * r + 2 * r * len);
    // the slot's floor and flat walls are on cell faces or exact along
    // their rays; only the half discs are curved across the rays, and a
    // family misplaces at most a band one spacing wide along them: the
    // mean of three well inside a quarter of that (measured: under 1 %)
    double bound = (2 * M_PI * r) * h * depth;
    assert_true(fabs(removed - exact) < bound / 4);
    // a cut that missed the half discs would be off by pi r^2 depth
    assert_true(M_PI * r * r * depth > 10 * bound / 4);
    fm_stock_free(s);
}

// many tiny steps remove exactly what one step does: nothing is skipped
// between the positions
static void test_steps_equal_one(void **state)
{
    (void)state;
    double h = 0.2 * MM, r = 2.5 * MM;
    fm_stock *one = block(20 * MM, 12 * MM, 6 * MM, h);
    fm_stock *many = fm_stock_copy(one);
    fm_cyl a = vcyl(4 * MM, 6 * MM, 3 * MM, r);
    fm_cyl b = vcyl(16 * MM, 7 * MM, 3.5 * MM, r); // ramps up and sideways
    fm_stock_cut(one, &a, &b);
    int n = 400;
    fm_cyl p = a;
    for (int k = 1; k <= n; k++) {
        fm_cyl q = a;
        for (int i = 0; i < 3; i++)
            q.tip[i] = a.tip[i] + (b.tip[i] - a.tip[i]) * k / n;
        fm_stock_cut(many, &p, &q);
        p = q;
    }
    fm_stock_diff d;
    fm_error err = {0};
    assert_int_equal(fm_stock_compare(many, one, &d, NULL, &err), 0);
    for (int k = 0; k < 3; k++)
        assert_int_equal(d.topo[k], 0);
    assert_true(d.all.n > 0);
    assert_true(d.all.max_abs < 1e-12);
    assert_close(fm_stock_volume(many), fm_stock_volume(one), 1e-12, 0);
    // positions alone (no sweep) would leave ridges between them
    fm_stock *jumps = block(20 * MM, 12 * MM, 6 * MM, h);
    for (int k = 0; k <= 4; k++) {
        fm_cyl q = a;
        for (int i = 0; i < 3; i++)
            q.tip[i] = a.tip[i] + (b.tip[i] - a.tip[i]) * k / 4;
        fm_stock_cut(jumps, &q, &q);
    }
    assert_true(fm_stock_volume(jumps) > fm_stock_volume(one) + 1e-9);
    fm_stock_free(jumps);
    fm_stock_free(one);
    fm_stock_free(many);
}

// the floor of a cut: z-dexel ends exactly at the tip, for rays well
// inside the slot
static void test_floor_exact(void **state)
{
    (void)state;
    double h = 0.25 * MM, r = 3 * MM, zt = 6.123456789 * MM;
    fm_stock *s = block(30 * MM, 20 * MM, 10 * MM, h);
    fm_cyl a = vcyl(8 * MM, 9 * MM, zt, r);
    fm_cyl b = vcyl(22 * MM, 11 * MM, zt, r);
    fm_stock_cut(s, &a, &b);
    int checked = 0;
    for (int j = 0; j < s->n[1]; j++) {
        for (int i = 0; i < s->n[0]; i++) {
            double x = s->c[0][i], y = s->c[1][j];
            // distance to the tip's path
            double dx = 14 * MM, dy = 2 * MM;
            double t = ((x - 8 * MM) * dx + (y - 9 * MM) * dy) /
                       (dx * dx + dy * dy);
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            double ex = x - 8 * MM - t * dx, ey = y - 9 * MM - t * dy;
            double dist = sqrt(ex * ex + ey * ey);
            const fm_ray *rr = ray(s, 2, i, j);
            const double *v = fm_ray_cv(rr);
            assert_int_equal(rr->n, 1);
            if (dist < r - 1e-9) {
                assert_true(fabs(v[1] - zt) <= 1e-12);
                checked++;
            } else if (dist > r + 1e-9) {
                assert_true(v[1] == 10 * MM);
            }
            assert_true(v[0] == 0);
        }
    }
    assert_true(checked > 1000);
    fm_stock_free(s);
}

// a side wall at x = x0 -+ r: the x-dexel ends exact, by the planar path
// (motion across the axis) and by the general one (a ramp of 1e-13 m)
static void test_wall_exact(void **state)
{
    (void)state;
    double h = 0.25 * MM, r = 2.75 * MM, x0 = 11.1 * MM, zt = 4 * MM;
    for (int ramp = 0; ramp < 2; ramp++) {
        fm_stock *s = block(25 * MM, 20 * MM, 8 * MM, h);
        // a slot along y through the whole block
        fm_cyl a = vcyl(x0, -5 * MM, zt, r), b = vcyl(x0, 25 * MM, zt, r);
        b.tip[2] += ramp * 1e-13;
        fm_stock_cut(s, &a, &b);
        int checked = 0;
        for (int k = 0; k < s->n[2]; k++) {
            for (int j = 0; j < s->n[1]; j++) {
                const fm_ray *rr = ray(s, 0, j, k);
                const double *v = fm_ray_cv(rr);
                if (s->c[2][k] < zt) {
                    assert_int_equal(rr->n, 1);
                    continue;
                }
                assert_int_equal(rr->n, 2);
                assert_true(v[0] == 0 && v[3] == 25 * MM);
                assert_near(v[1], x0 - r, 1e-12);
                assert_near(v[2], x0 + r, 1e-12);
                checked++;
            }
        }
        assert_true(checked > 100);
        fm_stock_free(s);
    }
}

// the exact interval of every ray through tilted, moving cutters, checked
// against the distance to the swept solid
static void test_sweep_random(void **state)
{
    (void)state;
    uint64_t seed = 12345;
    double h = 0.5 * MM;
    int rays = 0, hits = 0;
    for (int trial = 0; trial < 8; trial++) {
        fm_stock *s = block(40 * MM, 40 * MM, 40 * MM, h);
        fm_cyl c;
        for (int k = 0; k < 3; k++) {
            c.tip[k] = fm_test_rand(&seed, 14 * MM, 26 * MM);
            c.axis[k] = fm_test_rand(&seed, -1, 1);
        }
        if (trial % 4 == 0)
            c.axis[0] = c.axis[1] = 0; // along z
        if (trial % 4 == 1)
            c.axis[2] = 0; // across z
        double n = sqrt(c.axis[0] * c.axis[0] + c.axis[1] * c.axis[1] +
                        c.axis[2] * c.axis[2]);
        for (int k = 0; k < 3; k++)
            c.axis[k] /= n;
        c.r = fm_test_rand(&seed, 1 * MM, 5 * MM);
        c.len = fm_test_rand(&seed, 3 * MM, 12 * MM);
        fm_cyl e = c;
        double D[3];
        for (int k = 0; k < 3; k++) {
            D[k] = trial % 3 == 2 ? 0 : fm_test_rand(&seed, -8 * MM, 8 * MM);
            e.tip[k] += D[k];
        }
        fm_stock_cut(s, &c, &e);
        for (int a = 0; a < 3; a++) {
            const fm_family *f = &s->fam[a];
            for (int iv = 0; iv < f->nv; iv += 4) {
                for (int iu = 0; iu < f->nu; iu += 4) {
                    const fm_ray *rr = ray(s, a, iu, iv);
                    const double *v = fm_ray_cv(rr);
                    double p[3];
                    p[f->u] = s->c[f->u][iu];
                    p[f->v] = s->c[f->v][iv];
                    rays++;
                    if (rr->n == 1) {
                        // missed: no point along the ray is in the sweep
                        assert_true(v[0] == 0 && v[1] == 40 * MM);
                        for (int m = 0; m <= 40; m++) {
                            p[a] = 40 * MM * m / 40;
                            assert_true(sweep_dist(&c, D, p) > 0);
                        }
                        continue;
                    }
                    assert_int_equal(rr->n, 2);
                    hits++;
                    double s0 = v[1], s1 = v[2];
                    p[a] = s0;
                    assert_true(sweep_dist(&c, D, p) < 1e-12);
                    p[a] = s1;
                    assert_true(sweep_dist(&c, D, p) < 1e-12);
                    p[a] = 0.5 * (s0 + s1);
                    assert_true(sweep_dist(&c, D, p) < 1e-12);
                    if (s1 - s0 > 0.5 * MM) {
                        p[a] = s0 - 1e-7;
                        assert_true(sweep_dist(&c, D, p) > 0);
                        p[a] = s1 + 1e-7;
                        assert_true(sweep_dist(&c, D, p) > 0);
                    }
                }
            }
        }
        fm_stock_free(s);
    }
    print_message("sweep: %d rays, %d hit\n", rays, hits);
    assert_true(hits > 300 && rays > hits);
}

/* how deep p lies inside the cylinder c (negative outside) */
static double cyl_depth(const fm_cyl *c, const double p[3])
{
    double q[3], t = 0, rho2 = 0;
    for (int k = 0; k < 3; k++) {
        q[k] = p[k] - c->tip[k];
        t += q[k] * c->axis[k];
    }
    for (int k = 0; k < 3; k++) {
        double e = q[k] - t * c->axis[k];
        rho2 += e * e;
    }
    return fmin(fmin(t, c->len - t), c->r - sqrt(rho2));
}

// a tool turning about its tip removes what the turning cylinder sweeps
// (the cut is within 1 um; the check samples 200 angles, so outside it
// allows the 4 um between neighbouring samples at the shank end)
static void test_axis_change(void **state)
{
    (void)state;
    double h = 0.25 * MM, th = 5 * M_PI / 180;
    fm_stock *s = block(30 * MM, 30 * MM, 30 * MM, h);
    fm_cyl a = {{15 * MM, 15 * MM, 8 * MM}, {0, 0, 1}, 2 * MM, 15 * MM};
    fm_cyl b = a;
    b.axis[0] = sin(th);
    b.axis[2] = cos(th);
    fm_stock_cut(s, &a, &b);
    double zero[3] = {0, 0, 0};
    int nin = 0, nout = 0;
    for (int k = 0; k < s->n[2]; k += 2) {
        for (int j = 0; j < s->n[1]; j += 2) {
            if (fabs(s->c[1][j] - 15 * MM) > 2.5 * MM)
                continue;
            const fm_ray *rr = ray(s, 0, j, k);
            const double *v = fm_ray_cv(rr);
            double p[3] = {0, s->c[1][j], s->c[2][k]};
            for (int m = 0; m < 100; m++) {
                p[0] = 5 * MM + 20 * MM * (m + 0.5) / 100;
                double dmin = INFINITY, dep = -INFINITY;
                for (int q = 0; q <= 200; q++) {
                    fm_cyl c = a;
                    c.axis[0] = sin(th * q / 200);
                    c.axis[2] = cos(th * q / 200);
                    dmin = fmin(dmin, cyl_dist(&c, zero, 0, p));
                    dep = fmax(dep, cyl_depth(&c, p));
                }
                int mat = 0;
                for (int n = 0; n < rr->n; n++)
                    mat |= p[0] >= v[2 * n] && p[0] <= v[2 * n + 1];
                if (dmin > 1e-5) {
                    if (!mat)
                        print_error("p %g %g %g dmin %g\n", p[0], p[1], p[2],
                                    dmin);
                    assert_true(mat);
                    nout++;
                }
                if (dep > 1.5e-6) {
                    if (mat) {
                        print_error("p %g %g %g dep %g:", p[0] / MM, p[1] / MM,
                                    p[2] / MM, dep);
                        for (int n = 0; n < 2 * rr->n; n++)
                            print_error(" %g", v[n] / MM);
                        print_error("\n");
                    }
                    assert_false(mat);
                    nin++;
                }
            }
        }
    }
    assert_true(nin > 500 && nout > 500);
    fm_stock_free(s);
}

//---- long sweeps ----

/* a . b */
static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* the stock s cut by c moving along D in n equal pieces (into a copy) */
static fm_stock *cut_pieces(const fm_stock *s, const fm_cyl *c,
                            const double D[3], int n)
{
    fm_stock *t = fm_stock_copy(s);
    assert_non_null(t);
    fm_cyl p = *c;
    for (int k = 1; k <= n; k++) {
        fm_cyl q = *c;
        for (int i = 0; i < 3; i++)
            q.tip[i] = c->tip[i] + D[i] * k / n;
        fm_stock_cut(t, &p, &q);
        p = q;
    }
    return t;
}

/* one sweep leaves every ray as the same sweep in 1 mm pieces does (the
 * union of the pieces is the same solid); returns the volume it removed */
static double check_one_vs_pieces(const fm_stock *s, const fm_cyl *c,
                                  const double D[3], const char *what)
{
    double L = sqrt(D[0] * D[0] + D[1] * D[1] + D[2] * D[2]);
    fm_stock *one = cut_pieces(s, c, D, 1);
    fm_stock *many = cut_pieces(s, c, D, (int)ceil(L / MM - 1e-9));
    fm_stock_diff d;
    fm_error err = {0};
    assert_int_equal(fm_stock_compare(one, many, &d, NULL, &err), 0);
    double v0 = fm_stock_volume(s), v1 = fm_stock_volume(one);
    double vp = fm_stock_volume(many);
    if (d.topo[0] + d.topo[1] + d.topo[2] || !(d.all.max_abs <= 1e-12) ||
        !(fabs(v1 - vp) <= 1e-12 * (v0 - vp)))
        print_error("%s: one sweep removed %.9g mm^3, pieces %.9g; rays "
                    "off by %.3g m, %d %d %d of other topology\n", what,
                    (v0 - v1) / 1e-9, (v0 - vp) / 1e-9, d.all.max_abs,
                    d.topo[0], d.topo[1], d.topo[2]);
    for (int k = 0; k < 3; k++)
        assert_int_equal(d.topo[k], 0);
    assert_true(d.all.n > 1000);
    assert_true(d.all.max_abs <= 1e-12);
    assert_true(fabs(v1 - vp) <= 1e-12 * (v0 - vp));
    fm_stock_free(one);
    fm_stock_free(many);
    return v0 - v1;
}

// the milling developer's pass (jobs/face-milling.yaml): a D10 tool in
// half immersion 2 mm deep along y over a 100 mm block, in one sweep of
// 10, 20 and 116 mm; the 116 mm sweep once removed 937.3 mm^3, not 1000
static void test_long_sweep_face(void **state)
{
    (void)state;
    double h = 0.1 * MM, r = 5 * MM, ap = 2 * MM;
    double lo[3] = {0, 0, -10 * MM}, hi[3] = {30 * MM, 100 * MM, 0};
    fm_error err = {0};
    fm_stock *s = fm_stock_block(lo, hi, h, &err);
    assert_non_null(s);
    fm_cyl c = {{0, -8 * MM, -2 * MM}, {0, 0, 1}, r, 20 * MM};
    double lens[3] = {10 * MM, 20 * MM, 116 * MM};
    for (int k = 0; k < 3; k++) {
        double D[3] = {0, lens[k], 0}, y1 = c.tip[1] + lens[k];
        double got = check_one_vs_pieces(s, &c, D, "face milling");
        if (y1 > hi[1] + r) {
            // every face is normal to a ray family or on cell faces: the
            // dexels hold a_p a_e L up to the rounding of the volume sums
            // (430000 rays; 3e-11 measured)
            assert_close(got, ap * r * hi[1], 1e-9, 0);
            continue;
        }
        // a 5 mm strip up to y1 and a quarter disc beyond it; only that
        // quarter cylinder is curved across the rays: half a spacing
        // along it bounds the error (measured: 2 % of that)
        double exact = ap * (r * y1 + M_PI * r * r / 4);
        double bound = h / 2 * (M_PI * r / 2) * ap;
        assert_near(got, exact, bound);
    }
    fm_stock_free(s);
}

// long single sweeps along x, y and a diagonal, with the axis vertical
// (a pocket), tilted by 20 deg, tilted in general and within 1e-7 rad of
// vertical (where 1 - w_z^2 and the side's chord cancel), equal the same
// sweep in 1 mm pieces ray by ray, and the analytic volume: the cutter's
// own plus its shadow on the plane across D times |D|
static void test_long_sweeps(void **state)
{
    (void)state;
    double h = 0.25 * MM, r = 3 * MM, len = 8 * MM, th = 20 * M_PI / 180;
    double axis[4][3] = {{0, 0, 1},
                         {sin(th), 0, cos(th)},
                         {0.3, -0.2, sqrt(1 - 0.13)},
                         {1e-7, 0, 1}};
    double dir[3][3] = {{1, 0, 0}, {0, 1, 0}, {M_SQRT1_2, M_SQRT1_2, 0}};
    double lens[3] = {10 * MM, 20 * MM, 116 * MM};
    for (int ax = 0; ax < 4; ax++) {
        for (int di = 0; di < 3; di++) {
            for (int li = 0; li < 3; li++) {
                double L = lens[li], D[3], lo[3], hi[3], blo[3] = {0};
                double bhi[3], wn = sqrt(axis[ax][0] * axis[ax][0] +
                                         axis[ax][1] * axis[ax][1] +
                                         axis[ax][2] * axis[ax][2]);
                fm_cyl c = {{0}, {0}, r, len};
                for (int k = 0; k < 3; k++) {
                    c.axis[k] = axis[ax][k] / wn;
                    D[k] = dir[di][k] * L;
                }
                // the sweep's box with the tip start at 0, then a block
                // 2 mm larger on every side (a multiple of h)
                for (int k = 0; k < 3; k++) {
                    double w = c.axis[k], ext = r * sqrt(1 - w * w);
                    lo[k] = fmin(0, len * w) - ext + fmin(0, D[k]);
                    hi[k] = fmax(0, len * w) + ext + fmax(0, D[k]);
                    c.tip[k] = 2 * MM - lo[k];
                    bhi[k] = h * ceil((hi[k] - lo[k] + 4 * MM) / h);
                }
                // the vertical tool sticks out of the block: a pocket
                // 3 mm deep, its floor on a cell face
                int pocket = ax == 0;
                if (pocket) {
                    c.tip[2] = 2 * MM;
                    bhi[2] = 5 * MM;
                }
                fm_error err = {0};
                fm_stock *s = fm_stock_block(blo, bhi, h, &err);
                assert_non_null(s);
                char what[64];
                snprintf(what, sizeof what, "axis %d dir %d L %.0f mm", ax,
                         di, L / MM);
                double got = check_one_vs_pieces(s, &c, D, what);
                double cs = fabs(dot(c.axis, dir[di]));
                double sn = sqrt(1 - cs * cs), l = pocket ? 3 * MM : len;
                double exact = M_PI * r * r * l +
                               L * (2 * r * l * sn + M_PI * r * r * cs);
                // the cut's surface (an ellipse's perimeter is below
                // 2 pi r): a quarter spacing across it bounds the error
                // of the mean of the three families (measured: 0.10 h S
                // for 45 deg walls, where the lattice resonates, else
                // below 0.01 h S)
                double S = pocket ? l * (2 * M_PI * r + 2 * L)
                                  : 2 * M_PI * r * (l + r) +
                                        L * (2 * l * sn + 2 * M_PI * r);
                if (!(fabs(got - exact) <= h * S / 4))
                    print_error("%s: removed %.6g mm^3, exact %.6g\n", what,
                                got / 1e-9, exact / 1e-9);
                assert_true(fabs(got - exact) <= h * S / 4);
                fm_stock_free(s);
            }
        }
    }
}

//---- queries ----

// a copy is independent of its original
static void test_copy_independent(void **state)
{
    (void)state;
    fm_stock *s = block(20 * MM, 20 * MM, 10 * MM, 0.5 * MM);
    // three parallel slots: x-rays get four intervals (heap storage)
    for (int k = 0; k < 3; k++) {
        fm_cyl a = vcyl((4 + 6 * k) * MM, -5 * MM, 5 * MM, 1.5 * MM);
        fm_cyl b = vcyl((4 + 6 * k) * MM, 25 * MM, 5 * MM, 1.5 * MM);
        fm_stock_cut(s, &a, &b);
    }
    assert_true(s->heap_bytes > 0);
    double v = fm_stock_volume(s);
    fm_stock *c = fm_stock_copy(s);
    assert_non_null(c);
    assert_close(fm_stock_volume(c), v, 1e-15, 0);
    assert_int_equal(fm_stock_bytes(c), fm_stock_bytes(s));
    fm_cyl a = vcyl(10 * MM, 10 * MM, 2 * MM, 4 * MM);
    fm_stock_cut(c, &a, &a);
    assert_close(fm_stock_volume(s), v, 1e-15, 0);
    assert_true(fm_stock_volume(c) < v - 1e-8);
    fm_stock_free(s);
    // the copy still works alone
    fm_stock_cut(c, &a, &a);
    assert_true(fm_stock_ok(c));
    fm_stock_free(c);
}

static void check_rays(const fm_stock *s);

// 1 if a and b hold the same intervals on every ray, bit for bit
static int same_rays(const fm_stock *a, const fm_stock *b)
{
    for (int f = 0; f < 3; f++) {
        const fm_family *fa = &a->fam[f], *fb = &b->fam[f];
        for (size_t k = 0; k < (size_t)fa->nu * fa->nv; k++) {
            const fm_ray *ra = fm_fam_ray(fa, k), *rb = fm_fam_ray(fb, k);
            if (ra->n != rb->n ||
                memcmp(fm_ray_cv(ra), fm_ray_cv(rb), 2 * ra->n * sizeof(double)))
                return 0;
        }
    }
    return 1;
}

// copies share their blocks until a cut writes: each behaves as a deep
// copy whatever is cut and freed in which order, and a fresh copy holds
// little of its own
static void test_copy_on_write(void **state)
{
    (void)state;
    fm_stock *s = block(20 * MM, 20 * MM, 10 * MM, 0.25 * MM);
    for (int k = 0; k < 3; k++) { // heap rays too
        fm_cyl a = vcyl((4 + 6 * k) * MM, -5 * MM, 5 * MM, 1.5 * MM);
        fm_cyl b = vcyl((4 + 6 * k) * MM, 25 * MM, 5 * MM, 1.5 * MM);
        fm_stock_cut(s, &a, &b);
    }
    fm_stock *ref = fm_stock_copy(s), *c1 = fm_stock_copy(s);
    assert_non_null(ref);
    assert_non_null(c1);
    fm_stock *c2 = fm_stock_copy(c1); // a copy of a copy
    assert_non_null(c2);
    size_t all = fm_stock_bytes(s);
    assert_int_equal(fm_stock_bytes(c2), all);
    assert_true(fm_stock_own_bytes(c2) < all / 20);
    assert_true(same_rays(c2, s));
    // a small cut on c1 un-shares a few blocks only; s and c2 keep theirs
    fm_cyl a = vcyl(10 * MM, 10 * MM, 2 * MM, 2 * MM);
    fm_stock_cut(c1, &a, &a);
    assert_true(fm_stock_own_bytes(c1) < all / 2);
    assert_true(fm_stock_own_bytes(c1) > fm_stock_own_bytes(c2));
    assert_true(same_rays(s, ref) && same_rays(c2, ref));
    assert_false(same_rays(c1, ref));
    // the same cut on s makes it equal to c1 again, and leaves ref alone
    fm_stock_cut(s, &a, &a);
    assert_true(same_rays(s, c1));
    assert_true(same_rays(c2, ref));
    // free the original first: the copies keep the blocks alive
    fm_stock_free(s);
    fm_cyl b = vcyl(4 * MM, 4 * MM, 3 * MM, 1 * MM);
    fm_stock_cut(c2, &b, &b);
    assert_false(same_rays(c2, ref));
    assert_true(fm_stock_ok(c1) && fm_stock_ok(c2));
    check_rays(c1);
    check_rays(c2);
    check_rays(ref);
    fm_stock_free(c1);
    fm_stock_free(ref);
    // the last holder alone owns everything it still uses
    assert_int_equal(fm_stock_own_bytes(c2), fm_stock_bytes(c2) +
                     sizeof(fm_rblock *) * (c2->fam[0].nblk +
                     c2->fam[1].nblk + c2->fam[2].nblk) +
                     sizeof(fm_rblock) * (c2->fam[0].nblk + c2->fam[1].nblk +
                     c2->fam[2].nblk) - sizeof(fm_ray) * (
                     (size_t)c2->fam[0].nu * c2->fam[0].nv +
                     (size_t)c2->fam[1].nu * c2->fam[1].nv +
                     (size_t)c2->fam[2].nu * c2->fam[2].nv));
    fm_stock_free(c2);
}

// inside and material_along on a block with a slot along y
static void test_queries(void **state)
{
    (void)state;
    double h = 0.2 * MM, r = 3 * MM, x0 = 12 * MM, zt = 5 * MM;
    fm_stock *s = block(30 * MM, 20 * MM, 10 * MM, h);
    fm_cyl a = vcyl(x0, -5 * MM, zt, r), b = vcyl(x0, 25 * MM, zt, r);
    fm_stock_cut(s, &a, &b);
    double in1[3] = {5 * MM, 10 * MM, 8 * MM}, out1[3] = {x0, 10 * MM, 7 * MM};
    double in2[3] = {x0, 10 * MM, zt - 0.01 * h}; // just under the floor
    double out2[3] = {x0, 10 * MM, zt + 0.01 * h};
    double wall_in[3] = {x0 - r - 0.01 * h, 10 * MM, 8 * MM};
    double wall_out[3] = {x0 - r + 0.01 * h, 10 * MM, 8 * MM};
    double far[3] = {-1 * MM, 10 * MM, 5 * MM};
    assert_true(fm_stock_inside(s, in1));
    assert_false(fm_stock_inside(s, out1));
    assert_true(fm_stock_inside(s, in2));
    assert_false(fm_stock_inside(s, out2));
    assert_true(fm_stock_inside(s, wall_in));
    assert_false(fm_stock_inside(s, wall_out));
    assert_false(fm_stock_inside(s, far));
    // along x at a ray: exact
    double px[3] = {-5 * MM, s->c[1][30], s->c[2][40]};
    double ex[3] = {1, 0, 0};
    assert_true(s->c[2][40] > zt);
    assert_close(fm_stock_material_along(s, px, ex, 50 * MM),
                 30 * MM - 2 * r, 1e-12, 0);
    // a part of it, backwards
    double pb[3] = {20 * MM, s->c[1][30], s->c[2][40]};
    double mx[3] = {-1, 0, 0};
    assert_close(fm_stock_material_along(s, pb, mx, 10 * MM),
                 20 * MM - (x0 + r), 1e-12, 0);
    // down through the floor at the slot centre: 5 mm, exact
    double pz[3] = {x0, 10 * MM, 12 * MM}, mz[3] = {0, 0, -1};
    assert_close(fm_stock_material_along(s, pz, mz, 20 * MM), zt, 1e-12, 0);
    // a diagonal in the xz plane above the floor, across the slot: the
    // chord through the block minus the slot, to a spacing
    double c45 = sqrt(0.5);
    double pd[3] = {2 * MM, 10 * MM, 5.5 * MM}, dd[3] = {c45, 0, c45};
    // from z 5.5 to z 10 (top): x from 2 to 6.5 mm, all material (slot
    // starts at x0 - r = 9): 4.5 mm * sqrt2
    assert_near(fm_stock_material_along(s, pd, dd, 20 * MM),
                 4.5 * MM * sqrt(2), 2 * h);
    double pe[3] = {6 * MM, 10 * MM, 7 * MM}, de[3] = {1, 0, 0};
    double de2[3] = {c45 * 1.0, c45 * 0.6, c45 * 0.8};
    // tilted out of a family: compare with a fine march of inside()
    double L = 20 * MM, sum = 0;
    for (int m = 0; m < 20000; m++) {
        double t = (m + 0.5) * L / 20000;
        double p[3] = {pe[0] + t * de2[0], pe[1] + t * de2[1],
                       pe[2] + t * de2[2]};
        sum += fm_stock_inside(s, p) ? L / 20000 : 0;
    }
    assert_near(fm_stock_material_along(s, pe, de2, L), sum, 2 * h);
    assert_close(fm_stock_material_along(s, pe, de, L),
                 (x0 - r - 6 * MM) + (26 * MM - x0 - r), 1e-12, 0);
    assert_true(fm_stock_material_along(s, pe, de, 0) == 0);
    double bad[3] = {NAN, 0, 0}, zero[3] = {0, 0, 0};
    assert_true(fm_stock_material_along(s, bad, de, L) == 0);
    assert_true(fm_stock_material_along(s, pe, bad, L) == 0);
    assert_true(fm_stock_material_along(s, pe, zero, L) == 0);
    assert_false(fm_stock_inside(s, bad));
    fm_stock_free(s);
}

//---- comparison ----

// a slot offset by delta in +x: +delta (left) on the +x-facing wall and
// -delta (overcut) on the -x-facing wall; a deeper floor: -dz on +z
static void test_compare_offset(void **state)
{
    (void)state;
    double h = 0.25 * MM, r = 3 * MM, x0 = 12 * MM, zt = 5 * MM;
    // delta moves the walls across the y-rays at x = 9.125 and 15.125 mm
    double delta = 0.15 * MM, dz = 0.02 * MM;
    fm_stock *ideal = block(30 * MM, 20 * MM, 10 * MM, h);
    fm_stock *act = fm_stock_copy(ideal);
    fm_cyl a = vcyl(x0, -5 * MM, zt, r), b = vcyl(x0, 25 * MM, zt, r);
    fm_stock_cut(ideal, &a, &b);
    a.tip[0] += delta, b.tip[0] += delta;
    a.tip[2] -= dz, b.tip[2] -= dz;
    fm_stock_cut(act, &a, &b);
    const char *dir = fm_test_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/dev.csv", dir);
    FILE *f = fopen(path, "w+");
    assert_non_null(f);
    fm_stock_diff d;
    fm_error err = {0};
    assert_int_equal(fm_stock_compare(act, ideal, &d, f, &err), 0);
    assert_near(d.face[1].max_abs, delta, 1e-9); // +x wall
    assert_near(d.face[0].max_abs, delta, 1e-9); // -x wall
    assert_true(d.face[1].mean > 0 && d.face[0].mean < 0);
    assert_true(d.face[5].mean < 0); // the floor, and a wall moved out
    assert_true(d.face[4].max_abs == 0); // the bottom of the block
    assert_int_equal(d.topo[0], 0);
    assert_int_equal(d.topo[2], 0);
    // every x-row above the floor deviates by exactly delta on both walls
    rewind(f);
    char line[256];
    int np = 0, nm = 0, nz = 0, nfloor = 0;
    double sx = 0;
    while (fgets(line, sizeof line, f)) {
        char ax;
        int i, j;
        double si, sa, dv;
        assert_int_equal(sscanf(line, "%c,%d,%d,%lg,%lg,%lg", &ax, &i, &j,
                                &si, &sa, &dv), 6);
        if (ax == 'z' && si > 1 * MM && si < 10 * MM && sa < 10 * MM) {
            assert_near(dv, -dz, 1e-12); // floor too deep: overcut
            nfloor++;
        }
        if (ax != 'x')
            continue;
        sx += fabs(dv);
        if (fabs(dv) < 1e-15) {
            nz++;
        } else if (dv > 0) {
            assert_near(dv, delta, 1e-9);
            assert_near(si, x0 - r, 1e-12);
            np++;
        } else {
            assert_near(dv, -delta, 1e-9);
            assert_near(si, x0 + r, 1e-12);
            nm++;
        }
    }
    fclose(f);
    remove(path);
    remove(dir);
    int rows = 0;
    for (int k = 0; k < ideal->n[2]; k++)
        rows += ideal->c[2][k] > zt - dz;
    rows *= ideal->n[1];
    assert_int_equal(np, rows);
    assert_int_equal(nm, rows);
    assert_true(nz > 0 && nfloor > 100);
    assert_close(d.sum_abs[0], sx, 1e-12, 0);
    assert_close(d.sum_abs[0], 2 * rows * delta, 1e-9, 0);
    // y-rays through the slot are gone in one and whole in the other:
    // counted, and weighed by their whole length
    assert_int_equal(d.topo[1], 2 * rows / ideal->n[1]);
    assert_close(d.sum_abs[1], 2 * rows / ideal->n[1] * 20 * MM, 1e-12, 0);
    // a different grid is an error
    fm_stock *other = block(30 * MM, 20 * MM, 10 * MM, 2 * h);
    assert_int_equal(fm_stock_compare(act, other, &d, NULL, &err), FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
    fm_stock_free(other);
    fm_stock_free(ideal);
    fm_stock_free(act);
}

//---- STL ----

typedef struct edge {
    float a[3], b[3];
} edge;

static int cmp_edge(const void *p, const void *q)
{
    return memcmp(p, q, sizeof(edge));
}

static uint32_t get_u32(const unsigned char *b)
{
    return b[0] | b[1] << 8 | b[2] << 16 | (uint32_t)b[3] << 24;
}

static float get_f32(const unsigned char *b)
{
    uint32_t u = get_u32(b);
    float x;
    memcpy(&x, &u, 4);
    return x;
}

/* how often edge k's value occurs in the sorted array e of ne edges */
static size_t edge_count(const edge *e, size_t ne, const edge *k)
{
    const edge *p = bsearch(k, e, ne, sizeof(edge), cmp_edge);
    if (!p)
        return 0;
    size_t i = (size_t)(p - e), lo = i, hi = i;
    while (lo > 0 && !cmp_edge(&e[lo - 1], k))
        lo--;
    while (hi + 1 < ne && !cmp_edge(&e[hi + 1], k))
        hi++;
    return hi - lo + 1;
}

/* parse a binary STL back: closed (strict: every directed edge a->b once
 * and b->a once, a manifold; else as many b->a as a->b, watertight) and
 * its enclosed volume */
static double stl_check(FILE *f, unsigned long *ntri, int strict)
{
    rewind(f);
    unsigned char head[84];
    assert_int_equal(fread(head, 1, 84, f), 84);
    uint32_t n = get_u32(head + 80);
    *ntri = n;
    if (n == 0) {
        assert_int_equal(fgetc(f), EOF);
        return 0;
    }
    edge *e = malloc(sizeof(edge) * 3 * (size_t)n);
    assert_non_null(e);
    double vol = 0;
    for (uint32_t t = 0; t < n; t++) {
        unsigned char b[50];
        assert_int_equal(fread(b, 1, 50, f), 50);
        float v[3][3];
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++)
                v[k][c] = get_f32(b + 12 + 12 * k + 4 * c);
        double x[3][3];
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++)
                x[k][c] = v[k][c];
        vol += (x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1]) -
                x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0]) +
                x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0])) / 6;
        for (int k = 0; k < 3; k++) {
            memcpy(e[3 * t + k].a, v[k], sizeof v[k]);
            memcpy(e[3 * t + k].b, v[(k + 1) % 3], sizeof v[k]);
        }
    }
    assert_int_equal(fgetc(f), EOF);
    size_t ne = 3 * (size_t)n;
    qsort(e, ne, sizeof(edge), cmp_edge);
    for (size_t k = 0; k < ne; k++) {
        edge r;
        memcpy(r.a, e[k].b, sizeof r.a);
        memcpy(r.b, e[k].a, sizeof r.b);
        if (strict) {
            assert_true(k + 1 == ne || cmp_edge(&e[k], &e[k + 1]) != 0);
            assert_int_equal(edge_count(e, ne, &r), 1);
        } else {
            assert_int_equal(edge_count(e, ne, &r),
                             edge_count(e, ne, &e[k]));
        }
    }
    free(e);
    return vol;
}

// the STL of a machined block is closed and holds the dexel volume
static void test_stl(void **state)
{
    (void)state;
    double h = 0.5 * MM, X = 20 * MM, Y = 15 * MM, Z = 8 * MM;
    fm_stock *s = block(X, Y, Z, h);
    FILE *f = tmpfile();
    assert_non_null(f);
    fm_error err = {0};
    unsigned long nt;
    assert_int_equal(fm_stock_write_stl(s, f, &err), 0);
    double v = stl_check(f, &nt, 1);
    // Surface Nets bevels the 12 edges of the block by about a spacing
    double edges = 4 * (X + Y + Z);
    assert_near(v, fm_stock_volume(s), edges * h * h);
    fclose(f);
    // a slot, a pocket and a tilted plunge
    fm_cyl a = vcyl(4 * MM, -2 * MM, 5 * MM, 2 * MM);
    fm_cyl b = vcyl(8 * MM, 18 * MM, 4 * MM, 2 * MM);
    fm_stock_cut(s, &a, &b);
    fm_cyl c = {{15 * MM, 7 * MM, 3 * MM}, {0.3, 0.2, 0.9}, 2.5 * MM, 20 * MM};
    fm_cyl d = c;
    d.tip[1] += 3 * MM;
    fm_stock_cut(s, &c, &d);
    f = tmpfile();
    assert_int_equal(fm_stock_write_stl(s, f, &err), 0);
    v = stl_check(f, &nt, 1);
    assert_true(nt > 1000);
    double outline = edges + 2 * (2 * M_PI * 2 * MM + 2 * 20 * MM) +
                     2 * (2 * M_PI * 2.5 * MM + 6 * MM);
    assert_near(v, fm_stock_volume(s), outline * h * h);
    fclose(f);
    // any stream, a pipe too: the count is known before the first byte
    FILE *p = popen("cat > /dev/null", "w");
    assert_non_null(p);
    assert_int_equal(fm_stock_write_stl(s, p, &err), 0);
    assert_int_equal(pclose(p), 0);
    // nothing left: a valid empty STL
    fm_cyl all = {{10 * MM, 7.5 * MM, -1 * MM}, {0, 0, 1}, 20 * MM, 20 * MM};
    fm_stock_cut(s, &all, &all);
    assert_true(fm_stock_volume(s) == 0);
    f = tmpfile();
    assert_int_equal(fm_stock_write_stl(s, f, &err), 0);
    assert_int_equal(ftell(f), 84);
    fclose(f);
    fm_stock_free(s);
}

// flat faces merge: a block's mesh costs triangles along its edges, not
// over its faces, and the merged mesh is the unmerged one's surface
static void test_mesh_merge(void **state)
{
    (void)state;
    double h = 0.25 * MM, X = 30 * MM, Y = 20 * MM, Z = 10 * MM;
    fm_stock *s = block(X, Y, Z, h);
    fm_mesh mesh;
    fm_error err = {0};
    assert_int_equal(fm_stock_mesh(s, NULL, 0, &mesh, &err), FM_OK);
    // one lattice quad per cell of each face (the faces' area / h^2)
    double faces = 2 * (X * Y + Y * Z + X * Z) / (h * h);
    assert_true(mesh.quads > 0.95 * faces && mesh.quads < 1.05 * faces);
    // all but a ring along the 12 edges merged, one patch per face (the
    // ring is about 2 quads per lattice step of edge: 35200 quads, 33304
    // merged, 5664 triangles against 70400 unmerged)
    assert_true(mesh.quads_merged > 0.9 * mesh.quads);
    assert_true(mesh.quads - mesh.quads_merged < 2.5 * 4 * (X + Y + Z) / h);
    assert_true(mesh.ntri < 0.1 * 2 * mesh.quads);
    assert_int_equal(mesh.patches, 6);
    // every merged triangle lies in a face plane of the block
    int off = 0;
    for (long k = 0; k < 3 * mesh.ntri; k++) {
        const float *p = mesh.pt[k];
        int on = 0;
        for (int a = 0; a < 3; a++) {
            double hi = a == 0 ? X : a == 1 ? Y : Z;
            on |= p[a] == 0.0f || p[a] == (float)hi;
        }
        off += !on;
    }
    // off a face: the bevel vertices of the 12 edges only
    assert_true(off < 3 * 2 * 4 * (X + Y + Z) / h * 3);
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(fm_mesh_write_stl(&mesh, f, "block", &err), FM_OK);
    unsigned long nt;
    double v = stl_check(f, &nt, 1);
    assert_int_equal(nt, mesh.ntri);
    assert_near(v, fm_stock_volume(s), 4 * (X + Y + Z) * h * h);
    fclose(f);
    fm_mesh_free(&mesh);
    fm_stock_free(s);
}

// the deviation field: a floor milled 20 um too deep reads -20 um on its
// vertices, the untouched faces 0; the .vtp holds it
static void test_mesh_deviation(void **state)
{
    (void)state;
    double h = 0.25 * MM, dz = 0.02 * MM;
    fm_stock *ideal = block(30 * MM, 20 * MM, 10 * MM, h);
    fm_stock *act = fm_stock_copy(ideal);
    fm_cyl a = vcyl(12 * MM, -5 * MM, 5 * MM, 3 * MM);
    fm_cyl b = vcyl(12 * MM, 25 * MM, 5 * MM, 3 * MM);
    fm_stock_cut(ideal, &a, &b);
    a.tip[2] -= dz, b.tip[2] -= dz;
    fm_stock_cut(act, &a, &b);
    fm_mesh mesh;
    fm_error err = {0};
    assert_int_equal(fm_stock_mesh(act, ideal, 1e-7, &mesh, &err), FM_OK);
    assert_non_null(mesh.dev);
    int floor = 0, untouched = 0, other = 0;
    double lo = INFINITY, hi = -INFINITY;
    for (long k = 0; k < 3 * mesh.ntri; k++) {
        double d = mesh.dev[k], z = mesh.pt[k][2];
        if (isnan(d))
            continue;
        lo = fmin(lo, d), hi = fmax(hi, d);
        if (fabs(z - (5 * MM - dz)) < 1e-9 && fabs(d + dz) < 1e-9)
            floor++;
        else if (d == 0)
            untouched++;
        else
            other++;
    }
    assert_true(floor > 10 && untouched > 100);
    assert_near(lo, -dz, 1e-9);
    assert_true(hi <= 1e-7);
    // a tolerance above the offset reads it as no deviation at all
    fm_mesh coarse;
    assert_int_equal(fm_stock_mesh(act, ideal, 1.0 * MM, &coarse, &err), FM_OK);
    for (long k = 0; k < 3 * coarse.ntri; k++)
        assert_true(coarse.dev[k] == 0 || isnan(coarse.dev[k]));
    fm_mesh_free(&coarse);
    // the .vtp: points welded, the counts in the header
    FILE *f = tmpfile();
    assert_non_null(f);
    long np = 0;
    assert_int_equal(fm_mesh_write_vtp(&mesh, f, &np, &err), FM_OK);
    assert_true(np > 0 && np < 3 * mesh.ntri);
    rewind(f);
    char line[512], want[128];
    snprintf(want, sizeof want, "NumberOfPoints=\"%ld\"", np);
    int seen = 0;
    while (fgets(line, sizeof line, f))
        seen |= strstr(line, want) != NULL;
    assert_true(seen);
    fclose(f);
    // another grid is refused
    fm_stock *other_grid = block(30 * MM, 20 * MM, 10 * MM, 2 * h);
    fm_mesh bad;
    assert_int_equal(fm_stock_mesh(act, other_grid, 0, &bad, &err),
                     FM_BADINPUT);
    fm_stock_free(other_grid);
    fm_mesh_free(&mesh);
    fm_stock_free(act);
    fm_stock_free(ideal);
}

/* the rays hold sorted, disjoint, non-empty intervals inside the block */
static void check_rays(const fm_stock *s)
{
    for (int a = 0; a < 3; a++) {
        const fm_family *f = &s->fam[a];
        for (size_t k = 0; k < (size_t)f->nu * f->nv; k++) {
            const fm_ray *r = fm_fam_ray(f, k);
            const double *v = fm_ray_cv(r);
            assert_true(r->n >= 0 && (r->cap == 0) == (r->n <= FM_RAY_INLINE));
            for (int m = 0; m < r->n; m++) {
                assert_true(v[2 * m + 1] - v[2 * m] > FM_STOCK_EPS);
                assert_true(v[2 * m] >= s->lo[a] && v[2 * m + 1] <= s->hi[a]);
                if (m > 0)
                    assert_true(v[2 * m] > v[2 * m - 1]);
            }
        }
    }
}

// random 5-axis moves: the intervals stay well formed, the volume only
// falls, a copy compares equal, and the surface stays watertight
static void test_random_moves(void **state)
{
    (void)state;
    uint64_t seed = 777;
    fm_stock *s = block(20 * MM, 16 * MM, 12 * MM, 0.4 * MM);
    double v = fm_stock_volume(s);
    fm_cyl c = {{10 * MM, 8 * MM, 9 * MM}, {0, 0, 1}, 1.5 * MM, 10 * MM};
    for (int k = 0; k < 60; k++) {
        fm_cyl d = c;
        for (int i = 0; i < 3; i++) {
            d.tip[i] += fm_test_rand(&seed, -3 * MM, 3 * MM);
            d.axis[i] += fm_test_rand(&seed, -0.05, 0.05);
        }
        d.tip[2] = fmin(fmax(d.tip[2], 3 * MM), 14 * MM);
        d.r = c.r = fm_test_rand(&seed, 0.8 * MM, 2.5 * MM);
        fm_stock_cut(s, &c, &d);
        double vn = fm_stock_volume(s);
        assert_true(vn <= v + 1e-18);
        v = vn;
        c = d;
    }
    assert_true(fm_stock_ok(s));
    check_rays(s);
    assert_true(v < 0.9 * 20 * 16 * 12 * 1e-9);
    fm_stock *t = fm_stock_copy(s);
    fm_stock_diff d;
    fm_error err = {0};
    assert_int_equal(fm_stock_compare(t, s, &d, NULL, &err), 0);
    assert_true(d.all.max_abs == 0 && d.sum_abs[0] + d.sum_abs[1] +
                                          d.sum_abs[2] == 0);
    fm_stock_free(t);
    FILE *f = tmpfile();
    unsigned long nt;
    assert_int_equal(fm_stock_write_stl(s, f, &err), 0);
    stl_check(f, &nt, 0);
    assert_true(nt > 100);
    fclose(f);
    fm_stock_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_block_volume),
        cmocka_unit_test(test_copy_on_write),
        cmocka_unit_test(test_bad_sizes),
        cmocka_unit_test(test_slot_volume),
        cmocka_unit_test(test_steps_equal_one),
        cmocka_unit_test(test_floor_exact),
        cmocka_unit_test(test_wall_exact),
        cmocka_unit_test(test_sweep_random),
        cmocka_unit_test(test_axis_change),
        cmocka_unit_test(test_long_sweep_face),
        cmocka_unit_test(test_long_sweeps),
        cmocka_unit_test(test_copy_independent),
        cmocka_unit_test(test_queries),
        cmocka_unit_test(test_compare_offset),
        cmocka_unit_test(test_stl),
        cmocka_unit_test(test_mesh_merge),
        cmocka_unit_test(test_mesh_deviation),
        cmocka_unit_test(test_random_moves),
    };
    // FM_TEST_FILTER=test_stl runs one test (cmocka wildcards)
    if (getenv("FM_TEST_FILTER"))
        cmocka_set_test_filter(getenv("FM_TEST_FILTER"));
    return cmocka_run_group_tests(tests, NULL, NULL);
}

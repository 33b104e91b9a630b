/* test_cutforce.c: milling forces against closed-form solutions.
 *
 * Frame of Altintas (Manufacturing Automation, ch. 2): feed along +x,
 * cutter turning clockwise seen from the spindle (M3), immersion angle phi
 * measured clockwise from +y, so the edge of a tooth at phi points along
 * (sin phi, cos phi, 0) and the chip is h = c sin(phi).  The tool pose
 * puts tooth 0 there at spindle angle phi: x_t = +y, y_t = -x, z_t = +z.
 * Per unit axial length the force on the tool is
 *     fx = -(Ktc h + Kte) cos phi - (Krc h + Kre) sin phi
 *     fy =  (Ktc h + Kte) sin phi - (Krc h + Kre) cos phi
 *     fz = -(Kac h + Kae)               (the axis points to the shank)
 * and G below is its antiderivative in phi.  Averages over a revolution:
 * (N a / 2pi) [G]_{phi_st}^{phi_ex}; instantaneous helical forces: for
 * tooth j, z in [0, a] maps to phi_j - k_beta z, so the force is
 * (1 / k_beta) [G] over the engaged part of [phi_j - k_beta a, phi_j].
 *
 * M4 (counter-clockwise) is checked on the mirror image of the same cut in
 * the plane y = 0: stock, tool frame and spindle mirrored, the forces of
 * the closed forms come back with F_y negated (and the moment, a
 * pseudovector, with M_x and M_z negated).  The moment about the tip,
 * sum of r x dF with r = z axis + R u over the slices, is checked against
 * the hand integral of a straight-flute cutter (lever arm ap/2 along the
 * axis, R along the edge) and, with a helix, against quadrature over z.
 */
#include "fmtest.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mill/mill.h"

//---- the closed forms ----

typedef struct coefs {
    double kc[3], ke[3]; /* SI */
    double c;            /* feed per tooth, m */
} coefs;

// antiderivative in phi of the force per unit axial length
static void G(const coefs *k, double p, double g[3])
{
    double c = k->c, s = sin(p), co = cos(p);
    double ss = p / 2 - sin(2 * p) / 4; /* int sin^2 */
    double sc = s * s / 2;              /* int sin cos */
    g[0] = -k->kc[0] * c * sc - k->ke[0] * s - k->kc[1] * c * ss +
           k->ke[1] * co;
    g[1] = k->kc[0] * c * ss - k->ke[0] * co - k->kc[1] * c * sc -
           k->ke[1] * s;
    g[2] = k->kc[2] * c * co - k->ke[2] * p;
}

typedef struct chip_geom chip_geom;
static void seg_force(const coefs *k, const chip_geom *g, double p0,
                      double p1, double F[3]);

// mean force over a revolution with the whole depth a engaged
static void mean_force(const coefs *k, const chip_geom *g, int N, double a,
                       double st, double ex, double F[3])
{
    seg_force(k, g, st, ex, F);
    for (int i = 0; i < 3; i++)
        F[i] *= N * a / (2 * M_PI);
}

// instantaneous force at spindle angle phi with helix constant kb
static void inst_force(const coefs *k, const chip_geom *g, int N, double a,
                       double kb, double st, double ex, double phi,
                       double F[3])
{
    memset(F, 0, 3 * sizeof *F);
    for (int j = 0; j < N; j++) {
        double hi = phi + j * 2 * M_PI / N, lo = hi - kb * a;
        // engaged windows [st, ex] + 2 pi m overlapping [lo, hi]
        for (long m = (long)floor((lo - ex) / (2 * M_PI));
             st + 2 * M_PI * m <= hi; m++) {
            double w0 = fmax(lo, st + 2 * M_PI * m);
            double w1 = fmin(hi, ex + 2 * M_PI * m);
            if (w1 <= w0)
                continue;
            double d[3];
            seg_force(k, g, w0 - 2 * M_PI * m, w1 - 2 * M_PI * m, d);
            for (int i = 0; i < 3; i++)
                F[i] += d[i] / kb;
        }
    }
}

/* The closed forms take h = c sin(phi) over the whole arc.  In partial
 * immersion the true chip near the free face y = yf (the uncut block side)
 * is cut short by that face: along the edge's radius, material reaches
 * only (R cos phi - yf) / cos phi.  The simulation follows the geometry,
 * so partial immersions are checked against the same integrals done by
 * quadrature with that limit (the closed form differs by order f_z / R,
 * printed). */
typedef struct chip_geom {
    double R, yf;
    int face; /* 0: no free face in the arc (half immersion, slotting) */
} chip_geom;

// force per unit axial length at phi
static void f_unit(const coefs *k, const chip_geom *g, double p, double f[3])
{
    double s = sin(p), co = cos(p), h = k->c * s;
    if (g->face && fabs(co) > 1e-12)
        h = fmin(h, fmax(0, (g->R * co - g->yf) / co));
    double ft = k->kc[0] * h + k->ke[0], fr = k->kc[1] * h + k->ke[1];
    f[0] = -ft * co - fr * s;
    f[1] = ft * s - fr * co;
    f[2] = -(k->kc[2] * h + k->ke[2]);
}

// int_{p0}^{p1} f dphi: the closed form, or Simpson with the chip limit
static void seg_force(const coefs *k, const chip_geom *g, double p0,
                      double p1, double F[3])
{
    if (!g->face) {
        double g0[3], g1[3];
        G(k, p0, g0);
        G(k, p1, g1);
        for (int i = 0; i < 3; i++)
            F[i] = g1[i] - g0[i];
        return;
    }
    int n = 4000;
    double hstep = (p1 - p0) / n;
    memset(F, 0, 3 * sizeof *F);
    for (int i = 0; i <= n; i++) {
        double w = i == 0 || i == n ? 1 : i % 2 ? 4 : 2, f[3];
        f_unit(k, g, p0 + i * hstep, f);
        for (int c = 0; c < 3; c++)
            F[c] += w * f[c] * hstep / 3;
    }
}

//---- the simulated cut ----

typedef struct scenario {
    int teeth;
    double helix_deg, feed_mm, ap_mm, ae_mm;
    int down;        /* 1 down milling, 0 up milling (ae = D: slotting) */
    double step_deg;
    double dz_mm;
    int dir;         /* -1 or 0: M3; +1: M4, the mirror image in y */
} scenario;

static const double D = 10e-3;

// Al7075 of models/materials/al7075.yaml, per dz, SI
static void al7075(fm_material *m)
{
    memset(m, 0, sizeof *m);
    double kc[3] = {796e6, 168.8e6, 222e6}, ke[3] = {27.7e3, 30.8e3, 1.4e3};
    memcpy(m->kc, kc, sizeof kc);
    memcpy(m->ke, ke, sizeof ke);
}

static void engagement(const scenario *sc, double *st, double *ex,
                       chip_geom *g)
{
    double R = D / 2, ae = sc->ae_mm * 1e-3, w = acos((R - ae) / R);
    g->R = R;
    g->face = fabs(ae - R) > 1e-12 && ae < D;
    g->yf = sc->down ? -R + ae : R - ae;
    if (sc->ae_mm * 1e-3 >= D) {
        *st = 0;
        *ex = M_PI;
    } else if (sc->down) {
        *st = M_PI - w;
        *ex = M_PI;
    } else {
        *st = 0;
        *ex = w;
    }
}

/* Run a straight cut along +x in a block that was already machined up to
 * x = 15 mm (pre-cut along the nominal sweep, so steady state comes after
 * one tooth pass), for settle + count steps; F[step][3] of the last count
 * steps, their moments about the tip M[step][3] (M may be NULL), and their
 * spindle angles.  An M4 run is the mirror image in y of the M3 one; its
 * outputs are mirrored back (F_y, M_x, M_z negated), so that they compare
 * with the M3 closed forms. */
static void run_cut(const scenario *sc, int settle, int count, double *F,
                    double *M, double *phis)
{
    const double R = D / 2, ap = sc->ap_mm * 1e-3, ae = sc->ae_mm * 1e-3;
    const double W = 2e-3, x1 = 15e-3;
    double lo[3] = {0, 0, -1e-3}, hi[3] = {40e-3, 0, ap};
    if (ae >= D) {
        lo[1] = -R - W;
        hi[1] = R + W;
    } else if (sc->down) {
        lo[1] = -R - W;
        hi[1] = -R + ae;
    } else {
        lo[1] = R - ae;
        hi[1] = R + W;
    }
    int m4 = sc->dir == 1;
    if (m4) {
        double l = lo[1];
        lo[1] = -hi[1];
        hi[1] = -l;
    }
    fm_error err = {0};
    fm_stock *st = fm_stock_block(lo, hi, 0.1e-3, &err);
    assert_non_null(st);
    for (double x = -R - 2e-3; x < x1 - 1e-9; x += 1e-3) {
        fm_cyl a = {{x, 0, 0}, {0, 0, 1}, R, 10e-3}, b = a;
        b.tip[0] = fmin(x + 1e-3, x1);
        fm_stock_cut(st, &a, &b);
    }
    fm_mill_cfg cfg;
    fm_mill_cfg_defaults(&cfg);
    cfg.tool = (fm_tool){D, sc->helix_deg * M_PI / 180, 10e-3, sc->teeth};
    al7075(&cfg.mat);
    cfg.dir = m4 ? 1 : -1;
    cfg.dz = sc->dz_mm * 1e-3;
    fm_mill *m = fm_mill_new(&cfg, st, &err);
    assert_non_null(m);
    double step = sc->step_deg * M_PI / 180;
    double adv = sc->feed_mm * 1e-3 * sc->teeth / (2 * M_PI); /* m per rad */
    for (int i = 0; i < settle + count; i++) {
        double phi = i * step;
        // M3: x_t = +y, y_t = -x, so that tooth 0 points along
        // (sin phi, cos phi, 0); M4: x_t = -y, y_t = +x, its mirror image
        double pose[12] = {x1 + adv * phi, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 1};
        if (m4) {
            pose[4] = 1;
            pose[6] = -1;
        }
        fm_mill_out o;
        fm_mill_step(m, pose, phi, &o);
        if (m4) {
            o.force[1] = -o.force[1];
            o.moment[0] = -o.moment[0];
            o.moment[2] = -o.moment[2];
        }
        if (i >= settle) {
            memcpy(F + 3 * (i - settle), o.force, sizeof o.force);
            if (M)
                memcpy(M + 3 * (i - settle), o.moment, sizeof o.moment);
            phis[i - settle] = phi;
        }
    }
    fm_mill_free(m);
    fm_stock_free(st);
}

static coefs coefs_of(const scenario *sc)
{
    fm_material m;
    al7075(&m);
    coefs k;
    memcpy(k.kc, m.kc, sizeof k.kc);
    memcpy(k.ke, m.ke, sizeof k.ke);
    k.c = sc->feed_mm * 1e-3;
    return k;
}

//---- averages over whole revolutions ----

static void check_mean(const scenario *sc)
{
    int per_rev = (int)lround(360 / sc->step_deg), revs = 3;
    int n = per_rev * revs;
    double *F = malloc(sizeof *F * 3 * n), *phis = malloc(sizeof *phis * n);
    run_cut(sc, per_rev, n, F, NULL, phis);
    double sim[3] = {0, 0, 0}, ref[3], cf[3], st, ex;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            sim[k] += F[3 * i + k] / n;
    coefs c = coefs_of(sc);
    chip_geom g, none;
    engagement(sc, &st, &ex, &g);
    none = g;
    none.face = 0;
    mean_force(&c, &g, sc->teeth, sc->ap_mm * 1e-3, st, ex, ref);
    mean_force(&c, &none, sc->teeth, sc->ap_mm * 1e-3, st, ex, cf);
    double scale = sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
    print_message("%s N=%d beta=%g fz=%g ae=%g %s dz=%g: mean F sim (%.3f "
                  "%.3f %.3f) %s (%.3f %.3f %.3f), closed form (%.3f %.3f "
                  "%.3f) N\n", sc->dir == 1 ? "M4" : "M3", sc->teeth,
                  sc->helix_deg, sc->feed_mm, sc->ae_mm,
                  sc->down ? "down" : "up", sc->dz_mm, sim[0], sim[1], sim[2],
                  g.face ? "face-limited chip" : "reference", ref[0],
                  ref[1], ref[2], cf[0], cf[1], cf[2]);
    // 1% of each component, or of the resultant for a component near 0
    for (int k = 0; k < 3; k++)
        assert_close(sim[k], ref[k], 0.01, 0.05 * scale);
    free(F);
    free(phis);
}

static void test_mean_down(void **state)
{
    (void)state;
    scenario s[] = {{2, 30, 0.13, 2, 5, 1, 1, 0.10, -1},
                    {2, 30, 0.05, 2, 2, 1, 1, 0.05, -1},
                    {3, 45, 0.20, 3, 3, 1, 1, 0.05, -1},
                    {4, 0, 0.10, 2, 5, 1, 0.1, 0.05, -1}};
    for (size_t i = 0; i < sizeof s / sizeof *s; i++)
        check_mean(&s[i]);
}

static void test_mean_up(void **state)
{
    (void)state;
    scenario s[] = {{2, 30, 0.13, 2, 5, 0, 1, 0.10, -1},
                    {3, 45, 0.08, 3, 2.5, 0, 1, 0.05, -1},
                    {2, 0, 0.20, 2, 1, 0, 0.1, 0.05, -1}};
    for (size_t i = 0; i < sizeof s / sizeof *s; i++)
        check_mean(&s[i]);
}

static void test_mean_slot(void **state)
{
    (void)state;
    scenario s[] = {{2, 30, 0.10, 2, 10, 1, 1, 0.10, -1},
                    {4, 40, 0.05, 1, 10, 1, 1, 0.05, -1}};
    for (size_t i = 0; i < sizeof s / sizeof *s; i++)
        check_mean(&s[i]);
}

//---- instantaneous helical forces ----

// every step of one revolution: |F_sim - F_exact| <= 1% of the peak
static void check_inst(const scenario *sc)
{
    int per_rev = (int)lround(360 / sc->step_deg);
    double *F = malloc(sizeof *F * 3 * per_rev);
    double *phis = malloc(sizeof *phis * per_rev);
    run_cut(sc, per_rev, per_rev, F, NULL, phis);
    coefs c = coefs_of(sc);
    double st, ex, kb = 2 * tan(sc->helix_deg * M_PI / 180) / D;
    chip_geom g;
    engagement(sc, &st, &ex, &g);
    double peak = 0, worst = 0;
    double (*ref)[3] = malloc(sizeof *ref * per_rev);
    for (int i = 0; i < per_rev; i++) {
        inst_force(&c, &g, sc->teeth, sc->ap_mm * 1e-3, kb, st, ex, phis[i],
                   ref[i]);
        peak = fmax(peak, sqrt(ref[i][0] * ref[i][0] +
                               ref[i][1] * ref[i][1] +
                               ref[i][2] * ref[i][2]));
    }
    for (int i = 0; i < per_rev; i++) {
        double d0 = F[3 * i] - ref[i][0], d1 = F[3 * i + 1] - ref[i][1],
               d2 = F[3 * i + 2] - ref[i][2];
        worst = fmax(worst, sqrt(d0 * d0 + d1 * d1 + d2 * d2));
    }
    print_message("%s N=%d beta=%g fz=%g ae=%g %s dz=%g: peak %.2f N, worst "
                  "instantaneous error %.3f N (%.2f%%)\n",
                  sc->dir == 1 ? "M4" : "M3", sc->teeth,
                  sc->helix_deg, sc->feed_mm, sc->ae_mm,
                  sc->down ? "down" : "up", sc->dz_mm, peak, worst,
                  100 * worst / peak);
    assert_true(worst <= 0.01 * peak);
    free(ref);
    free(F);
    free(phis);
}

static void test_instantaneous(void **state)
{
    (void)state;
    // dz 0.05 mm, and the default 0.1 mm
    scenario s[] = {{2, 30, 0.13, 2, 5, 1, 1, 0.05, -1},
                    {2, 30, 0.13, 2, 5, 0, 1, 0.05, -1},
                    {3, 45, 0.10, 3, 10, 1, 1, 0.05, -1},
                    {4, 20, 0.08, 2, 2, 1, 1, 0.05, -1},
                    {2, 30, 0.13, 2, 5, 1, 1, 0.10, -1},
                    {2, 30, 0.13, 2, 5, 0, 1, 0.10, -1},
                    {3, 45, 0.10, 3, 10, 1, 1, 0.10, -1},
                    {4, 20, 0.08, 2, 2, 1, 1, 0.10, -1}};
    for (size_t i = 0; i < sizeof s / sizeof *s; i++)
        check_inst(&s[i]);
}

//---- M4: the mirror image ----

// the spindle turning the other way: means and every step of a revolution
// against the mirrored closed forms (the tangential force follows dir)
static void test_m4(void **state)
{
    (void)state;
    scenario mean[] = {{2, 30, 0.13, 2, 5, 1, 1, 0.10, 1},
                       {3, 45, 0.08, 3, 2.5, 0, 1, 0.05, 1},
                       {2, 30, 0.10, 2, 10, 1, 1, 0.10, 1}};
    for (size_t i = 0; i < sizeof mean / sizeof *mean; i++)
        check_mean(&mean[i]);
    scenario inst[] = {{2, 30, 0.13, 2, 5, 1, 1, 0.05, 1},
                       {2, 30, 0.13, 2, 5, 0, 1, 0.10, 1},
                       {3, 45, 0.10, 3, 10, 1, 1, 0.10, 1}};
    for (size_t i = 0; i < sizeof inst / sizeof *inst; i++)
        check_inst(&inst[i]);
}

//---- the moment about the tip ----

// r x f
static void moment_of(const double r[3], const double f[3], double m[3])
{
    m[0] = r[1] * f[2] - r[2] * f[1];
    m[1] = r[2] * f[0] - r[0] * f[2];
    m[2] = r[0] * f[1] - r[1] * f[0];
}

// p in [0, 2 pi)
static double wrap(double p)
{
    p = fmod(p, 2 * M_PI);
    return p < 0 ? p + 2 * M_PI : p;
}

/* Straight flutes (k_beta = 0), by hand: every slice of tooth j has the
 * same angle p_j and force per length f(p_j), so over the depth a the
 * tooth carries F_j = a f(p_j) at the mean height a/2 and at the radius R
 * along its edge u_j = (sin p_j, cos p_j, 0):
 *     M = sum_j ((a/2) e_z + R u_j) x F_j
 * (int_0^a z dz = a^2 / 2). */
static void straight_moment(const coefs *k, const chip_geom *g, int N,
                            double a, double st, double ex, double phi,
                            double M[3])
{
    memset(M, 0, 3 * sizeof *M);
    for (int j = 0; j < N; j++) {
        double p = wrap(phi + j * 2 * M_PI / N), f[3], m[3];
        if (p < st || p > ex)
            continue;
        f_unit(k, g, p, f);
        for (int c = 0; c < 3; c++)
            f[c] *= a;
        double r[3] = {g->R * sin(p), g->R * cos(p), a / 2};
        moment_of(r, f, m);
        for (int c = 0; c < 3; c++)
            M[c] += m[c];
    }
}

// any helix: the same sum over z by the midpoint rule, the slice at z of
// tooth j at angle phi_j - k_beta z, its edge at z e_z + R u
static void helix_moment(const coefs *k, const chip_geom *g, int N, double a,
                         double kb, double st, double ex, double phi,
                         double M[3])
{
    const int n = 4000;
    memset(M, 0, 3 * sizeof *M);
    for (int j = 0; j < N; j++)
        for (int i = 0; i < n; i++) {
            double z = (i + 0.5) * a / n, f[3], m[3];
            double p = wrap(phi + j * 2 * M_PI / N - kb * z);
            if (p < st || p > ex)
                continue;
            f_unit(k, g, p, f);
            double r[3] = {g->R * sin(p), g->R * cos(p), z};
            moment_of(r, f, m);
            for (int c = 0; c < 3; c++)
                M[c] += m[c] * a / n;
        }
}

// every step of one revolution: |M_sim - M_exact| <= 1% of the peak; for
// straight flutes the steps where a tooth is within 1.5 steps of entry or
// exit are left out (the whole edge enters at once: the force jumps)
static void check_moment(const scenario *sc)
{
    int per_rev = (int)lround(360 / sc->step_deg);
    double *F = malloc(sizeof *F * 3 * per_rev);
    double *M = malloc(sizeof *M * 3 * per_rev);
    double *phis = malloc(sizeof *phis * per_rev);
    run_cut(sc, per_rev, per_rev, F, M, phis);
    coefs c = coefs_of(sc);
    double st, ex, kb = 2 * tan(sc->helix_deg * M_PI / 180) / D;
    double a = sc->ap_mm * 1e-3, step = sc->step_deg * M_PI / 180;
    chip_geom g;
    engagement(sc, &st, &ex, &g);
    double peak = 0, worst = 0, arm = 0;
    int used = 0;
    for (int i = 0; i < per_rev; i++) {
        double ref[3];
        if (kb == 0) {
            int near = 0;
            for (int j = 0; j < sc->teeth; j++) {
                double p = wrap(phis[i] + j * 2 * M_PI / sc->teeth);
                near |= fabs(p - st) < 1.5 * step || fabs(p - ex) < 1.5 * step;
            }
            if (near)
                continue;
            straight_moment(&c, &g, sc->teeth, a, st, ex, phis[i], ref);
            // the two hand integrals agree where the quadrature applies
            double q[3];
            helix_moment(&c, &g, sc->teeth, a, 0, st, ex, phis[i], q);
            for (int k = 0; k < 3; k++)
                assert_close(q[k], ref[k], 1e-9, 1e-9);
        } else {
            helix_moment(&c, &g, sc->teeth, a, kb, st, ex, phis[i], ref);
        }
        used++;
        double d = 0, r = 0;
        for (int k = 0; k < 3; k++) {
            d += (M[3 * i + k] - ref[k]) * (M[3 * i + k] - ref[k]);
            r += ref[k] * ref[k];
        }
        worst = fmax(worst, sqrt(d));
        peak = fmax(peak, sqrt(r));
        // the part of the moment the axial lever arm makes: z e_z x F
        arm = fmax(arm, fabs(ref[0]) + fabs(ref[1]));
    }
    print_message("%s N=%d beta=%g ap=%g ae=%g %s: moment about the tip: "
                  "peak %.4f N m (x, y up to %.4f), worst error %.5f N m "
                  "(%.2f%%) over %d steps\n", sc->dir == 1 ? "M4" : "M3",
                  sc->teeth, sc->helix_deg, sc->ap_mm, sc->ae_mm,
                  sc->down ? "down" : "up", peak, arm, worst,
                  100 * worst / peak, used);
    assert_true(used > per_rev / 2);
    assert_true(arm > 0.2 * peak); // both lever arms matter here
    assert_true(worst <= 0.01 * peak);
    free(F);
    free(M);
    free(phis);
}

static void test_moment(void **state)
{
    (void)state;
    // straight flutes: half immersion (no free face in the arc), M3, M4;
    // helical: slotting, M3 and M4
    scenario s[] = {{2, 0, 0.10, 6, 5, 1, 1, 0.10, -1},
                    {2, 0, 0.10, 6, 5, 1, 1, 0.10, 1},
                    {3, 30, 0.10, 4, 10, 1, 1, 0.10, -1},
                    {3, 30, 0.10, 4, 10, 1, 1, 0.10, 1}};
    for (size_t i = 0; i < sizeof s / sizeof *s; i++)
        check_moment(&s[i]);
}

//---- a vibrating tool: the regenerative chip ----

/* Slotting while the tool vibrates along the feed, v(t) = a sin(w t), as
 * a flexible robot would: the chip of a tooth at angle psi is
 *     h = (f_z + dv) sin(psi),  dv = v(t) - v(t - T),
 * T the tooth period (the previous tooth swept psi exactly T earlier):
 * +-50% here, and h > 0 on (0, pi) still.  (Across the feed a vibration
 * moves the zeros of h off the walls, where a tooth inside the previous
 * envelope leaves an older surface to the next: multiple regeneration,
 * which the model keeps and no closed form does; the edge force, all or
 * nothing at h = 0, makes that visible.)  Reference: the chip integrated
 * over the helix by Simpson's rule. */
static void vib(double t, double v[2])
{
    v[0] = 30e-6 * sin(2 * M_PI * 250 * t);
    v[1] = 0;
}

static void vib_ref(const coefs *k, int N, double ap, double kb, double phi,
                    double omega, double F[3])
{
    double v0[2], v1[2], T = 2 * M_PI / N / omega, t = phi / omega;
    vib(t, v0);
    vib(t - T, v1);
    double A = k->c + v0[0] - v1[0], B = v0[1] - v1[1];
    int n = 20000;
    memset(F, 0, 3 * sizeof *F);
    for (int j = 0; j < N; j++) {
        for (int i = 0; i <= n; i++) {
            double z = ap * i / n, w = i == 0 || i == n ? 1 : i % 2 ? 4 : 2;
            double p = phi + j * 2 * M_PI / N - kb * z;
            double h = A * sin(p) + B * cos(p);
            if (h <= 0)
                continue;
            double ft = k->kc[0] * h + k->ke[0], fr = k->kc[1] * h + k->ke[1];
            double f[3] = {-ft * cos(p) - fr * sin(p), ft * sin(p) - fr * cos(p),
                           -(k->kc[2] * h + k->ke[2])};
            for (int c = 0; c < 3; c++)
                F[c] += w * f[c] * ap / n / 3;
        }
    }
}

static void test_vibrating_tool(void **state)
{
    (void)state;
    const double R = D / 2, ap = 2e-3, W = 2e-3, x1 = 15e-3;
    const int N = 2, per_rev = 360, settle = 4 * per_rev;
    scenario sc = {N, 30, 0.10, 2, 10, 1, 1, 0.05, -1};
    double lo[3] = {0, -R - W, -1e-3}, hi[3] = {40e-3, R + W, ap};
    fm_error err = {0};
    fm_stock *st = fm_stock_block(lo, hi, 0.1e-3, &err);
    assert_non_null(st);
    for (double x = -R - 2e-3; x < x1 - 1e-9; x += 1e-3) {
        fm_cyl a = {{x, 0, 0}, {0, 0, 1}, R, 10e-3}, b = a;
        b.tip[0] = fmin(x + 1e-3, x1);
        fm_stock_cut(st, &a, &b);
    }
    fm_mill_cfg cfg;
    fm_mill_cfg_defaults(&cfg);
    cfg.tool = (fm_tool){D, 30 * M_PI / 180, 10e-3, N};
    al7075(&cfg.mat);
    fm_mill *m = fm_mill_new(&cfg, st, &err);
    assert_non_null(m);
    coefs c = coefs_of(&sc);
    double omega = 11250 * 2 * M_PI / 60, step = M_PI / 180;
    double adv = sc.feed_mm * 1e-3 * N / (2 * M_PI);
    double kb = 2 * tan(30 * M_PI / 180) / D, peak = 0, worst = 0, dmax = 0;
    for (int i = 0; i < settle + per_rev; i++) {
        double phi = i * step, v[2];
        vib(phi / omega, v);
        double pose[12] = {x1 + adv * phi + v[0], v[1], 0, 0, -1, 0, 1, 0, 0,
                           0, 0, 1};
        // trial evaluations (an integrator's stages) change nothing, and
        // probe what the step then returns
        fm_mill_out o, trial, same;
        double off[12];
        memcpy(off, pose, sizeof off);
        off[0] += 3e-6;
        fm_mill_probe(m, off, phi + 0.3 * step, &trial);
        fm_mill_probe(m, pose, phi, &same);
        fm_mill_step(m, pose, phi, &o);
        assert_memory_equal(same.force, o.force, sizeof o.force);
        assert_memory_equal(same.moment, o.moment, sizeof o.moment);
        assert_int_equal(same.engaged, o.engaged);
        if (i < settle)
            continue;
        double ref[3], ref0[3], d = 0;
        vib_ref(&c, N, ap, kb, phi, omega, ref);
        chip_geom none = {R, 0, 0};
        inst_force(&c, &none, N, ap, kb, 0, M_PI, phi, ref0);
        for (int k = 0; k < 3; k++) {
            d += (o.force[k] - ref[k]) * (o.force[k] - ref[k]);
            dmax = fmax(dmax, fabs(ref[k] - ref0[k]));
        }
        worst = fmax(worst, sqrt(d));
        peak = fmax(peak, sqrt(ref[0] * ref[0] + ref[1] * ref[1] +
                               ref[2] * ref[2]));
    }
    print_message("vibrating tool (30 um along the feed, 250 Hz): peak %.1f N, the "
                  "vibration changes the force by up to %.1f N, worst error "
                  "%.3f N (%.2f%%)\n", peak, dmax, worst, 100 * worst / peak);
    // the vibration must matter, and the model must follow it
    assert_true(dmax > 0.1 * peak);
    assert_true(worst <= 0.01 * peak);
    fm_mill_free(m);
    fm_stock_free(st);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mean_down),
        cmocka_unit_test(test_mean_up),
        cmocka_unit_test(test_mean_slot),
        cmocka_unit_test(test_instantaneous),
        cmocka_unit_test(test_m4),
        cmocka_unit_test(test_moment),
        cmocka_unit_test(test_vibrating_tool),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

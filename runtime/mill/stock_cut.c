/* stock_cut.c: material removal by the volume a flat-end cutter sweeps.
 *
 * A cylinder translating with a fixed axis sweeps a convex solid (the hull
 * of its start and end positions).  A ray s -> o + s e meets it in one
 * interval: the projection onto s of the convex region
 *     R = { (s, lambda) : lambda in [0,1], o + s e - lambda D in C }
 * where C is the cylinder at its start and D the motion of its tip.  R is
 * cut out by two lines lambda = 0, 1, the two end planes of C (lines in
 * the (s, lambda) plane) and the side of C (a conic: ellipse, strip or
 * nothing).  The extremes of s over R lie at vertices (where two of these
 * meet) or where the conic's tangent is parallel to lambda, so evaluating
 * the exact s-interval at every such lambda and keeping the extremes gives
 * the exact interval: a few quadratics per ray, no iteration.
 *
 * A change of axis is split into pieces, each a translation with a fixed
 * axis (the first and last with the exact end axes).  On the smooth side
 * and end faces the pieces meet like tangents to a curve (error of second
 * order, len * angle^2 / 8); at the rims, where side and end meet at a
 * right angle, the union of two pieces leaves a notch of first order,
 * (r + len) * angle / 2.  The number of pieces keeps that below
 * FM_CUT_ROT_TOL, up to FM_CUT_MAX_PIECES (for turns > ~ 3 deg with a
 * 20 mm tool, where the bound grows in proportion).
 */
#include "mill/stock_impl.h"

#include <math.h>

/* pieces of an axis change are at most this far from the true sweep (m),
 * and never more than FM_CUT_MAX_PIECES */
#define FM_CUT_ROT_TOL 1e-6
#define FM_CUT_MAX_PIECES 1024

//---- small helpers ----

/* fmin/fmax without their NaN rules, so that they inline */
static inline double min2(double a, double b)
{
    return a < b ? a : b;
}
static inline double max2(double a, double b)
{
    return a > b ? a : b;
}

/* a . b */
static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* y = a + k b */
static void axpy3(double y[3], const double a[3], double k, const double b[3])
{
    y[0] = a[0] + k * b[0];
    y[1] = a[1] + k * b[1];
    y[2] = a[2] + k * b[2];
}

//---- one translation ----

/* everything about one translating cylinder that does not depend on the
 * ray, for the rays of one family */
typedef struct sweep {
    const double *P; /* tip at the start */
    double w[3];     /* unit axis */
    double D[3];     /* tip motion */
    double r, r2, len;
    double Dw;       /* D . w */
    double Dp[3];    /* D across the axis */
    double Cp;       /* |Dp|^2 */
    // per family
    int a;
    double wa;       /* w[a] */
    int slab_s;      /* the end planes bound s (ray not parallel to them) */
    int par;         /* the ray is parallel to the axis */
    double ep[3];    /* e across the axis */
    double A;        /* |ep|^2 */
    double Dpp[3];   /* Dp across ep too: lambda extremes of the conic */
    double Cpp;
    int sext;        /* the conic is an ellipse: s extremes exist */
    double Dh[3];    /* Dp / |Dp| */
    double e1[3];    /* ep across Dh */
    double E2;       /* |e1|^2 */
    int flat;        /* ray and motion across the axis: a 2D problem */
    double seg[2];   /* then the motion in the (e, w x e) plane */
} sweep;

/* the ray's quantities relative to the sweep */
typedef struct rayc {
    double cw;    /* (o - P) . w */
    double cp[3]; /* (o - P) across the axis */
} rayc;

/* the s-interval of the ray inside the cylinder moved by lambda D; 0 if
 * empty.  Points within FM_STOCK_EPS of the cylinder count as inside. */
static int slice(const sweep *w, const rayc *rc, double lam, double *lo,
                 double *hi)
{
    const double tol = FM_STOCK_EPS;
    double s0 = -INFINITY, s1 = INFINITY;
    // end planes: 0 <= cw + s wa - lam Dw <= len
    if (w->slab_s) {
        double b = -rc->cw + lam * w->Dw;
        double sa = b / w->wa, sb = (w->len + b) / w->wa;
        s0 = sa < sb ? sa : sb;
        s1 = sa < sb ? sb : sa;
    } else {
        double t = rc->cw - lam * w->Dw;
        if (t < -tol || t > w->len + tol)
            return 0;
    }
    // side: |cp + s ep - lam Dp| <= r
    double g[3];
    axpy3(g, rc->cp, -lam, w->Dp);
    if (w->par) {
        if (dot3(g, g) > (w->r + tol) * (w->r + tol))
            return 0;
    } else {
        double m = -dot3(g, w->ep) / w->A;
        double gp[3];
        axpy3(gp, g, m, w->ep);
        double h2 = w->r2 - dot3(gp, gp);
        if (h2 < 0) {
            if (h2 < -2 * w->r * tol)
                return 0;
            h2 = 0;
        }
        double half = sqrt(h2 / w->A);
        if (m - half > s0)
            s0 = m - half;
        if (m + half < s1)
            s1 = m + half;
    }
    if (s0 > s1) {
        if (s0 > s1 + tol)
            return 0;
        s0 = s1 = 0.5 * (s0 + s1);
    }
    *lo = s0;
    *hi = s1;
    return 1;
}

/* roots of |g0 + lam g1|^2 = r2 (g1g1 = |g1|^2 > 0) into lam[]; a double
 * root where the nearest approach misses by less than FM_STOCK_EPS; count */
static int circle_roots(const double g0[3], const double g1[3], double g1g1,
                        double r2, double *lam)
{
    double lc = -dot3(g0, g1) / g1g1;
    double q[3];
    axpy3(q, g0, lc, g1);
    double rest = r2 - dot3(q, q);
    if (rest < 0) {
        if (rest < -2 * sqrt(r2) * FM_STOCK_EPS)
            return 0;
        rest = 0;
    }
    double dl = sqrt(rest / g1g1);
    lam[0] = lc - dl;
    lam[1] = lc + dl;
    return 2;
}

/* intersect [*lo, *hi] with the s where (s, t) lies in the interval
 * k0 + k1 s + k2 t in [a, b]; 0 if that leaves nothing */
static int clip_lin(double k0, double k1, double k2, double t, double a,
                    double b, double *lo, double *hi)
{
    double c = k0 + k2 * t;
    if (fabs(k1) < 1e-300)
        return c >= a && c <= b;
    double s0 = (a - c) / k1, s1 = (b - c) / k1;
    if (s0 > s1) {
        double x = s0;
        s0 = s1;
        s1 = x;
    }
    *lo = max2(*lo, s0);
    *hi = min2(*hi, s1);
    return *hi >= *lo;
}

/* the u-range [*u0, *u1] of the row at v = y inside the stadium of radius
 * r around the segment P0-P1 (coordinates (u, v)); 0 if the row misses */
static int stadium_row(const double P0[2], const double P1[2], double r,
                       double y, double *u0, double *u1)
{
    double lo = INFINITY, hi = -INFINITY;
    // the end discs
    for (int k = 0; k < 2; k++) {
        const double *c = k ? P1 : P0;
        double dy = y - c[1], h2 = r * r - dy * dy;
        if (h2 >= 0) {
            double hw = sqrt(h2);
            lo = min2(lo, c[0] - hw);
            hi = max2(hi, c[0] + hw);
        }
    }
    // the rectangle between them
    double d[2] = {P1[0] - P0[0], P1[1] - P0[1]};
    double l = sqrt(d[0] * d[0] + d[1] * d[1]);
    if (l > 0) {
        double e[2] = {d[0] / l, d[1] / l};
        double a = -INFINITY, b = INFINITY;
        // along: (u - P0u) e0 + (y - P0v) e1 in [0, l]
        if (clip_lin(-P0[0] * e[0] - P0[1] * e[1], e[0], e[1], y, 0, l, &a,
                     &b) &&
            clip_lin(P0[0] * e[1] - P0[1] * e[0], -e[1], e[0], y, -r, r, &a,
                     &b)) {
            lo = min2(lo, a);
            hi = max2(hi, b);
        }
    }
    if (!(hi >= lo))
        return 0;
    *u0 = lo;
    *u1 = hi;
    return 1;
}

/* lambda clamped to [0, 1] when it lies within rounding of it; 0 if it
 * lies outside */
static int unit_lam(double *l)
{
    if (*l < 0) {
        if (*l < -1e-12)
            return 0;
        *l = 0;
    } else if (*l > 1) {
        if (*l > 1 + 1e-12)
            return 0;
        *l = 1;
    }
    return 1;
}

/* the exact interval [*s0, *s1] of the ray inside the swept solid; 0 if
 * the ray misses it.  Points of the region's boundary that are known to
 * lie on the side (a vertex with an end plane, an s extreme of the conic)
 * give their s directly: re-testing them against the side would let
 * rounding decide, and for a ray nearly along the axis (|ep| small) the
 * side's chord cancels badly, which dropped the vertex that bounds s and
 * left the floor of a long sweep up to |D| times the tilt too high */
static int ray_sweep(const sweep *w, const double o[3], double *s0,
                     double *s1)
{
    rayc rc;
    double c[3] = {o[0] - w->P[0], o[1] - w->P[1], o[2] - w->P[2]};
    rc.cw = dot3(c, w->w);
    axpy3(rc.cp, c, -rc.cw, w->w);
    if (w->flat) {
        // the ray lies in one plane across the axis, where the solid's
        // section is the disc swept along the motion: a stadium
        if (rc.cw < -FM_STOCK_EPS || rc.cw > w->len + FM_STOCK_EPS)
            return 0;
        // coordinates along e and (negated) along n = w x e, as w->seg
        int a1 = (w->a + 1) % 3, a2 = (w->a + 2) % 3;
        double ce = rc.cp[w->a];
        double cn = rc.cp[a2] * w->w[a1] - rc.cp[a1] * w->w[a2];
        double zero[2] = {0, 0}, u0, u1;
        if (!stadium_row(zero, w->seg, w->r, cn, &u0, &u1))
            return 0;
        *s0 = u0 - ce;
        *s1 = u1 - ce;
        return 1;
    }

    double lam[8];
    int nl = 0;
    double lo = INFINITY, hi = -INFINITY;
    lam[nl++] = 0;
    lam[nl++] = 1;
    // lambda extremes of the conic; if even the nearest approach of the
    // infinite cylinder's sweep misses the ray, nothing is cut
    {
        double cpp[3];
        if (w->par) {
            cpp[0] = rc.cp[0], cpp[1] = rc.cp[1], cpp[2] = rc.cp[2];
        } else {
            axpy3(cpp, rc.cp, -dot3(rc.cp, w->ep) / w->A, w->ep);
        }
        if (w->Cpp > 1e-30) {
            double mlam[2];
            double mDpp[3] = {-w->Dpp[0], -w->Dpp[1], -w->Dpp[2]};
            if (!circle_roots(cpp, mDpp, w->Cpp, w->r2, mlam))
                return 0;
            lam[nl++] = mlam[0];
            lam[nl++] = mlam[1];
        } else if (dot3(cpp, cpp) >
                   (w->r + FM_STOCK_EPS) * (w->r + FM_STOCK_EPS)) {
            return 0;
        }
    }
    // s extremes of the ellipse: where lambda minimises the distance to
    // the axis for the given s
    if (w->sext) {
        double c1[3];
        axpy3(c1, rc.cp, -dot3(rc.cp, w->Dh), w->Dh);
        double sr[2];
        if (circle_roots(c1, w->e1, w->E2, w->r2, sr) == 2) {
            double cD = dot3(rc.cp, w->Dp), eD = dot3(w->ep, w->Dp);
            for (int k = 0; k < 2; k++) {
                // on the side by construction: only the end planes and
                // the ends of the motion can rule the point out
                double l = (cD + sr[k] * eD) / w->Cp;
                double t = rc.cw + sr[k] * w->wa - l * w->Dw;
                if (unit_lam(&l) && t >= -FM_STOCK_EPS &&
                    t <= w->len + FM_STOCK_EPS) {
                    lo = min2(lo, sr[k]);
                    hi = max2(hi, sr[k]);
                }
            }
        }
    }
    // where the end planes meet the side, or bound lambda themselves
    if (w->slab_s && !w->par) {
        double s1c = w->Dw / w->wa;
        double g1[3];
        axpy3(g1, w->Dp, -s1c, w->ep);
        g1[0] = -g1[0], g1[1] = -g1[1], g1[2] = -g1[2];
        double g1g1 = dot3(g1, g1);
        if (g1g1 > 1e-30) {
            for (int k = 0; k < 2; k++) {
                double g0[3], lv[2];
                axpy3(g0, rc.cp, (k * w->len - rc.cw) / w->wa, w->ep);
                int nv = circle_roots(g0, g1, g1g1, w->r2, lv);
                // a vertex lies on end plane k and on the side: its s
                // follows from the plane, the motion range decides
                for (int m = 0; m < nv; m++) {
                    if (!unit_lam(&lv[m]))
                        continue;
                    double sv = (k * w->len - rc.cw + lv[m] * w->Dw) / w->wa;
                    lo = min2(lo, sv);
                    hi = max2(hi, sv);
                }
            }
        }
    } else if (!w->slab_s && fabs(w->Dw) > 1e-300) {
        lam[nl++] = rc.cw / w->Dw;
        lam[nl++] = (rc.cw - w->len) / w->Dw;
    }

    for (int k = 0; k < nl; k++) {
        double l = lam[k], a, b;
        if (!unit_lam(&l) || !slice(w, &rc, l, &a, &b))
            continue;
        if (a < lo)
            lo = a;
        if (b > hi)
            hi = b;
    }
    if (!(hi >= lo) || !isfinite(lo) || !isfinite(hi))
        return 0;
    *s0 = lo;
    *s1 = hi;
    return 1;
}

/* the per-family constants of the sweep */
static void sweep_family(sweep *w, int a)
{
    w->a = a;
    w->wa = w->w[a];
    w->slab_s = fabs(w->wa) > 1e-12;
    double e[3] = {0, 0, 0};
    e[a] = 1;
    axpy3(w->ep, e, -w->wa, w->w);
    // |ep|^2 = 1 - wa^2, but summed from the small components it stays
    // accurate for rays nearly along the axis
    w->A = 0;
    for (int k = 0; k < 3; k++)
        if (k != a)
            w->A += w->w[k] * w->w[k];
    w->par = w->A < 1e-20;
    if (w->par) {
        for (int k = 0; k < 3; k++)
            w->Dpp[k] = w->Dp[k];
    } else {
        axpy3(w->Dpp, w->Dp, -dot3(w->Dp, w->ep) / w->A, w->ep);
    }
    w->Cpp = dot3(w->Dpp, w->Dpp);
    w->flat = !w->slab_s && fabs(w->Dw) < 1e-15;
    if (w->flat) {
        // coordinates along e and along -(w x e): a mirror, as in
        // ray_sweep, leaves distances alone
        int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
        w->seg[0] = w->Dp[a];
        w->seg[1] = w->Dp[a2] * w->w[a1] - w->Dp[a1] * w->w[a2];
    }
    w->sext = 0;
    if (!w->par && w->Cp > 1e-30) {
        double n = sqrt(w->Cp);
        for (int k = 0; k < 3; k++)
            w->Dh[k] = w->Dp[k] / n;
        axpy3(w->e1, w->ep, -dot3(w->ep, w->Dh), w->Dh);
        w->E2 = dot3(w->e1, w->e1);
        w->sext = w->E2 > 1e-20 * w->A;
    }
}

/* first and last cell whose centre lies in [x0, x1] along axis b; 0 if
 * none */
static int cell_range(const fm_stock *s, int b, double x0, double x1, int *i0,
                      int *i1)
{
    double f0 = ceil((x0 - s->lo[b]) / s->d[b] - 0.5);
    double f1 = floor((x1 - s->lo[b]) / s->d[b] - 0.5);
    if (f0 < 0)
        f0 = 0;
    if (f1 > s->n[b] - 1)
        f1 = s->n[b] - 1;
    if (!(f1 >= f0))
        return 0;
    *i0 = (int)f0;
    *i1 = (int)f1;
    return 1;
}

/* 1 if the ray holds material inside (x0, x1) by more than the box's
 * margin: a floor or wall the tool only touches is no work */
static int ray_has(const fm_ray *r, double x0, double x1)
{
    const double *v = fm_ray_cv(r);
    x0 += 2 * FM_STOCK_EPS;
    x1 -= 2 * FM_STOCK_EPS;
    for (int m = 0; m < r->n; m++)
        if (v[2 * m + 1] > x0 && v[2 * m] < x1)
            return 1;
    return 0;
}

/* remove what the cylinder (axis w, unit) sweeps moving from P0 to P1 */
static void cut_translation(fm_stock *s, const double P0[3],
                            const double P1[3], const double w[3], double r,
                            double len)
{
    sweep sw;
    sw.P = P0;
    for (int k = 0; k < 3; k++) {
        sw.w[k] = w[k];
        sw.D[k] = P1[k] - P0[k];
    }
    sw.r = r;
    sw.r2 = r * r;
    sw.len = len;
    sw.Dw = dot3(sw.D, sw.w);
    axpy3(sw.Dp, sw.D, -sw.Dw, sw.w);
    sw.Cp = dot3(sw.Dp, sw.Dp);

    // bounding box: each end disc of radius r with normal w reaches
    // r sqrt(1 - w_k^2) along axis k, summed from the other components:
    // 1 - w_k^2 cancels to 0 for an axis within 1e-8 of k, the box then
    // cut off the rim's rise and ray_has skipped rays the tool cuts
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        double wk1 = w[(k + 1) % 3], wk2 = w[(k + 2) % 3];
        double ext = r * sqrt(wk1 * wk1 + wk2 * wk2) + FM_STOCK_EPS;
        double e0 = P0[k] + len * w[k], e1 = P1[k] + len * w[k];
        lo[k] = fmin(fmin(P0[k], e0), fmin(P1[k], e1)) - ext;
        hi[k] = fmax(fmax(P0[k], e0), fmax(P1[k], e1)) + ext;
        if (hi[k] <= s->lo[k] || lo[k] >= s->hi[k])
            return;
    }
    for (int a = 0; a < 3; a++) {
        fm_family *f = &s->fam[a];
        int u = f->u, v = f->v, iu0, iu1, iv0, iv1;
        if (!cell_range(s, u, lo[u], hi[u], &iu0, &iu1) ||
            !cell_range(s, v, lo[v], hi[v], &iv0, &iv1))
            continue;
        sweep_family(&sw, a);
        // rays along the axis see the sweep as a stadium: only the rays
        // inside it need a look (the margin covers a slightly tilted axis)
        double sp0[2] = {P0[u], P0[v]}, sp1[2] = {P1[u], P1[v]};
        double rr = r + 2 * FM_STOCK_EPS + len * sqrt(sw.A);
        double o[3];
        o[a] = 0;
        for (int iv = iv0; iv <= iv1; iv++) {
            o[v] = s->c[v][iv];
            int ju0 = iu0, ju1 = iu1;
            if (sw.par) {
                double x0, x1;
                if (!stadium_row(sp0, sp1, rr, o[v], &x0, &x1) ||
                    !cell_range(s, u, x0, x1, &ju0, &ju1))
                    continue;
                ju0 = ju0 > iu0 ? ju0 : iu0;
                ju1 = ju1 < iu1 ? ju1 : iu1;
            }
            size_t row = (size_t)f->nu * (size_t)iv;
            for (int iu = ju0; iu <= ju1; iu++) {
                // most rays in the box hold no material where the tool is
                if (!ray_has(fm_fam_ray(f, row + iu), lo[a], hi[a]))
                    continue;
                o[u] = s->c[u][iu];
                double s0, s1;
                fm_ray *ray;
                if (ray_sweep(&sw, o, &s0, &s1) &&
                    (ray = fm_fam_ray_w(s, f, row + iu)))
                    fm_ray_subtract(s, ray, s0, s1);
            }
        }
    }
}

//---- the cut ----

/* unit vector of v into u; 0 if v is zero or not finite */
static int unit3(double u[3], const double v[3])
{
    double n = sqrt(dot3(v, v));
    if (!(n > 0) || !isfinite(n))
        return 0;
    for (int k = 0; k < 3; k++)
        u[k] = v[k] / n;
    return 1;
}

/* remove the sweep from a to b: one translation, or pieces of a turn */
void fm_stock_cut(fm_stock *s, const fm_cyl *a, const fm_cyl *b)
{
    double wa[3], wb[3];
    // a degenerate tool cuts nothing
    if (!(a->r > 0) || !(a->len > 0) || !isfinite(a->r) ||
        !isfinite(a->len) || !unit3(wa, a->axis) || !unit3(wb, b->axis))
        return;
    for (int k = 0; k < 3; k++)
        if (!isfinite(a->tip[k]) || !isfinite(b->tip[k]))
            return;
    double cs = dot3(wa, wb);
    double cr[3] = {wa[1] * wb[2] - wa[2] * wb[1],
                    wa[2] * wb[0] - wa[0] * wb[2],
                    wa[0] * wb[1] - wa[1] * wb[0]};
    double sn = sqrt(dot3(cr, cr));
    double ang = atan2(sn, cs);
    if (ang < 1e-12) {
        cut_translation(s, a->tip, b->tip, wa, a->r, a->len);
        return;
    }
    if (sn < 1e-9) {
        // a half turn has no unique path: sweep with each axis
        cut_translation(s, a->tip, b->tip, wa, a->r, a->len);
        cut_translation(s, a->tip, b->tip, wb, a->r, a->len);
        return;
    }
    // piece k is a translation with the axis at k/np over the fractions
    // within half a step of k/np: the end cylinders are exact, and where
    // two pieces meet their union is off by second order only
    double dmax = 2 * FM_CUT_ROT_TOL / (a->r + a->len);
    int np = (int)ceil(ang / dmax);
    if (np > FM_CUT_MAX_PIECES)
        np = FM_CUT_MAX_PIECES;
    if (np < 1)
        np = 1;
    for (int p = 0; p <= np; p++) {
        double l0 = fmax(0, (p - 0.5) / np), l1 = fmin(1, (p + 0.5) / np);
        double lm = (double)p / np;
        double P0[3], P1[3], w[3];
        double k0 = sin((1 - lm) * ang) / sn, k1 = sin(lm * ang) / sn;
        for (int k = 0; k < 3; k++) {
            P0[k] = a->tip[k] + l0 * (b->tip[k] - a->tip[k]);
            P1[k] = a->tip[k] + l1 * (b->tip[k] - a->tip[k]);
            w[k] = k0 * wa[k] + k1 * wb[k];
        }
        double wu[3];
        if (unit3(wu, w))
            cut_translation(s, P0, P1, wu, a->r, a->len);
    }
}

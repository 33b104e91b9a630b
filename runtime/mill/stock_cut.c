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
 *
 * The pieces of a call, and of a whole path (fm_stock_cut_path), are
 * removed together, ray by ray ("many translations at once" below): a
 * cheap bound of each piece on the ray decides which need the exact
 * interval, so a vibrating tool's tens of chords per removal cost about
 * what one does.  Where one boundary alone decides an end of the interval
 * (the usual case), sweep_ends finds it without the general search.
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
    double P[3];     /* tip at the start */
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

/* 1 if the point at s on the ray, with the cylinder moved by lam D, lies
 * inside the side (by more than rounding) */
static int inside_side(const sweep *w, const rayc *rc, double s, double lam)
{
    double g[3];
    axpy3(g, rc->cp, -lam, w->Dp);
    axpy3(g, g, s, w->ep);
    return dot3(g, g) < w->r2 * (1 - 1e-12);
}

/* the interval of the ray in the sweep where each end is decided by one
 * boundary alone, the common case; 0 leaves it to the general search.
 * A ray within 84 deg of the axis: its ends on the end planes at lambda
 * 0 or 1 (s is linear in lambda there), if those points lie inside the
 * side.  A ray more than 6 deg off the axis: its ends on the side, where
 * s = m +- half with m +- half concave (convex) in lambda, so at lambda
 * 0 or 1 when the slope there points that way, if those points lie
 * between the end planes.  Either point lies in R and nothing in R goes
 * further, so it is the end ray_sweep finds (up to rounding: it is the
 * same expression as slice's at that lambda) */
static int sweep_ends(const sweep *w, const rayc *rc, double *s0,
                      double *s1)
{
    if (w->slab_s && fabs(w->wa) >= 0.1) {
        int up = w->Dw / w->wa >= 0; /* s grows with lambda */
        double ll = up ? 0 : 1, lh = up ? 1 : 0;
        double bl = -rc->cw + ll * w->Dw, bh = -rc->cw + lh * w->Dw;
        double lo = w->wa > 0 ? bl / w->wa : (w->len + bl) / w->wa;
        double hi = w->wa > 0 ? (w->len + bh) / w->wa : bh / w->wa;
        // a motion across the axis leaves s the same at either lambda:
        // either point inside will do
        int il = inside_side(w, rc, lo, ll) ||
                 (w->Dw == 0 && inside_side(w, rc, lo, 1 - ll));
        int ih = inside_side(w, rc, hi, lh) ||
                 (w->Dw == 0 && inside_side(w, rc, hi, 1 - lh));
        if (il && ih) {
            *s0 = lo;
            *s1 = hi;
            return 1;
        }
    }
    if (w->par || w->A < 0.01)
        return 0;
    // m, half and the slopes of m +- half (times A half) at lambda 0, 1
    double m[2], half[2], dhi[2], dlo[2];
    double eD = dot3(w->ep, w->Dp);
    for (int k = 0; k < 2; k++) {
        double g[3], gp[3];
        axpy3(g, rc->cp, -(double)k, w->Dp);
        m[k] = -dot3(g, w->ep) / w->A;
        axpy3(gp, g, m[k], w->ep);
        double h2 = w->r2 - dot3(gp, gp);
        if (!(h2 > 0))
            return 0;
        half[k] = sqrt(h2 / w->A);
        double gD = dot3(gp, w->Dpp);
        dhi[k] = eD * half[k] + gD;
        dlo[k] = eD * half[k] - gD;
    }
    int kh = dhi[1] >= 0 ? 1 : dhi[0] <= 0 ? 0 : -1;
    int kl = dlo[0] >= 0 ? 0 : dlo[1] <= 0 ? 1 : -1;
    if (kh < 0 || kl < 0)
        return 0;
    double hi = m[kh] + half[kh], lo = m[kl] - half[kl];
    // both points between the end planes
    double th = rc->cw - kh * w->Dw, tl = rc->cw - kl * w->Dw;
    if (w->slab_s) {
        th += hi * w->wa;
        tl += lo * w->wa;
    }
    if (!(th >= 0 && th <= w->len && tl >= 0 && tl <= w->len))
        return 0;
    *s0 = lo;
    *s1 = hi;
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

    if (sweep_ends(w, &rc, s0, s1))
        return 1;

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

//---- many translations at once ----

/* A call removes a batch of pieces (translations with a fixed axis: the
 * chords of a tool path, and the pieces of their axis changes) ray by ray:
 * every ray is read once, and the exact interval (ray_sweep) of a piece
 * is computed only where a cheap bound of it (pbound below) still meets
 * material on the ray.  The pieces a ray needs are taken deepest first, so
 * that the others then find nothing left within their bound: one or two
 * exact intervals per ray whatever the batch, where one call per piece
 * would compute every piece's on every ray it holds material near.  The
 * result is the one piece by piece: every piece whose interval meets the
 * material is subtracted exactly; only the order differs, which matters
 * only below FM_STOCK_MINCUT. */
#define FM_CUT_BATCH 32 /* pieces at once: about 50 KB of stack */

/* a piece: one translating cylinder and its bounding box */
typedef struct piece {
    sweep sw;
    double lo[3], hi[3];
} piece;

/* a bound of a piece's interval on the rays of one family, in terms of
 * the ray's position (ou, ov) on the lattice: the box along the rays; the
 * end planes, s in [(k0 - cw) / wa, (k1 - cw) / wa], cw = (o - P) . w
 * affine in (ou, ov); and the side, s within H of m(lambda) (ray_sweep's
 * m), H from the least distance across of the ray from the moving axis
 * (one coordinate q, affine, along w x e).  A bound is used only where it
 * is well conditioned (|wa|, |ep|^2 not small), and inflated beyond
 * ray_sweep's tolerances and rounding */
typedef struct pbound {
    int iu0, iu1, iv0, iv1; /* the box's rays */
    int cull;               /* rays along the axis: cull rows to the stadium */
    double rr;              /* the stadium's radius */
    double alo, ahi;        /* the box along the rays */
    double cu, cv, c0;      /* cw = cu ou + cv ov - c0 */
    int slab;               /* the end planes bound s */
    double k0, k1, iwa;
    int tcheck;             /* rays across the axis: cw must allow t */
    double t0, t1;          /* cw within [t0, t1] */
    int side;               /* the side bounds s */
    double nu, nv, q0, q1;  /* q = nu ou + nv ov - q0 over [q - q1, q] */
    double rt2, Pa, wa, iA, dm, mside;
} pbound;

/* the bound of piece p on family a (sweep_family done) */
static void piece_bound(const piece *p, int a, int u, int v, pbound *b)
{
    const sweep *w = &p->sw;
    const double tol = 4 * FM_STOCK_EPS;
    b->alo = p->lo[a];
    b->ahi = p->hi[a];
    // rays within 45 deg of the axis: the stadium is narrower than the
    // box away from its middle row (it covers any tilt, by len |ep|)
    b->rr = w->r + 2 * FM_STOCK_EPS + w->len * sqrt(w->A);
    b->cull = w->par || w->A < 0.5;
    b->cu = w->w[u];
    b->cv = w->w[v];
    b->c0 = dot3(w->P, w->w);
    // the end planes: 0 <= cw + s wa - lam Dw <= len, inflated by tol
    // and by unit_lam's slack on lambda, then by tol along s
    b->slab = w->slab_s && fabs(w->wa) >= 0.1;
    b->tcheck = !w->slab_s;
    double slack = tol + 2e-12 * fabs(w->Dw);
    if (b->slab) {
        b->iwa = 1 / w->wa;
        b->k0 = fmin(0, w->Dw) - slack - tol * fabs(w->wa);
        b->k1 = w->len + fmax(0, w->Dw) + slack + tol * fabs(w->wa);
    }
    if (b->tcheck) {
        b->t0 = fmin(0, w->Dw) - slack;
        b->t1 = w->len + fmax(0, w->Dw) + slack;
    }
    // the side: with n = w x e / |w x e|, the ray's offset across both
    // is q - lam q1, and s lies within sqrt((r^2 - q^2) / A) of m
    b->side = !w->par && w->A >= 0.01;
    if (b->side) {
        double e[3] = {0, 0, 0}, n[3];
        e[a] = 1;
        n[0] = w->w[1] * e[2] - w->w[2] * e[1];
        n[1] = w->w[2] * e[0] - w->w[0] * e[2];
        n[2] = w->w[0] * e[1] - w->w[1] * e[0];
        double nn = sqrt(dot3(n, n));
        for (int k = 0; k < 3; k++)
            n[k] /= nn;
        b->nu = n[u];
        b->nv = n[v];
        b->q0 = dot3(w->P, n);
        b->q1 = dot3(w->D, n);
        b->rt2 = (w->r + tol) * (w->r + tol);
        b->Pa = w->P[a];
        b->wa = w->wa;
        b->iA = 1 / w->A;
        b->dm = (w->D[a] - w->wa * w->Dw) / w->A;
        b->mside = tol + 2e-12 * fabs(b->dm);
    }
}

/* a piece's bound on the rays of one row (ov fixed): what depends on the
 * ray is affine in ou */
typedef struct rowbound {
    int ju0, ju1;            /* the piece's rays in this row */
    int j;                   /* the piece */
    int slab, tcheck, side;  /* as in pbound */
    double alo, ahi;         /* the box along the rays */
    double cw, s0, s1, q, m; /* cw, the slab's ends, q, m0 at ou = 0 */
    double gc, gs, gq, gm;   /* and their slopes along ou */
    double t0, t1, q1, rt2, iA, dm, mside; /* pbound's */
} rowbound;

/* the row constants of bound b at ov (all a ray needs, in one place) */
static void row_bound(const pbound *b, double ov, rowbound *rb)
{
    rb->slab = b->slab;
    rb->tcheck = b->tcheck;
    rb->side = b->side;
    rb->alo = b->alo;
    rb->ahi = b->ahi;
    rb->cw = b->cv * ov - b->c0;
    rb->gc = b->cu;
    if (b->slab) {
        double s0 = (b->k0 - rb->cw) * b->iwa, s1 = (b->k1 - rb->cw) * b->iwa;
        rb->s0 = min2(s0, s1);
        rb->s1 = max2(s0, s1);
        rb->gs = -b->cu * b->iwa;
    }
    if (b->tcheck) {
        rb->t0 = b->t0;
        rb->t1 = b->t1;
    }
    if (b->side) {
        rb->q = b->nv * ov - b->q0;
        rb->gq = b->nu;
        rb->m = (b->Pa + b->wa * rb->cw) * b->iA;
        rb->gm = b->wa * b->cu * b->iA;
        rb->q1 = b->q1;
        rb->rt2 = b->rt2;
        rb->iA = b->iA;
        rb->dm = b->dm;
        rb->mside = b->mside;
    }
}

/* the bound [*lo, *hi] of the piece's interval on the ray at ou of the
 * row; 0 if the ray surely misses the piece */
static inline int bound_ray(const rowbound *rb, double ou, double *lo,
                            double *hi)
{
    double l = rb->alo, h = rb->ahi;
    if (rb->slab) {
        double x = rb->gs * ou;
        l = max2(l, rb->s0 + x);
        h = min2(h, rb->s1 + x);
    } else if (rb->tcheck) {
        double cw = rb->cw + rb->gc * ou;
        if (cw < rb->t0 || cw > rb->t1)
            return 0;
    }
    if (rb->side) {
        double q = rb->q + rb->gq * ou, q2 = q - rb->q1;
        double d = (q > 0) != (q2 > 0) ? 0 : min2(fabs(q), fabs(q2));
        double d2 = d * d;
        if (d2 > rb->rt2)
            return 0;
        double H = sqrt((rb->rt2 - d2) * rb->iA) + rb->mside;
        double m0 = rb->m + rb->gm * ou, m1 = m0 + rb->dm;
        l = max2(l, min2(m0, m1) - H);
        h = min2(h, max2(m0, m1) + H);
    }
    *lo = l;
    *hi = h;
    return h >= l;
}

/* the pieces' sweeps, ray by ray, in one family */
static void cut_family(fm_stock *s, piece *pc, int n, int a)
{
    fm_family *f = &s->fam[a];
    int u = f->u, v = f->v;
    pbound pb[FM_CUT_BATCH];
    int idx[FM_CUT_BATCH], np = 0, V0 = s->n[v], V1 = -1;
    for (int k = 0; k < n; k++) {
        pbound *b = &pb[np];
        if (!cell_range(s, u, pc[k].lo[u], pc[k].hi[u], &b->iu0, &b->iu1) ||
            !cell_range(s, v, pc[k].lo[v], pc[k].hi[v], &b->iv0, &b->iv1))
            continue;
        sweep_family(&pc[k].sw, a);
        piece_bound(&pc[k], a, u, v, b);
        idx[np++] = k;
        V0 = b->iv0 < V0 ? b->iv0 : V0;
        V1 = b->iv1 > V1 ? b->iv1 : V1;
    }
    double o[3];
    o[a] = 0;
    for (int iv = V0; iv <= V1; iv++) {
        o[v] = s->c[v][iv];
        // the pieces in this row, their rays, and the row's extent
        rowbound rb[FM_CUT_BATCH];
        int na = 0;
        int U0 = s->n[u], U1 = -1;
        double alo = INFINITY, ahi = -INFINITY;
        for (int j = 0; j < np; j++) {
            const pbound *b = &pb[j];
            if (iv < b->iv0 || iv > b->iv1)
                continue;
            int j0 = b->iu0, j1 = b->iu1;
            if (b->cull) {
                // rays along the axis see the sweep as a stadium: only the
                // rays inside it need a look
                const sweep *w = &pc[idx[j]].sw;
                double sp0[2] = {w->P[u], w->P[v]};
                double sp1[2] = {w->P[u] + w->D[u], w->P[v] + w->D[v]};
                double x0, x1;
                if (!stadium_row(sp0, sp1, b->rr, o[v], &x0, &x1) ||
                    !cell_range(s, u, x0, x1, &j0, &j1))
                    continue;
                j0 = j0 > b->iu0 ? j0 : b->iu0;
                j1 = j1 < b->iu1 ? j1 : b->iu1;
                if (j1 < j0)
                    continue;
            }
            row_bound(b, o[v], &rb[na]);
            rb[na].j = j;
            rb[na].ju0 = j0;
            rb[na++].ju1 = j1;
            U0 = j0 < U0 ? j0 : U0;
            U1 = j1 > U1 ? j1 : U1;
            alo = min2(alo, b->alo);
            ahi = max2(ahi, b->ahi);
        }
        size_t row = (size_t)f->nu * (size_t)iv;
        for (int iu = U0; iu <= U1; iu++) {
            // most rays in the box hold no material where the tool is
            const fm_ray *rd = fm_fam_ray(f, row + iu);
            if (!ray_has(rd, alo, ahi))
                continue;
            o[u] = s->c[u][iu];
            // the pieces whose bound still meets material here, the
            // bound clipped to the ray's material
            const double *mv = fm_ray_cv(rd);
            double mlo = mv[0], mhi = mv[2 * rd->n - 1];
            int cj[FM_CUT_BATCH], nc = 0, best = -1;
            double clo[FM_CUT_BATCH], chi[FM_CUT_BATCH];
            for (int q = 0; q < na; q++) {
                if (iu < rb[q].ju0 || iu > rb[q].ju1)
                    continue;
                double l, h;
                if (!bound_ray(&rb[q], o[u], &l, &h))
                    continue;
                l = max2(l, mlo);
                h = min2(h, mhi);
                if (h - l > 4 * FM_STOCK_EPS &&
                    (rd->n == 1 || ray_has(rd, l, h))) {
                    if (best < 0 || h - l > chi[best] - clo[best])
                        best = nc;
                    clo[nc] = l;
                    chi[nc] = h;
                    cj[nc++] = rb[q].j;
                }
            }
            // the one reaching furthest into the material first: what it
            // cuts, the others' bounds mostly lie in
            fm_ray *ray = NULL;
            while (best >= 0) {
                double s0, s1;
                int cut = ray_sweep(&pc[idx[cj[best]]].sw, o, &s0, &s1) &&
                          (ray || (ray = fm_fam_ray_w(s, f, row + iu)));
                if (cut) {
                    fm_ray_subtract(s, ray, s0, s1);
                    rd = ray;
                    s0 -= 2 * FM_STOCK_EPS;
                    s1 += 2 * FM_STOCK_EPS;
                }
                // drop it and those with no material left in their bound;
                // the next of the rest
                int m = 0, next = -1;
                for (int c = 0; c < nc; c++) {
                    if (c == best || (cut && clo[c] >= s0 && chi[c] <= s1) ||
                        (cut && !ray_has(rd, clo[c], chi[c])))
                        continue;
                    if (next < 0 || chi[c] - clo[c] > chi[next] - clo[next])
                        next = m;
                    clo[m] = clo[c];
                    chi[m] = chi[c];
                    cj[m++] = cj[c];
                }
                nc = m;
                best = next;
            }
        }
    }
}

/* the box of the cylinder (axis w, unit) moving from P0 to P1 as piece p;
 * 0 if it misses the stock */
static int piece_init(const fm_stock *s, piece *p, const double P0[3],
                      const double P1[3], const double w[3], double r,
                      double len)
{
    sweep *sw = &p->sw;
    for (int k = 0; k < 3; k++) {
        sw->P[k] = P0[k];
        sw->w[k] = w[k];
        sw->D[k] = P1[k] - P0[k];
    }
    sw->r = r;
    sw->r2 = r * r;
    sw->len = len;
    sw->Dw = dot3(sw->D, sw->w);
    axpy3(sw->Dp, sw->D, -sw->Dw, sw->w);
    sw->Cp = dot3(sw->Dp, sw->Dp);

    // bounding box: each end disc of radius r with normal w reaches
    // r sqrt(1 - w_k^2) along axis k, summed from the other components:
    // 1 - w_k^2 cancels to 0 for an axis within 1e-8 of k, the box then
    // cut off the rim's rise and ray_has skipped rays the tool cuts
    for (int k = 0; k < 3; k++) {
        double wk1 = w[(k + 1) % 3], wk2 = w[(k + 2) % 3];
        double ext = r * sqrt(wk1 * wk1 + wk2 * wk2) + FM_STOCK_EPS;
        double e0 = P0[k] + len * w[k], e1 = P1[k] + len * w[k];
        p->lo[k] = fmin(fmin(P0[k], e0), fmin(P1[k], e1)) - ext;
        p->hi[k] = fmax(fmax(P0[k], e0), fmax(P1[k], e1)) + ext;
        if (p->hi[k] <= s->lo[k] || p->lo[k] >= s->hi[k])
            return 0;
    }
    return 1;
}

/* pieces waiting to be cut together */
typedef struct batch {
    fm_stock *s;
    int n;
    piece pc[FM_CUT_BATCH];
} batch;

static void batch_flush(batch *bt)
{
    for (int a = 0; a < 3 && bt->n > 0; a++)
        cut_family(bt->s, bt->pc, bt->n, a);
    bt->n = 0;
}

/* add the translation of the cylinder (axis w, unit) from P0 to P1 */
static void batch_add(batch *bt, const double P0[3], const double P1[3],
                      const double w[3], double r, double len)
{
    if (piece_init(bt->s, &bt->pc[bt->n], P0, P1, w, r, len) &&
        ++bt->n == FM_CUT_BATCH)
        batch_flush(bt);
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

/* add the sweep from a to b: one translation, or pieces of a turn */
static void batch_cut(batch *bt, const fm_cyl *a, const fm_cyl *b)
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
        batch_add(bt, a->tip, b->tip, wa, a->r, a->len);
        return;
    }
    if (sn < 1e-9) {
        // a half turn has no unique path: sweep with each axis
        batch_add(bt, a->tip, b->tip, wa, a->r, a->len);
        batch_add(bt, a->tip, b->tip, wb, a->r, a->len);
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
            batch_add(bt, P0, P1, wu, a->r, a->len);
    }
}

/* remove the sweep from a to b */
void fm_stock_cut(fm_stock *s, const fm_cyl *a, const fm_cyl *b)
{
    batch bt;
    bt.s = s;
    bt.n = 0;
    batch_cut(&bt, a, b);
    batch_flush(&bt);
}

/* remove the sweeps from c[0] through c[n - 1] in one pass over the rays */
void fm_stock_cut_path(fm_stock *s, const fm_cyl *c, int n)
{
    batch bt;
    bt.s = s;
    bt.n = 0;
    for (int k = 0; k + 1 < n; k++)
        batch_cut(&bt, &c[k], &c[k + 1]);
    if (n == 1)
        batch_cut(&bt, &c[0], &c[0]);
    batch_flush(&bt);
}

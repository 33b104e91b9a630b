/* stock.c: the tri-dexel workpiece: building, copying (shared blocks,
 * copy-on-write: stock_impl.h), the interval algebra of one ray, and the
 * point and segment queries.  Removal is in stock_cut.c, the comparison
 * with an ideal part in stock_compare.c, the STL surface in
 * stock_mesh.c. */
#include "mill/stock_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* no lattice larger than this many rays (about 20 GB) */
#define FM_STOCK_MAX_RAYS 500000000.0

//---- one ray ----

/* make room for at least need intervals; FM_OK or FM_FAIL */
static int ray_reserve(fm_stock *s, fm_ray *r, int need)
{
    int cap = r->cap ? r->cap : FM_RAY_INLINE;
    if (need <= cap)
        return FM_OK;
    int ncap = cap * 2 > need ? cap * 2 : need;
    double *p = malloc(sizeof(double) * 2 * (size_t)ncap);
    if (!p) {
        s->nomem = 1;
        return FM_FAIL;
    }
    memcpy(p, fm_ray_cv(r), sizeof(double) * 2 * (size_t)r->n);
    if (r->cap) {
        free(r->u.heap);
        s->heap_bytes -= sizeof(double) * 2 * (size_t)r->cap;
    }
    r->u.heap = p;
    r->cap = ncap;
    s->heap_bytes += sizeof(double) * 2 * (size_t)ncap;
    return FM_OK;
}

/* back to inline storage once few enough intervals remain */
static void ray_shrink(fm_stock *s, fm_ray *r)
{
    if (!r->cap || r->n > FM_RAY_INLINE)
        return;
    double tmp[2 * FM_RAY_INLINE];
    memcpy(tmp, r->u.heap, sizeof(double) * 2 * (size_t)r->n);
    free(r->u.heap);
    s->heap_bytes -= sizeof(double) * 2 * (size_t)r->cap;
    r->cap = 0;
    memcpy(r->u.in, tmp, sizeof tmp);
}

/* replace the intervals overlapping [c0, c1] by the 0-2 pieces left */
int fm_ray_subtract(fm_stock *s, fm_ray *r, double c0, double c1)
{
    int n = r->n;
    if (n == 0 || !(c1 - c0 > FM_STOCK_EPS))
        return FM_OK;
    double *v = fm_ray_v(r);
    if (c1 <= v[0] || c0 >= v[2 * n - 1])
        return FM_OK;
    // intervals i0..i1 overlap the cut; everything else stays
    int i0 = 0;
    while (i0 < n && v[2 * i0 + 1] <= c0)
        i0++;
    int i1 = i0 - 1;
    while (i1 + 1 < n && v[2 * (i1 + 1)] < c1)
        i1++;
    if (i1 < i0)
        return FM_OK; // the cut lies in a gap
    double a = v[2 * i0], b = v[2 * i1 + 1];
    double piece[4];
    int np = 0;
    if (c0 - a > FM_STOCK_EPS) {
        piece[2 * np] = a;
        piece[2 * np + 1] = c0;
        np++;
    }
    if (b - c1 > FM_STOCK_EPS) {
        piece[2 * np] = c1;
        piece[2 * np + 1] = b;
        np++;
    }
    int k = i1 - i0 + 1;
    if (k == 1 && np == 2 && c1 - c0 < FM_STOCK_MINCUT)
        return FM_OK;
    int nn = n - k + np;
    if (ray_reserve(s, r, nn))
        return FM_FAIL;
    v = fm_ray_v(r);
    memmove(v + 2 * (i0 + np), v + 2 * (i1 + 1),
            sizeof(double) * 2 * (size_t)(n - i1 - 1));
    memcpy(v + 2 * i0, piece, sizeof(double) * 2 * (size_t)np);
    r->n = nn;
    ray_shrink(s, r);
    return FM_OK;
}

//---- blocks of rays ----

/* drop one reference to b; the last one frees the block and the heap
 * arrays of its rays */
static void block_release(fm_rblock *b)
{
    if (!b || atomic_fetch_sub_explicit(&b->refs, 1, memory_order_acq_rel) != 1)
        return;
    for (int i = 0; i < FM_RBLOCK; i++)
        if (b->ray[i].cap)
            free(b->ray[i].u.heap);
    free(b);
}

/* a private copy of b with one reference: heap rays get arrays of their
 * own; NULL when out of memory */
static fm_rblock *block_clone(const fm_rblock *b)
{
    fm_rblock *c = malloc(sizeof *c);
    if (!c)
        return NULL;
    memcpy(c->ray, b->ray, sizeof c->ray);
    atomic_init(&c->refs, 1);
    for (int i = 0; i < FM_RBLOCK; i++) {
        fm_ray *r = &c->ray[i];
        if (!r->cap)
            continue;
        double *p = malloc(sizeof(double) * 2 * (size_t)r->cap);
        if (!p) {
            // the rest still point into b: drop them, then free
            for (int k = i; k < FM_RBLOCK; k++)
                c->ray[k].cap = c->ray[k].n = 0;
            block_release(c);
            return NULL;
        }
        memcpy(p, r->u.heap, sizeof(double) * 2 * (size_t)r->n);
        r->u.heap = p;
    }
    return c;
}

/* the block is this stock's alone: another reference can only appear by
 * copying this stock, which is not done while it is cut */
static int block_private(const fm_rblock *b)
{
    return atomic_load_explicit(&b->refs, memory_order_acquire) == 1;
}

fm_ray *fm_fam_ray_w(fm_stock *s, fm_family *f, size_t k)
{
    fm_rblock **bp = &f->blk[k >> FM_RBLOCK_SHIFT];
    if (!block_private(*bp)) {
        fm_rblock *c = block_clone(*bp);
        if (!c) {
            s->nomem = 1;
            return NULL;
        }
        block_release(*bp);
        *bp = c;
    }
    return &(*bp)->ray[k & (FM_RBLOCK - 1)];
}

//---- building ----

/* a full block: one interval per ray */
fm_stock *fm_stock_block(const double lo[3], const double hi[3],
                         double spacing, fm_error *err)
{
    if (!(spacing > 0) || !isfinite(spacing)) {
        fm_error_set(err, FM_BADINPUT, "stock: spacing %g must be > 0",
                     spacing);
        return NULL;
    }
    double nray = 0;
    int n[3];
    for (int a = 0; a < 3; a++) {
        double len = hi[a] - lo[a];
        if (!isfinite(lo[a]) || !isfinite(hi[a]) || !(len > 0)) {
            fm_error_set(err, FM_BADINPUT,
                         "stock: block is empty along %c (%g to %g)",
                         "xyz"[a], lo[a], hi[a]);
            return NULL;
        }
        // a size that is a multiple of the spacing up to rounding keeps it
        double cells = ceil(len / spacing - 1e-9);
        if (cells > FM_STOCK_MAX_RAYS) {
            fm_error_set(err, FM_BADINPUT,
                         "stock: spacing %g too fine for a block of %g",
                         spacing, len);
            return NULL;
        }
        n[a] = cells < 1 ? 1 : (int)cells;
    }
    nray = (double)n[1] * n[2] + (double)n[0] * n[2] + (double)n[0] * n[1];
    if (nray > FM_STOCK_MAX_RAYS) {
        fm_error_set(err, FM_BADINPUT,
                     "stock: %.3g rays at spacing %g are too many (max %.3g)",
                     nray, spacing, FM_STOCK_MAX_RAYS);
        return NULL;
    }
    fm_stock *s = calloc(1, sizeof *s);
    if (!s)
        goto nomem;
    s->h = spacing;
    for (int a = 0; a < 3; a++) {
        s->lo[a] = lo[a];
        s->hi[a] = hi[a];
        s->n[a] = n[a];
        s->d[a] = (hi[a] - lo[a]) / n[a];
        s->c[a] = malloc(sizeof(double) * (size_t)n[a]);
        if (!s->c[a])
            goto nomem;
        for (int i = 0; i < n[a]; i++)
            s->c[a][i] = lo[a] + (i + 0.5) * s->d[a];
    }
    for (int a = 0; a < 3; a++) {
        fm_family *f = &s->fam[a];
        f->axis = a;
        f->u = a == 0 ? 1 : 0;
        f->v = a == 2 ? 1 : 2;
        f->nu = n[f->u];
        f->nv = n[f->v];
        size_t nr = (size_t)f->nu * (size_t)f->nv;
        f->nblk = (nr + FM_RBLOCK - 1) / FM_RBLOCK;
        f->blk = calloc(f->nblk, sizeof *f->blk);
        if (!f->blk)
            goto nomem;
        for (size_t ib = 0; ib < f->nblk; ib++) {
            fm_rblock *b = f->blk[ib] = malloc(sizeof *b);
            if (!b)
                goto nomem;
            atomic_init(&b->refs, 1);
            memset(b->ray, 0, sizeof b->ray);
            // rays past nr (in the last block) stay empty and unused
            for (size_t i = 0; i < FM_RBLOCK && ib * FM_RBLOCK + i < nr; i++) {
                b->ray[i].n = 1;
                b->ray[i].u.in[0] = lo[a];
                b->ray[i].u.in[1] = hi[a];
            }
        }
    }
    return s;
nomem:
    fm_stock_free(s);
    fm_error_set(err, FM_FAIL, "stock: out of memory for %.3g rays", nray);
    return NULL;
}

/* the blocks (each freed by its last holder), the coordinates */
void fm_stock_free(fm_stock *s)
{
    if (!s)
        return;
    for (int a = 0; a < 3; a++) {
        fm_family *f = &s->fam[a];
        for (size_t ib = 0; f->blk && ib < f->nblk; ib++)
            block_release(f->blk[ib]);
        free(f->blk);
        free(s->c[a]);
    }
    free(s);
}

/* a deep copy in meaning: the blocks are shared, and copied by the first
 * cut that writes into one (fm_fam_ray_w) */
fm_stock *fm_stock_copy(const fm_stock *src)
{
    fm_stock *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    *s = *src;
    for (int a = 0; a < 3; a++) {
        s->c[a] = NULL;
        s->fam[a].blk = NULL;
    }
    for (int a = 0; a < 3; a++) {
        s->c[a] = malloc(sizeof(double) * (size_t)s->n[a]);
        if (!s->c[a])
            goto nomem;
        memcpy(s->c[a], src->c[a], sizeof(double) * (size_t)s->n[a]);
        const fm_family *g = &src->fam[a];
        fm_family *f = &s->fam[a];
        f->blk = malloc(sizeof *f->blk * f->nblk);
        if (!f->blk)
            goto nomem;
        for (size_t ib = 0; ib < f->nblk; ib++) {
            f->blk[ib] = g->blk[ib];
            atomic_fetch_add_explicit(&f->blk[ib]->refs, 1,
                                      memory_order_relaxed);
        }
    }
    return s;
nomem:
    fm_stock_free(s);
    return NULL;
}

//---- queries ----

/* no cut ran out of memory */
int fm_stock_ok(const fm_stock *s)
{
    return !s->nomem;
}

/* the block and the coarsest lattice spacing */
void fm_stock_bounds(const fm_stock *s, double lo[3], double hi[3],
                     double *spacing)
{
    for (int a = 0; a < 3; a++) {
        if (lo)
            lo[a] = s->lo[a];
        if (hi)
            hi[a] = s->hi[a];
    }
    if (spacing)
        *spacing = fmax(s->d[0], fmax(s->d[1], s->d[2]));
}

/* rays, coordinates and heap intervals */
size_t fm_stock_bytes(const fm_stock *s)
{
    size_t b = sizeof *s + s->heap_bytes;
    for (int a = 0; a < 3; a++)
        b += sizeof(double) * (size_t)s->n[a] +
             sizeof(fm_ray) * (size_t)s->fam[a].nu * (size_t)s->fam[a].nv;
    return b;
}

/* the tables, the coordinates, and the blocks no other stock holds */
size_t fm_stock_own_bytes(const fm_stock *s)
{
    size_t b = sizeof *s;
    for (int a = 0; a < 3; a++) {
        const fm_family *f = &s->fam[a];
        b += sizeof(double) * (size_t)s->n[a] + sizeof *f->blk * f->nblk;
        for (size_t ib = 0; ib < f->nblk; ib++) {
            const fm_rblock *k = f->blk[ib];
            if (!block_private(k))
                continue;
            b += sizeof *k;
            for (int i = 0; i < FM_RBLOCK; i++)
                b += sizeof(double) * 2 * (size_t)k->ray[i].cap;
        }
    }
    return b;
}

/* the mean of the three families' integrals */
double fm_stock_volume(const fm_stock *s)
{
    // each family integrates exactly along its rays and samples across
    // them: faces normal to a are exact in family a only, so the mean
    // spreads the across-ray error of every face over three estimates
    double vol = 0;
    for (int a = 0; a < 3; a++) {
        const fm_family *f = &s->fam[a];
        size_t nr = (size_t)f->nu * (size_t)f->nv;
        double len = 0;
        for (size_t k = 0; k < nr; k++) {
            const fm_ray *r = fm_fam_ray(f, k);
            const double *v = fm_ray_cv(r);
            for (int m = 0; m < r->n; m++)
                len += v[2 * m + 1] - v[2 * m];
        }
        vol += len * s->d[f->u] * s->d[f->v];
    }
    return vol / 3;
}

/* the ray of family a nearest to x, or NULL outside the lattice */
static const fm_ray *nearest_ray(const fm_stock *s, int a, const double x[3])
{
    const fm_family *f = &s->fam[a];
    int iu = fm_stock_cell(s, f->u, x[f->u]);
    int iv = fm_stock_cell(s, f->v, x[f->v]);
    if (iu < 0 || iv < 0)
        return NULL;
    return fm_fam_ray(f, (size_t)iu + (size_t)f->nu * (size_t)iv);
}

/* inside by the family whose nearest ray sees a boundary closest */
int fm_stock_inside(const fm_stock *s, const double x[3])
{
    // each family answers from its nearest ray; the one that sees a
    // boundary closest to x along its ray is the one most nearly normal to
    // the surface there (its ends are exact), so it decides
    int inside = 0;
    double best = INFINITY;
    for (int a = 0; a < 3; a++) {
        const fm_ray *r = nearest_ray(s, a, x);
        if (!r)
            return 0; // outside the block: no ray holds material there
        const double *v = fm_ray_cv(r);
        double xa = x[a];
        for (int m = 0; m < r->n; m++) {
            double d0 = fabs(xa - v[2 * m]), d1 = fabs(v[2 * m + 1] - xa);
            double d = d0 < d1 ? d0 : d1;
            if (d < best) {
                best = d;
                inside = xa >= v[2 * m] && xa <= v[2 * m + 1];
            }
            if (v[2 * m] > xa)
                break; // later intervals are farther still
        }
    }
    return inside;
}

/* length of the ray's material inside [s0, s1] */
static double ray_overlap(const fm_ray *r, double s0, double s1)
{
    const double *v = fm_ray_cv(r);
    double len = 0;
    for (int m = 0; m < r->n; m++) {
        double a = v[2 * m] > s0 ? v[2 * m] : s0;
        double b = v[2 * m + 1] < s1 ? v[2 * m + 1] : s1;
        if (b > a)
            len += b - a;
    }
    return len;
}

/* material on the segment, column by column of the best family */
double fm_stock_material_along(const fm_stock *s, const double x[3],
                               const double dir[3], double len)
{
    if (!(len > 0) || !isfinite(len))
        return 0;
    for (int k = 0; k < 3; k++)
        if (!isfinite(x[k]) || !isfinite(dir[k]))
            return 0;
    // the family most nearly along dir; the segment crosses its columns
    // (cells around each ray) in turn, and within a column the ray's
    // intervals stand for the material (2D DDA over the column grid)
    int a = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(dir[k]) > fabs(dir[a]))
            a = k;
    if (!(fabs(dir[a]) > 0))
        return 0;
    const fm_family *f = &s->fam[a];
    int ax[2] = {f->u, f->v};
    // clip to the lattice across the rays
    double t0 = 0, t1 = len;
    for (int k = 0; k < 2; k++) {
        int b = ax[k];
        if (dir[b] == 0) {
            if (x[b] < s->lo[b] || x[b] >= s->hi[b])
                return 0;
            continue;
        }
        double ta = (s->lo[b] - x[b]) / dir[b];
        double tb = (s->hi[b] - x[b]) / dir[b];
        if (ta > tb) {
            double t = ta;
            ta = tb;
            tb = t;
        }
        if (ta > t0)
            t0 = ta;
        if (tb < t1)
            t1 = tb;
    }
    if (!(t1 > t0))
        return 0;
    int idx[2];
    double tnext[2], tstep[2];
    double tm = 0.5 * (t0 + t1);
    for (int k = 0; k < 2; k++) {
        int b = ax[k];
        // the starting column from a point just inside the clipped segment
        double p = x[b] + (t0 + 1e-9 * (tm - t0)) * dir[b];
        int i = (int)floor((p - s->lo[b]) / s->d[b]);
        i = i < 0 ? 0 : i >= s->n[b] ? s->n[b] - 1 : i;
        idx[k] = i;
        if (dir[b] > 0) {
            tnext[k] = (s->lo[b] + (i + 1) * s->d[b] - x[b]) / dir[b];
            tstep[k] = s->d[b] / dir[b];
        } else if (dir[b] < 0) {
            tnext[k] = (s->lo[b] + i * s->d[b] - x[b]) / dir[b];
            tstep[k] = -s->d[b] / dir[b];
        } else {
            tnext[k] = INFINITY;
            tstep[k] = INFINITY;
        }
    }
    double sum = 0, t = t0;
    int guard = f->nu + f->nv + 4;
    while (t < t1 && guard-- > 0) {
        int k = tnext[0] < tnext[1] ? 0 : 1;
        double te = tnext[k] < t1 ? tnext[k] : t1;
        if (te > t) {
            const fm_ray *r =
                fm_fam_ray(f, (size_t)idx[0] + (size_t)f->nu * (size_t)idx[1]);
            double sa = x[a] + t * dir[a], sb = x[a] + te * dir[a];
            if (sa > sb) {
                double tmp = sa;
                sa = sb;
                sb = tmp;
            }
            sum += ray_overlap(r, sa, sb) / fabs(dir[a]);
        }
        t = te;
        if (t >= t1)
            break;
        int b = ax[k];
        idx[k] += dir[b] > 0 ? 1 : -1;
        if (idx[k] < 0 || idx[k] >= s->n[b])
            break;
        tnext[k] += tstep[k];
    }
    return sum;
}

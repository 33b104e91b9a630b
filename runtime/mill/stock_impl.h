/* stock_impl.h: the inside of the tri-dexel workpiece, shared by
 * stock.c (build, queries), stock_cut.c (removal), stock_compare.c (eq. 11)
 * and stock_mesh.c (STL).  Nothing outside these files includes it.
 *
 * One lattice of cell centres c[a][i] = lo[a] + (i + 0.5) d[a] serves all
 * three families: the ray of family a at (iu, iv) runs along axis a through
 * (c[u][iu], c[v][iv]), so a lattice edge along a IS a stretch of an a-ray
 * and the mesher can put its vertices on exact ray ends.
 *
 * Checkpoints are cheap: the rays of a family are stored in blocks of
 * FM_RBLOCK consecutive rays (row segments), and copies of a stock share
 * their blocks by reference count.  A block is copied only when a cut is
 * about to write into it while another stock still holds it
 * (copy-on-write), so a copy costs a table of pointers, and the stocks
 * then grow apart by the blocks their cuts touch.  Rays are read with
 * fm_fam_ray and written only through fm_fam_ray_w, which un-shares.
 * Several threads may read, copy and free stocks that share blocks; one
 * stock is not cut by two threads at once, nor copied while it is cut.
 */
#ifndef FM_STOCK_IMPL_H
#define FM_STOCK_IMPL_H

#include <stdatomic.h>

#include "mill/stock.h"

/* intervals stored inside the ray itself: a block, a slot or a pocket
 * leaves at most two on almost every ray, so only rare rays reach the heap */
#define FM_RAY_INLINE 2

/* interval ends closer than this (m) are one point: slivers thinner than
 * this are dropped and grazing contacts cut nothing */
#define FM_STOCK_EPS 1e-12

/* a cut shorter than this (m) that would split one interval in two is a
 * grazing contact: its depth into the material is below 1e-14 m, rounding
 * decides whether it happens, and it would only change the topology */
#define FM_STOCK_MINCUT 1e-8

/* one dexel: the sorted disjoint material intervals [v[2k], v[2k+1]] along
 * the ray; v is u.in while cap == 0, else the heap array u.heap */
typedef struct fm_ray {
    int n;   /* intervals */
    int cap; /* heap capacity in intervals, 0 while inline */
    union {
        double in[2 * FM_RAY_INLINE];
        double *heap;
    } u;
} fm_ray;

/* rays per block: a power of two (64 rays: 2.5 KB) */
#define FM_RBLOCK_SHIFT 6
#define FM_RBLOCK (1 << FM_RBLOCK_SHIFT)

/* FM_RBLOCK consecutive rays, shared by every stock that holds it; the
 * heap arrays of its rays belong to the block */
typedef struct fm_rblock {
    atomic_int refs; /* stocks holding the block */
    fm_ray ray[FM_RBLOCK];
} fm_rblock;

/* the rays along one axis; u < v are the two other axes */
typedef struct fm_family {
    int axis, u, v;
    int nu, nv;
    fm_rblock **blk; /* ray k = iu + nu * iv is blk[k / FM_RBLOCK]->ray[k %
                        FM_RBLOCK]; nblk blocks, the last one partly used */
    size_t nblk;
} fm_family;

struct fm_stock {
    double lo[3], hi[3]; /* the block the stock was made from          */
    double d[3];         /* lattice spacing per axis (<= requested h)  */
    double h;            /* requested spacing                          */
    int n[3];            /* cells (= rays) per axis                    */
    double *c[3];        /* cell-centre coordinates per axis           */
    fm_family fam[3];
    size_t heap_bytes;   /* intervals that overflowed to the heap      */
    int nomem;           /* a cut could not grow a ray: result partial */
};

/* the interval array of a ray */
static inline double *fm_ray_v(fm_ray *r)
{
    return r->cap ? r->u.heap : r->u.in;
}
static inline const double *fm_ray_cv(const fm_ray *r)
{
    return r->cap ? r->u.heap : r->u.in;
}

/* ray k of a family, for reading */
static inline const fm_ray *fm_fam_ray(const fm_family *f, size_t k)
{
    return &f->blk[k >> FM_RBLOCK_SHIFT]->ray[k & (FM_RBLOCK - 1)];
}

/* ray k of a family of s, for writing: its block is first copied if
 * another stock shares it.  NULL when out of memory (s->nomem is set) */
fm_ray *fm_fam_ray_w(fm_stock *s, fm_family *f, size_t k);

/* remove [c0, c1] from the ray (from fm_fam_ray_w); FM_OK, or FM_FAIL when
 * the ray cannot grow (then the ray is unchanged and s->nomem is set) */
int fm_ray_subtract(fm_stock *s, fm_ray *r, double c0, double c1);

/* index of the cell (= ray) containing coordinate x along axis a, or -1
 * outside the lattice */
static inline int fm_stock_cell(const fm_stock *s, int a, double x)
{
    double f = (x - s->lo[a]) / s->d[a];
    if (!(f >= 0) || f >= s->n[a])
        return -1;
    int i = (int)f;
    return i < s->n[a] ? i : s->n[a] - 1;
}

#endif

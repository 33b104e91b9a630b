/* stock_impl.h: the inside of the tri-dexel workpiece, shared by
 * stock.c (build, queries), stock_cut.c (removal), stock_compare.c (eq. 11)
 * and stock_mesh.c (STL).  Nothing outside these files includes it.
 *
 * One lattice of cell centres c[a][i] = lo[a] + (i + 0.5) d[a] serves all
 * three families: the ray of family a at (iu, iv) runs along axis a through
 * (c[u][iu], c[v][iv]), so a lattice edge along a IS a stretch of an a-ray
 * and the mesher can put its vertices on exact ray ends.
 */
#ifndef FM_STOCK_IMPL_H
#define FM_STOCK_IMPL_H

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

/* the rays along one axis; u < v are the two other axes */
typedef struct fm_family {
    int axis, u, v;
    int nu, nv;
    fm_ray *ray; /* nu * nv, index iu + nu * iv */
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

/* remove [c0, c1] from the ray; 0, or -1 when the ray cannot grow (then
 * the ray is unchanged and s->nomem is set) */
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

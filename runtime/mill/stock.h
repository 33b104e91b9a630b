/* stock.h: the workpiece as a tri-dexel model.
 *
 * Three families of rays on regular grids, along x, y and z, each holding
 * the sorted material intervals [enter, leave] it crosses.  Interval ends
 * are exact along the ray (continuous), so faces normal to each family are
 * as precise as floating point; the grid spacing only limits positions
 * across the rays.  All coordinates are in the stock (workpiece) frame, in
 * metres.
 */
#ifndef FM_STOCK_H
#define FM_STOCK_H

#include <stdio.h>
#include "base/base.h"

typedef struct fm_stock fm_stock;

/* an axis-aligned block [lo, hi] sampled with rays every `spacing` metres
 * (rays through cell centres); NULL and err on bad sizes or memory */
fm_stock *fm_stock_block(const double lo[3], const double hi[3],
                         double spacing, fm_error *err);
/* a copy that behaves as a deep copy (cutting one never changes the
 * other); cheap: the copies share the rays' storage in blocks, and a cut
 * copies a block before it writes into one that is shared.  NULL when out
 * of memory.  Stocks sharing blocks may live in different threads. */
fm_stock *fm_stock_copy(const fm_stock *s);
void fm_stock_free(fm_stock *s);

/* a flat-end cutter: a solid cylinder of radius r from its tip centre
 * `tip` along the unit axis `axis` (tip towards shank) over length len */
typedef struct fm_cyl {
    double tip[3];
    double axis[3];
    double r, len;
} fm_cyl;

/* remove the volume swept by the cylinder as it moves linearly from a to b
 * (same r and len); exact for a translation, and for a change of axis
 * correct to second order in the angle between a.axis and b.axis on the
 * cylinder's faces and within 1 um at its rims (stock_cut.c) */
void fm_stock_cut(fm_stock *s, const fm_cyl *a, const fm_cyl *b);
/* the same for a path: the sweeps from c[k] to c[k + 1] for k < n - 1
 * (c[0] alone if n is 1), all in one pass over the rays, which costs
 * little more than one fm_stock_cut for a short path that vibrates or
 * turns slightly (every piece's exact interval is computed only on the
 * rays where a bound of it still meets material: stock_cut.c) */
void fm_stock_cut_path(fm_stock *s, const fm_cyl *c, int n);

/* 1 while every cut was complete; 0 once a cut could not allocate (rare:
 * only rays holding more than two intervals use the heap) */
int fm_stock_ok(const fm_stock *s);

/* 1 if x is inside material (from the dexels nearest to x) */
int fm_stock_inside(const fm_stock *s, const double x[3]);

/* length of material along the segment from x over len metres in the unit
 * direction dir */
double fm_stock_material_along(const fm_stock *s, const double x[3],
                               const double dir[3], double len);

/* material volume, m^3 (the mean over the three ray families) */
double fm_stock_volume(const fm_stock *s);

/* bounding box and spacing */
void fm_stock_bounds(const fm_stock *s, double lo[3], double hi[3],
                     double *spacing);
/* memory the stock would hold alone, bytes */
size_t fm_stock_bytes(const fm_stock *s);
/* memory it holds that no other stock shares: what a checkpoint costs */
size_t fm_stock_own_bytes(const fm_stock *s);

/* eq. 11: compare a simulated workpiece with the ideal one (same grids).
 * For every ray and every interval end, the signed deviation along the ray
 * of the actual boundary from the ideal one: > 0 where material was left
 * (undercut), < 0 where too much was removed (overcut). */
typedef struct fm_face_err {
    int n;              /* boundary points compared      */
    double max_abs;     /* m */
    double rms;         /* m */
    double mean;        /* signed, m */
} fm_face_err;

typedef struct fm_stock_diff {
    /* per face of the stock frame: index 2*axis + (0: facing -axis,
     * 1: facing +axis), i.e. -x, +x, -y, +y, -z, +z */
    fm_face_err face[6];
    fm_face_err all;
    double sum_abs[3];  /* eq. 11's sum of |d_delta| per ray family, m */
    int topo[3];        /* rays whose interval count differs (an interval
                           appeared or vanished), per family: they are not
                           in face/all; their sum_abs share is the length
                           of the symmetric difference along the ray */
} fm_stock_diff;

/* fills diff; if csv is not NULL writes one line per compared boundary
 * point: axis,i,j,s_ideal,s_actual,deviation */
int fm_stock_compare(const fm_stock *actual, const fm_stock *ideal,
                     fm_stock_diff *diff, FILE *csv, fm_error *err);
/* the same, with only the points whose |deviation| exceeds csv_min (m)
 * in the CSV (csv_min < 0: every point); *rows (may be NULL) receives the
 * count of lines written.  The statistics still cover every point. */
int fm_stock_compare_csv(const fm_stock *actual, const fm_stock *ideal,
                         fm_stock_diff *diff, FILE *csv, double csv_min,
                         long *rows, fm_error *err);

/* closed triangulated surface of the material, binary STL, flat faces
 * merged (mill/mesh.h has the mesh itself and the .vtp with deviations);
 * any stream */
int fm_stock_write_stl(const fm_stock *s, FILE *f, fm_error *err);

#endif

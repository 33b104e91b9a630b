/* mesh.h: the surface of a tri-dexel workpiece as a triangle mesh, and
 * the two files it is written to (docs/workpiece.md):
 *  - binary STL, the geometry (any CAD or slicer opens it);
 *  - VTK XML PolyData (.vtp), the geometry with the deviation from the
 *    ideal workpiece as a point field, which ParaView colours directly.
 *
 * The mesh is closed and compact: Surface Nets on the dexel lattice, with
 * flat patches (lattice quads in one axis-normal plane with one deviation)
 * merged into one fan per rectangle that keeps every vertex on its border,
 * so no vertex of a neighbour lies inside another's edge (no T-junction)
 * and the mesh stays watertight.  A flat block costs triangles in
 * proportion to its edges' length, not its faces' area.
 */
#ifndef FM_MESH_H
#define FM_MESH_H

#include <stdio.h>
#include "mill/stock.h"

#ifdef __cplusplus
extern "C" {
#endif

/* a triangle soup: corner k of triangle t is pt[3 t + k] (counter-
 * clockwise seen from outside the material), shared corners bit-identical */
typedef struct fm_mesh {
    long ntri;
    float (*pt)[3];  /* 3 ntri corners, m                                  */
    float *dev;      /* 3 ntri deviations from the ideal workpiece, m (NULL
                        without one): NaN where no dexel end of the vertex
                        pairs with the ideal (an interval appeared or
                        vanished), 0 within the tolerance                  */
    long cap;        /* triangles allocated                                */
    /* what the merging did */
    long quads;      /* lattice quads of the surface                       */
    long quads_merged; /* of them, inside merged flat patches              */
    long patches;    /* merged patches (one fan each)                      */
} fm_mesh;

/* the closed surface of s.  With ideal (same grid) every vertex carries
 * the deviation of the dexel ends it is made of (stock.h's sign: > 0
 * material left); deviations within dev_tol of 0 count as 0, both in the
 * field and when deciding what is flat enough to merge.  0, or -1 and err
 * (out of memory, different grids). */
int fm_stock_mesh(const fm_stock *s, const fm_stock *ideal, double dev_tol,
                  fm_mesh *mesh, fm_error *err);
void fm_mesh_free(fm_mesh *mesh);

/* binary STL, m; title goes into the 80-byte header (may be NULL).  Any
 * stream: the triangle count is known before the first byte. */
int fm_mesh_write_stl(const fm_mesh *mesh, FILE *f, const char *title,
                      fm_error *err);

/* VTK XML PolyData, file version 0.1, base64 binary (header_type UInt64,
 * little-endian): shared corners welded into points, triangles as polys,
 * point field "deviation" (m; 0 everywhere without an ideal).  *npoints
 * (may be NULL) receives the point count. */
int fm_mesh_write_vtp(const fm_mesh *mesh, FILE *f, long *npoints,
                      fm_error *err);

#ifdef __cplusplus
}
#endif

#endif

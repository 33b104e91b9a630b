/* massprops.h: mass, centre of mass and inertia of solids of uniform
 * density: URDF's box, cylinder and sphere, and the solid a closed
 * triangle mesh (STL or OBJ) bounds.  import-urdf gives them to links
 * that have no <inertial> (docs/model-format.md, "Inertia from
 * geometry"), as MuJoCo's inertiafromgeom does.
 *
 * Inertias are about the centre of mass, as tensor entries in the order
 * xx yy zz xy xz yz (xy = -integral of x y dm, as URDF's ixy). */
#ifndef FM_MASSPROPS_H
#define FM_MASSPROPS_H

#include "base/base.h"

typedef struct fm_massprops {
    double mass;              /* kg                                       */
    double com[3];            /* m, in the frame the solid is given in    */
    double I[6];              /* kg m^2, about com, in that frame's axes  */
} fm_massprops;

/* the primitives at their URDF origin: the box of edge lengths size, the
 * cylinder along z, centred; the sphere */
void fm_mp_box(double rho, const double size[3], fm_massprops *p);
void fm_mp_cylinder(double rho, double radius, double length,
                    fm_massprops *p);
void fm_mp_sphere(double rho, double radius, fm_massprops *p);

/* p, given in a frame placed at (xyz, URDF rpy), expressed in the parent
 * frame */
void fm_mp_place(fm_massprops *p, const double xyz[3], const double rpy[3]);

/* out = R I R^T: inertia I in axes turned by the rotation R (row-major) */
void fm_inertia_rotate(const double R[9], const double I[6], double out[6]);

/* acc = acc and p together (the mass-weighted CoM, parallel axes); acc
 * starts zeroed */
void fm_mp_add(fm_massprops *acc, const fm_massprops *p);

/* the solid bounded by the triangle mesh in path: binary or ASCII STL,
 * or Wavefront OBJ (by the extension .obj), each coordinate multiplied
 * by scale (URDF's <mesh scale>).  Triangles facing inward are taken as
 * the same solid, *flipped set.  FM_OK, or FM_BADINPUT with err
 * ("path:line:col: what" in a text file): unreadable, truncated, not a
 * mesh, not closed (its faces' area vectors do not sum to zero), or no
 * volume. */
int fm_mp_mesh(const char *path, const double scale[3], double rho,
               fm_massprops *p, int *flipped, fm_error *err);

#endif

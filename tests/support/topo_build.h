/* topo_build.h: robot topologies built in memory, without YAML, for tests
 * and benchmarks.
 *
 * A small builder (fm_tb_init, fm_tb_add, fm_tb_mass, fm_tb_spring) and the
 * reference models built with it.  Every topology is malloc'ed and freed
 * with fm_topo_free.  Bodies must be added depth-first from the base (the
 * DOF order of topo.h); names and parameter names are made from indices.
 */
#ifndef FM_TOPO_BUILD_H
#define FM_TOPO_BUILD_H

#include "generator/topo.h"

//---- builder ----

/* an empty topology named name, gravity (0, 0, -9.81), TCP on the base */
void fm_tb_init(fm_topo *t, const char *name);

/* append a body (massless, actuated if it has a joint) and return its
 * index; xyz/rpy may be NULL for zero; axis is normalised (NULL: z) */
int fm_tb_add(fm_topo *t, int parent, enum fm_joint joint, const double *xyz,
              const double *rpy, const double *axis);

/* give body b a mass, CoM (body frame) and inertia about the CoM
 * (xx yy zz xy xz yz); com/inertia may be NULL for zero */
void fm_tb_mass(fm_topo *t, int b, double m, const double *com,
                const double *inertia);

/* make body b's mass the runtime parameter named "m<b>" with default m;
 * returns the parameter index */
int fm_tb_mass_param(fm_topo *t, int b, double m);

/* make body b's joint unactuated with stiffness k and damping d, as two
 * new parameters "k<b>" and "d<b>" */
void fm_tb_spring(fm_topo *t, int b, double k, double d, enum fm_flex flex);

/* a parameter; returns its index */
int fm_tb_param(fm_topo *t, const char *name, double value,
                enum fm_param_kind kind);

//---- reference models ----

/* revolute about y at the origin, point mass m at (0, 0, -l) with inertia
 * iyy about its CoM: M = m l^2 + iyy, F_gravity = -m g l sin q */
void fm_tb_pendulum(fm_topo *t, double m, double l, double iyy);

/* two revolute joints about y, point masses m1 at (0,0,-l1) in body 1 and
 * m2 at (0,0,-l2) in body 2, joint 2 at the tip of link 1 */
void fm_tb_double_pendulum(fm_topo *t, double m1, double l1, double m2,
                           double l2);

/* the tool-mass system of the paper (4.1): supports moving along x and y
 * (actuated prismatic, masses msx and msy), then x and y springs (k 1e5,
 * d 4e3, unactuated) carrying the 200 kg tool.  DOFs: sx sy ux uy;
 * parameters k2 d2 k3 d3 (stiffness, damping of bodies 2 and 3). */
void fm_tb_tool_mass(fm_topo *t, double msx, double msy);

enum fm_tb_chain {
    FM_TB_DH,      /* axes alternating z and x (DH-like), offsets along them */
    FM_TB_SKEW     /* skewed axes and offsets, generic full inertias        */
};

/* serial chain of n revolute DOFs, a mass and a generic inertia at every
 * body, TCP offset from the last body; deterministic */
void fm_tb_chain(fm_topo *t, int n, enum fm_tb_chain kind);

/* a tree: a trunk of 3 DOFs (revolute z, y, y), a branch from body 1 with
 * a revolute x and a prismatic DOF, a fixed body with mass on the trunk;
 * TCP on the trunk's tip */
void fm_tb_tree(fm_topo *t);

/* nseg segments, each an actuated revolute joint followed by three massless
 * unactuated frames (z, x, y: the tri-axial flexibility of the paper's eq.
 * 10, with springs), then the link mass.  merged = 1 builds the same robot
 * without the flexible frames (the rigid model written directly). */
void fm_tb_triaxial(fm_topo *t, int nseg, int merged);

#endif

/* dyn_int.h: what the formulation files (dyn*.c) share.
 *
 * Frames.  Only bodies with a joint get a symbolic frame: one per DOF.  A
 * fixed body is welded, by a constant transform E, to the frame of its
 * nearest moving ancestor (or to the world), so fixed joints, chains of
 * constant origins and axis alignments cost nothing: they are folded into
 * the constants D that link one symbolic frame to the next.  A DOF frame
 * is turned so that its joint axis is its z axis (the rotation has four
 * non-trivial entries).
 *
 * The free turn of a DOF frame about its axis is chosen DH-like: so that
 * the constant rotation to its first child's joint frame is Rx(b) Rz(g),
 * and D Rz(q) = Rx(b) Rz(q + g) costs a third of a dense D's flops.
 *
 * Reference frames.  Each tree hanging from the world is computed in the
 * frame of its first moving body (its "root"), not in the world: in that
 * frame nothing depends on the root's q, so M does not depend on q1 and
 * the first links are constants.  M, h and F are frame invariant; the
 * world-frame quantities (TCP, J, COM) are rotated back at the end.
 *
 * Names (fm_ex_hint) carry 0-based DOF numbers, like the emitter's S<k> and
 * C<k>: R2_13 is row 1, column 3 of DOF 2's axis-aligned frame in its
 * root's coords, p2_x its origin, oz2 = o x z, Ic2_* its composite inertia,
 * F2_1..6 = Ic S; wL2, dwL2, aL2, fL2 the h recursion in DOF 2's own frame;
 * Rw0/pw0 a root in the world, g0 gravity in the root's coords.
 */
#ifndef FM_DYN_INT_H
#define FM_DYN_INT_H

#include "generator/dyn.h"

/* a symbolic frame: rotation (row-major) and origin, in reference coords */
typedef struct dyn_frame {
    fm_ex R[9], p[3];
} dyn_frame;

/* a spatial motion or force vector: angular (or moment) first */
typedef struct dyn_sv {
    fm_ex a[3], l[3];
} dyn_sv;

/* a spatial inertia about the reference origin: 10 numbers */
typedef struct dyn_inertia {
    fm_ex m, h[3];      /* mass, first moment m*c                   */
    fm_ex I[6];         /* about the origin: xx yy zz xy xz yz      */
} dyn_inertia;

/* the builder threaded through the formulations */
typedef struct dynb {
    const fm_topo *t;
    fm_expool *x;
    fm_dyn *d;
    int n, nb;            /* DOFs (moving joints, mimics included), bodies */
    int *dof;             /* body -> DOF or -1                             */
    int *body;            /* DOF -> body                                   */
    /* coordinates: DOF j turns by qm[j] q[qi[j]] + qo[j].  Without mimic
     * joints (mimic = 0) DOF j is coordinate j (qi[j] = j, qm = 1, qo =
     * 0) and nq = n; a mimic's motion subspace then adds to its leader's
     * column with the multiplier: M = G^T M_j G, h = G^T h_j, J = J_j G
     * with G[j][qi[j]] = qm[j] (the derivation opens dyn.c) */
    int nq, mimic;
    int *qi;
    double *qm, *qo;
    int *frame;           /* body -> DOF of its symbolic frame, -1: world  */
    double (*E)[12];      /* body -> constant pose in its frame (R9, p3)   */
    double (*D)[12];      /* DOF -> constant pose of its joint frame,
                             axis-aligned, in the parent's frame          */
    int *pd;              /* DOF -> parent DOF, -1 for a root              */
    int *root;            /* DOF -> root DOF of its tree                   */
    dyn_frame *F;         /* DOF -> frame, in its root's coordinates       */
    dyn_frame *W;         /* DOF -> world pose of its root's frame (roots) */
    dyn_sv *S;            /* DOF -> motion subspace at the reference origin */
    dyn_inertia *I;       /* DOF -> inertia of what is welded to the frame */
    int *hasI;            /* DOF -> 1 if I is not zero                     */
    dyn_inertia *Ic;      /* DOF -> composite inertia of the subtree       */
    dyn_inertia *IL;      /* DOF -> I in the DOF's own frame: constants
                             (but for a parametric mass)                  */
    double *phi;          /* DOF -> turn of its aligned frame about z      */
    int *split;           /* DOF -> 1 if D = Dx Rz(gam), Dx a rotation
                             about x: then D Rz(q) = Dx Rz(q + gam)       */
    double (*Dx)[9], *gam;
} dynb;

/* cos and sin of q_j + gam_j from those of q_j (revolute, split DOFs) */
void dyn_turn_angle(dynb *b, int j, fm_ex c, fm_ex s, fm_ex *cg, fm_ex *sg);

/* the joint value of DOF j and its rate: q[j] and qd[j], or for a mimic
 * qm q[qi] + qo and qm qd[qi] */
fm_ex dyn_angle(dynb *b, int j);
fm_ex dyn_rate(dynb *b, int j);
/* add DOF j's generalized entry v into coordinate entry *acc: qm[j] v */
void dyn_gather(dynb *b, int j, fm_ex v, fm_ex *acc);

//---- symbolic vector algebra (dyn_vec.c) ----

fm_ex dv_k(dynb *b, double v);
fm_ex dv_dot(dynb *b, const fm_ex u[3], const fm_ex v[3]);
void dv_add(dynb *b, const fm_ex u[3], const fm_ex v[3], fm_ex out[3]);
void dv_sub(dynb *b, const fm_ex u[3], const fm_ex v[3], fm_ex out[3]);
void dv_scale(dynb *b, fm_ex s, const fm_ex u[3], fm_ex out[3]);
void dv_cross(dynb *b, const fm_ex u[3], const fm_ex v[3], fm_ex out[3]);
void dv_const(dynb *b, const double c[3], fm_ex out[3]);
/* gravity as the base accelerating upwards: -g, world frame */
void dv_base_accel(dynb *b, fm_ex out[3]);
/* R u for a symbolic R (row-major 9) */
void dv_rot(dynb *b, const fm_ex R[9], const fm_ex u[3], fm_ex out[3]);
/* C u for a constant C */
void dv_cmat(dynb *b, const double C[9], const fm_ex u[3], fm_ex out[3]);
/* R c for a constant c; R C for a constant C */
void dv_rotc(dynb *b, const fm_ex R[9], const double c[3], fm_ex out[3]);
void dv_matc(dynb *b, const fm_ex R[9], const double C[9], fm_ex out[9]);
/* K Rz(q) from c = cos q, s = sin q: the first two columns turn */
void dv_turnz(dynb *b, const fm_ex K[9], fm_ex c, fm_ex s, fm_ex out[9]);
/* symmetric 3x3 (xx yy zz xy xz yz) times u */
void dv_symv(dynb *b, const fm_ex I[6], const fm_ex u[3], fm_ex out[3]);
/* spatial algebra */
fm_ex dv_sdot(dynb *b, const dyn_sv *u, const dyn_sv *f);
void dv_sadd(dynb *b, const dyn_sv *u, const dyn_sv *v, dyn_sv *out);
void dv_inertia_mul(dynb *b, const dyn_inertia *I, const dyn_sv *u,
                    dyn_sv *out);
void dv_inertia_add(dynb *b, const dyn_inertia *u, const dyn_inertia *v,
                    dyn_inertia *out);
void dv_inertia_zero(dynb *b, dyn_inertia *I);
/* name hint "<fmt><suffix>" on a non-trivial node */
void dv_hint(dynb *b, fm_ex e, const char *fmt, int index, const char *suffix);
void dv_hint3(dynb *b, const fm_ex v[3], const char *fmt, int index);

//---- constant geometry (dyn_vec.c) ----

/* rotation of URDF rpy (Rz Ry Rx), entries within 1e-15 of 0, +-1 snapped */
void dc_rpy(const double rpy[3], double R[9]);
/* a rotation whose z column is the unit axis a; a signed permutation when
 * a is a coordinate axis */
void dc_align(const double a[3], double A[9]);
/* poses as R9 + p3: c = a * b */
void dc_pose_mul(const double a[12], const double b[12], double c[12]);
void dc_pose_id(double a[12]);

//---- formulations ----

int dyn_kinematics(dynb *b, fm_error *err);   /* dyn_kin.c: frames, S  */
void dyn_tcp(dynb *b);                         /* dyn_kin.c: TCP, J, COM */
/* the TCP's constant pose in its DOF frame; that frame, or -1 (world) */
int dyn_tcp_const(dynb *b, double et[12]);
/* the TCP point in reference coords; its DOF frame, or -1 (world) */
int dyn_tcp_point(dynb *b, fm_ex P[3]);
int dyn_inertias(dynb *b, fm_error *err);     /* dyn_mass.c: I, Ic     */
void dyn_mass(dynb *b);                        /* dyn_mass.c: M, F_grav */
/* dyn_bias.c: h, Jdqd; the inverse dynamics; FM_FAIL when out of memory */
int dyn_bias(dynb *b);
int dyn_inverse(dynb *b);
/* dyn_aba.c: the forward dynamics (articulated bodies); FM_FAIL when out
 * of memory; d->fwd stays NULL for a model with mimic joints */
int dyn_forward(dynb *b);

/* the joint of DOF j, for the recursions in DOF frames (dyn_bias.c):
 * child frame = parent frame * (R, r) */
typedef struct dyn_joint {
    fm_ex R[9];         /* D Rz(q) (revolute) or D: once per joint, so
                           that a dense D costs 15 flops per vector    */
    fm_ex r[3];         /* origin of the child in the parent        */
} dyn_joint;

void dyn_joint_of(dynb *b, int j, dyn_joint *J);
/* R^T u (parent to child coordinates) and R u */
void dyn_joint_rt(dynb *b, const dyn_joint *J, const fm_ex u[3],
                  fm_ex out[3]);
void dyn_joint_r(dynb *b, const dyn_joint *J, const fm_ex u[3],
                 fm_ex out[3]);
/* a child-frame force in the parent frame: [R n + r x R f ; R f] */
void dyn_force_out(dynb *b, const dyn_joint *J, const dyn_sv *f,
                   dyn_sv *out);
/* the planar part of u x (e_z s): (u_y s, -u_x s, 0) */
void dyn_cross_ez(dynb *b, const fm_ex u[3], fm_ex s, fm_ex out[3]);

#endif

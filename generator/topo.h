/* topo.h: a robot topology, as the generator sees it.
 *
 * Readers (model_yaml.c, urdf.c) expand every piece of sugar (tri-axial
 * joints, segmented links) into this flat tree of bodies, each with at most
 * one joint.  Bodies are stored in DOF order: depth-first from the base,
 * children in file order (the order of KDL and MuJoCo).  DOF k is the k-th
 * body whose joint is not FM_JOINT_FIXED and not a mimic (fm_body_is_dof).
 */
#ifndef FM_TOPO_H
#define FM_TOPO_H

#include "base/base.h"

enum fm_joint { FM_JOINT_FIXED, FM_JOINT_REVOLUTE, FM_JOINT_PRISMATIC };

/* unactuated DOFs by origin, so that reports can separate the joints'
 * compliance from the links' */
enum fm_flex { FM_FLEX_NONE, FM_FLEX_JOINT, FM_FLEX_LINK };

typedef struct fm_body {
    char name[FM_NAME_MAX];   /* validated C identifier                    */
    int parent;               /* index of parent body; -1 = base (world)   */

    /* joint between parent and this body, URDF conventions: the joint frame
     * is at origin_xyz/origin_rpy in the parent's frame, the body frame is
     * the joint frame moved by q along/about axis */
    enum fm_joint joint;
    double origin_xyz[3];
    double origin_rpy[3];     /* fixed-axis roll, pitch, yaw (URDF)        */
    double axis[3];           /* unit, in the joint frame                  */

    int actuated;             /* 1: driven by a motor; 0: spring/damper    */
    enum fm_flex flex;        /* unactuated: what the spring stands for    */
    double armature;          /* actuated: rotor inertia reflected to joint */
    int k_param, d_param;     /* unactuated: indices into fm_topo.param    */

    /* inertial, in the body frame; a frame with mass 0 and mass_param < 0
     * is massless and costs nothing */
    double mass;
    int mass_param;           /* >= 0: mass is this runtime parameter      */
    double com[3];
    double inertia[6];        /* about the CoM: xx yy zz xy xz yz          */
    int inertia_unchecked;    /* 1: taken as given (unchecked: true), not
                                 checked physical                         */

    /* a mimic joint (mimic = 1) has no coordinate of its own: its value is
     * mimic_mult * q_L + mimic_off, q_L the coordinate of the joint of body
     * mimic_of, a moving joint that is no mimic itself (a gear pair, the
     * second jaw of a gripper).  Not a DOF: fm_body_is_dof */
    int mimic, mimic_of;
    double mimic_mult, mimic_off;

    /* joint limits, each present when its FM_LIMIT_* bit is set in limits:
     * position q_lo < q_hi (rad or m), velocity qd_max > 0 (rad/s or m/s),
     * effort tau_max > 0 (N.m or N).  Data for the simulation, not used by
     * the dynamics */
    unsigned limits;
    double q_lo, q_hi, qd_max, tau_max;

    int line, col;            /* where it was defined (1-based), for errors */
} fm_body;

enum { FM_LIMIT_POS = 1, FM_LIMIT_VEL = 2, FM_LIMIT_EFFORT = 4 };

/* 1 if body b's joint is a DOF: a moving joint that is not a mimic */
static inline int fm_body_is_dof(const fm_body *b)
{
    return b->joint != FM_JOINT_FIXED && !b->mimic;
}

/* JOINT_DAMPING and FRICTION: an actuated joint's viscous damping
 * (N.m.s/rad or N.s/m) and Coulomb friction (N.m or N), named
 * damping_BODY and friction_BODY; data for the simulation, which the
 * generated kernels do not use */
enum fm_param_kind { FM_PARAM_STIFFNESS, FM_PARAM_DAMPING, FM_PARAM_MASS,
                     FM_PARAM_OTHER, FM_PARAM_JOINT_DAMPING,
                     FM_PARAM_FRICTION };

typedef struct fm_param {
    char name[FM_NAME_MAX];   /* validated C identifier                    */
    double value;             /* default                                   */
    enum fm_param_kind kind;
} fm_param;

/* a named configuration of the actuated DOFs (unactuated ones at zero),
 * e.g. the pose of a milling job */
typedef struct fm_pose {
    char name[FM_NAME_MAX];
    double *q;                /* nact values, in actuated-DOF order (owned) */
} fm_pose;

typedef struct fm_topo {
    char name[FM_NAME_MAX];   /* validated C identifier: the code prefix   */
    char source[512];         /* file it was read from                     */
    fm_body *body;            /* nbody, in DOF order (owned)               */
    int nbody;
    fm_param *param;          /* nparam (owned)                            */
    int nparam;
    int tcp_body;             /* the TCP frame is rigidly attached here    */
    double tcp_xyz[3], tcp_rpy[3];
    double gravity[3];        /* m/s^2 in the base frame                   */
    fm_pose *pose;            /* npose (owned)                             */
    int npose;
} fm_topo;

void fm_topo_free(fm_topo *t);

/* number of DOFs, and the DOF index of each body (-1 for a fixed joint) */
int fm_topo_ndof(const fm_topo *t);
int fm_topo_dof_of_body(const fm_topo *t, int body);

/* turn body b's moving joint into a fixed one at joint value v (rad or m):
 * the motion folds into the joint origin; limits and springs go */
void fm_body_freeze(fm_body *b, double v);

/* the rigid model the controller believes in: a copy of t in which every
 * unactuated joint becomes fixed at zero deflection (a mimic of one, at
 * its offset); same parameters */
int fm_topo_rigid(const fm_topo *t, fm_topo *out, fm_error *err);

/* readers: 0 on success; on failure fill err (code FM_BADINPUT, message
 * "file:line:col: ...") and leave *t empty */
int fm_topo_read_yaml(const char *path, fm_topo *t, fm_error *err);

/* URDF import: write an equivalent YAML model.  overlay (may be NULL) is a
 * YAML file marking joints unactuated with k and d; tcp_link (may be NULL)
 * names the link carrying the TCP.  The default options of fm_urdf_opts. */
int fm_urdf_import(const char *urdf_path, const char *overlay_path,
                   const char *tcp_link, const char *yaml_out_path,
                   fm_error *err);

/* what the importer does with an inertia that is not physical (principal
 * moments violating the triangle inequality, or negative within the
 * rounding of the file's digits): keep it and warn, correct it, refuse it
 * (and, for FM_URDF_STRICT, any inertia that is not positive definite) */
enum fm_urdf_inertia { FM_URDF_KEEP, FM_URDF_FIX, FM_URDF_STRICT };

/* a joint fixed at a value by the importer (--freeze JOINT=value) */
typedef struct fm_urdf_freeze {
    const char *joint;        /* URDF joint name                           */
    double value;             /* rad or m; 0 for a floating/planar joint   */
} fm_urdf_freeze;

typedef struct fm_urdf_opts {
    const char *overlay_path; /* NULL: no flexibility                      */
    const char *tcp_link;     /* NULL: the last moving link, depth-first   */
    enum fm_urdf_inertia inertia;
    const fm_urdf_freeze *freeze;
    int nfreeze;
    /* links without an <inertial> get one from their collision geometry
     * (box, cylinder, sphere, STL or OBJ mesh) at a uniform density: when
     * no moving link has one (a kinematics-only file), or for every such
     * link with geometry_all; never with FM_URDF_STRICT */
    double density;           /* kg/m^3; 0: 1000, MuJoCo's default         */
    int geometry_all;
    /* where package://PKG/... meshes are looked for, before
     * ROS_PACKAGE_PATH and the directories above the URDF: DIR/PKG/...,
     * or DIR/... when DIR is named PKG */
    const char *const *package_path;
    int npackage_path;
    /* every rename, default and warning, one line each ("file:line:col:
     * ..." when it has a place); may be NULL */
    void (*note)(void *ctx, const char *msg);
    void *note_ctx;
    /* called with the YAML written to a temporary file, before it is
     * renamed into place: nonzero (and err set) keeps the previous output;
     * may be NULL */
    int (*check)(void *ctx, const char *yaml_path, fm_error *err);
    void *check_ctx;
} fm_urdf_opts;

/* FM_OK, or FM_BADINPUT / FM_FAIL with err filled */
int fm_urdf_import_opts(const char *urdf_path, const char *yaml_out_path,
                        const fm_urdf_opts *opts, fm_error *err);

#endif

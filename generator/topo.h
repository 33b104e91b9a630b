/* topo.h: a robot topology, as the generator sees it.
 *
 * Readers (model_yaml.c, urdf.c) expand every piece of sugar (tri-axial
 * joints, segmented links) into this flat tree of bodies, each with at most
 * one joint.  Bodies are stored in DOF order: depth-first from the base,
 * children in file order (the order of KDL and MuJoCo).  DOF k is the k-th
 * body whose joint is not FM_JOINT_FIXED.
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

    int line, col;            /* where it was defined (1-based), for errors */
} fm_body;

enum fm_param_kind { FM_PARAM_STIFFNESS, FM_PARAM_DAMPING, FM_PARAM_MASS,
                     FM_PARAM_OTHER };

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

/* the rigid model the controller believes in: a copy of t in which every
 * unactuated joint becomes fixed at zero deflection; same parameters */
int fm_topo_rigid(const fm_topo *t, fm_topo *out, fm_error *err);

/* readers: 0 on success; on failure fill err (code FM_BADINPUT, message
 * "file:line:col: ...") and leave *t empty */
int fm_topo_read_yaml(const char *path, fm_topo *t, fm_error *err);

/* URDF import: write an equivalent YAML model.  overlay (may be NULL) is a
 * YAML file marking joints unactuated with k and d; tcp_link (may be NULL)
 * names the link carrying the TCP. */
int fm_urdf_import(const char *urdf_path, const char *overlay_path,
                   const char *tcp_link, const char *yaml_out_path,
                   fm_error *err);

#endif

/* model_int.h: internals shared by the YAML model reader (model_yaml.c),
 * its sugar expansion (model_sugar.c) and the URDF importer (urdf.c).
 * Not a public interface. */
#ifndef FM_MODEL_INT_H
#define FM_MODEL_INT_H

#include "generator/topo.h"
#include "base/yamlin.h"

enum { YFLEX_NONE, YFLEX_TRIAXIAL, YFLEX_TORSIONAL };

#define FM_SEG_MAX 64   /* segments of one link */

/* one body as written in the file, before its sugar is expanded */
typedef struct ybody {
    char name[FM_NAME_MAX];
    yaml_node_t *node;          /* the body's mapping, for messages         */
    yaml_node_t *parent_node;
    int parent;                 /* index into the file's bodies; -1 base    */

    enum fm_joint jtype;
    double xyz[3], rpy[3], axis[3];
    int actuated;
    double armature;
    double k, d;                /* unactuated joint                         */

    int flex;                   /* YFLEX_*                                  */
    double fk[3], fd[3];        /* triaxial: about z, x, y; torsional: [0]  */
    double pivot;               /* triaxial: the springs turn about the
                                   point pivot * axis of the joint frame    */
    yaml_node_t *flex_node;

    int has_mass;
    double mass;
    int mass_param;             /* index into fm_topo.param, or -1          */
    double com[3], inertia[6];
    yaml_node_t *mass_node;

    int nseg;                   /* 0: no segments                           */
    int seg_axis;               /* 0 x, 1 y, 2 z of the body frame          */
    double seg_len, seg_k, seg_d;
    yaml_node_t *seg_node;

    /* set by the expansion: the expanded body that children and the TCP
     * attach to, and where it sits in this body's frame (its axes are
     * parallel to the body frame at zero deflection) */
    int tip;
    double tip_off[3];
} ybody;

/* the state of one model read */
typedef struct mreader {
    fm_ydoc doc;
    fm_error *err;
    fm_topo *t;
    int cap_body, cap_param;
    ybody *yb;
    int nyb;
} mreader;

/* append a body (zeroed, no parent, no parameters); index or -1 */
int fm_mr_add_body(mreader *r, const char *name, yaml_node_t *at);
/* append a parameter; a name used twice is an error at `at`; index or -1 */
int fm_mr_add_param(mreader *r, const char *name, double value,
                    enum fm_param_kind kind, yaml_node_t *at);

/* expand file body b into plain bodies under expanded body `parent` */
int fm_mr_expand(mreader *r, ybody *b, int parent);

/* inertia checks: 0 if a valid inertia about the CoM (positive definite,
 * principal moments obey the triangle inequality); else -1 and *why */
int fm_inertia_check(const double I[6], const char **why);

/* the rigid-body split of a link into n segments along unit axis e (the
 * body axis seg_axis) over length len: segment j carries m/n at com_j (body
 * frame) and inertia I_j about its own CoM, all equal, such that the
 * segments together have exactly the given mass, CoM and inertia.  -1 if
 * the link is too slender for that split (I_j would not be physical). */
int fm_segment_split(double m, const double com[3], const double I[6],
                     int n, int axis, double len, double (*com_j)[3],
                     double Ij[6], const char **why);

/* rotation of URDF fixed-axis roll-pitch-yaw, R = Rz(y) Ry(p) Rx(r),
 * row-major, and back */
void fm_rpy_to_rot(const double rpy[3], double R[9]);
void fm_rot_to_rpy(const double R[9], double rpy[3]);
/* the joint frame of modified DH (Craig): RotX(alpha) TransX(a) RotZ(theta)
 * TransZ(d), as origin xyz and rpy */
void fm_mdh_origin(double alpha, double a, double d, double theta,
                   double xyz[3], double rpy[3]);

#endif

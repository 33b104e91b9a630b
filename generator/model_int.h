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

    int inertia_unchecked;      /* inertia: {..., unchecked: true}          */

    /* joint extras: a mimic (the joint follows body mimic_name's joint),
     * limits (FM_LIMIT_* bits), joint damping and friction */
    int mimic;
    char mimic_name[FM_NAME_MAX];
    double mimic_mult, mimic_off;
    yaml_node_t *mimic_node;
    unsigned limits;
    double q_lo, q_hi, qd_max, tau_max;
    int has_fv, has_fc;
    double fv, fc;
    yaml_node_t *fv_node, *fc_node;

    /* set by the walk: the expanded bodies [first, first + count) */
    int first, count;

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

/* inertia checks: 0 if a valid inertia about the CoM (positive
 * semi-definite, principal moments obey the triangle inequality, both
 * within 1e-12 of the largest moment); else -1 and *why */
int fm_inertia_check(const double I[6], const char **why);
/* the same, but positive definite (import-urdf --strict) */
int fm_inertia_check_pd(const double I[6], const char **why);

/* principal moments e (ascending) and axes (axis k in vec[3k..3k+2], its
 * largest component positive) of a symmetric I (xx yy zz xy xz yz), by
 * cyclic Jacobi rotations: + - * / and sqrt only, all correctly rounded,
 * so the generated constants are the same bits whatever LAPACK or libm is
 * installed; -1 if not finite or not converged.  Also the principal axes
 * of the generator's constant inertias (dyn_mass.c). */
int fm_inertia_principal(const double I[6], double e[3], double vec[9]);

/* what an inertia about the CoM is, the principal moments e compared
 * within tol (an absolute tolerance, the rounding of the values) plus
 * 1e-12 of the largest moment: OK; ROUNDED: physical, but the smallest
 * moment is below zero within the tolerance; TRIANGLE: I1 + I2 < I3;
 * NEGATIVE: a moment below zero beyond the tolerance; BAD: not finite */
enum { FM_INERTIA_OK, FM_INERTIA_ROUNDED, FM_INERTIA_TRIANGLE,
       FM_INERTIA_NEGATIVE, FM_INERTIA_BAD };
int fm_inertia_class(const double I[6], double tol, double e[3]);

/* import-urdf --fix-inertia: in the principal axes, moments below zero
 * (rounding) become 0, then a largest moment above the sum of the other
 * two comes down to that sum.  1 if I changed, 0 if not, -1 if not
 * finite */
int fm_inertia_fix(double I[6], double tol);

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
/* fold a joint value v (rad or m) of a revolute or prismatic joint with
 * unit axis into its origin: the origin of the joint frame moved by v */
void fm_joint_fold(enum fm_joint type, const double axis[3], double v,
                   double xyz[3], double rpy[3]);
/* the joint frame of modified DH (Craig): RotX(alpha) TransX(a) RotZ(theta)
 * TransZ(d), as origin xyz and rpy */
void fm_mdh_origin(double alpha, double a, double d, double theta,
                   double xyz[3], double rpy[3]);

#endif

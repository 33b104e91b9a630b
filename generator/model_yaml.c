/* model_yaml.c: the robot model file (docs/model-format.md) -> fm_topo.
 *
 * Two passes: every body is read and checked in file order (so errors come
 * in reading order), then the tree is walked depth-first from the base,
 * children in file order, and each body is expanded (model_sugar.c) into
 * plain bodies.  That walk fixes the DOF order.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "generator/model_int.h"

//---- growing the topology ----

int fm_mr_add_body(mreader *r, const char *name, yaml_node_t *at)
{
    fm_topo *t = r->t;
    for (int i = 0; i < t->nbody; i++)
        if (strcmp(t->body[i].name, name) == 0) {
            fm_yerr(&r->doc, at, r->err, "body name '%s' is used twice "
                    "(once made by the expansion of flexibility or "
                    "segments)", name);
            return -1; // an index: -1 is no body
        }
    if (t->nbody == r->cap_body) {
        int cap = r->cap_body ? 2 * r->cap_body : 16;
        fm_body *nb = realloc(t->body, cap * sizeof *nb);
        if (!nb) {
            fm_error_set(r->err, FM_FAIL, "out of memory");
            return -1;
        }
        t->body = nb;
        r->cap_body = cap;
    }
    fm_body *b = &t->body[t->nbody];
    memset(b, 0, sizeof *b);
    strcpy(b->name, name);
    b->parent = -1;
    b->k_param = b->d_param = b->mass_param = -1;
    b->line = fm_yline(at);
    b->col = fm_ycol(at);
    return t->nbody++;
}

int fm_mr_add_param(mreader *r, const char *name, double value,
                    enum fm_param_kind kind, yaml_node_t *at)
{
    fm_topo *t = r->t;
    for (int i = 0; i < t->nparam; i++)
        if (strcmp(t->param[i].name, name) == 0) {
            fm_yerr(&r->doc, at, r->err, "parameter '%s' is defined twice",
                    name);
            return -1; // an index: -1 is no parameter
        }
    if (t->nparam == r->cap_param) {
        int cap = r->cap_param ? 2 * r->cap_param : 16;
        fm_param *np = realloc(t->param, cap * sizeof *np);
        if (!np) {
            fm_error_set(r->err, FM_FAIL, "out of memory");
            return -1;
        }
        t->param = np;
        r->cap_param = cap;
    }
    fm_param *p = &t->param[t->nparam];
    memset(p, 0, sizeof *p);
    strcpy(p->name, name);
    p->value = value;
    p->kind = kind;
    return t->nparam++;
}

static int find_param(const fm_topo *t, const char *name)
{
    for (int i = 0; i < t->nparam; i++)
        if (strcmp(t->param[i].name, name) == 0)
            return i;
    return -1;
}

//---- small typed reads ----

// an optional number under key: untouched when absent
static int opt_num(mreader *r, yaml_node_t *map, const char *key,
                   double lo, double hi, double *out)
{
    yaml_node_t *n = fm_ymap_get(&r->doc, map, key);
    return n ? fm_ynum_range(&r->doc, n, lo, hi, out, r->err) : 0;
}

static int need_num(mreader *r, yaml_node_t *map, const char *key,
                    double lo, double hi, double *out)
{
    yaml_node_t *n = fm_ymap_need(&r->doc, map, key, r->err);
    return n ? fm_ynum_range(&r->doc, n, lo, hi, out, r->err) : -1;
}

// a stiffness (> 0) and a damping (>= 0)
static int need_kd(mreader *r, yaml_node_t *map, const char *kk,
                   const char *dk, double *k, double *d)
{
    if (need_num(r, map, kk, 0, INFINITY, k) ||
        need_num(r, map, dk, 0, INFINITY, d))
        return fm_error_code(r->err);
    if (*k == 0)
        return fm_yerr(&r->doc, fm_ymap_get(&r->doc, map, kk), r->err,
                       "a stiffness must be positive");
    return 0;
}

// a direction: normalised; zero or non-finite is an error
static int read_axis(mreader *r, yaml_node_t *n, double e[3])
{
    if (fm_yvec(&r->doc, n, e, 3, r->err))
        return fm_error_code(r->err);
    double len = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (!(len > 1e-9) || !isfinite(len))
        return fm_yerr(&r->doc, n, r->err, "an axis must be a non-zero "
                       "direction");
    for (int i = 0; i < 3; i++)
        e[i] /= len;
    return 0;
}

//---- joints ----

static int read_origin(mreader *r, yaml_node_t *n, ybody *b, int *mdh)
{
    static const char *const keys[] = {"xyz", "rpy", "mdh", NULL};
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    yaml_node_t *xyz = fm_ymap_get(&r->doc, n, "xyz");
    yaml_node_t *rpy = fm_ymap_get(&r->doc, n, "rpy");
    yaml_node_t *dh = fm_ymap_get(&r->doc, n, "mdh");
    *mdh = dh != NULL;
    if (dh) {
        if (xyz || rpy)
            return fm_yerr(&r->doc, xyz ? xyz : rpy, r->err, "'mdh' "
                           "replaces 'xyz' and 'rpy': give one or the other");
        double p[4]; // alpha_{i-1}, a_{i-1}, d_i, theta offset
        if (fm_yvec(&r->doc, dh, p, 4, r->err))
            return fm_error_code(r->err);
        fm_mdh_origin(p[0], p[1], p[2], p[3], b->xyz, b->rpy);
        return 0;
    }
    if (xyz && fm_yvec(&r->doc, xyz, b->xyz, 3, r->err))
        return fm_error_code(r->err);
    if (rpy && fm_yvec(&r->doc, rpy, b->rpy, 3, r->err))
        return fm_error_code(r->err);
    return 0;
}

// mimic: {leader: BODY, multiplier: m, offset: o}: the joint's value is
// m q_leader + o, no DOF of its own
static int read_mimic(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"leader", "multiplier", "offset",
                                       NULL};
    b->mimic = 1;
    b->mimic_node = n;
    b->mimic_mult = 1;
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    yaml_node_t *ln = fm_ymap_need(&r->doc, n, "leader", r->err);
    if (!ln || fm_ystr(&r->doc, ln, b->mimic_name, sizeof b->mimic_name,
                       r->err) ||
        opt_num(r, n, "multiplier", -INFINITY, INFINITY, &b->mimic_mult) ||
        opt_num(r, n, "offset", -INFINITY, INFINITY, &b->mimic_off))
        return fm_error_code(r->err);
    if (b->mimic_mult == 0)
        return fm_yerr(&r->doc, fm_ymap_get(&r->doc, n, "multiplier"),
                       r->err, "a mimic multiplier of 0 is a fixed joint: "
                       "write it as one");
    if (!b->actuated)
        return fm_yerr(&r->doc, n, r->err, "a mimic joint follows its "
                       "leader: it is no spring (no 'actuated: false')");
    return 0;
}

// limits: {lower, upper, velocity, effort}, each optional, lower and upper
// together
static int read_limits(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"lower", "upper", "velocity",
                                       "effort", NULL};
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    yaml_node_t *lo = fm_ymap_get(&r->doc, n, "lower");
    yaml_node_t *hi = fm_ymap_get(&r->doc, n, "upper");
    if (!lo != !hi)
        return fm_yerr(&r->doc, lo ? lo : hi, r->err, "a position limit "
                       "needs both 'lower' and 'upper'");
    if (lo) {
        if (fm_ynum(&r->doc, lo, &b->q_lo, r->err) ||
            fm_ynum(&r->doc, hi, &b->q_hi, r->err))
            return fm_error_code(r->err);
        if (!(b->q_lo < b->q_hi))
            return fm_yerr(&r->doc, hi, r->err, "the upper position limit "
                           "must be above the lower one");
        b->limits |= FM_LIMIT_POS;
    }
    static const char *const pos[2] = {"velocity", "effort"};
    double *dst[2] = {&b->qd_max, &b->tau_max};
    for (int k = 0; k < 2; k++) {
        yaml_node_t *v = fm_ymap_get(&r->doc, n, pos[k]);
        if (!v)
            continue;
        if (fm_ynum(&r->doc, v, dst[k], r->err))
            return fm_error_code(r->err);
        if (!(*dst[k] > 0))
            return fm_yerr(&r->doc, v, r->err, "a %s limit must be "
                           "positive", pos[k]);
        b->limits |= k == 0 ? FM_LIMIT_VEL : FM_LIMIT_EFFORT;
    }
    return 0;
}

// what a moving joint may carry beyond its motion: mimic, limits, joint
// damping and friction (actuated joints)
static int read_joint_extras(mreader *r, yaml_node_t *n, ybody *b)
{
    yaml_node_t *mn = fm_ymap_get(&r->doc, n, "mimic");
    yaml_node_t *ln = fm_ymap_get(&r->doc, n, "limits");
    yaml_node_t *fv = fm_ymap_get(&r->doc, n, "damping");
    yaml_node_t *fc = fm_ymap_get(&r->doc, n, "friction");
    yaml_node_t *arm = fm_ymap_get(&r->doc, n, "armature");
    if (mn && read_mimic(r, mn, b))
        return fm_error_code(r->err);
    if (mn && (ln || fv || fc || arm))
        return fm_yerr(&r->doc, ln ? ln : fv ? fv : fc ? fc : arm, r->err,
                       "a mimic joint has no motor, limits or friction of "
                       "its own: they belong to its leader");
    if (ln && read_limits(r, ln, b))
        return fm_error_code(r->err);
    if ((fv || fc) && !b->actuated)
        return fm_yerr(&r->doc, fv ? fv : fc, r->err, "'damping' and "
                       "'friction' belong to an actuated joint; an "
                       "unactuated one has its spring's 'd'");
    b->fv_node = fv;
    b->fc_node = fc;
    if (fv && (b->has_fv = 1, fm_ynum_range(&r->doc, fv, 0, INFINITY, &b->fv,
                                            r->err)))
        return fm_error_code(r->err);
    if (fc && (b->has_fc = 1, fm_ynum_range(&r->doc, fc, 0, INFINITY, &b->fc,
                                            r->err)))
        return fm_error_code(r->err);
    return 0;
}

static int read_joint(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const types[] = {"fixed", "revolute", "prismatic",
                                        NULL};
    static const enum fm_joint jt[] = {FM_JOINT_FIXED, FM_JOINT_REVOLUTE,
                                       FM_JOINT_PRISMATIC};
    static const char *const fixed_keys[] = {"type", "origin", NULL};
    static const char *const moving_keys[] = {"type", "origin", "axis",
                                              "actuated", "armature", "k",
                                              "d", "mimic", "limits",
                                              "damping", "friction", NULL};
    int type;
    yaml_node_t *tn = fm_ymap_need(&r->doc, n, "type", r->err);
    if (!tn || fm_yenum(&r->doc, tn, types, &type, r->err))
        return fm_error_code(r->err);
    b->jtype = jt[type];
    // a pivot is where a joint's tilting springs turn, not a joint property
    yaml_node_t *pv = fm_ymap_get(&r->doc, n, "pivot");
    if (pv)
        return fm_yerr(&r->doc, pv, r->err, "'pivot' places the tilting "
                       "springs of a tri-axial flexible joint: write it as "
                       "flex: {triaxial: {..., pivot: P}}");
    if (fm_ymap_check(&r->doc, n, b->jtype == FM_JOINT_FIXED ? fixed_keys
                                                              : moving_keys,
                      r->err))
        return fm_error_code(r->err);
    int mdh = 0;
    yaml_node_t *on = fm_ymap_get(&r->doc, n, "origin");
    if (on && read_origin(r, on, b, &mdh))
        return fm_error_code(r->err);
    if (b->jtype == FM_JOINT_FIXED)
        return 0;

    // modified DH puts every joint axis on z
    yaml_node_t *an = fm_ymap_get(&r->doc, n, "axis");
    if (!an && mdh) {
        b->axis[2] = 1;
    } else {
        an = fm_ymap_need(&r->doc, n, "axis", r->err);
        if (!an || read_axis(r, an, b->axis))
            return fm_error_code(r->err);
    }
    b->actuated = 1;
    yaml_node_t *act = fm_ymap_get(&r->doc, n, "actuated");
    if (act && fm_ybool(&r->doc, act, &b->actuated, r->err))
        return fm_error_code(r->err);
    if (read_joint_extras(r, n, b))
        return fm_error_code(r->err);
    yaml_node_t *arm = fm_ymap_get(&r->doc, n, "armature");
    yaml_node_t *kn = fm_ymap_get(&r->doc, n, "k");
    yaml_node_t *dn = fm_ymap_get(&r->doc, n, "d");
    if (b->actuated) {
        if (kn || dn)
            return fm_yerr(&r->doc, kn ? kn : dn, r->err, "'k' and 'd' "
                           "belong to an unactuated joint (actuated: "
                           "false); for gearbox flexibility use 'flex'");
        return opt_num(r, n, "armature", 0, INFINITY, &b->armature);
    }
    if (arm)
        return fm_yerr(&r->doc, arm, r->err, "an armature belongs to an "
                       "actuated joint; this one is unactuated");
    if (!kn)
        return fm_yerr(&r->doc, n, r->err, "an unactuated joint needs a "
                       "stiffness 'k' and a damping 'd'");
    return need_kd(r, n, "k", "d", &b->k, &b->d);
}

static int read_flex(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"triaxial", "torsional", NULL};
    static const char *const tri_keys[] = {"kz", "kx", "ky", "dz", "dx",
                                           "dy", "pivot", NULL};
    static const char *const tor_keys[] = {"k", "d", NULL};
    b->flex_node = n;
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    if (fm_ymap_len(n) != 1)
        return fm_yerr(&r->doc, n, r->err, "'flex' takes exactly one of "
                       "'triaxial' or 'torsional'");
    if (b->jtype != FM_JOINT_REVOLUTE || !b->actuated || b->mimic)
        return fm_yerr(&r->doc, n, r->err, "joint flexibility follows an "
                       "actuated revolute joint%s", b->mimic ? " (a mimic "
                       "joint's belongs to its leader)" : "");
    yaml_node_t *tri = fm_ymap_get(&r->doc, n, "triaxial");
    if (tri) {
        b->flex = YFLEX_TRIAXIAL;
        if (fm_ymap_check(&r->doc, tri, tri_keys, r->err))
            return fm_error_code(r->err);
        // the pivot: signed distance along the joint axis from the joint
        // frame's origin (default 0, the origin itself)
        return need_kd(r, tri, "kz", "dz", &b->fk[0], &b->fd[0]) ||
               need_kd(r, tri, "kx", "dx", &b->fk[1], &b->fd[1]) ||
               need_kd(r, tri, "ky", "dy", &b->fk[2], &b->fd[2]) ||
               opt_num(r, tri, "pivot", -INFINITY, INFINITY, &b->pivot)
                   ? fm_error_code(r->err) : FM_OK;
    }
    yaml_node_t *tor = fm_ymap_get(&r->doc, n, "torsional");
    b->flex = YFLEX_TORSIONAL;
    // a rotation about the axis is the same about any point on it
    yaml_node_t *pv = fm_yis_map(tor) ? fm_ymap_get(&r->doc, tor, "pivot")
                                      : NULL;
    if (pv)
        return fm_yerr(&r->doc, pv, r->err, "a torsional spring turns about "
                       "the joint axis, which a pivot along that axis does "
                       "not move; 'pivot' belongs to 'triaxial'");
    if (fm_ymap_check(&r->doc, tor, tor_keys, r->err))
        return fm_error_code(r->err);
    return need_kd(r, tor, "k", "d", &b->fk[0], &b->fd[0]);
}

//---- inertial ----

static int read_mass(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"param", "value", NULL};
    b->has_mass = 1;
    b->mass_node = n;
    if (!fm_yis_map(n)) {
        if (fm_ynum(&r->doc, n, &b->mass, r->err))
            return fm_error_code(r->err);
        if (!(b->mass > 0))
            return fm_yerr(&r->doc, n, r->err, "a mass must be positive "
                           "(leave it out for a massless frame)");
        return 0;
    }
    // a payload: the mass is a runtime parameter
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    char name[FM_NAME_MAX];
    yaml_node_t *pn = fm_ymap_need(&r->doc, n, "param", r->err);
    if (!pn || fm_yident(&r->doc, pn, name, sizeof name, r->err))
        return fm_error_code(r->err);
    yaml_node_t *vn = fm_ymap_get(&r->doc, n, "value");
    int i = find_param(r->t, name);
    if (i >= 0 && vn)
        return fm_yerr(&r->doc, vn, r->err, "parameter '%s' already has a "
                       "value under 'parameters'", name);
    if (i < 0 && !vn)
        return fm_yerr(&r->doc, pn, r->err, "unknown parameter '%s': give "
                       "it a 'value' here or list it under 'parameters'",
                       name);
    if (i < 0) {
        double v;
        if (fm_ynum(&r->doc, vn, &v, r->err))
            return fm_error_code(r->err);
        if ((i = fm_mr_add_param(r, name, v, FM_PARAM_MASS, pn)) < 0)
            return fm_error_code(r->err);
    }
    r->t->param[i].kind = FM_PARAM_MASS;
    b->mass = r->t->param[i].value;
    b->mass_param = i;
    if (!(b->mass > 0))
        return fm_yerr(&r->doc, vn ? vn : pn, r->err, "a mass must be "
                       "positive");
    return 0;
}

static int read_inertia(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"xx", "yy", "zz", "xy", "xz", "yz",
                                       "unchecked", NULL};
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    // unchecked: true takes the values as given (an imported URDF inertia
    // that is not physical, kept as the file has it)
    yaml_node_t *un = fm_ymap_get(&r->doc, n, "unchecked");
    if (un && fm_ybool(&r->doc, un, &b->inertia_unchecked, r->err))
        return fm_error_code(r->err);
    // the moments are required, the products default to zero
    for (int i = 0; i < 6; i++) {
        int rc = i < 3 ? need_num(r, n, keys[i], -INFINITY, INFINITY,
                                  &b->inertia[i])
                       : opt_num(r, n, keys[i], -INFINITY, INFINITY,
                                 &b->inertia[i]);
        if (rc)
            return fm_error_code(r->err);
    }
    const char *why;
    if (!b->inertia_unchecked && fm_inertia_check(b->inertia, &why))
        return fm_yerr(&r->doc, n, r->err, "%s", why);
    return 0;
}

static int read_segments(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"n", "axis", "length", "k", "d", NULL};
    static const char *const axes[] = {"x", "y", "z", NULL};
    b->seg_node = n;
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    long ns;
    yaml_node_t *nn = fm_ymap_need(&r->doc, n, "n", r->err);
    if (!nn || fm_yint(&r->doc, nn, 2, FM_SEG_MAX, &ns, r->err))
        return fm_error_code(r->err);
    b->nseg = (int)ns;
    yaml_node_t *an = fm_ymap_need(&r->doc, n, "axis", r->err);
    if (!an || fm_yenum(&r->doc, an, axes, &b->seg_axis, r->err))
        return fm_error_code(r->err);
    if (need_num(r, n, "length", 0, INFINITY, &b->seg_len))
        return fm_error_code(r->err);
    if (!(b->seg_len > 0))
        return fm_yerr(&r->doc, fm_ymap_get(&r->doc, n, "length"), r->err,
                       "a length must be positive");
    if (need_kd(r, n, "k", "d", &b->seg_k, &b->seg_d))
        return fm_error_code(r->err);
    if (!b->has_mass)
        return fm_yerr(&r->doc, n, r->err, "segments split a body's mass: "
                       "give it a 'mass' and an 'inertia'");
    if (b->mass_param >= 0)
        return fm_yerr(&r->doc, n, r->err, "a segmented link needs a fixed "
                       "mass, not a parameter");
    return 0;
}

//---- bodies ----

static int read_body(mreader *r, yaml_node_t *n, ybody *b)
{
    static const char *const keys[] = {"name", "parent", "joint", "flex",
                                       "mass", "com", "inertia", "segments",
                                       NULL};
    memset(b, 0, sizeof *b);
    b->node = n;
    b->mass_param = -1;
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    yaml_node_t *nn = fm_ymap_need(&r->doc, n, "name", r->err);
    if (!nn || fm_yident(&r->doc, nn, b->name, sizeof b->name, r->err))
        return fm_error_code(r->err);
    if (strcmp(b->name, "base") == 0)
        return fm_yerr(&r->doc, nn, r->err, "'base' names the world frame; "
                       "choose another body name");
    b->parent_node = fm_ymap_need(&r->doc, n, "parent", r->err);
    yaml_node_t *jn = fm_ymap_need(&r->doc, n, "joint", r->err);
    if (!b->parent_node || !jn || read_joint(r, jn, b))
        return fm_error_code(r->err);
    yaml_node_t *fn = fm_ymap_get(&r->doc, n, "flex");
    if (fn && read_flex(r, fn, b))
        return fm_error_code(r->err);
    yaml_node_t *mn = fm_ymap_get(&r->doc, n, "mass");
    if (mn && read_mass(r, mn, b))
        return fm_error_code(r->err);
    yaml_node_t *cn = fm_ymap_get(&r->doc, n, "com");
    yaml_node_t *in = fm_ymap_get(&r->doc, n, "inertia");
    if ((cn || in) && !b->has_mass)
        return fm_yerr(&r->doc, cn ? cn : in, r->err, "'%s' without a "
                       "'mass'", cn ? "com" : "inertia");
    if (cn && fm_yvec(&r->doc, cn, b->com, 3, r->err))
        return fm_error_code(r->err);
    if (in && read_inertia(r, in, b))
        return fm_error_code(r->err);
    yaml_node_t *sn = fm_ymap_get(&r->doc, n, "segments");
    return sn ? read_segments(r, sn, b) : 0;
}

// each body's parent by name; duplicate names
static int link_parents(mreader *r)
{
    for (int i = 0; i < r->nyb; i++) {
        ybody *b = &r->yb[i];
        for (int j = 0; j < i; j++)
            if (strcmp(r->yb[j].name, b->name) == 0)
                return fm_yerr(&r->doc, fm_ymap_get(&r->doc, b->node,
                                                    "name"), r->err,
                               "duplicate body name '%s' (first at line "
                               "%d)", b->name, fm_yline(r->yb[j].node));
    }
    for (int i = 0; i < r->nyb; i++) {
        ybody *b = &r->yb[i];
        char pname[FM_NAME_MAX];
        if (fm_ystr(&r->doc, b->parent_node, pname, sizeof pname, r->err))
            return fm_error_code(r->err);
        b->parent = -2;
        if (strcmp(pname, "base") == 0)
            b->parent = -1;
        for (int j = 0; j < r->nyb && b->parent == -2; j++)
            if (strcmp(r->yb[j].name, pname) == 0)
                b->parent = j;
        if (b->parent == -2)
            return fm_yerr(&r->doc, b->parent_node, r->err, "unknown parent "
                           "'%s' (a body name or 'base')", pname);
    }
    return 0;
}

// depth-first from the base, children in file order, expanding each body
static int walk_tree(mreader *r)
{
    int n = r->nyb, rc = 0;
    int *stack = malloc((n + 1) * sizeof *stack);
    char *seen = calloc(n + 1, 1);
    if (!stack || !seen) {
        free(stack);
        free(seen);
        fm_error_set(r->err, FM_FAIL, "out of memory");
        return fm_error_code(r->err);
    }
    // roots pushed in reverse so that the first in the file comes out first
    int top = 0;
    for (int i = n - 1; i >= 0; i--)
        if (r->yb[i].parent == -1)
            stack[top++] = i;
    while (top > 0 && rc == 0) {
        int i = stack[--top];
        ybody *b = &r->yb[i];
        seen[i] = 1;
        int parent = -1;
        if (b->parent >= 0) {
            const ybody *p = &r->yb[b->parent];
            parent = p->tip;
            for (int a = 0; a < 3; a++)
                b->xyz[a] -= p->tip_off[a];
        }
        b->first = r->t->nbody;
        rc = fm_mr_expand(r, b, parent);
        b->count = r->t->nbody - b->first;
        for (int j = n - 1; j >= 0 && rc == 0; j--)
            if (r->yb[j].parent == i)
                stack[top++] = j;
    }
    // whatever the walk did not reach hangs from a loop of parents
    for (int i = 0; i < n && rc == 0; i++)
        if (!seen[i])
            rc = fm_yerr(&r->doc, r->yb[i].parent_node, r->err, "body '%s' "
                         "is part of a cycle of parents (it never reaches "
                         "'base')", r->yb[i].name);
    free(stack);
    free(seen);
    return rc;
}

//---- joint extras ----

// the expanded body that carries file body b's joint (it keeps b's name)
static int joint_body(const mreader *r, const char *name)
{
    for (int i = 0; i < r->t->nbody; i++)
        if (strcmp(r->t->body[i].name, name) == 0)
            return i;
    return -1;
}

// damping_BODY or friction_BODY, kind k, value v
static int add_friction(mreader *r, const ybody *b, const char *prefix,
                        double v, enum fm_param_kind k, yaml_node_t *at)
{
    char name[FM_NAME_MAX];
    int n = snprintf(name, sizeof name, "%s%s", prefix, b->name);
    if (n < 0 || n >= FM_NAME_MAX)
        return fm_yerr(&r->doc, at, r->err, "parameter name '%s%s' is too "
                       "long (at most %d characters)", prefix, b->name,
                       FM_NAME_MAX - 1);
    return fm_mr_add_param(r, name, v, k, at) < 0 ? fm_error_code(r->err)
                                                  : FM_OK;
}

// after the walk: mimic leaders, limits and the unchecked flag onto the
// expanded bodies; then the damping_ and friction_ parameters in DOF order
static int finish_joints(mreader *r)
{
    fm_topo *t = r->t;
    for (int i = 0; i < r->nyb; i++) {
        ybody *b = &r->yb[i];
        for (int k = b->first; k < b->first + b->count; k++)
            if (t->body[k].mass != 0 || t->body[k].mass_param >= 0)
                t->body[k].inertia_unchecked = b->inertia_unchecked;
        if (b->jtype == FM_JOINT_FIXED)
            continue;
        fm_body *x = &t->body[b->first];
        x->limits = b->limits;
        x->q_lo = b->q_lo;
        x->q_hi = b->q_hi;
        x->qd_max = b->qd_max;
        x->tau_max = b->tau_max;
        if (!b->mimic)
            continue;
        yaml_node_t *at = fm_ymap_get(&r->doc, b->mimic_node, "leader");
        int l = joint_body(r, b->mimic_name);
        const ybody *yl = NULL;
        for (int j = 0; j < r->nyb && !yl; j++)
            if (strcmp(r->yb[j].name, b->mimic_name) == 0)
                yl = &r->yb[j];
        if (!yl || l < 0)
            return fm_yerr(&r->doc, at, r->err, "unknown mimic leader '%s' "
                           "(a body name)", b->mimic_name);
        if (yl == b)
            return fm_yerr(&r->doc, at, r->err, "a joint cannot mimic "
                           "itself");
        if (yl->jtype == FM_JOINT_FIXED || yl->mimic)
            return fm_yerr(&r->doc, at, r->err, "mimic leader '%s' must be "
                           "a moving joint that is no mimic itself",
                           b->mimic_name);
        x->mimic = 1;
        x->mimic_of = l;
        x->mimic_mult = b->mimic_mult;
        x->mimic_off = b->mimic_off;
        x->actuated = 0;
        x->armature = 0;
    }
    for (int k = 0; k < t->nbody; k++) {
        const ybody *b = NULL;
        for (int i = 0; i < r->nyb && !b; i++)
            if (r->yb[i].first == k && r->yb[i].count > 0)
                b = &r->yb[i];
        if (!b)
            continue;
        if (b->has_fv && add_friction(r, b, "damping_", b->fv,
                                      FM_PARAM_JOINT_DAMPING, b->fv_node))
            return fm_error_code(r->err);
        if (b->has_fc && add_friction(r, b, "friction_", b->fc,
                                      FM_PARAM_FRICTION, b->fc_node))
            return fm_error_code(r->err);
    }
    return 0;
}

//---- the rest of the file ----

static int read_parameters(mreader *r, yaml_node_t *n)
{
    if (!fm_yis_map(n))
        return fm_yerr(&r->doc, n, r->err, "'parameters' is a mapping of "
                       "names to values");
    for (int i = 0; i < fm_ymap_len(n); i++) {
        char name[FM_NAME_MAX];
        double v;
        yaml_node_t *k = fm_ymap_key_at(&r->doc, n, i);
        if (fm_yident(&r->doc, k, name, sizeof name, r->err) ||
            fm_ynum(&r->doc, fm_ymap_val_at(&r->doc, n, i), &v, r->err) ||
            fm_mr_add_param(r, name, v, FM_PARAM_OTHER, k) < 0)
            return fm_error_code(r->err);
    }
    return 0;
}

static const ybody *find_ybody(const mreader *r, const char *name)
{
    for (int i = 0; i < r->nyb; i++)
        if (strcmp(r->yb[i].name, name) == 0)
            return &r->yb[i];
    return NULL;
}

static int read_tcp(mreader *r, yaml_node_t *n)
{
    static const char *const keys[] = {"body", "xyz", "rpy", NULL};
    if (fm_ymap_check(&r->doc, n, keys, r->err))
        return fm_error_code(r->err);
    char name[FM_NAME_MAX];
    yaml_node_t *bn = fm_ymap_need(&r->doc, n, "body", r->err);
    if (!bn || fm_ystr(&r->doc, bn, name, sizeof name, r->err))
        return fm_error_code(r->err);
    const ybody *b = find_ybody(r, name);
    if (!b)
        return fm_yerr(&r->doc, bn, r->err, "unknown TCP body '%s'", name);
    fm_topo *t = r->t;
    yaml_node_t *xyz = fm_ymap_get(&r->doc, n, "xyz");
    yaml_node_t *rpy = fm_ymap_get(&r->doc, n, "rpy");
    if ((xyz && fm_yvec(&r->doc, xyz, t->tcp_xyz, 3, r->err)) ||
        (rpy && fm_yvec(&r->doc, rpy, t->tcp_rpy, 3, r->err)))
        return fm_error_code(r->err);
    t->tcp_body = b->tip;
    for (int a = 0; a < 3; a++)
        t->tcp_xyz[a] -= b->tip_off[a];
    return 0;
}

static int read_poses(mreader *r, yaml_node_t *n)
{
    fm_topo *t = r->t;
    if (!fm_yis_map(n))
        return fm_yerr(&r->doc, n, r->err, "'poses' is a mapping of names "
                       "to joint values");
    int nact = 0;
    for (int i = 0; i < t->nbody; i++)
        nact += fm_body_is_dof(&t->body[i]) && t->body[i].actuated;
    int np = fm_ymap_len(n);
    t->pose = calloc(np ? np : 1, sizeof *t->pose);
    if (!t->pose) {
        fm_error_set(r->err, FM_FAIL, "out of memory");
        return fm_error_code(r->err);
    }
    for (int i = 0; i < np; i++) {
        fm_pose *p = &t->pose[i];
        yaml_node_t *k = fm_ymap_key_at(&r->doc, n, i);
        yaml_node_t *v = fm_ymap_val_at(&r->doc, n, i);
        if (fm_yident(&r->doc, k, p->name, sizeof p->name, r->err))
            return fm_error_code(r->err);
        if (fm_yseq_len(v) != nact || !fm_yis_seq(v))
            return fm_yerr(&r->doc, v, r->err, "pose '%s' needs %d values, "
                           "one per actuated joint in DOF order, got %d",
                           p->name, nact, fm_yseq_len(v));
        if (!(p->q = malloc((nact ? nact : 1) * sizeof *p->q))) {
            fm_error_set(r->err, FM_FAIL, "out of memory");
            return fm_error_code(r->err);
        }
        t->npose = i + 1;
        if (fm_yvec(&r->doc, v, p->q, nact, r->err))
            return fm_error_code(r->err);
    }
    return 0;
}

static int read_model(mreader *r)
{
    static const char *const keys[] = {"name", "description", "gravity",
                                       "parameters", "bodies", "tcp",
                                       "poses", NULL};
    fm_topo *t = r->t;
    yaml_node_t *root = fm_ydoc_root(&r->doc);
    if (fm_ymap_check(&r->doc, root, keys, r->err))
        return fm_error_code(r->err);
    yaml_node_t *nn = fm_ymap_need(&r->doc, root, "name", r->err);
    if (!nn || fm_yident(&r->doc, nn, t->name, sizeof t->name, r->err))
        return fm_error_code(r->err);
    yaml_node_t *desc = fm_ymap_get(&r->doc, root, "description");
    if (desc && !fm_yis_scalar(desc))
        return fm_yerr(&r->doc, desc, r->err, "'description' is text");
    t->gravity[2] = -9.81;
    yaml_node_t *g = fm_ymap_get(&r->doc, root, "gravity");
    if (g && fm_yvec(&r->doc, g, t->gravity, 3, r->err))
        return fm_error_code(r->err);
    yaml_node_t *pn = fm_ymap_get(&r->doc, root, "parameters");
    if (pn && read_parameters(r, pn))
        return fm_error_code(r->err);

    yaml_node_t *bn = fm_ymap_need(&r->doc, root, "bodies", r->err);
    if (!bn)
        return fm_error_code(r->err);
    if (!fm_yis_seq(bn) || fm_yseq_len(bn) == 0)
        return fm_yerr(&r->doc, bn, r->err, "'bodies' is a non-empty list");
    r->nyb = fm_yseq_len(bn);
    if (!(r->yb = calloc(r->nyb, sizeof *r->yb))) {
        fm_error_set(r->err, FM_FAIL, "out of memory");
        return fm_error_code(r->err);
    }
    for (int i = 0; i < r->nyb; i++)
        if (read_body(r, fm_yseq_at(&r->doc, bn, i), &r->yb[i]))
            return fm_error_code(r->err);
    if (link_parents(r) || walk_tree(r) || finish_joints(r))
        return fm_error_code(r->err);
    if (fm_topo_ndof(t) == 0)
        return fm_yerr(&r->doc, bn, r->err, "the model has no degree of "
                       "freedom (every joint is fixed)");

    yaml_node_t *tn = fm_ymap_need(&r->doc, root, "tcp", r->err);
    if (!tn || read_tcp(r, tn))
        return fm_error_code(r->err);
    yaml_node_t *po = fm_ymap_get(&r->doc, root, "poses");
    return po ? read_poses(r, po) : 0;
}

int fm_topo_read_yaml(const char *path, fm_topo *t, fm_error *err)
{
    mreader r;
    memset(&r, 0, sizeof r);
    memset(t, 0, sizeof *t);
    r.err = err;
    r.t = t;
    if (fm_ydoc_load(&r.doc, path, err))
        return fm_error_code(err);
    snprintf(t->source, sizeof t->source, "%s", path);
    int rc = read_model(&r);
    free(r.yb);
    fm_ydoc_free(&r.doc);
    if (rc) {
        if (err && err->code == FM_OK)
            fm_error_set(err, FM_FAIL, "%s: cannot read the model", path);
        fm_topo_free(t);
    }
    return rc ? fm_error_code(err) : FM_OK;
}

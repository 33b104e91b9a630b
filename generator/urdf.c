/* urdf.c: URDF (libxml2) -> the YAML model format, with an optional
 * overlay YAML that marks joints flexible (docs/model-format.md, "URDF
 * import").
 *
 * The tree is rebuilt from the joints: the root is the one link that is no
 * joint's child, and bodies are written depth-first from it, children in
 * file order, which is also the order the YAML reader gives the DOFs.  Each
 * non-root link becomes a body named after the link, with its parent joint.
 *
 * The importer takes what Pinocchio, KDL and MuJoCo take, and says what it
 * changed (opts->note, and comments in the YAML): names that are no valid
 * body name are renamed, a robot without a name is named after the file,
 * inertias that are not physical are kept (or corrected, or refused, by
 * the options), mimic joints become mimic joints of the model, --freeze
 * welds joints at a value.  It refuses what no positive definite M can
 * come of (a negative mass or principal moment, a DOF that moves nothing),
 * floating and planar joints (flexmill models fixed-base machines) and
 * xacro (expand it first).  The root link's inertial is never looked at:
 * the root is the fixed base; nor, past a note, is a non-physical one on
 * a link welded to the base (it cannot reach M either).  Inertia entries
 * all below mass x (1 um)^2 are a tool's rounding noise: a point mass.
 */
#include <errno.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/ident.h"
#include "base/num.h"
#include "base/out.h"
#include "generator/massprops.h"
#include "generator/model_int.h"

/* body names leave room for derived names (k_NAME_z, friction_NAME) */
#define UNAME_MAX 48

typedef struct ulink {
    char name[FM_NAME_MAX];   /* the body name: sanitised, maybe renamed  */
    char *raw;                /* as in the file (xmlChar, owned)          */
    const char *renamed;      /* why the name differs from raw, or NULL   */
    xmlNode *node;
    int parent_joint;         /* -1: none (the root)                      */
    double mass, com[3];
    double Ifile[6];          /* about the CoM, in the inertial frame     */
    double I[6];              /* about the CoM, in the link's axes        */
    double Itol;              /* rounding of the file's digits of Ifile   */
    double inertial_rpy[3];
    int has_inertia;          /* an <inertia> with a non-zero entry       */
    xmlNode *mass_node, *inertia_node;
    int unchecked;            /* written with unchecked: true             */
    char comment[320];        /* what happened to the inertia, for YAML   */
} ulink;

/* URDF joint types; FM_JOINT_* where the model has them */
enum { UJ_FIXED, UJ_REVOLUTE, UJ_CONTINUOUS, UJ_PRISMATIC, UJ_FLOATING,
       UJ_PLANAR };

typedef struct ujoint {
    char *raw;                /* name as in the file (owned)              */
    xmlNode *node;
    int utype;                /* UJ_*                                     */
    enum fm_joint type;       /* what the model gets (floating: fixed)    */
    int parent, child;        /* link indices                             */
    double xyz[3], rpy[3], axis[3];
    /* <limit> and <dynamics> */
    unsigned limits;          /* FM_LIMIT_*                               */
    double lo, hi, vel, eff;
    double damping, friction;
    /* <mimic>: value = mult * value of joint leader + off */
    xmlNode *mimic_node;
    char *mimic_raw;          /* leader's name as in the file (owned)     */
    int leader;               /* resolved to a joint that is no mimic     */
    double mult, off;
    /* --freeze, or the frozen leader of a mimic, or a DOF moving nothing */
    int frozen;
    double value;
    const char *why_frozen;   /* for the YAML's comment                  */
    /* from the overlay */
    int unactuated;
    double k, d, armature;
    int flex;                 /* YFLEX_*                                  */
    double fk[3], fd[3];
    char comment[320];        /* what was not imported, for the YAML      */
} ujoint;

typedef struct uread {
    const char *path;
    fm_error *err;
    const fm_urdf_opts *o;
    ulink *link;
    int nlink;
    ujoint *joint;
    int njoint;
    char robot[FM_NAME_MAX];
    char robot_note[200];     /* how the robot got its name, if not as is */
} uread;

//---- messages and small parsers ----

static int uerr(uread *u, const xmlNode *n, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int uerr(uread *u, const xmlNode *n, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    long line = n ? xmlGetLineNo(n) : 0;
    // libxml2 keeps no column for elements: column 1
    fm_error_at(u->err, u->path, line > 0 ? (int)line : 1, 1, "%s", msg);
    return -1;
}

// a note (a rename, a default, a warning) at n's line, through opts->note
static void unote(uread *u, const xmlNode *n, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void unote(uread *u, const xmlNode *n, const char *fmt, ...)
{
    if (!u->o || !u->o->note)
        return;
    char msg[768], line[1400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    long ln = n ? xmlGetLineNo(n) : 0;
    if (ln > 0)
        snprintf(line, sizeof line, "%s:%ld:1: %s", u->path, ln, msg);
    else
        snprintf(line, sizeof line, "%s: %s", u->path, msg);
    u->o->note(u->o->note_ctx, line);
}

// append "; what" (or "what") to a comment buffer
static void add_comment(char *buf, size_t size, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void add_comment(char *buf, size_t size, const char *fmt, ...)
{
    size_t n = strlen(buf);
    if (n && n + 2 < size) {
        strcpy(buf + n, "; ");
        n += 2;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + n, size - n, fmt, ap);
    va_end(ap);
}

static int is_elem(const xmlNode *n, const char *name)
{
    return n->type == XML_ELEMENT_NODE &&
           strcmp((const char *)n->name, name) == 0;
}

static xmlNode *child_elem(xmlNode *n, const char *name)
{
    for (xmlNode *c = n->children; c; c = c->next)
        if (is_elem(c, name))
            return c;
    return NULL;
}

// attribute text (owned by the caller, xmlFree) or NULL
static char *attr(xmlNode *n, const char *name)
{
    return (char *)xmlGetProp(n, (const xmlChar *)name);
}

// "a b c": exactly len decimal literals (no nan, inf or hex)
static int parse_nums(const char *s, double *out, int len)
{
    int k = 0;
    const char *p = s;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
            p++;
        if (!*p)
            break;
        const char *q = p;
        while (*q && strchr("0123456789+-.eE", *q))
            q++;
        if (q == p || (*q && !strchr(" \t\n\r", *q)) || k == len)
            return -1;
        char buf[64], *end;
        if ((size_t)(q - p) >= sizeof buf)
            return -1;
        memcpy(buf, p, q - p);
        buf[q - p] = 0;
        double v = fm_strtod(buf, &end);
        if (*end || !isfinite(v))
            return -1;
        out[k++] = v;
        p = q;
    }
    return k == len ? 0 : -1;
}

// a numeric attribute of n; absent -> def (when def_ok) or an error
static int num_attr(uread *u, xmlNode *n, const char *name, double *out,
                    int len, int def_ok)
{
    char *s = attr(n, name);
    if (!s) {
        if (def_ok)
            return 0;
        return uerr(u, n, "<%s> needs the attribute '%s'",
                    (const char *)n->name, name);
    }
    int rc = parse_nums(s, out, len);
    if (rc)
        uerr(u, n, "attribute %s=\"%.60s\" of <%s>: expected %d number%s",
             name, s, (const char *)n->name, len, len > 1 ? "s" : "");
    xmlFree(s);
    return rc;
}

// <origin xyz rpy> under n (both default to zero)
static int read_origin(uread *u, xmlNode *n, double xyz[3], double rpy[3])
{
    xmlNode *o = child_elem(n, "origin");
    memset(xyz, 0, 3 * sizeof *xyz);
    memset(rpy, 0, 3 * sizeof *rpy);
    if (!o)
        return 0;
    return num_attr(u, o, "xyz", xyz, 3, 1) || num_attr(u, o, "rpy", rpy, 3, 1)
               ? -1 : 0;
}

//---- xacro ----

static const char xacro_hint[] =
    "expand it first: xacro ROBOT.urdf.xacro > ROBOT.urdf (xacro is part of "
    "ROS; without ROS: pip install xacro)";

// 1 if the path names a xacro file
static int xacro_path(const char *path)
{
    size_t n = strlen(path);
    return n >= 6 && strcmp(path + n - 6, ".xacro") == 0;
}

// the first element or attribute value of the tree that only xacro
// understands: an element in the xacro namespace (or named xacro:...), a
// ${...} or $(...) substitution
static xmlNode *find_xacro(xmlNode *n, const char **what)
{
    for (; n; n = n->next) {
        if (n->type != XML_ELEMENT_NODE)
            continue;
        if ((n->ns && n->ns->href &&
             strstr((const char *)n->ns->href, "xacro")) ||
            strncmp((const char *)n->name, "xacro:", 6) == 0) {
            *what = "element";
            return n;
        }
        for (xmlAttr *a = n->properties; a; a = a->next) {
            char *v = (char *)xmlNodeGetContent((xmlNode *)a);
            int sub = v && (strstr(v, "${") || strstr(v, "$("));
            xmlFree(v);
            if (sub) {
                *what = "substitution";
                return n;
            }
        }
        xmlNode *c = find_xacro(n->children, what);
        if (c)
            return c;
    }
    return NULL;
}

//---- names ----

// the documented mapping: characters other than letters, digits and '_'
// become '_', a leading digit gets "n_" in front; then a name that stays
// reserved gets '_' behind (base_, sqrt_, int_), one with a reserved
// prefix "n_" in front (fm_x -> n_fm_x), a long one is cut.  Returns why
// the name is not raw (NULL: it is)
static const char *sanitise(const char *raw, char *out, size_t max)
{
    size_t len = strlen(raw), k = 0;
    const char *why = NULL;
    if (len == 0) {
        snprintf(out, max, "unnamed");
        return "empty name";
    }
    if (raw[0] >= '0' && raw[0] <= '9') {
        out[k++] = 'n';
        out[k++] = '_';
    }
    for (size_t i = 0; i < len && k + 1 < max; i++) {
        char c = raw[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                 (c >= '0' && c <= '9') || c == '_';
        out[k++] = ok ? c : '_';
    }
    out[k] = 0;
    if (strcmp(out, raw) != 0)
        why = k < strlen(raw) ? "too long" : "not a C identifier";
    if ((out[0] == '_' && (out[1] == '_' || (out[1] >= 'A' && out[1] <= 'Z'))) ||
        !strncmp(out, "fm_", 3) || !strncmp(out, "FM_", 3)) {
        memmove(out + 2, out, strlen(out) + 1);
        out[0] = 'n';
        out[1] = '_';
        out[max - 1] = 0;
        why = "a reserved prefix";
    }
    if (strlen(out) + 2 > max) // room for a '_' or a "_2"
        out[max - 3] = 0, why = "too long";
    if (strcmp(out, "base") == 0) {
        strcat(out, "_");
        why = "'base' names the world frame of flexmill models";
    } else if (!fm_ident_ok(out)) {
        strcat(out, "_");
        why = "reserved in generated C";
    }
    return why;
}

// 1 if a body already has the name
static int name_taken(const uread *u, const char *name)
{
    for (int i = 0; i < u->nlink; i++)
        if (strcmp(u->link[i].name, name) == 0)
            return 1;
    return 0;
}

// body names for every link but the root (the model's base): the URDF
// name where it is one, else the documented mapping, made distinct by _2, _3, ... (names as in the file
// first, so that they keep them); each change noted
static void assign_names(uread *u, int root)
{
    char s[FM_NAME_MAX];
    for (int i = 0; i < u->nlink; i++) {
        ulink *l = &u->link[i];
        l->name[0] = 0;
        if (i == root) // the world frame of the model
            strcpy(l->name, "base");
        else if (!sanitise(l->raw, s, UNAME_MAX))
            strcpy(l->name, s);
    }
    for (int i = 0; i < u->nlink; i++) {
        ulink *l = &u->link[i];
        if (l->name[0])
            continue;
        l->renamed = sanitise(l->raw, s, UNAME_MAX);
        char c[FM_NAME_MAX];
        snprintf(c, sizeof c, "%s", s);
        size_t n = strlen(s);
        if (name_taken(u, c)) {
            while (n > 1 && s[n - 1] == '_') // base_ taken: base_2
                n--;
            l->renamed = l->renamed && strcmp(l->renamed, "not a C "
                                               "identifier")
                             ? l->renamed : "another link maps to the same "
                                            "name";
        }
        for (int k = 2; name_taken(u, c); k++)
            snprintf(c, sizeof c, "%.*s_%d", (int)(n < UNAME_MAX - 8 ? n
                     : UNAME_MAX - 8), s, k);
        strcpy(l->name, c);
        unote(u, l->node, "note: link '%.80s' is body '%s' (%s)", l->raw,
              l->name, l->renamed);
    }
}

// the model name: the robot's, or the file's base name without .urdf
static void robot_name(uread *u, xmlNode *root, const char *raw)
{
    char base[256];
    if (!raw) {
        const char *b = strrchr(u->path, '/');
        snprintf(base, sizeof base, "%s", b ? b + 1 : u->path);
        char *dot = strchr(base, '.');
        if (dot && dot != base)
            *dot = 0;
        raw = base;
    }
    const char *why = sanitise(raw, u->robot, UNAME_MAX);
    if (raw == base)
        snprintf(u->robot_note, sizeof u->robot_note, "the <robot> has no "
                 "name: named '%s' after the file", u->robot);
    else if (why)
        snprintf(u->robot_note, sizeof u->robot_note, "robot '%.80s' is "
                 "model '%s' (%s)", raw, u->robot, why);
    if (u->robot_note[0])
        unote(u, root, "%s%s", raw == base ? "warning: " : "note: ",
              u->robot_note);
}

//---- reading the URDF ----

// half a unit in the last digit of the decimal literal s: "0.0172" ->
// 5e-5, "1.5e-3" -> 5e-5
static double half_digit(const char *s)
{
    const char *p = s;
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' ||
           *p == '+' || *p == '-')
        p++;
    int dec = 0, point = 0;
    for (; *p && ((*p >= '0' && *p <= '9') || *p == '.'); p++) {
        if (*p == '.')
            point = 1;
        else
            dec += point;
    }
    long ex = (*p == 'e' || *p == 'E') ? strtol(p + 1, NULL, 10) : 0;
    if (ex < -300 || ex > 300)
        return 0;
    return 0.5 * pow(10, (double)(ex - dec));
}

// <inertial>: mass, CoM and inertia as the file has them; the values are
// checked later, and never for the root (the fixed base)
static int read_inertial(uread *u, xmlNode *ln, ulink *l)
{
    xmlNode *in = child_elem(ln, "inertial");
    if (!in)
        return 0;
    double xyz[3], rpy[3];
    if (read_origin(u, in, xyz, rpy))
        return -1;
    xmlNode *mn = child_elem(in, "mass");
    if (!mn)
        return uerr(u, in, "<inertial> needs a <mass>");
    l->mass_node = mn;
    if (num_attr(u, mn, "value", &l->mass, 1, 0))
        return -1;
    memcpy(l->com, xyz, sizeof l->com);
    memcpy(l->inertial_rpy, rpy, sizeof l->inertial_rpy);
    xmlNode *im = child_elem(in, "inertia");
    if (!im)
        return 0; // a point mass
    l->inertia_node = im;
    static const char *const key[6] = {"ixx", "iyy", "izz", "ixy", "ixz",
                                       "iyz"};
    // each entry rounded to its printed digits, at least 4 significant
    // ones assumed (a short "0.01" is more likely exact than 50% off), an
    // exact zero not at all; eigenvalues move by at most the 2-norm of
    // the rounding, at most 3 times the largest entry's
    double tol = 0;
    for (int i = 0; i < 6; i++) {
        if (num_attr(u, im, key[i], &l->Ifile[i], 1, i >= 3))
            return -1;
        char *s = attr(im, key[i]);
        if (s && l->Ifile[i] != 0)
            tol = fmax(tol, fmin(half_digit(s), 5e-4 * fabs(l->Ifile[i])));
        xmlFree(s);
        l->has_inertia |= l->Ifile[i] != 0;
    }
    l->Itol = 3 * tol;
    return 0;
}

// Ifile turned into the link's axes: R I R^T, rounding noise of the
// rotation snapped to zero
static void rotate_inertia(ulink *l)
{
    const double *I = l->Ifile;
    double R[9], out[6];
    fm_rpy_to_rot(l->inertial_rpy, R);
    fm_inertia_rotate(R, I, out);
    double tr = fabs(I[0]) + fabs(I[1]) + fabs(I[2]);
    for (int i = 0; i < 6; i++)
        l->I[i] = fabs(out[i]) < 1e-14 * tr ? 0.0 : out[i];
}

static int find_link(const uread *u, const char *raw)
{
    for (int i = 0; i < u->nlink; i++)
        if (strcmp(u->link[i].raw, raw) == 0)
            return i;
    return -1;
}

static int find_joint(const uread *u, const char *raw)
{
    for (int i = 0; i < u->njoint; i++)
        if (strcmp(u->joint[i].raw, raw) == 0)
            return i;
    return -1;
}

static int read_link(uread *u, xmlNode *n)
{
    ulink *l = &u->link[u->nlink];
    memset(l, 0, sizeof *l);
    l->node = n;
    l->parent_joint = -1;
    if (!(l->raw = attr(n, "name")))
        return uerr(u, n, "<link> without a name");
    u->nlink++; // owned from here on, freed with the others
    if (find_link(u, l->raw) != u->nlink - 1)
        return uerr(u, n, "link '%.80s' is defined twice", l->raw);
    return read_inertial(u, n, l);
}

// parent or child link of a joint, by the element's link attribute
static int joint_link(uread *u, xmlNode *jn, const char *elem, int *out)
{
    xmlNode *e = child_elem(jn, elem);
    if (!e)
        return uerr(u, jn, "<joint> needs a <%s link=...>", elem);
    char *s = attr(e, "link");
    if (!s)
        return uerr(u, e, "<%s> needs the attribute 'link'", elem);
    *out = find_link(u, s);
    int rc = *out < 0 ? uerr(u, e, "unknown link '%.80s'", s) : 0;
    xmlFree(s);
    return rc;
}

// <limit lower upper velocity effort>: what is given and valid; a zero
// velocity or effort (as files write for "unspecified") is no limit
static int read_limit(uread *u, ujoint *j)
{
    xmlNode *n = child_elem(j->node, "limit");
    if (!n)
        return 0;
    double v[4] = {0, 0, 0, 0};
    static const char *const key[4] = {"lower", "upper", "velocity",
                                       "effort"};
    int has[4];
    for (int i = 0; i < 4; i++) {
        char *s = attr(n, key[i]);
        has[i] = s != NULL;
        xmlFree(s);
        if (num_attr(u, n, key[i], &v[i], 1, 1))
            return -1;
    }
    if ((has[0] || has[1]) && j->utype == UJ_CONTINUOUS) {
        if (v[0] != 0 || v[1] != 0)
            add_comment(j->comment, sizeof j->comment, "continuous: its "
                        "<limit lower upper> is ignored");
    } else if (has[0] || has[1]) {
        if (v[0] < v[1]) {
            j->limits |= FM_LIMIT_POS;
            j->lo = v[0];
            j->hi = v[1];
        } else {
            unote(u, n, "warning: joint '%.80s': <limit lower=%g upper=%g> "
                  "is no range: no position limit imported", j->raw, v[0],
                  v[1]);
            add_comment(j->comment, sizeof j->comment, "<limit lower=%g "
                        "upper=%g> is no range: not imported", v[0], v[1]);
        }
    }
    for (int k = 2; k < 4; k++) {
        if (v[k] > 0) {
            j->limits |= k == 2 ? FM_LIMIT_VEL : FM_LIMIT_EFFORT;
            *(k == 2 ? &j->vel : &j->eff) = v[k];
        } else if (v[k] < 0) {
            unote(u, n, "warning: joint '%.80s': negative %s limit %g: not "
                  "imported", j->raw, key[k], v[k]);
            add_comment(j->comment, sizeof j->comment, "negative %s limit "
                        "%g not imported", key[k], v[k]);
        }
    }
    return 0;
}

// <dynamics damping friction>: non-negative values (0: none)
static int read_dynamics(uread *u, ujoint *j)
{
    xmlNode *n = child_elem(j->node, "dynamics");
    if (!n)
        return 0;
    if (num_attr(u, n, "damping", &j->damping, 1, 1) ||
        num_attr(u, n, "friction", &j->friction, 1, 1))
        return -1;
    double *v[2] = {&j->damping, &j->friction};
    static const char *const key[2] = {"damping", "friction"};
    for (int k = 0; k < 2; k++)
        if (*v[k] < 0) {
            unote(u, n, "warning: joint '%.80s': negative %s %g: not "
                  "imported", j->raw, key[k], *v[k]);
            add_comment(j->comment, sizeof j->comment, "negative <dynamics "
                        "%s=%g> not imported", key[k], *v[k]);
            *v[k] = 0;
        }
    return 0;
}

static int read_joint(uread *u, xmlNode *n)
{
    static const char *const types[] = {"fixed", "revolute", "continuous",
                                        "prismatic", "floating", "planar",
                                        NULL};
    static const enum fm_joint jt[] = {FM_JOINT_FIXED, FM_JOINT_REVOLUTE,
                                       FM_JOINT_REVOLUTE, FM_JOINT_PRISMATIC,
                                       FM_JOINT_FIXED, FM_JOINT_FIXED};
    ujoint *j = &u->joint[u->njoint];
    memset(j, 0, sizeof *j);
    j->node = n;
    j->leader = -1;
    if (!(j->raw = attr(n, "name")))
        return uerr(u, n, "<joint> without a name");
    u->njoint++;
    if (find_joint(u, j->raw) != u->njoint - 1)
        return uerr(u, n, "joint '%.80s' is defined twice", j->raw);
    char *type = attr(n, "type");
    int t = -1;
    for (int i = 0; type && types[i] && t < 0; i++)
        if (strcmp(type, types[i]) == 0)
            t = i;
    if (t < 0) {
        int rc = uerr(u, n, "joint '%.80s': type '%.40s' is not a URDF "
                      "joint type (revolute, continuous, prismatic, fixed, "
                      "floating, planar)", j->raw, type ? type : "");
        xmlFree(type);
        return rc;
    }
    xmlFree(type);
    j->utype = t;
    j->type = jt[t];
    if (joint_link(u, n, "parent", &j->parent) ||
        joint_link(u, n, "child", &j->child) ||
        read_origin(u, n, j->xyz, j->rpy))
        return -1;
    if (j->parent == j->child)
        return uerr(u, n, "joint '%.80s' connects link '%.80s' to itself",
                    j->raw, u->link[j->child].raw);
    ulink *c = &u->link[j->child];
    if (c->parent_joint >= 0)
        return uerr(u, n, "link '%.80s' is the child of two joints ('%.80s'"
                    " and '%.80s')", c->raw, u->joint[c->parent_joint].raw,
                    j->raw);
    c->parent_joint = u->njoint - 1;
    if (j->type == FM_JOINT_FIXED) {
        if (child_elem(n, "mimic"))
            add_comment(j->comment, sizeof j->comment, "its <mimic> is "
                        "ignored: the joint does not move");
        return 0;
    }
    j->axis[0] = 1; // URDF's default
    xmlNode *ax = child_elem(n, "axis");
    if (ax && num_attr(u, ax, "xyz", j->axis, 3, 1))
        return -1;
    double len = sqrt(j->axis[0] * j->axis[0] + j->axis[1] * j->axis[1] +
                      j->axis[2] * j->axis[2]);
    if (!(len > 1e-9))
        return uerr(u, ax ? ax : n, "joint '%.80s': zero axis", j->raw);
    for (int i = 0; i < 3; i++)
        j->axis[i] /= len;
    if (read_limit(u, j) || read_dynamics(u, j))
        return -1;
    xmlNode *mi = child_elem(n, "mimic");
    if (mi) {
        j->mimic_node = mi;
        j->mult = 1;
        if (!(j->mimic_raw = attr(mi, "joint")))
            return uerr(u, mi, "<mimic> needs the attribute 'joint'");
        if (num_attr(u, mi, "multiplier", &j->mult, 1, 1) ||
            num_attr(u, mi, "offset", &j->off, 1, 1))
            return -1;
    }
    return 0;
}

static int read_urdf(uread *u, xmlDoc *doc)
{
    xmlNode *root = xmlDocGetRootElement(doc);
    if (!root || !is_elem(root, "robot"))
        return uerr(u, root, "the root element must be <robot>");
    const char *what = NULL;
    xmlNode *x = find_xacro(root, &what);
    if (x) {
        char el[160];
        int pre = x->ns && x->ns->prefix;
        snprintf(el, sizeof el, "%s%s%.100s",
                 pre ? (const char *)x->ns->prefix : "", pre ? ":" : "",
                 (const char *)x->name);
        if (what[0] == 'e')
            return uerr(u, x, "<%s> is xacro, not URDF: %s", el, xacro_hint);
        return uerr(u, x, "<%s> has a xacro ${...} or $(...) substitution: "
                    "this is xacro, not URDF: %s", el, xacro_hint);
    }
    char *name = attr(root, "name");
    robot_name(u, root, name);
    xmlFree(name);
    int nl = 0, nj = 0;
    for (xmlNode *c = root->children; c; c = c->next) {
        nl += is_elem(c, "link");
        nj += is_elem(c, "joint");
    }
    u->link = calloc(nl ? nl : 1, sizeof *u->link);
    u->joint = calloc(nj ? nj : 1, sizeof *u->joint);
    if (!u->link || !u->joint) {
        fm_error_set(u->err, FM_FAIL, "out of memory");
        return -1;
    }
    // links first: joints refer to links defined anywhere in the file
    for (xmlNode *c = root->children; c; c = c->next)
        if (is_elem(c, "link") && read_link(u, c))
            return -1;
    for (xmlNode *c = root->children; c; c = c->next)
        if (is_elem(c, "joint") && read_joint(u, c))
            return -1;
    if (u->nlink == 0)
        return uerr(u, root, "the robot has no links");
    return 0;
}

//---- the overlay ----

static int read_overlay(uread *u, const char *path)
{
    static const char *const keys[] = {"unactuated", "triaxial", "torsional",
                                       "armature", NULL};
    static const char *const kd[] = {"k", "d", NULL};
    static const char *const tri[] = {"kz", "kx", "ky", "dz", "dx", "dy",
                                      NULL};
    fm_ydoc d;
    if (fm_ydoc_load(&d, path, u->err))
        return -1;
    yaml_node_t *root = fm_ydoc_root(&d);
    int rc = 0;
    if (!fm_yis_map(root))
        rc = fm_yerr(&d, root, u->err, "an overlay maps joint names to "
                     "their flexibility");
    for (int i = 0; rc == 0 && i < fm_ymap_len(root); i++) {
        yaml_node_t *k = fm_ymap_key_at(&d, root, i);
        yaml_node_t *v = fm_ymap_val_at(&d, root, i);
        char name[256];
        if ((rc = fm_ystr(&d, k, name, sizeof name, u->err)))
            break;
        ujoint *j = NULL;
        for (int a = 0; a < u->njoint && !j; a++)
            if (strcmp(u->joint[a].raw, name) == 0)
                j = &u->joint[a];
        if (!j) {
            rc = fm_yerr(&d, k, u->err, "no joint '%s' in %s", name,
                         u->path);
            break;
        }
        if (j->type == FM_JOINT_FIXED) {
            rc = fm_yerr(&d, k, u->err, "joint '%s' is fixed", name);
            break;
        }
        if (j->frozen) {
            rc = fm_yerr(&d, k, u->err, "joint '%s' is frozen (--freeze or "
                         "a frozen mimic leader)", name);
            break;
        }
        if (j->leader >= 0) {
            rc = fm_yerr(&d, k, u->err, "joint '%s' mimics '%s': its "
                         "flexibility is its leader's", name,
                         u->joint[j->leader].raw);
            break;
        }
        if ((rc = fm_ymap_check(&d, v, keys, u->err)))
            break;
        yaml_node_t *un = fm_ymap_get(&d, v, "unactuated");
        yaml_node_t *tn = fm_ymap_get(&d, v, "triaxial");
        yaml_node_t *on = fm_ymap_get(&d, v, "torsional");
        yaml_node_t *an = fm_ymap_get(&d, v, "armature");
        if (un && (tn || on || an)) {
            rc = fm_yerr(&d, un, u->err, "an unactuated joint takes no "
                         "armature and no further flexibility");
            break;
        }
        if (tn && on) {
            rc = fm_yerr(&d, on, u->err, "give 'triaxial' or 'torsional', "
                         "not both");
            break;
        }
        if ((tn || on) && j->type != FM_JOINT_REVOLUTE) {
            rc = fm_yerr(&d, tn ? tn : on, u->err, "joint flexibility "
                         "follows a revolute joint; '%s' is prismatic", name);
            break;
        }
        yaml_node_t *kv[6];
        if (un) {
            j->unactuated = 1;
            if ((rc = fm_ymap_check(&d, un, kd, u->err)) ||
                !(kv[0] = fm_ymap_need(&d, un, "k", u->err)) ||
                !(kv[1] = fm_ymap_need(&d, un, "d", u->err)) ||
                fm_ynum_range(&d, kv[0], 1e-300, INFINITY, &j->k, u->err) ||
                fm_ynum_range(&d, kv[1], 0, INFINITY, &j->d, u->err))
                rc = -1;
        }
        if (rc == 0 && an)
            rc = fm_ynum_range(&d, an, 0, INFINITY, &j->armature, u->err);
        if (rc == 0 && on) {
            j->flex = YFLEX_TORSIONAL;
            if (fm_ymap_check(&d, on, kd, u->err) ||
                !(kv[0] = fm_ymap_need(&d, on, "k", u->err)) ||
                !(kv[1] = fm_ymap_need(&d, on, "d", u->err)) ||
                fm_ynum_range(&d, kv[0], 1e-300, INFINITY, &j->fk[0],
                              u->err) ||
                fm_ynum_range(&d, kv[1], 0, INFINITY, &j->fd[0], u->err))
                rc = -1;
        }
        if (rc == 0 && tn) {
            j->flex = YFLEX_TRIAXIAL;
            if (fm_ymap_check(&d, tn, tri, u->err))
                rc = -1;
            for (int a = 0; a < 6 && rc == 0; a++) {
                double *dst = a < 3 ? &j->fk[a] : &j->fd[a - 3];
                if (!(kv[a] = fm_ymap_need(&d, tn, tri[a], u->err)) ||
                    fm_ynum_range(&d, kv[a], a < 3 ? 1e-300 : 0, INFINITY,
                                  dst, u->err))
                    rc = -1;
            }
        }
    }
    fm_ydoc_free(&d);
    return rc;
}

//---- freezing, mimic joints, floating joints ----

// --freeze JOINT[=value]: the joint welds where the value puts it
static int apply_freezes(uread *u)
{
    const fm_urdf_opts *o = u->o;
    for (int i = 0; o && i < o->nfreeze; i++) {
        const fm_urdf_freeze *fz = &o->freeze[i];
        int k = fz->joint ? find_joint(u, fz->joint) : -1;
        if (k < 0) {
            fm_error_set(u->err, FM_BADINPUT, "%s: --freeze %s: no joint "
                         "'%s' in the file", u->path, fz->joint ? fz->joint
                         : "", fz->joint ? fz->joint : "");
            return -1;
        }
        ujoint *j = &u->joint[k];
        if (j->frozen)
            return uerr(u, j->node, "--freeze %s: joint '%s' is frozen "
                        "twice", fz->joint, j->raw);
        if (j->utype == UJ_FIXED)
            return uerr(u, j->node, "--freeze %s: joint '%s' is fixed "
                        "already", fz->joint, j->raw);
        if (!isfinite(fz->value))
            return uerr(u, j->node, "--freeze %s: the value is not a "
                        "finite number", fz->joint);
        if ((j->utype == UJ_FLOATING || j->utype == UJ_PLANAR) &&
            fz->value != 0)
            return uerr(u, j->node, "--freeze %s: a %s joint freezes at "
                        "its origin (no value)", fz->joint,
                        j->utype == UJ_FLOATING ? "floating" : "planar");
        j->frozen = 1;
        j->value = fz->value;
        j->why_frozen = "--freeze";
        if ((j->limits & FM_LIMIT_POS) &&
            (fz->value < j->lo || fz->value > j->hi))
            unote(u, j->node, "warning: --freeze %s: %g is outside the "
                  "joint's limits [%g, %g]", fz->joint, fz->value, j->lo,
                  j->hi);
        unote(u, j->node, "note: joint '%s' frozen at %g (--freeze)",
              j->raw, fz->value);
    }
    return 0;
}

// every mimic joint to a leader that is no mimic (chains composed), or
// frozen where its leader is; a multiplier of 0 freezes at the offset
static int resolve_mimics(uread *u)
{
    int n = u->njoint, rc = 0;
    int *lead = malloc((n ? n : 1) * sizeof *lead);
    double *mult = malloc((n ? n : 1) * sizeof *mult);
    double *off = malloc((n ? n : 1) * sizeof *off);
    if (!lead || !mult || !off) {
        free(lead), free(mult), free(off);
        fm_error_set(u->err, FM_FAIL, "out of memory");
        return -1;
    }
    for (int i = 0; i < n && !rc; i++) {
        ujoint *j = &u->joint[i];
        lead[i] = -1;
        if (!j->mimic_raw)
            continue;
        if (j->frozen) {
            unote(u, j->mimic_node, "note: joint '%s' is frozen: its <mimic> "
                  "of '%.80s' does not apply", j->raw, j->mimic_raw);
            continue;
        }
        // follow the chain: v_i = m v_l + o, until a joint that is no
        // mimic (or a frozen one)
        double m = 1, o = 0;
        int l = i, steps = 0;
        while (u->joint[l].mimic_raw && !u->joint[l].frozen) {
            const ujoint *a = &u->joint[l];
            int next = find_joint(u, a->mimic_raw);
            if (next < 0) {
                rc = uerr(u, a->mimic_node, "joint '%.80s' mimics '%.80s', "
                          "which is no joint of the file", a->raw,
                          a->mimic_raw);
                break;
            }
            o += m * a->off;
            m *= a->mult;
            l = next;
            if (++steps > n) {
                rc = uerr(u, j->mimic_node, "joint '%.80s': its mimic "
                          "leaders form a loop", j->raw);
                break;
            }
        }
        if (rc)
            break;
        const ujoint *r = &u->joint[l];
        if (r->frozen || m == 0) {
            j->frozen = 1;
            j->value = m * (r->frozen ? r->value : 0) + o;
            j->why_frozen = m == 0 ? "a mimic with multiplier 0"
                                   : "a mimic of a frozen joint";
            unote(u, j->mimic_node, "note: joint '%s' mimics %s '%.80s': "
                  "frozen at %g", j->raw, m == 0 ? "with multiplier 0"
                  : "frozen", r->raw, j->value);
            continue;
        }
        if (r->utype == UJ_FIXED || r->utype == UJ_FLOATING ||
            r->utype == UJ_PLANAR) {
            rc = uerr(u, j->mimic_node, "joint '%.80s' mimics '%.80s', a "
                      "%s joint: a mimic follows a revolute, continuous or "
                      "prismatic joint", j->raw, r->raw,
                      r->utype == UJ_FIXED ? "fixed" : r->utype == UJ_FLOATING
                      ? "floating" : "planar");
            break;
        }
        lead[i] = l;
        mult[i] = m;
        off[i] = o;
    }
    for (int i = 0; i < n && !rc; i++)
        if (lead[i] >= 0) {
            u->joint[i].leader = lead[i];
            u->joint[i].mult = mult[i];
            u->joint[i].off = off[i];
        }
    free(lead);
    free(mult);
    free(off);
    return rc;
}

// 1 if joint j is a DOF of the model: moving, not frozen, no mimic
static int is_dof(const ujoint *j)
{
    return j->type != FM_JOINT_FIXED && !j->frozen && j->leader < 0;
}

// floating and planar joints are refused unless frozen; then there must
// be something that moves
static int check_moving(uread *u, int root)
{
    int nfloat = 0, ndof = 0, first = -1;
    for (int i = 0; i < u->njoint; i++) {
        const ujoint *j = &u->joint[i];
        if (j->frozen)
            continue;
        if (j->utype == UJ_FLOATING || j->utype == UJ_PLANAR) {
            if (first < 0)
                first = i;
            nfloat++;
        }
        ndof += is_dof(j);
    }
    if (nfloat && !ndof) {
        const ujoint *j = &u->joint[first];
        return uerr(u, j->node, "the only movable joint%s of the robot %s "
                    "%s ('%.80s'%s): flexmill models fixed-base machines, "
                    "and with %s welded nothing moves", nfloat > 1 ? "s" : "",
                    nfloat > 1 ? "are" : "is", nfloat > 1 ? "floating or "
                    "planar" : j->utype == UJ_FLOATING ? "floating"
                    : "planar", j->raw, nfloat > 1 ? ", ..." : "",
                    nfloat > 1 ? "them" : "it");
    }
    if (nfloat) {
        const ujoint *j = &u->joint[first];
        return uerr(u, j->node, "joint '%.80s' is %s: flexmill models "
                    "fixed-base machines (the root link is the base); weld "
                    "it at its origin with --freeze %.80s", j->raw,
                    j->utype == UJ_FLOATING ? "floating" : "planar", j->raw);
    }
    if (!ndof)
        return uerr(u, u->link[root].node, "no moving joint: the model "
                    "would have no degree of freedom");
    return 0;
}

//---- inertias ----

// 1 if some joint between the root and link li moves
static int link_moves(const uread *u, int li)
{
    for (int l = li; u->link[l].parent_joint >= 0;) {
        const ujoint *j = &u->joint[u->link[l].parent_joint];
        if (j->type != FM_JOINT_FIXED && !j->frozen)
            return 1;
        l = j->parent;
    }
    return 0;
}

// an inertial that no mass distribution has: refused, unless the link
// is welded to the base (no joint between it and the root moves), where
// it cannot reach M, as the root's own: then it is not imported, noted
static int bad_inertial(uread *u, ulink *l, xmlNode *n, const char *what)
{
    if (link_moves(u, (int)(l - u->link)))
        return uerr(u, n, "link '%.80s': %s", l->raw, what);
    unote(u, n, "note: link '%.80s' is welded to the base: %s; its "
          "inertial is not imported (it cannot reach M)", l->raw, what);
    add_comment(l->comment, sizeof l->comment, "URDF inertial not "
                "imported: welded to the base, %s", what);
    l->mass = 0;
    l->has_inertia = 0;
    return 0;
}

// entries all below m (1 um)^2: no link of that mass is that small, so
// this is a tool's rounding noise for zero (iCub's reduced model writes
// 4e-18 and -5e-20): a point mass, noted
#define UPOINT_L2 1e-12

// the inertial of every link but the root, by the chosen policy
static int check_inertias(uread *u, int root)
{
    enum fm_urdf_inertia pol = u->o ? u->o->inertia : FM_URDF_KEEP;
    for (int i = 0; i < u->nlink; i++) {
        ulink *l = &u->link[i];
        char what[240];
        if (i == root)
            continue; // the fixed base: never looked at
        if (l->mass < 0) {
            snprintf(what, sizeof what, "negative mass %g", l->mass);
            if (bad_inertial(u, l, l->mass_node, what))
                return -1;
            continue;
        }
        if (l->mass == 0) {
            if (l->has_inertia)
                add_comment(l->comment, sizeof l->comment, "URDF mass 0: "
                            "a massless frame, its inertia is not imported");
            l->has_inertia = 0;
            continue;
        }
        if (!l->has_inertia)
            continue; // a point mass
        const char *why;
        if (pol == FM_URDF_STRICT && fm_inertia_check_pd(l->Ifile, &why)) {
            snprintf(what, sizeof what, "%s (--strict)", why);
            if (bad_inertial(u, l, l->inertia_node, what))
                return -1;
            continue;
        }
        double big = 0;
        for (int a = 0; a < 6; a++)
            big = fmax(big, fabs(l->Ifile[a]));
        if (big < UPOINT_L2 * l->mass) {
            unote(u, l->inertia_node, "note: link '%.80s': inertia entries "
                  "below mass x (1 um)^2 (largest %.3g): a point mass",
                  l->raw, big);
            add_comment(l->comment, sizeof l->comment, "URDF inertia "
                        "below mass x (1 um)^2 (largest %.3g): a point "
                        "mass", big);
            l->has_inertia = 0;
            continue;
        }
        double e[3];
        int cls = fm_inertia_class(l->Ifile, l->Itol, e);
        if (cls == FM_INERTIA_NEGATIVE || cls == FM_INERTIA_BAD) {
            snprintf(what, sizeof what, "the inertia has a negative "
                     "principal moment (principal moments %.6g, %.6g, "
                     "%.6g), beyond the rounding of the file's digits: no "
                     "mass distribution has it", e[0], e[1], e[2]);
            if (bad_inertial(u, l, l->inertia_node, what))
                return -1;
            continue;
        }
        if (cls == FM_INERTIA_TRIANGLE || cls == FM_INERTIA_ROUNDED) {
            if (cls == FM_INERTIA_TRIANGLE)
                snprintf(what, sizeof what, "principal moments %.6g, %.6g, "
                         "%.6g violate the triangle inequality (I1 + I2 >= "
                         "I3) by %.2g%%", e[0], e[1], e[2],
                         100 * (e[2] - e[0] - e[1]) / e[2]);
            else
                snprintf(what, sizeof what, "the smallest principal moment "
                         "%.3g is below zero, within the rounding of the "
                         "file's digits", e[0]);
            if (pol == FM_URDF_FIX) {
                fm_inertia_fix(l->Ifile, l->Itol);
                double f[3];
                fm_inertia_class(l->Ifile, 0, f);
                unote(u, l->inertia_node, "note: link '%.80s': %s: corrected "
                      "to %.6g, %.6g, %.6g (--fix-inertia)", l->raw, what,
                      f[0], f[1], f[2]);
                add_comment(l->comment, sizeof l->comment, "URDF inertia: "
                            "%s; corrected by --fix-inertia", what);
            } else {
                unote(u, l->inertia_node, "warning: link '%.80s': %s: kept as "
                      "is (--fix-inertia corrects it, --strict refuses it)",
                      l->raw, what);
                add_comment(l->comment, sizeof l->comment, "URDF inertia: "
                            "%s; kept as is", what);
                l->unchecked = 1;
            }
        }
        rotate_inertia(l);
        if (!l->unchecked && fm_inertia_check(l->I, &why)) {
            // physical within the file's digits, not within 1e-12
            l->unchecked = 1;
            add_comment(l->comment, sizeof l->comment, "URDF inertia "
                        "physical within the rounding of the file's "
                        "digits; kept as is");
        }
    }
    return 0;
}

//---- what moves ----

// mark the links of the subtree of link li (li included)
static void mark_subtree(const uread *u, int li, char *in)
{
    in[li] = 1;
    for (int j = 0; j < u->njoint; j++)
        if (u->joint[j].parent == li && !in[u->joint[j].child])
            mark_subtree(u, u->joint[j].child, in);
}

// 1 if some link that moves has a mass (a file with dynamics)
static int moving_mass(const uread *u, int root)
{
    for (int i = 0; i < u->nlink; i++)
        if (i != root && u->link[i].mass > 0 && link_moves(u, i))
            return 1;
    return 0;
}

// a DOF that moves nothing has no dynamics, and M a zero row and column:
// welded at 0 (or the nearest limit) with its mimics, which changes no
// other entry of M.  A spring the overlay asked for is refused instead.
static int freeze_massless(uread *u, int k)
{
    ujoint *j = &u->joint[k];
    const char *strict = u->o->inertia == FM_URDF_STRICT ? " (--strict)"
                                                          : "";
    if (strict[0] || j->unactuated || j->flex != YFLEX_NONE)
        return uerr(u, j->node, "joint '%.80s' moves no mass and no "
                    "inertia (link '%.80s' and what hangs from it have no "
                    "<inertial> with a mass): M would be singular%s; weld "
                    "it with --freeze %.80s, or give the links an "
                    "<inertial>", j->raw, u->link[j->child].raw,
                    strict[0] ? strict : " (the overlay makes it flexible)",
                    j->raw);
    double v = 0;
    if (j->limits & FM_LIMIT_POS)
        v = fmin(fmax(v, j->lo), j->hi);
    j->frozen = 1;
    j->value = v;
    j->why_frozen = "it moves no mass";
    unote(u, j->node, "warning: joint '%s' moves no mass and no inertia "
          "(link '%s' and what hangs from it have no <inertial> with a "
          "mass), so M would be singular: frozen at %g, which changes no "
          "other entry of M (--strict refuses it; an <inertial> keeps it)",
          j->raw, u->link[j->child].raw, v);
    for (int m = 0; m < u->njoint; m++) {
        ujoint *f = &u->joint[m];
        if (f->leader != k || f->frozen)
            continue;
        f->frozen = 1;
        f->value = f->mult * v + f->off;
        f->why_frozen = "a mimic of a frozen joint";
        unote(u, f->mimic_node, "note: joint '%s' mimics '%s': frozen at "
              "%g", f->raw, j->raw, f->value);
    }
    return 0;
}

// every DOF must move a mass, or M is singular: freeze those that do not
static int check_moved_mass(uread *u, int root)
{
    char *in = malloc(u->nlink + 1);
    if (!in) {
        fm_error_set(u->err, FM_FAIL, "out of memory");
        return -1;
    }
    int rc = 0;
    if (!moving_mass(u, root))
        rc = uerr(u, u->link[root].node, "no moving link has a mass (an "
                  "<inertial>)%s: the file describes the robot's "
                  "kinematics only, and dynamics need its inertias",
                  u->o->inertia == FM_URDF_STRICT ? ", and --strict "
                  "estimates none from geometry" : " or collision geometry "
                  "to estimate one from");
    for (int k = 0; k < u->njoint && !rc; k++) {
        const ujoint *j = &u->joint[k];
        if (!is_dof(j) || j->armature > 0)
            continue;
        memset(in, 0, u->nlink + 1);
        mark_subtree(u, j->child, in);
        for (int m = 0; m < u->njoint; m++)
            if (u->joint[m].leader == k)
                mark_subtree(u, u->joint[m].child, in);
        int moved = 0;
        for (int i = 0; i < u->nlink; i++)
            moved |= in[i] && u->link[i].mass > 0;
        if (!moved)
            rc = freeze_massless(u, k);
    }
    free(in);
    return rc;
}

//---- inertia from geometry ----

#define UDENSITY 1000.0 /* kg/m^3: MuJoCo's default (water) */
#define UVOLUME_MAX 10.0 /* m^3: above any robot link's solid */

static int readable(const char *path)
{
    return access(path, R_OK) == 0;
}

// out = a/b/c (empty parts skipped); 1 if readable, else noted in tried
static int try_path(const char *a, const char *b, const char *c, char *out,
                    size_t n, char *tried, size_t tn)
{
    snprintf(out, n, "%s%s%s%s%s", a, b[0] ? "/" : "", b, c[0] ? "/" : "",
             c);
    if (readable(out))
        return 1;
    add_comment(tried, tn, "%s", out);
    return 0;
}

// the last component of directory d
static const char *last_part(const char *d, char *buf, size_t n)
{
    snprintf(buf, n, "%s", d);
    size_t len = strlen(buf);
    while (len > 1 && buf[len - 1] == '/')
        buf[--len] = 0;
    const char *s = strrchr(buf, '/');
    return s ? s + 1 : buf;
}

// package PKG under d: d/PKG/rest, or d/rest when d is PKG itself
static int try_pkg_dir(const char *d, const char *pkg, const char *rest,
                       char *out, size_t n, char *tried, size_t tn)
{
    char b[1024];
    if (!d[0])
        return 0;
    return try_path(d, pkg, rest, out, n, tried, tn) ||
           (strcmp(last_part(d, b, sizeof b), pkg) == 0 &&
            try_path(d, "", rest, out, n, tried, tn));
}

// package://PKG/rest: the --package-path directories, ROS_PACKAGE_PATH,
// then the URDF's directory and up to three above it (a ROS package's
// urdf/ directory, its workspace)
static int find_package(uread *u, const char *pkg, const char *rest,
                        char *out, size_t n, char *tried, size_t tn)
{
    for (int i = 0; i < u->o->npackage_path; i++)
        if (try_pkg_dir(u->o->package_path[i], pkg, rest, out, n, tried,
                        tn))
            return 1;
    const char *env = getenv("ROS_PACKAGE_PATH");
    for (const char *p = env; p && *p; ) {
        const char *e = strchr(p, ':');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        char d[1024];
        snprintf(d, sizeof d, "%.*s", (int)len, p);
        if (try_pkg_dir(d, pkg, rest, out, n, tried, tn))
            return 1;
        p = e ? e + 1 : p + len;
    }
    char d[4096];
    if (!realpath(u->path, d))
        return 0;
    for (int up = 0; up < 4; up++) {
        char *s = strrchr(d, '/');
        if (!s || s == d)
            break;
        *s = 0; // the directory above
        if (try_pkg_dir(d, pkg, rest, out, n, tried, tn))
            return 1;
    }
    return 0;
}

// a <mesh filename> to a readable file: package://, file://, absolute, or
// relative to the URDF's directory
static int find_mesh(uread *u, const char *uri, char *out, size_t n,
                     char *tried, size_t tn)
{
    if (strncmp(uri, "package://", 10) == 0) {
        const char *pkg = uri + 10, *slash = strchr(pkg, '/');
        char name[256];
        if (!slash || slash == pkg || (size_t)(slash - pkg) >= sizeof name) {
            add_comment(tried, tn, "nothing: a package:// URI is "
                        "package://PKG/PATH");
            return 0;
        }
        snprintf(name, sizeof name, "%.*s", (int)(slash - pkg), pkg);
        return find_package(u, name, slash + 1, out, n, tried, tn);
    }
    if (strncmp(uri, "file://", 7) == 0)
        return try_path(uri + 7, "", "", out, n, tried, tn);
    if (strstr(uri, "://")) {
        add_comment(tried, tn, "a URI scheme other than package:// and "
                    "file://");
        return 0;
    }
    if (uri[0] == '/')
        return try_path(uri, "", "", out, n, tried, tn);
    char d[1024];
    snprintf(d, sizeof d, "%s", u->path);
    char *s = strrchr(d, '/');
    if (s)
        *s = 0;
    return try_path(s ? d : ".", "", uri, out, n, tried, tn);
}

// a positive number attribute (sizes of the primitives)
static int size_attr(uread *u, xmlNode *n, const char *name, double *v,
                     int len)
{
    if (num_attr(u, n, name, v, len, 0))
        return -1;
    for (int i = 0; i < len; i++)
        if (v[i] < 0)
            return uerr(u, n, "<%s %s>: a negative size",
                        (const char *)n->name, name);
    return 0;
}

// one <collision> or <visual> of link l: its solid in the link's frame
static int shape_props(uread *u, const ulink *l, xmlNode *e, double rho,
                       fm_massprops *p)
{
    double xyz[3], rpy[3], v[3];
    if (read_origin(u, e, xyz, rpy))
        return -1;
    xmlNode *g = child_elem(e, "geometry"), *s = NULL;
    for (xmlNode *c = g ? g->children : NULL; c && !s; c = c->next)
        if (c->type == XML_ELEMENT_NODE)
            s = c;
    if (!s)
        return uerr(u, e, "link '%.80s': <%s> without a <geometry> shape",
                    l->raw, (const char *)e->name);
    if (is_elem(s, "box")) {
        if (size_attr(u, s, "size", v, 3))
            return -1;
        fm_mp_box(rho, v, p);
    } else if (is_elem(s, "cylinder")) {
        if (size_attr(u, s, "radius", v, 1) ||
            size_attr(u, s, "length", v + 1, 1))
            return -1;
        fm_mp_cylinder(rho, v[0], v[1], p);
    } else if (is_elem(s, "sphere")) {
        if (size_attr(u, s, "radius", v, 1))
            return -1;
        fm_mp_sphere(rho, v[0], p);
    } else if (is_elem(s, "mesh")) {
        double scale[3] = {1, 1, 1};
        if (num_attr(u, s, "scale", scale, 3, 1))
            return -1;
        char *uri = attr(s, "filename");
        if (!uri)
            return uerr(u, s, "<mesh> needs the attribute 'filename'");
        char path[4096], tried[1024] = "";
        int found = find_mesh(u, uri, path, sizeof path, tried, sizeof tried);
        fm_error me = {0};
        int flipped = 0, rc = 0;
        if (!found)
            rc = uerr(u, s, "link '%.80s' has no <inertial>, and its mesh "
                      "'%.200s' is not found (tried %s): give "
                      "--package-path DIR (the directory holding the "
                      "package), or the link an <inertial>", l->raw, uri,
                      tried[0] ? tried : "nothing");
        else if (fm_mp_mesh(path, scale, rho, p, &flipped, &me))
            rc = uerr(u, s, "link '%.80s' has no <inertial>, and its mesh "
                      "gives none: %s", l->raw, me.msg);
        else if (flipped)
            unote(u, s, "note: link '%s': the triangles of mesh '%s' face "
                  "inward: taken as the solid they bound", l->raw, uri);
        xmlFree(uri);
        if (rc)
            return rc;
    } else {
        return uerr(u, s, "link '%.80s': unknown geometry <%.40s>", l->raw,
                    (const char *)s->name);
    }
    fm_mp_place(p, xyz, rpy);
    return 0;
}

// links without an <inertial> get one from their collision geometry (or
// visual, if they have none) when no moving link has one, or with
// geometry_all; welded links cannot reach M and keep none
static int geometry_inertias(uread *u, int root)
{
    if (u->o->inertia == FM_URDF_STRICT)
        return 0;
    int any = moving_mass(u, root), nest = 0;
    if (any && !u->o->geometry_all)
        return 0;
    double rho = u->o->density > 0 ? u->o->density : UDENSITY;
    for (int i = 0; i < u->nlink; i++) {
        ulink *l = &u->link[i];
        if (i == root || l->mass_node || !link_moves(u, i))
            continue;
        const char *src = child_elem(l->node, "collision") ? "collision"
                          : "visual";
        fm_massprops acc, p;
        memset(&acc, 0, sizeof acc);
        int nshape = 0;
        for (xmlNode *e = l->node->children; e; e = e->next) {
            if (!is_elem(e, src))
                continue;
            if (shape_props(u, l, e, rho, &p))
                return -1;
            fm_mp_add(&acc, &p);
            nshape++;
        }
        if (!(acc.mass > 0))
            continue; // no geometry, or of no volume: a massless frame
        // the rounding of rotations and sums, snapped to zero
        double tr = acc.I[0] + acc.I[1] + acc.I[2];
        for (int k = 0; k < 6; k++)
            if (fabs(acc.I[k]) < 1e-14 * tr)
                acc.I[k] = 0;
        l->mass = acc.mass;
        memcpy(l->com, acc.com, sizeof l->com);
        memcpy(l->I, acc.I, sizeof l->I);
        memcpy(l->Ifile, acc.I, sizeof l->Ifile);
        l->has_inertia = 1;
        const char *why;
        l->unchecked = fm_inertia_check(l->I, &why) != 0;
        unote(u, l->node, "warning: link '%s' has no <inertial>: %.4g kg "
              "at (%.4g, %.4g, %.4g) m, estimated from its %s geometry "
              "(%d shape%s) at %g kg/m^3 (--density); an <inertial> gives "
              "the real values", l->raw, acc.mass, acc.com[0], acc.com[1],
              acc.com[2], src, nshape, nshape > 1 ? "s" : "", rho);
        add_comment(l->comment, sizeof l->comment, "no URDF inertial: "
                    "estimated from its %s geometry at %g kg/m^3", src, rho);
        // more than any robot link's solid: a mesh in millimetres, most
        // likely, that lacks its scale
        if (acc.mass / rho > UVOLUME_MAX)
            unote(u, l->node, "warning: link '%s': its geometry holds %.3g "
                  "m^3; is a mesh in millimetres without scale=\"0.001 "
                  "0.001 0.001\"?", l->raw, acc.mass / rho);
        nest++;
    }
    if (nest && !any)
        unote(u, u->link[root].node, "warning: no moving link has an "
              "<inertial> (the file describes the kinematics only): %d "
              "link%s get%s mass and inertia from %s geometry at a "
              "uniform %g kg/m^3, as MuJoCo does; the dynamics are as good "
              "as that estimate", nest, nest > 1 ? "s" : "",
              nest > 1 ? "" : "s", nest > 1 ? "their" : "its", rho);
    return 0;
}

//---- writing YAML ----

// v in the fewest digits that read back as exactly v (at most %.17g)
static void put_num(FILE *f, double v)
{
    char buf[FM_FMT_DOUBLE_SIZE];
    fputs(fm_fmt_double(buf, v + 0.0), f); // + 0.0: no "-0"
}

static void put_vec(FILE *f, const double *v)
{
    for (int i = 0; i < 3; i++) {
        fputs(i ? ", " : "[", f);
        put_num(f, v[i]);
    }
    fputs("]", f);
}

// "key: v" after a separator
static void put_kv(FILE *f, const char *sep, const char *key, double v)
{
    fprintf(f, "%s%s: ", sep, key);
    put_num(f, v);
}

// a comment line "    # text" (text without newlines)
static void put_comment(FILE *f, const char *what, const char *text)
{
    if (text[0])
        fprintf(f, "    # %s%s\n", what, text);
}

// what a moving joint carries beyond its motion: mimic, limits, damping
// and friction (what does not apply goes to the comment)
static void put_joint_extras(FILE *f, const uread *u, ujoint *j)
{
    int has_dyn = j->damping > 0 || j->friction > 0;
    if (j->leader >= 0) {
        const ujoint *l = &u->joint[j->leader];
        fprintf(f, ",\n            mimic: {leader: %s",
                u->link[l->child].name);
        put_kv(f, ", ", "multiplier", j->mult);
        put_kv(f, ", ", "offset", j->off);
        fputs("}", f);
        if (j->limits || has_dyn)
            add_comment(j->comment, sizeof j->comment, "a mimic has no DOF: "
                        "its <limit> and <dynamics> are its leader's "
                        "business, not imported");
        return;
    }
    if (j->limits) {
        const char *sep = "";
        fputs(",\n            limits: {", f);
        if (j->limits & FM_LIMIT_POS) {
            put_kv(f, "", "lower", j->lo);
            put_kv(f, ", ", "upper", j->hi);
            sep = ", ";
        }
        if (j->limits & FM_LIMIT_VEL) {
            put_kv(f, sep, "velocity", j->vel);
            sep = ", ";
        }
        if (j->limits & FM_LIMIT_EFFORT)
            put_kv(f, sep, "effort", j->eff);
        fputs("}", f);
    }
    if (!has_dyn)
        return;
    if (j->unactuated) {
        add_comment(j->comment, sizeof j->comment, "<dynamics damping=%g "
                    "friction=%g> not imported: the overlay's spring "
                    "replaces the joint", j->damping, j->friction);
        return;
    }
    if (j->damping > 0)
        put_kv(f, ", ", "damping", j->damping);
    if (j->friction > 0)
        put_kv(f, ", ", "friction", j->friction);
}

static void write_body(FILE *f, const uread *u, int li)
{
    const ulink *l = &u->link[li];
    ujoint *j = &u->joint[l->parent_joint];
    const ulink *p = &u->link[j->parent];
    static const char *const tname[] = {"fixed", "revolute", "prismatic"};
    fprintf(f, "  - name: %s            # URDF joint '%s'", l->name, j->raw);
    if (l->renamed)
        fprintf(f, ", link '%s'", l->raw);
    fprintf(f, "\n    parent: %s\n", p->parent_joint < 0 ? "base" : p->name);
    double xyz[3], rpy[3];
    memcpy(xyz, j->xyz, sizeof xyz);
    memcpy(rpy, j->rpy, sizeof rpy);
    char jc[400] = "";
    if (j->frozen) {
        // welded where the value puts it
        fm_joint_fold(j->type, j->axis, j->value, xyz, rpy);
        snprintf(jc, sizeof jc, "%s joint frozen at %g", j->utype ==
                 UJ_FLOATING ? "floating" : j->utype == UJ_PLANAR ? "planar"
                 : j->type == FM_JOINT_PRISMATIC ? "prismatic" : "revolute",
                 j->value);
        if (j->limits || j->damping > 0 || j->friction > 0)
            add_comment(jc, sizeof jc, "its <limit> and <dynamics> are not "
                        "imported");
        fprintf(f, "    joint: {type: fixed");
    } else {
        fprintf(f, "    joint: {type: %s", tname[j->type]);
    }
    if (j->type != FM_JOINT_FIXED && !j->frozen) {
        fprintf(f, ", axis: ");
        put_vec(f, j->axis);
        if (j->unactuated) {
            fprintf(f, ", actuated: false");
            put_kv(f, ", ", "k", j->k);
            put_kv(f, ", ", "d", j->d);
        } else if (j->armature > 0) {
            put_kv(f, ", ", "armature", j->armature);
        }
        put_joint_extras(f, u, j);
    }
    fprintf(f, ",\n            origin: {xyz: ");
    put_vec(f, xyz);
    fprintf(f, ", rpy: ");
    put_vec(f, rpy);
    fprintf(f, "}}\n");
    put_comment(f, "", jc);
    put_comment(f, "joint: ", j->comment);
    put_comment(f, "", l->comment);
    if (j->flex == YFLEX_TORSIONAL) {
        put_kv(f, "    flex: {torsional: {", "k", j->fk[0]);
        put_kv(f, ", ", "d", j->fd[0]);
        fprintf(f, "}}\n");
    } else if (j->flex == YFLEX_TRIAXIAL) {
        static const char *const key[6] = {"kz", "kx", "ky", "dz", "dx", "dy"};
        fprintf(f, "    flex: {triaxial: {");
        for (int a = 0; a < 6; a++)
            put_kv(f, a == 0 ? "" : a == 3 ? ",\n                      " : ", ",
                   key[a], a < 3 ? j->fk[a] : j->fd[a - 3]);
        fprintf(f, "}}\n");
    }
    if (l->mass > 0) {
        put_kv(f, "    ", "mass", l->mass);
        fprintf(f, "\n    com: ");
        put_vec(f, l->com);
        fprintf(f, "\n");
        const double *I = l->I;
        if (l->has_inertia) {
            static const char *const key[6] = {"xx", "yy", "zz", "xy", "xz",
                                               "yz"};
            fprintf(f, "    inertia: {");
            for (int a = 0; a < 6; a++)
                put_kv(f, a == 0 ? "" : a == 3 ? ",\n              " : ", ",
                       key[a], I[a]);
            fprintf(f, "%s}\n", l->unchecked ? ", unchecked: true" : "");
        }
    }
}

// bodies depth-first from the root, children in file order (of joints)
static int write_yaml(uread *u, int root, int tcp, FILE *f)
{
    fprintf(f, "# imported from %s by flexmill import-urdf\n", u->path);
    fprintf(f, "# the root link '%s' is the base (its inertia is dropped)\n",
            u->link[root].raw);
    if (u->robot_note[0])
        fprintf(f, "# %s\n", u->robot_note);
    for (int i = 0; i < u->nlink; i++)
        if (u->link[i].renamed && i != root)
            fprintf(f, "# renamed: link '%s' is body '%s' (%s)\n",
                    u->link[i].raw, u->link[i].name, u->link[i].renamed);
    for (int i = 0; i < u->njoint; i++)
        if (u->joint[i].frozen) {
            locale_t loc = fm_locale_c();
            fprintf(f, "# frozen: joint '%s' at %g (%s)\n", u->joint[i].raw,
                    u->joint[i].value, u->joint[i].why_frozen);
            fm_locale_restore(loc);
        }
    fprintf(f, "name: %s\ngravity: [0, 0, -9.81]\nbodies:\n", u->robot);
    int *stack = malloc((u->nlink + 1) * sizeof *stack), top = 0;
    if (!stack) {
        fm_error_set(u->err, FM_FAIL, "out of memory");
        return -1;
    }
    stack[top++] = root;
    while (top > 0) {
        int li = stack[--top];
        if (li != root)
            write_body(f, u, li);
        for (int j = u->njoint - 1; j >= 0; j--)
            if (u->joint[j].parent == li)
                stack[top++] = u->joint[j].child;
    }
    free(stack);
    fprintf(f, "tcp: {body: %s, xyz: [0, 0, 0]}\n", u->link[tcp].name);
    return 0;
}

//---- the import ----

// the root, and that the joints form one tree
static int check_tree(uread *u, int *root)
{
    *root = -1;
    for (int i = 0; i < u->nlink; i++) {
        if (u->link[i].parent_joint >= 0)
            continue;
        if (*root >= 0)
            return uerr(u, u->link[i].node, "links '%.80s' and '%.80s' both "
                        "have no parent joint: a URDF is one tree",
                        u->link[*root].raw, u->link[i].raw);
        *root = i;
    }
    if (*root < 0)
        return uerr(u, u->link[0].node, "every link has a parent joint: the "
                    "joints form a loop");
    // every link must reach the root; links on a loop never do
    for (int i = 0; i < u->nlink; i++) {
        int l = i, steps = 0;
        while (u->link[l].parent_joint >= 0 && steps++ <= u->nlink)
            l = u->joint[u->link[l].parent_joint].parent;
        if (l != *root)
            return uerr(u, u->link[i].node, "link '%.80s' is on a loop of "
                        "joints", u->link[i].raw);
    }
    return 0;
}

// the TCP link: --tcp, or the last link of the depth-first order that
// moves (the tip of a chain)
static int find_tcp(uread *u, const char *tcp_link, int root, int *tcp)
{
    if (tcp_link) {
        *tcp = find_link(u, tcp_link);
        if (*tcp < 0) {
            fm_error_set(u->err, FM_BADINPUT, "%s: no link '%s' for the TCP",
                         u->path, tcp_link);
            return -1;
        }
        if (*tcp == root)
            return uerr(u, u->link[*tcp].node, "the TCP cannot be on the "
                        "root link '%s': it never moves", tcp_link);
        return 0;
    }
    *tcp = -1;
    int *stack = malloc((u->nlink + 1) * sizeof *stack), top = 0;
    if (!stack) {
        fm_error_set(u->err, FM_FAIL, "out of memory");
        return -1;
    }
    stack[top++] = root;
    while (top > 0) {
        int li = stack[--top];
        if (li != root && (*tcp < 0 || link_moves(u, li)))
            *tcp = li;
        for (int j = u->njoint - 1; j >= 0; j--)
            if (u->joint[j].parent == li)
                stack[top++] = u->joint[j].child;
    }
    free(stack);
    return 0;
}

static void uread_free(uread *u)
{
    for (int i = 0; i < u->nlink; i++)
        xmlFree(u->link[i].raw);
    for (int i = 0; i < u->njoint; i++) {
        xmlFree(u->joint[i].raw);
        xmlFree(u->joint[i].mimic_raw);
    }
    free(u->link);
    free(u->joint);
}

// parse the XML file; syntax errors with libxml2's line and column
static xmlDoc *parse_xml(const char *path, fm_error *err)
{
    // libxml2 reports a missing file on stderr whatever the options say
    FILE *probe = fopen(path, "rb");
    if (!probe) {
        fm_error_set(err, FM_BADINPUT, "%s: cannot open: %s", path,
                     FM_STRERROR(errno));
        return NULL;
    }
    fclose(probe);
    xmlParserCtxt *ctx = xmlNewParserCtxt();
    if (!ctx) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return NULL;
    }
    xmlDoc *doc = xmlCtxtReadFile(ctx, path, NULL, XML_PARSE_NONET |
                                  XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (!doc) {
        const xmlError *e = xmlCtxtGetLastError(ctx);
        if (e && e->line > 0) {
            char msg[512];
            snprintf(msg, sizeof msg, "%s", e->message ? e->message : "");
            size_t n = strlen(msg);
            while (n && (msg[n - 1] == '\n' || msg[n - 1] == ' '))
                msg[--n] = 0;
            fm_error_at(err, path, e->line, e->int2 > 0 ? e->int2 : 1,
                        "malformed XML: %s", msg);
        } else {
            fm_error_set(err, FM_BADINPUT, "%s: cannot read: %s", path,
                         e && e->message ? e->message : "unknown error");
        }
    }
    xmlFreeParserCtxt(ctx);
    return doc;
}

int fm_urdf_import_opts(const char *urdf_path, const char *yaml_out_path,
                        const fm_urdf_opts *opts, fm_error *err)
{
    static const fm_urdf_opts dflt = {0};
    uread u;
    memset(&u, 0, sizeof u);
    u.path = urdf_path;
    u.err = err;
    u.o = opts ? opts : &dflt;
    if (xacro_path(urdf_path)) {
        fm_error_set(err, FM_BADINPUT, "%s: a .xacro file is xacro, not "
                     "URDF: %s", urdf_path, xacro_hint);
        return FM_BADINPUT;
    }
    xmlDoc *doc = parse_xml(urdf_path, err);
    if (!doc)
        return err && err->code ? err->code : FM_FAIL;
    int root = -1, tcp = -1, rc = read_urdf(&u, doc);
    if (rc == 0)
        rc = check_tree(&u, &root);
    if (rc == 0) {
        assign_names(&u, root);
        rc = apply_freezes(&u);
    }
    if (rc == 0)
        rc = resolve_mimics(&u);
    if (rc == 0)
        rc = check_moving(&u, root);
    if (rc == 0 && u.o->overlay_path)
        rc = read_overlay(&u, u.o->overlay_path);
    if (rc == 0)
        rc = check_inertias(&u, root);
    if (rc == 0)
        rc = geometry_inertias(&u, root);
    if (rc == 0)
        rc = check_moved_mass(&u, root);
    if (rc == 0)
        rc = find_tcp(&u, u.o->tcp_link, root, &tcp);
    if (rc == 0) {
        fm_out o;
        FILE *f = fm_out_open(&o, yaml_out_path, err);
        rc = f ? write_yaml(&u, root, tcp, f) : -1;
        // the caller's check sees the complete file before it replaces
        // the previous output
        if (rc == 0 && u.o->check) {
            if (fflush(f)) {
                fm_error_set(err, FM_FAIL, "%s: cannot write: %s", o.tmp,
                             FM_STRERROR(errno));
                rc = -1;
            } else {
                rc = u.o->check(u.o->check_ctx, o.tmp, err) ? -1 : 0;
            }
        }
        if (rc == 0)
            rc = fm_out_commit(&o, err);
        else if (f)
            fm_out_abort(&o);
    }
    uread_free(&u);
    xmlFreeDoc(doc);
    if (rc == 0)
        return FM_OK;
    return err && err->code ? err->code : FM_FAIL;
}

int fm_urdf_import(const char *urdf_path, const char *overlay_path,
                   const char *tcp_link, const char *yaml_out_path,
                   fm_error *err)
{
    fm_urdf_opts o = {0};
    o.overlay_path = overlay_path;
    o.tcp_link = tcp_link;
    return fm_urdf_import_opts(urdf_path, yaml_out_path, &o, err);
}

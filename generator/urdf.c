/* urdf.c: URDF (libxml2) -> the YAML model format, with an optional
 * overlay YAML that marks joints flexible (docs/model-format.md, "URDF
 * import").
 *
 * The tree is rebuilt from the joints: the root is the one link that is no
 * joint's child, and bodies are written depth-first from it, children in
 * file order, which is also the order the YAML reader gives the DOFs.  Each
 * non-root link becomes a body named after the link, with its parent joint.
 */
#include <errno.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/ident.h"
#include "base/out.h"
#include "generator/model_int.h"

typedef struct ulink {
    char name[FM_NAME_MAX];   /* sanitised */
    char *raw;                /* as in the file (xmlChar, owned)          */
    xmlNode *node;
    int parent_joint;         /* -1: none (the root)                      */
    double mass, com[3], I[6];
} ulink;

typedef struct ujoint {
    char *raw;                /* name as in the file (owned)              */
    xmlNode *node;
    enum fm_joint type;
    int parent, child;        /* link indices                             */
    double xyz[3], rpy[3], axis[3];
    /* from the overlay */
    int unactuated;
    double k, d, armature;
    int flex;                 /* YFLEX_*                                  */
    double fk[3], fd[3];
} ujoint;

typedef struct uread {
    const char *path;
    fm_error *err;
    ulink *link;
    int nlink;
    ujoint *joint;
    int njoint;
    char robot[FM_NAME_MAX];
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
        double v = strtod(buf, &end);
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

//---- names ----

// the documented mapping: characters other than letters, digits and '_'
// become '_', and a leading digit gets "n_" in front
static int sanitise(uread *u, xmlNode *n, const char *raw, char *out,
                    const char *what)
{
    size_t len = strlen(raw), k = 0;
    if (len == 0)
        return uerr(u, n, "empty %s name", what);
    if (raw[0] >= '0' && raw[0] <= '9') {
        out[k++] = 'n';
        out[k++] = '_';
    }
    for (size_t i = 0; i < len; i++) {
        char c = raw[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                 (c >= '0' && c <= '9') || c == '_';
        if (k + 1 >= FM_NAME_MAX)
            return uerr(u, n, "%s name '%.80s' is too long (at most %d "
                        "characters)", what, raw, FM_NAME_MAX - 3);
        out[k++] = ok ? c : '_';
    }
    out[k] = 0;
    if (!fm_ident_ok(out) || strcmp(out, "base") == 0)
        return uerr(u, n, "%s name '%.80s' (as '%s') is reserved in "
                    "flexmill models: rename it", what, raw, out);
    return 0;
}

//---- reading the URDF ----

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
    if (num_attr(u, mn, "value", &l->mass, 1, 0))
        return -1;
    if (l->mass < 0)
        return uerr(u, mn, "negative mass %g", l->mass);
    if (l->mass == 0) // a massless frame: nothing else matters
        return 0;
    memcpy(l->com, xyz, sizeof l->com);
    xmlNode *im = child_elem(in, "inertia");
    if (!im)
        return 0; // a point mass
    static const char *const key[6] = {"ixx", "iyy", "izz", "ixy", "ixz",
                                       "iyz"};
    double I[6];
    int any = 0;
    for (int i = 0; i < 6; i++) {
        I[i] = 0;
        if (num_attr(u, im, key[i], &I[i], 1, i >= 3))
            return -1;
        any |= I[i] != 0;
    }
    if (!any)
        return 0;
    const char *why;
    if (fm_inertia_check(I, &why))
        return uerr(u, im, "%s", why);
    // about the CoM in the inertial frame -> in the link's axes: R I R^T
    double R[9], A[9] = {I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
    double B[9];
    fm_rpy_to_rot(rpy, R);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                for (int m = 0; m < 3; m++)
                    s += R[3 * i + k] * A[3 * k + m] * R[3 * j + m];
            B[3 * i + j] = s;
        }
    // rounding noise of the rotation is not a product of inertia
    double out[6] = {B[0], B[4], B[8], B[1], B[2], B[5]};
    double tr = I[0] + I[1] + I[2];
    for (int i = 0; i < 6; i++)
        l->I[i] = fabs(out[i]) < 1e-14 * tr ? 0.0 : out[i];
    return 0;
}

static int find_link(const uread *u, const char *raw)
{
    for (int i = 0; i < u->nlink; i++)
        if (strcmp(u->link[i].raw, raw) == 0)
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
    if (sanitise(u, n, l->raw, l->name, "link"))
        return -1;
    for (int i = 0; i < u->nlink - 1; i++)
        if (strcmp(u->link[i].name, l->name) == 0)
            return uerr(u, n, "links '%.80s' and '%.80s' both map to the "
                        "name '%s'", u->link[i].raw, l->raw, l->name);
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

static int read_joint(uread *u, xmlNode *n)
{
    static const char *const types[] = {"revolute", "continuous",
                                        "prismatic", "fixed", NULL};
    static const enum fm_joint jt[] = {FM_JOINT_REVOLUTE, FM_JOINT_REVOLUTE,
                                       FM_JOINT_PRISMATIC, FM_JOINT_FIXED};
    ujoint *j = &u->joint[u->njoint];
    memset(j, 0, sizeof *j);
    j->node = n;
    if (!(j->raw = attr(n, "name")))
        return uerr(u, n, "<joint> without a name");
    u->njoint++;
    for (int i = 0; i < u->njoint - 1; i++)
        if (strcmp(u->joint[i].raw, j->raw) == 0)
            return uerr(u, n, "joint '%.80s' is defined twice", j->raw);
    char *type = attr(n, "type");
    int t = -1;
    for (int i = 0; type && types[i] && t < 0; i++)
        if (strcmp(type, types[i]) == 0)
            t = i;
    if (t < 0) {
        int rc = uerr(u, n, "joint '%.80s': type '%.40s' is not supported "
                      "(revolute, continuous, prismatic or fixed)", j->raw,
                      type ? type : "");
        xmlFree(type);
        return rc;
    }
    xmlFree(type);
    j->type = jt[t];
    if (child_elem(n, "mimic"))
        return uerr(u, child_elem(n, "mimic"), "mimic joints are not "
                    "supported");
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
    if (j->type == FM_JOINT_FIXED)
        return 0;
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
    return 0;
}

static int read_urdf(uread *u, xmlDoc *doc)
{
    xmlNode *root = xmlDocGetRootElement(doc);
    if (!root || !is_elem(root, "robot"))
        return uerr(u, root, "the root element must be <robot>");
    char *name = attr(root, "name");
    int rc = name ? sanitise(u, root, name, u->robot, "robot")
                  : uerr(u, root, "<robot> without a name");
    xmlFree(name);
    if (rc)
        return -1;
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

//---- writing YAML ----

// v in the fewest digits that read back as exactly v (at most %.17g)
static void put_num(FILE *f, double v)
{
    char buf[40];
    v += 0.0; // no "-0"
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    fputs(buf, f);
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

static void write_body(FILE *f, const uread *u, int li)
{
    const ulink *l = &u->link[li];
    const ujoint *j = &u->joint[l->parent_joint];
    const ulink *p = &u->link[j->parent];
    static const char *const tname[] = {"fixed", "revolute", "prismatic"};
    fprintf(f, "  - name: %s            # URDF joint '%s'\n    parent: %s\n",
            l->name, j->raw, p->parent_joint < 0 ? "base" : p->name);
    fprintf(f, "    joint: {type: %s", tname[j->type]);
    if (j->type != FM_JOINT_FIXED) {
        fprintf(f, ", axis: ");
        put_vec(f, j->axis);
        if (j->unactuated) {
            fprintf(f, ", actuated: false");
            put_kv(f, ", ", "k", j->k);
            put_kv(f, ", ", "d", j->d);
        } else if (j->armature > 0) {
            put_kv(f, ", ", "armature", j->armature);
        }
    }
    fprintf(f, ",\n            origin: {xyz: ");
    put_vec(f, j->xyz);
    fprintf(f, ", rpy: ");
    put_vec(f, j->rpy);
    fprintf(f, "}}\n");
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
        if (I[0] || I[1] || I[2]) {
            static const char *const key[6] = {"xx", "yy", "zz", "xy", "xz",
                                               "yz"};
            fprintf(f, "    inertia: {");
            for (int a = 0; a < 6; a++)
                put_kv(f, a == 0 ? "" : a == 3 ? ",\n              " : ", ",
                       key[a], I[a]);
            fprintf(f, "}\n");
        }
    }
}

// bodies depth-first from the root, children in file order (of joints)
static int write_yaml(uread *u, int root, int tcp, FILE *f)
{
    fprintf(f, "# imported from %s by flexmill import-urdf\n", u->path);
    fprintf(f, "# the root link '%s' is the base (its inertia is dropped)\n",
            u->link[root].raw);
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

// the root, checks that the joints form one tree, and the TCP link
static int check_tree(uread *u, const char *tcp_link, int *root, int *tcp)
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
    int moving = 0;
    for (int j = 0; j < u->njoint; j++)
        moving += u->joint[j].type != FM_JOINT_FIXED;
    if (moving == 0)
        return uerr(u, u->link[*root].node, "no moving joint: the model "
                    "would have no degree of freedom");
    if (tcp_link) {
        *tcp = find_link(u, tcp_link);
        if (*tcp < 0) {
            fm_error_set(u->err, FM_BADINPUT, "%s: no link '%s' for the TCP",
                         u->path, tcp_link);
            return -1;
        }
        if (*tcp == *root)
            return uerr(u, u->link[*tcp].node, "the TCP cannot be on the "
                        "root link '%s': it never moves", tcp_link);
        return 0;
    }
    // by default the last link of the depth-first order: the chain's tip
    *tcp = -1;
    int *stack = malloc((u->nlink + 1) * sizeof *stack), top = 0;
    if (!stack) {
        fm_error_set(u->err, FM_FAIL, "out of memory");
        return -1;
    }
    stack[top++] = *root;
    while (top > 0) {
        int li = stack[--top];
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
    for (int i = 0; i < u->njoint; i++)
        xmlFree(u->joint[i].raw);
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
                     strerror(errno));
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

int fm_urdf_import(const char *urdf_path, const char *overlay_path,
                   const char *tcp_link, const char *yaml_out_path,
                   fm_error *err)
{
    uread u;
    memset(&u, 0, sizeof u);
    u.path = urdf_path;
    u.err = err;
    xmlDoc *doc = parse_xml(urdf_path, err);
    if (!doc)
        return -1;
    int root = -1, tcp = -1, rc = read_urdf(&u, doc);
    if (rc == 0)
        rc = check_tree(&u, tcp_link, &root, &tcp);
    if (rc == 0 && overlay_path)
        rc = read_overlay(&u, overlay_path);
    if (rc == 0) {
        fm_out o;
        FILE *f = fm_out_open(&o, yaml_out_path, err);
        rc = f ? write_yaml(&u, root, tcp, f) : -1;
        if (rc == 0)
            rc = fm_out_commit(&o, err);
        else if (f)
            fm_out_abort(&o);
    }
    uread_free(&u);
    xmlFreeDoc(doc);
    return rc;
}

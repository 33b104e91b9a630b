/* model_sugar.c: expansion of the model file's sugar (tri-axial and
 * torsional joint flexibility, segmented links) into plain bodies with one
 * joint each, and the geometry both readers need.
 *
 * Every expanded frame is parallel to the body frame at zero deflection,
 * so the only correction for what hangs below is a translation (tip_off).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/ident.h"
#include "generator/model_int.h"

//---- geometry ----

// x exactly 0 when it is rounding noise of 0, so that the generator's
// pruning of zeros sees a zero
static double snap0(double x)
{
    return fabs(x) < 1e-15 ? 0.0 : x;
}

// an angle exactly k*pi/2 when it is within rounding of it
static double snap_angle(double x)
{
    double k = nearbyint(x / M_PI_2);
    return fabs(x - k * M_PI_2) < 1e-12 ? k * M_PI_2 : x;
}

void fm_rpy_to_rot(const double rpy[3], double R[9])
{
    double cr = cos(rpy[0]), sr = sin(rpy[0]);
    double cp = cos(rpy[1]), sp = sin(rpy[1]);
    double cy = cos(rpy[2]), sy = sin(rpy[2]);
    R[0] = cy * cp; R[1] = cy * sp * sr - sy * cr; R[2] = cy * sp * cr + sy * sr;
    R[3] = sy * cp; R[4] = sy * sp * sr + cy * cr; R[5] = sy * sp * cr - cy * sr;
    R[6] = -sp;     R[7] = cp * sr;                R[8] = cp * cr;
}

void fm_rot_to_rpy(const double R[9], double rpy[3])
{
    double cp = hypot(R[0], R[3]);
    if (cp > 1e-9) {
        rpy[0] = atan2(R[7], R[8]);
        rpy[1] = atan2(-R[6], cp);
        rpy[2] = atan2(R[3], R[0]);
    } else {
        // pitch +-pi/2: roll and yaw turn about the same axis; put it all
        // in roll (R = Ry(p) Rx(r))
        rpy[0] = atan2(-R[5], R[4]);
        rpy[1] = R[6] < 0 ? M_PI_2 : -M_PI_2;
        rpy[2] = 0;
    }
    for (int i = 0; i < 3; i++)
        rpy[i] = snap0(snap_angle(rpy[i]));
}

void fm_joint_fold(enum fm_joint type, const double axis[3], double v,
                   double xyz[3], double rpy[3])
{
    if (v == 0 || type == FM_JOINT_FIXED)
        return;
    double R[9];
    fm_rpy_to_rot(rpy, R);
    if (type == FM_JOINT_PRISMATIC) {
        for (int i = 0; i < 3; i++)
            xyz[i] = snap0(xyz[i] + v * (R[3 * i] * axis[0] +
                                         R[3 * i + 1] * axis[1] +
                                         R[3 * i + 2] * axis[2]));
        return;
    }
    // Rodrigues: A = c E + s [a]x + (1 - c) a a^T, then R A
    double c = cos(v), s = sin(v), k = 1 - c, A[9], B[9];
    const double *a = axis;
    A[0] = c + k * a[0] * a[0];
    A[1] = k * a[0] * a[1] - s * a[2];
    A[2] = k * a[0] * a[2] + s * a[1];
    A[3] = k * a[1] * a[0] + s * a[2];
    A[4] = c + k * a[1] * a[1];
    A[5] = k * a[1] * a[2] - s * a[0];
    A[6] = k * a[2] * a[0] - s * a[1];
    A[7] = k * a[2] * a[1] + s * a[0];
    A[8] = c + k * a[2] * a[2];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            B[3 * i + j] = R[3 * i] * A[j] + R[3 * i + 1] * A[3 + j] +
                           R[3 * i + 2] * A[6 + j];
    fm_rot_to_rpy(B, rpy);
}

void fm_mdh_origin(double alpha, double a, double d, double theta,
                   double xyz[3], double rpy[3])
{
    // TransZ(d) commutes with the joint's own RotZ(q), so the joint frame
    // is RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
    double ca = cos(alpha), sa = sin(alpha), ct = cos(theta), st = sin(theta);
    xyz[0] = a;
    xyz[1] = snap0(-sa * d);
    xyz[2] = snap0(ca * d);
    double R[9] = {ct, -st, 0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca};
    for (int i = 0; i < 9; i++)
        R[i] = snap0(R[i]);
    fm_rot_to_rpy(R, rpy);
}

//---- inertia ----

// principal minors of the symmetric 3x3 (a b c ; b d e ; c e f) are all
// >= -tol * scale^order
static int psd3(double a, double d, double f, double b, double c, double e,
                double tol, double s)
{
    double det = a * (d * f - e * e) - b * (b * f - c * e) + c * (b * e - d * c);
    return a >= -tol * s && d >= -tol * s && f >= -tol * s &&
           a * d - b * b >= -tol * s * s && a * f - c * c >= -tol * s * s &&
           d * f - e * e >= -tol * s * s && det >= -tol * s * s * s;
}

// the strict rule (import-urdf --strict): positive definite, triangle
// inequality within 1e-12, without an eigen-decomposition
int fm_inertia_check_pd(const double I[6], const char **why)
{
    double xx = I[0], yy = I[1], zz = I[2], xy = I[3], xz = I[4], yz = I[5];
    for (int i = 0; i < 6; i++)
        if (!isfinite(I[i])) {
            *why = "inertia is not finite";
            return -1;
        }
    double det = xx * (yy * zz - yz * yz) - xy * (xy * zz - xz * yz) +
                 xz * (xy * yz - yy * xz);
    if (!(xx > 0 && xx * yy - xy * xy > 0 && det > 0)) {
        *why = "inertia is not positive definite";
        return -1;
    }
    // I = tr(S) E - S with S = sum m r r^T: physical iff S = tr(I)/2 E - I
    // is positive semi-definite, which is the triangle inequality of the
    // principal moments, checked without an eigen-decomposition
    double h = 0.5 * (xx + yy + zz);
    if (!psd3(h - xx, h - yy, h - zz, -xy, -xz, -yz, 1e-12, h)) {
        *why = "principal moments of inertia violate the triangle "
               "inequality (I1 + I2 >= I3)";
        return -1;
    }
    return 0;
}

// one Jacobi rotation of the symmetric a in the plane (p, q), zeroing
// a[p][q]; v collects the rotations
static void jacobi(double a[3][3], double v[3][3], int p, int q)
{
    double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
    double t = fabs(theta) > 1e150 ? 0.5 / theta
             : (theta < 0 ? -1 : 1) / (fabs(theta) + sqrt(theta * theta + 1));
    double c = 1 / sqrt(t * t + 1), s = t * c;
    for (int k = 0; k < 3; k++) {
        double kp = a[k][p], kq = a[k][q];
        a[k][p] = c * kp - s * kq;
        a[k][q] = s * kp + c * kq;
    }
    for (int k = 0; k < 3; k++) {
        double pk = a[p][k], qk = a[q][k];
        a[p][k] = c * pk - s * qk;
        a[q][k] = s * pk + c * qk;
    }
    a[p][q] = a[q][p] = 0;
    for (int k = 0; k < 3; k++) {
        double kp = v[k][p], kq = v[k][q];
        v[k][p] = c * kp - s * kq;
        v[k][q] = s * kp + c * kq;
    }
}

int fm_inertia_principal(const double I[6], double e[3], double vec[9])
{
    double a[3][3] = {{I[0], I[3], I[4]}, {I[3], I[1], I[5]},
                      {I[4], I[5], I[2]}};
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int i = 0; i < 6; i++)
        if (!isfinite(I[i]))
            return -1;
    int sweep = 0;
    for (; sweep < 50; sweep++) {
        if (a[0][1] == 0 && a[0][2] == 0 && a[1][2] == 0)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (a[p][q] == 0)
                    continue;
                double g = 100 * fabs(a[p][q]);
                if (fabs(a[p][p]) + g == fabs(a[p][p]) &&
                    fabs(a[q][q]) + g == fabs(a[q][q]))
                    a[p][q] = a[q][p] = 0; // below the diagonal's rounding
                else
                    jacobi(a, v, p, q);
            }
    }
    if (sweep == 50)
        return -1;
    int idx[3] = {0, 1, 2};
    for (int i = 1; i < 3; i++)
        for (int j = i; j > 0 && a[idx[j]][idx[j]] < a[idx[j - 1]][idx[j - 1]];
             j--) {
            int t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
    // each vector's largest component positive, so that the result does
    // not depend on a library's sign choice (the generator folds these
    // axes into constants)
    for (int k = 0; k < 3; k++) {
        int c = idx[k], big = 0;
        e[k] = a[c][c];
        for (int i = 1; i < 3; i++)
            if (fabs(v[i][c]) > fabs(v[big][c]))
                big = i;
        double sg = v[big][c] < 0 ? -1 : 1;
        for (int i = 0; i < 3; i++)
            vec[3 * k + i] = sg * v[i][c] + 0.0; // no -0
    }
    return 0;
}

int fm_inertia_class(const double I[6], double tol, double e[3])
{
    double vec[9];
    if (fm_inertia_principal(I, e, vec))
        return FM_INERTIA_BAD;
    double t = tol + 1e-12 * fmax(fabs(e[0]), fabs(e[2]));
    if (e[0] < -t)
        return FM_INERTIA_NEGATIVE;
    // ascending: the triangle inequality is I1 + I2 >= I3 for the largest
    if (e[0] + e[1] < e[2] - t)
        return FM_INERTIA_TRIANGLE;
    // rounding below zero that a generator would carry into M
    return e[0] < 0 ? FM_INERTIA_ROUNDED : FM_INERTIA_OK;
}

int fm_inertia_fix(double I[6], double tol)
{
    double e[3], v[9];
    if (fm_inertia_principal(I, e, v))
        return -1;
    double t = tol + 1e-12 * fmax(fabs(e[0]), fabs(e[2]));
    int changed = 0;
    for (int k = 0; k < 3; k++)
        if (e[k] < 0) { // rounding (beyond it the inertia is refused)
            e[k] = 0;
            changed = 1;
        }
    if (e[0] + e[1] < e[2] - t) { // the largest moment down to the others'
        e[2] = e[0] + e[1];
        changed = 1;
    }
    if (!changed)
        return 0;
    // I = sum_k e_k v_k v_k^T
    static const int pi[6] = {0, 1, 2, 0, 0, 1}, pj[6] = {0, 1, 2, 1, 2, 2};
    for (int i = 0; i < 6; i++) {
        double s = 0;
        for (int k = 0; k < 3; k++)
            s += e[k] * v[3 * k + pi[i]] * v[3 * k + pj[i]];
        I[i] = fabs(s) < 1e-15 * fmax(e[2], 1e-300) ? 0.0 : s;
    }
    return 1;
}

int fm_inertia_check(const double I[6], const char **why)
{
    double e[3];
    switch (fm_inertia_class(I, 0, e)) {
    case FM_INERTIA_OK:
    case FM_INERTIA_ROUNDED:
        return 0;
    case FM_INERTIA_TRIANGLE:
        *why = "principal moments of inertia violate the triangle "
               "inequality (I1 + I2 >= I3); 'unchecked: true' keeps them";
        return -1;
    case FM_INERTIA_NEGATIVE:
        *why = "inertia is not positive semi-definite (a principal moment "
               "is negative)";
        return -1;
    default:
        *why = "inertia is not finite";
        return -1;
    }
}

int fm_segment_split(double m, const double com[3], const double I[6],
                     int n, int axis, double len, double (*com_j)[3],
                     double Ij[6], const char **why)
{
    // centres evenly spread along the axis about the link's CoM, len/n
    // apart; their parallel-axis share is (m/n) sum s_j^2 (E - e e^T) with
    // sum s_j^2 = len^2 (n^2 - 1) / (12 n); what is left is shared equally
    double sum_s2 = 0;
    for (int j = 0; j < n; j++) {
        double s = ((j + 0.5) / n - 0.5) * len;
        for (int i = 0; i < 3; i++)
            com_j[j][i] = com[i] + (i == axis ? s : 0);
        sum_s2 += s * s;
    }
    double p = m / n * sum_s2;
    for (int i = 0; i < 6; i++)
        Ij[i] = I[i] / n;
    for (int i = 0; i < 3; i++)
        if (i != axis)
            Ij[i] -= p / n;
    if (fm_inertia_check(Ij, why)) {
        *why = "the link's inertia is too small for a split into segments "
               "over this length (each segment would be unphysical)";
        return -1;
    }
    return 0;
}

//---- expansion ----

// name = base + suffix, as a valid identifier, or an error at b
static int make_name(mreader *r, const ybody *b, const char *prefix,
                     const char *base, const char *suffix, char *out)
{
    int n = snprintf(out, FM_NAME_MAX, "%s%s%s", prefix, base, suffix);
    if (n < 0 || n >= FM_NAME_MAX || !fm_ident_ok(out))
        return fm_yerr(&r->doc, b->node, r->err, "name '%s%s%s' derived "
                       "from body '%s' is too long or invalid", prefix,
                       base, suffix, b->name);
    return 0;
}

// an unactuated DOF on body i: its k_ and d_ parameters
static int add_spring(mreader *r, const ybody *b, int i, double k, double d,
                      yaml_node_t *at)
{
    char kn[FM_NAME_MAX], dn[FM_NAME_MAX];
    const char *name = r->t->body[i].name;
    if (make_name(r, b, "k_", name, "", kn) ||
        make_name(r, b, "d_", name, "", dn))
        return fm_error_code(r->err);
    int kp = fm_mr_add_param(r, kn, k, FM_PARAM_STIFFNESS, at);
    int dp = kp < 0 ? -1 : fm_mr_add_param(r, dn, d, FM_PARAM_DAMPING, at);
    if (dp < 0)
        return fm_error_code(r->err);
    fm_body *x = &r->t->body[i];
    x->actuated = 0;
    x->k_param = kp;
    x->d_param = dp;
    return 0;
}

// a massless frame named after b, child of the last body, at off in its
// frame with parallel axes; its index, or -1 with r->err set
static int add_frame(mreader *r, const ybody *b, const char *suffix,
                     const double off[3], enum fm_joint joint)
{
    char name[FM_NAME_MAX];
    if (make_name(r, b, "", b->name, suffix, name))
        return -1;
    int parent = r->t->nbody - 1;
    int i = fm_mr_add_body(r, name, b->node);
    if (i < 0)
        return -1;
    fm_body *x = &r->t->body[i];
    x->parent = parent;
    x->joint = joint;
    memcpy(x->origin_xyz, off, sizeof x->origin_xyz);
    return i;
}

// a massless revolute spring frame about unit axis e
static int add_flex_frame(mreader *r, const ybody *b, const char *suffix,
                          const double e[3], enum fm_flex kind,
                          const double off[3], double k, double d,
                          yaml_node_t *at)
{
    int i = add_frame(r, b, suffix, off, FM_JOINT_REVOLUTE);
    if (i < 0)
        return fm_error_code(r->err);
    fm_body *x = &r->t->body[i];
    memcpy(x->axis, e, sizeof x->axis);
    x->flex = kind;
    return add_spring(r, b, i, k, d, at);
}

// a massless fixed frame at off in the last body's frame, axes parallel
static int add_offset_frame(mreader *r, const ybody *b, const char *suffix,
                            const double off[3])
{
    return add_frame(r, b, suffix, off, FM_JOINT_FIXED) < 0
               ? fm_error_code(r->err) : 0;
}

static void put_inertial(fm_body *x, double m, int mp, const double c[3],
                         const double I[6])
{
    x->mass = m;
    x->mass_param = mp;
    memcpy(x->com, c, sizeof x->com);
    memcpy(x->inertia, I, sizeof x->inertia);
}

int fm_mr_expand(mreader *r, ybody *b, int parent)
{
    static const double ex[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    static const double zero[3] = {0, 0, 0};

    // the joint itself, carrying the file's name
    int i = fm_mr_add_body(r, b->name, b->node);
    if (i < 0)
        return fm_error_code(r->err);
    fm_body *x = &r->t->body[i];
    x->parent = parent;
    x->joint = b->jtype;
    memcpy(x->origin_xyz, b->xyz, sizeof x->origin_xyz);
    memcpy(x->origin_rpy, b->rpy, sizeof x->origin_rpy);
    memcpy(x->axis, b->axis, sizeof x->axis);
    x->actuated = b->jtype != FM_JOINT_FIXED && b->actuated;
    x->armature = x->actuated ? b->armature : 0;
    if (b->jtype != FM_JOINT_FIXED && !b->actuated) {
        x->flex = FM_FLEX_JOINT;
        if (add_spring(r, b, i, b->k, b->d, b->node))
            return fm_error_code(r->err);
    }

    // joint flexibility after the gearbox (paper eq. 10: z, then x, then y
    // of the joint frame), turning about the pivot: the z frame sits at
    // the pivot, and a fixed frame _back translates back to the joint
    // origin, so the body's mass, children and TCP keep their coordinates.
    // The pivot is on the joint axis, which the joint's rotation leaves in
    // place.  Without a pivot there is no _back frame: the expansion is
    // exactly what it was before pivots existed.
    if (b->flex == YFLEX_TRIAXIAL) {
        static const char *const sfx[3] = {"_z", "_x", "_y"};
        static const int ax[3] = {2, 0, 1};
        double piv[3], back[3];
        for (int a = 0; a < 3; a++) {
            piv[a] = snap0(b->pivot * b->axis[a]);
            back[a] = snap0(-piv[a]);
        }
        for (int a = 0; a < 3; a++)
            if (add_flex_frame(r, b, sfx[a], ex[ax[a]], FM_FLEX_JOINT,
                               a == 0 ? piv : zero, b->fk[a], b->fd[a],
                               b->flex_node))
                return fm_error_code(r->err);
        if (b->pivot != 0 && add_offset_frame(r, b, "_back", back))
            return fm_error_code(r->err);
    } else if (b->flex == YFLEX_TORSIONAL) {
        if (add_flex_frame(r, b, "_t", b->axis, FM_FLEX_JOINT, zero,
                           b->fk[0], b->fd[0], b->flex_node))
            return fm_error_code(r->err);
    }

    memset(b->tip_off, 0, sizeof b->tip_off);
    if (!b->has_mass) {
        b->tip = r->t->nbody - 1;
        return 0;
    }
    if (b->nseg == 0) {
        put_inertial(&r->t->body[r->t->nbody - 1], b->mass, b->mass_param,
                     b->com, b->inertia);
        b->tip = r->t->nbody - 1;
        return 0;
    }

    // lumped link bending: segment j's frame sits at j*len/n along the
    // axis, behind two springs about the perpendicular axes
    double comj[FM_SEG_MAX][3], Ij[6];
    const char *why;
    int n = b->nseg, u = (b->seg_axis + 1) % 3, v = (b->seg_axis + 2) % 3;
    if (fm_segment_split(b->mass, b->com, b->inertia, n, b->seg_axis,
                         b->seg_len, comj, Ij, &why))
        return fm_yerr(&r->doc, b->seg_node, r->err, "%s", why);
    double step[3] = {0, 0, 0};
    step[b->seg_axis] = b->seg_len / n;
    put_inertial(&r->t->body[r->t->nbody - 1], b->mass / n, -1, comj[0], Ij);
    for (int j = 1; j < n; j++) {
        char su[16], sv[16];
        snprintf(su, sizeof su, "_b%d%c", j, "xyz"[u]);
        snprintf(sv, sizeof sv, "_b%d%c", j, "xyz"[v]);
        if (add_flex_frame(r, b, su, ex[u], FM_FLEX_LINK, step, b->seg_k,
                           b->seg_d, b->seg_node) ||
            add_flex_frame(r, b, sv, ex[v], FM_FLEX_LINK, zero, b->seg_k,
                           b->seg_d, b->seg_node))
            return fm_error_code(r->err);
        double c[3];
        for (int a = 0; a < 3; a++)
            c[a] = comj[j][a] - j * step[a];
        put_inertial(&r->t->body[r->t->nbody - 1], b->mass / n, -1, c, Ij);
    }
    b->tip = r->t->nbody - 1;
    b->tip_off[b->seg_axis] = (n - 1) * b->seg_len / n;
    return 0;
}

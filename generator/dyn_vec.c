/* dyn_vec.c: symbolic 3-vector and spatial algebra for the formulations,
 * and the constant geometry folded before anything symbolic is built.
 *
 * The helpers build nodes in a fixed operand order, so that the same
 * product built twice is one node (hash-consing), and they lean on the
 * constructors' pruning: a constant 0 or 1 entry costs nothing.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "generator/dyn_int.h"

//---- 3-vectors ----

fm_ex dv_k(dynb *b, double v)
{
    return fm_ex_const(b->x, v);
}

// u . v
fm_ex dv_dot(dynb *b, const fm_ex u[3], const fm_ex v[3])
{
    fm_expool *x = b->x;
    return fm_ex_add(x, fm_ex_add(x, fm_ex_mul(x, u[0], v[0]),
                                  fm_ex_mul(x, u[1], v[1])),
                     fm_ex_mul(x, u[2], v[2]));
}

// u + v
void dv_add(dynb *b, const fm_ex u[3], const fm_ex v[3], fm_ex out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = fm_ex_add(b->x, u[i], v[i]);
}

// u - v
void dv_sub(dynb *b, const fm_ex u[3], const fm_ex v[3], fm_ex out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = fm_ex_sub(b->x, u[i], v[i]);
}

// s u
void dv_scale(dynb *b, fm_ex s, const fm_ex u[3], fm_ex out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = fm_ex_mul(b->x, s, u[i]);
}

// u x v
void dv_cross(dynb *b, const fm_ex u[3], const fm_ex v[3], fm_ex out[3])
{
    fm_expool *x = b->x;
    fm_ex r[3];
    for (int i = 0; i < 3; i++) {
        int j = (i + 1) % 3, k = (i + 2) % 3;
        r[i] = fm_ex_sub(x, fm_ex_mul(x, u[j], v[k]), fm_ex_mul(x, u[k], v[j]));
    }
    memcpy(out, r, sizeof r);
}

// a constant vector
void dv_const(dynb *b, const double c[3], fm_ex out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = dv_k(b, c[i]);
}

void dv_base_accel(dynb *b, fm_ex out[3])
{
    double g[3];
    for (int i = 0; i < 3; i++)
        g[i] = -b->t->gravity[i];
    dv_const(b, g, out);
}

// R u
void dv_rot(dynb *b, const fm_ex R[9], const fm_ex u[3], fm_ex out[3])
{
    fm_ex r[3];
    for (int i = 0; i < 3; i++)
        r[i] = dv_dot(b, R + 3 * i, u);
    memcpy(out, r, sizeof r);
}

// C u, C constant: a signed permutation costs nothing
void dv_cmat(dynb *b, const double C[9], const fm_ex u[3], fm_ex out[3])
{
    fm_ex r[3];
    for (int i = 0; i < 3; i++) {
        fm_ex c[3];
        dv_const(b, C + 3 * i, c);
        r[i] = dv_dot(b, c, u);
    }
    memcpy(out, r, sizeof r);
}

// out = K Rz(q): only the first two columns turn
void dv_turnz(dynb *b, const fm_ex K[9], fm_ex c, fm_ex s, fm_ex out[9])
{
    fm_expool *x = b->x;
    fm_ex r[9];
    for (int i = 0; i < 3; i++) {
        fm_ex k0 = K[3 * i], k1 = K[3 * i + 1];
        r[3 * i] = fm_ex_add(x, fm_ex_mul(x, k0, c), fm_ex_mul(x, k1, s));
        r[3 * i + 1] = fm_ex_sub(x, fm_ex_mul(x, k1, c), fm_ex_mul(x, k0, s));
        r[3 * i + 2] = K[3 * i + 2];
    }
    memcpy(out, r, sizeof r);
}

// R c, c constant
void dv_rotc(dynb *b, const fm_ex R[9], const double c[3], fm_ex out[3])
{
    fm_ex u[3];
    dv_const(b, c, u);
    dv_rot(b, R, u, out);
}

// R C, C constant, column by column
void dv_matc(dynb *b, const fm_ex R[9], const double C[9], fm_ex out[9])
{
    fm_ex r[9];
    for (int j = 0; j < 3; j++) {
        double c[3] = {C[j], C[3 + j], C[6 + j]};
        fm_ex col[3];
        dv_rotc(b, R, c, col);
        for (int i = 0; i < 3; i++)
            r[3 * i + j] = col[i];
    }
    memcpy(out, r, sizeof r);
}

// I u for a symmetric I stored as xx yy zz xy xz yz
void dv_symv(dynb *b, const fm_ex I[6], const fm_ex u[3], fm_ex out[3])
{
    fm_ex r0[3] = {I[0], I[3], I[4]}, r1[3] = {I[3], I[1], I[5]},
          r2[3] = {I[4], I[5], I[2]};
    fm_ex r[3] = {dv_dot(b, r0, u), dv_dot(b, r1, u), dv_dot(b, r2, u)};
    memcpy(out, r, sizeof r);
}

//---- spatial vectors ----

fm_ex dv_sdot(dynb *b, const dyn_sv *u, const dyn_sv *f)
{
    return fm_ex_add(b->x, dv_dot(b, u->a, f->a), dv_dot(b, u->l, f->l));
}

// u + v for spatial vectors
void dv_sadd(dynb *b, const dyn_sv *u, const dyn_sv *v, dyn_sv *out)
{
    dv_add(b, u->a, v->a, out->a);
    dv_add(b, u->l, v->l, out->l);
}

// I u = [Ibar w + h x v ; m v - h x w] for u = [w; v]
void dv_inertia_mul(dynb *b, const dyn_inertia *I, const dyn_sv *u,
                    dyn_sv *out)
{
    dyn_sv r;
    fm_ex t1[3], t2[3], t3[3];
    dv_symv(b, I->I, u->a, t1);
    dv_cross(b, I->h, u->l, t2);
    dv_add(b, t1, t2, r.a);
    dv_scale(b, I->m, u->l, t1);
    dv_cross(b, I->h, u->a, t3);
    dv_sub(b, t1, t3, r.l);
    *out = r;
}

// u + v for spatial inertias: 10 additions
void dv_inertia_add(dynb *b, const dyn_inertia *u, const dyn_inertia *v,
                    dyn_inertia *out)
{
    out->m = fm_ex_add(b->x, u->m, v->m);
    dv_add(b, u->h, v->h, out->h);
    for (int i = 0; i < 6; i++)
        out->I[i] = fm_ex_add(b->x, u->I[i], v->I[i]);
}

// the inertia of nothing
void dv_inertia_zero(dynb *b, dyn_inertia *I)
{
    fm_ex z = dv_k(b, 0);
    I->m = z;
    for (int i = 0; i < 3; i++)
        I->h[i] = z;
    for (int i = 0; i < 6; i++)
        I->I[i] = z;
}

//---- hints ----

void dv_hint(dynb *b, fm_ex e, const char *fmt, int index, const char *suffix)
{
    const fm_exnode *d = fm_ex_node(b->x, e);
    if (!d || d->op == FM_EX_CONST || d->op == FM_EX_Q || d->op == FM_EX_QD ||
        d->op == FM_EX_QDD || d->op == FM_EX_P || d->op == FM_EX_NEG ||
        d->op == FM_EX_SIN || d->op == FM_EX_COS)
        return; // leaves, S<k>/C<k> have the emitter's names; -x is x's
    char name[48];
    int n = snprintf(name, sizeof name, fmt, index);
    if (n > 0 && (size_t)n < sizeof name)
        snprintf(name + n, sizeof name - n, "%s", suffix);
    fm_ex_hint(b->x, e, name);
}

// hints <fmt % index>_x, _y, _z on a vector
void dv_hint3(dynb *b, const fm_ex v[3], const char *fmt, int index)
{
    static const char *const xyz[3] = {"_x", "_y", "_z"};
    for (int i = 0; i < 3; i++)
        dv_hint(b, v[i], fmt, index, xyz[i]);
}

//---- constant geometry ----

// round-off of pi/2 turns: exact zeros and ones let the constructors prune
static double snap(double v)
{
    if (fabs(v) < 1e-15)
        return 0;
    if (fabs(v - 1) < 1e-15)
        return 1;
    if (fabs(v + 1) < 1e-15)
        return -1;
    return v;
}

// URDF's rpy rotation Rz(y) Ry(p) Rx(r), round-off snapped
void dc_rpy(const double rpy[3], double R[9])
{
    double cr = cos(rpy[0]), sr = sin(rpy[0]), cp = cos(rpy[1]),
           sp = sin(rpy[1]), cy = cos(rpy[2]), sy = sin(rpy[2]);
    double r[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                   sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                   -sp,     cp * sr,                cp * cr};
    for (int i = 0; i < 9; i++)
        R[i] = snap(r[i]);
}

// a rotation whose z column is the unit axis a
void dc_align(const double a[3], double A[9])
{
    // a coordinate axis: a signed cyclic permutation
    for (int k = 0; k < 3; k++) {
        int i = (k + 1) % 3, j = (k + 2) % 3;
        if (fabs(a[i]) < 1e-15 && fabs(a[j]) < 1e-15 && a[k] != 0) {
            double s = a[k] > 0 ? 1 : -1;
            memset(A, 0, 9 * sizeof *A);
            // columns: x -> e_i, y -> s e_j, z -> s e_k (right-handed)
            A[3 * i + 0] = 1;
            A[3 * j + 1] = s;
            A[3 * k + 2] = s;
            return;
        }
    }
    // general: z = a, x = the unit part of the least aligned coordinate
    // axis orthogonal to a, y = z x x
    int m = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(a[k]) < fabs(a[m]))
            m = k;
    double e[3] = {0, 0, 0}, xa[3], ya[3];
    e[m] = 1;
    for (int k = 0; k < 3; k++)
        xa[k] = e[k] - a[m] * a[k];
    double nx = sqrt(xa[0] * xa[0] + xa[1] * xa[1] + xa[2] * xa[2]);
    for (int k = 0; k < 3; k++)
        xa[k] /= nx;
    ya[0] = a[1] * xa[2] - a[2] * xa[1];
    ya[1] = a[2] * xa[0] - a[0] * xa[2];
    ya[2] = a[0] * xa[1] - a[1] * xa[0];
    for (int k = 0; k < 3; k++) {
        A[3 * k + 0] = xa[k];
        A[3 * k + 1] = ya[k];
        A[3 * k + 2] = a[k];
    }
}

// c = a b for poses stored as R9 + p3 (c may alias a or b)
void dc_pose_mul(const double a[12], const double b[12], double c[12])
{
    double r[12];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = snap(a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] +
                                a[3 * i + 2] * b[6 + j]);
        r[9 + i] = a[9 + i] + a[3 * i] * b[9] + a[3 * i + 1] * b[10] +
                   a[3 * i + 2] * b[11];
    }
    memcpy(c, r, sizeof r);
}

// the identity pose
void dc_pose_id(double a[12])
{
    memset(a, 0, 12 * sizeof *a);
    a[0] = a[4] = a[8] = 1;
}

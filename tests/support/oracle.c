/* oracle.c: the numeric reference, from the definitions (eqs. 2-4) */
#include "oracle.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

//---- small numeric helpers ----

static void v3_cross(const double a[3], const double b[3], double c[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(c, t, sizeof t);
}

static double v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// c = a * b for 4x4 row-major homogeneous transforms
static void t4_mul(const double a[16], const double b[16], double c[16])
{
    double t[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a[4 * i + k] * b[4 * k + j];
            t[4 * i + j] = s;
        }
    memcpy(c, t, sizeof t);
}

// the transform Trans(xyz) * Rz(yaw) Ry(pitch) Rx(roll), URDF's origin
static void t4_origin(const double xyz[3], const double rpy[3], double t[16])
{
    double cr = cos(rpy[0]), sr = sin(rpy[0]), cp = cos(rpy[1]),
           sp = sin(rpy[1]), cy = cos(rpy[2]), sy = sin(rpy[2]);
    double r[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                   sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                   -sp,     cp * sr,                cp * cr};
    memset(t, 0, 16 * sizeof *t);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            t[4 * i + j] = r[3 * i + j];
        t[4 * i + 3] = xyz[i];
    }
    t[15] = 1;
}

// the joint's motion: rotation by q about the unit axis (Rodrigues) or
// translation by q along it
static void t4_motion(enum fm_joint j, const double a[3], double q,
                      double t[16])
{
    memset(t, 0, 16 * sizeof *t);
    t[0] = t[5] = t[10] = t[15] = 1;
    if (j == FM_JOINT_PRISMATIC) {
        for (int i = 0; i < 3; i++)
            t[4 * i + 3] = a[i] * q;
    } else if (j == FM_JOINT_REVOLUTE) {
        double c = cos(q), s = sin(q), v = 1 - c;
        double k[3][3] = {{0, -a[2], a[1]}, {a[2], 0, -a[0]},
                          {-a[1], a[0], 0}};
        for (int i = 0; i < 3; i++)
            for (int m = 0; m < 3; m++)
                t[4 * i + m] = (i == m ? c : 0) + s * k[i][m] +
                               v * a[i] * a[m];
    }
}

// world vector of a frame-local one: R x
static void t4_rot(const double t[16], const double x[3], double y[3])
{
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = t[4 * i] * x[0] + t[4 * i + 1] * x[1] + t[4 * i + 2] * x[2];
    memcpy(y, r, sizeof r);
}

// world point of a frame-local one: R x + p
static void t4_point(const double t[16], const double x[3], double y[3])
{
    t4_rot(t, x, y);
    for (int i = 0; i < 3; i++)
        y[i] += t[4 * i + 3];
}

static int has_mass(const fm_body *b)
{
    return b->mass != 0 || b->mass_param >= 0;
}

//---- life cycle ----

int fm_oracle_init(fm_oracle *o, const fm_topo *t)
{
    memset(o, 0, sizeof *o);
    o->ndof = fm_topo_ndof(t);
    for (int i = 0; i < t->nbody; i++)
        o->nbody += has_mass(&t->body[i]);
    int n = o->ndof;
    o->nout[FM_MASS] = n * n;
    o->nout[FM_H] = o->nout[FM_F_GRAVITY] = o->nout[FM_F_SPRING] = n;
    o->nout[FM_TCP_POSE] = 12;
    o->nout[FM_J_TCP] = 6 * n;
    o->nout[FM_JDQD_TCP] = 6;
    o->nout[FM_COM] = 3 * o->nbody;
    for (int k = 0; k < FM_NQUANT; k++) {
        o->out[k] = calloc(o->nout[k] ? o->nout[k] : 1, sizeof(double));
        if (!o->out[k])
            return -1;
    }
    o->T = calloc(t->nbody ? t->nbody : 1, sizeof *o->T);
    return o->T ? 0 : -1;
}

void fm_oracle_free(fm_oracle *o)
{
    for (int k = 0; k < FM_NQUANT; k++)
        free(o->out[k]);
    free(o->T);
    memset(o, 0, sizeof *o);
}

//---- evaluation ----

typedef struct okin {
    const fm_topo *t;
    int *dof;           /* body -> DOF or -1 */
    double (*z)[3];     /* world joint axis per body       */
    double (*o)[3];     /* world joint-frame origin        */
    double (*w)[3];     /* angular velocity of each body   */
    double (*wp)[3];    /* angular velocity of the parent  */
    const double *qd;
} okin;

// 1 if body a is body b or one of its ancestors
static int is_ancestor(const fm_topo *t, int a, int b)
{
    for (; b >= 0; b = t->body[b].parent)
        if (b == a)
            return 1;
    return 0;
}

// Jacobian column of DOF body j for world point x on body b: linear jl,
// angular ja (zero unless j is an ancestor of b)
static void jcol(const okin *k, int j, int b, const double x[3],
                 double jl[3], double ja[3])
{
    memset(jl, 0, 3 * sizeof *jl);
    memset(ja, 0, 3 * sizeof *ja);
    if (k->dof[j] < 0 || !is_ancestor(k->t, j, b))
        return;
    if (k->t->body[j].joint == FM_JOINT_PRISMATIC) {
        memcpy(jl, k->z[j], 3 * sizeof *jl);
        return;
    }
    double r[3] = {x[0] - k->o[j][0], x[1] - k->o[j][1], x[2] - k->o[j][2]};
    v3_cross(k->z[j], r, jl);
    memcpy(ja, k->z[j], 3 * sizeof *ja);
}

// velocity of the world point x moving with body b (b = -1: the world)
static void point_vel(const okin *k, int b, const double x[3], double v[3])
{
    v[0] = v[1] = v[2] = 0;
    for (int j = 0; j < k->t->nbody && b >= 0; j++) {
        if (k->dof[j] < 0)
            continue;
        double jl[3], ja[3];
        jcol(k, j, b, x, jl, ja);
        for (int i = 0; i < 3; i++)
            v[i] += jl[i] * k->qd[k->dof[j]];
    }
}

// time derivative of the Jacobian column of DOF body j at point x of
// body b whose velocity is xd: the axis turns with the parent body
static void jcol_dot(const okin *k, int j, int b, const double x[3],
                     const double xd[3], double jl[3], double ja[3])
{
    memset(jl, 0, 3 * sizeof *jl);
    memset(ja, 0, 3 * sizeof *ja);
    if (k->dof[j] < 0 || !is_ancestor(k->t, j, b))
        return;
    double zd[3];
    v3_cross(k->wp[j], k->z[j], zd);
    if (k->t->body[j].joint == FM_JOINT_PRISMATIC) {
        memcpy(jl, zd, sizeof zd);
        return;
    }
    double od[3];
    point_vel(k, k->t->body[j].parent, k->o[j], od);
    double r[3] = {x[0] - k->o[j][0], x[1] - k->o[j][1], x[2] - k->o[j][2]};
    double rd[3] = {xd[0] - od[0], xd[1] - od[1], xd[2] - od[2]};
    double a[3], c[3];
    v3_cross(zd, r, a);
    v3_cross(k->z[j], rd, c);
    for (int i = 0; i < 3; i++)
        jl[i] = a[i] + c[i];
    memcpy(ja, zd, sizeof zd);
}

// world rotational inertia of body b about its CoM: R I R^T
static void world_inertia(const double T[16], const double in[6],
                          double iw[3][3])
{
    double il[3][3] = {{in[0], in[3], in[4]},
                       {in[3], in[1], in[5]},
                       {in[4], in[5], in[2]}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++)
                    s += T[4 * i + a] * il[a][c] * T[4 * j + c];
            iw[i][j] = s;
        }
}

void fm_oracle_eval(fm_oracle *o, const fm_topo *t, const double *q,
                    const double *qd, const double *pin)
{
    int n = o->ndof, nb = t->nbody;
    double *p = calloc(t->nparam + 1, sizeof *p);
    for (int i = 0; i < t->nparam; i++)
        p[i] = pin ? pin[i] : t->param[i].value;
    okin k = {t, calloc(nb + 1, sizeof(int)), calloc(nb + 1, sizeof *k.z),
              calloc(nb + 1, sizeof *k.o), calloc(nb + 1, sizeof *k.w),
              calloc(nb + 1, sizeof *k.wp), qd};
    for (int kq = 0; kq < FM_NQUANT; kq++)
        memset(o->out[kq], 0, o->nout[kq] * sizeof(double));

    // forward kinematics: T_b = T_parent * origin * motion(q)
    int ndof = 0;
    for (int b = 0; b < nb; b++) {
        const fm_body *y = &t->body[b];
        double tj[16], tm[16], id[16] = {1, 0, 0, 0, 0, 1, 0, 0,
                                         0, 0, 1, 0, 0, 0, 0, 1};
        t4_origin(y->origin_xyz, y->origin_rpy, tj);
        t4_mul(y->parent >= 0 ? o->T[y->parent] : id, tj, tj);
        k.dof[b] = y->joint == FM_JOINT_FIXED ? -1 : ndof++;
        double qb = k.dof[b] >= 0 ? q[k.dof[b]] : 0;
        t4_motion(y->joint, y->axis, qb, tm);
        t4_mul(tj, tm, o->T[b]);
        t4_rot(tj, y->axis, k.z[b]);
        for (int i = 0; i < 3; i++) {
            k.o[b][i] = tj[4 * i + 3];
            k.wp[b][i] = y->parent >= 0 ? k.w[y->parent][i] : 0;
            k.w[b][i] = k.wp[b][i];
            if (y->joint == FM_JOINT_REVOLUTE)
                k.w[b][i] += k.z[b][i] * qd[k.dof[b]];
        }
    }

    double *M = o->out[FM_MASS], *h = o->out[FM_H], *fg = o->out[FM_F_GRAVITY];
    double(*js)[3] = calloc(n + 1, sizeof *js), (*jw)[3] = calloc(n + 1, sizeof *jw);
    double(*jsd)[3] = calloc(n + 1, sizeof *jsd), (*jwd)[3] = calloc(n + 1, sizeof *jwd);
    int row = 0;
    for (int b = 0; b < nb; b++) {
        const fm_body *y = &t->body[b];
        if (!has_mass(y))
            continue;
        double m = y->mass_param >= 0 ? p[y->mass_param] : y->mass;
        double c[3], cd[3], iw[3][3];
        t4_point(o->T[b], y->com, c);
        memcpy(o->out[FM_COM] + 3 * row++, c, sizeof c);
        world_inertia(o->T[b], y->inertia, iw);
        point_vel(&k, b, c, cd);
        for (int j = 0; j < nb; j++)
            if (k.dof[j] >= 0) {
                jcol(&k, j, b, c, js[k.dof[j]], jw[k.dof[j]]);
                jcol_dot(&k, j, b, c, cd, jsd[k.dof[j]], jwd[k.dof[j]]);
            }
        // eq. (2): M += m Js^T Js + Jw^T I Jw
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double iwj[3];
                for (int a = 0; a < 3; a++)
                    iwj[a] = v3_dot(iw[a], jw[j]);
                M[i * n + j] += m * v3_dot(js[i], js[j]) + v3_dot(jw[i], iwj);
            }
        // eq. (3): h += m Js^T Jsd qd + Jw^T (I Jwd qd + w x I w)
        double asd[3] = {0, 0, 0}, awd[3] = {0, 0, 0}, iww[3], gyr[3], iaw[3];
        for (int j = 0; j < n; j++)
            for (int a = 0; a < 3; a++) {
                asd[a] += jsd[j][a] * qd[j];
                awd[a] += jwd[j][a] * qd[j];
            }
        for (int a = 0; a < 3; a++) {
            iww[a] = v3_dot(iw[a], k.w[b]);
            iaw[a] = v3_dot(iw[a], awd);
        }
        v3_cross(k.w[b], iww, gyr);
        for (int i = 0; i < n; i++) {
            h[i] += m * v3_dot(js[i], asd) + v3_dot(jw[i], iaw) +
                    v3_dot(jw[i], gyr);
            // eq. (4) with the weight as the only force
            fg[i] += m * v3_dot(js[i], t->gravity);
        }
    }

    for (int b = 0; b < nb; b++) {
        const fm_body *y = &t->body[b];
        int d = k.dof[b];
        if (d < 0)
            continue;
        if (y->actuated) {
            M[d * n + d] += y->armature;
        } else {
            double kk = y->k_param >= 0 ? p[y->k_param] : 0;
            double dd = y->d_param >= 0 ? p[y->d_param] : 0;
            o->out[FM_F_SPRING][d] = -(kk * q[d] + dd * qd[d]);
        }
    }

    // the TCP: pose, Jacobian and Jdot qd
    double to[16], id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    t4_origin(t->tcp_xyz, t->tcp_rpy, to);
    t4_mul(t->tcp_body >= 0 ? o->T[t->tcp_body] : id, to, o->tcp);
    double pt[3] = {o->tcp[3], o->tcp[7], o->tcp[11]}, ptd[3];
    double *pose = o->out[FM_TCP_POSE];
    for (int i = 0; i < 3; i++) {
        pose[i] = pt[i];
        for (int j = 0; j < 3; j++)
            pose[3 + 3 * i + j] = o->tcp[4 * i + j];
    }
    point_vel(&k, t->tcp_body, pt, ptd);
    double *J = o->out[FM_J_TCP], *jd = o->out[FM_JDQD_TCP];
    for (int j = 0; j < nb; j++) {
        int d = k.dof[j];
        if (d < 0 || t->tcp_body < 0)
            continue;
        double jl[3], ja[3], jld[3], jad[3];
        jcol(&k, j, t->tcp_body, pt, jl, ja);
        jcol_dot(&k, j, t->tcp_body, pt, ptd, jld, jad);
        for (int a = 0; a < 3; a++) {
            J[a * n + d] = jl[a];
            J[(3 + a) * n + d] = ja[a];
            jd[a] += jld[a] * qd[d];
            jd[3 + a] += jad[a] * qd[d];
        }
    }
    free(js);
    free(jw);
    free(jsd);
    free(jwd);
    free(k.dof);
    free(k.z);
    free(k.o);
    free(k.w);
    free(k.wp);
    free(p);
}

/* dyn_bias.c: h(q, qd) by Newton-Euler with qdd = 0 and no gravity (O(n)),
 * and Jdot*qd at the TCP from the acceleration recursion.
 *
 * h is computed in each DOF's own (axis-aligned) frame: there the inertias
 * are constants and S is a unit axis, and a DH-like joint transform is a
 * permutation times one planar rotation, so the transforms cost less than
 * building world-frame inertias would.  Jdot*qd uses spatial vectors at
 * the reference origin (Featherstone's world convention, in each tree's
 * root frame): a joint's S is fixed in its parent, so its rate is
 * v_parent x S and nothing is transformed between bodies.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_int.h"

// velocities and velocity-product accelerations, from the roots out
static void forward(dynb *b)
{
    fm_expool *x = b->x;
    for (int j = 0; j < b->n; j++) {
        fm_ex qd = fm_ex_var(x, FM_EX_QD, j);
        dyn_sv vj;
        dv_scale(b, qd, b->S[j].a, vj.a);
        dv_scale(b, qd, b->S[j].l, vj.l);
        int p = b->pd[j];
        if (p < 0) {
            b->v[j] = vj;
            dv_const(b, (double[3]){0, 0, 0}, b->a[j].a);
            dv_const(b, (double[3]){0, 0, 0}, b->a[j].l);
        } else {
            // a_j = a_p + v_p x (S_j qd_j): v_j x S_j qd_j less vJ x vJ = 0
            dyn_sv c;
            dv_sadd(b, &b->v[p], &vj, &b->v[j]);
            dv_crossm(b, &b->v[p], &vj, &c);
            dv_sadd(b, &b->a[p], &c, &b->a[j]);
        }
        dv_hint3(b, b->v[j].a, "om%d", j);
        dv_hint3(b, b->v[j].l, "vo%d", j);
        dv_hint3(b, b->a[j].a, "al%d", j);
        dv_hint3(b, b->a[j].l, "ao%d", j);
    }
}

//---- h in the DOF frames ----

// the joint of DOF j: child frame = parent frame * (R, r), R = D Rz(q)
typedef struct joint {
    const double *D;    /* constant part, R9 + p3                   */
    fm_ex c, s;         /* cos, sin of q (revolute), else 1, 0      */
    fm_ex r[3];         /* origin of the child in the parent        */
} joint;

static void joint_of(dynb *b, int j, joint *J)
{
    fm_expool *x = b->x;
    fm_ex q = fm_ex_var(x, FM_EX_Q, j);
    J->D = b->D[j];
    dv_const(b, J->D + 9, J->r);
    if (b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE) {
        J->c = fm_ex_cos(x, q);
        J->s = fm_ex_sin(x, q);
    } else {
        J->c = dv_k(b, 1);
        J->s = dv_k(b, 0);
        fm_ex ax[3] = {dv_k(b, J->D[2]), dv_k(b, J->D[5]), dv_k(b, J->D[8])};
        dv_scale(b, q, ax, ax);
        dv_add(b, J->r, ax, J->r);
    }
}

// R^T u = Rz^T (D^T u)
static void joint_rt(dynb *b, const joint *J, const fm_ex u[3], fm_ex out[3])
{
    fm_expool *x = b->x;
    double Dt[9];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            Dt[3 * i + k] = J->D[3 * k + i];
    fm_ex y[3];
    dv_cmat(b, Dt, u, y);
    out[0] = fm_ex_add(x, fm_ex_mul(x, J->c, y[0]), fm_ex_mul(x, J->s, y[1]));
    out[1] = fm_ex_sub(x, fm_ex_mul(x, J->c, y[1]), fm_ex_mul(x, J->s, y[0]));
    out[2] = y[2];
}

// R u = D (Rz u)
static void joint_r(dynb *b, const joint *J, const fm_ex u[3], fm_ex out[3])
{
    fm_expool *x = b->x;
    fm_ex y[3];
    y[0] = fm_ex_sub(x, fm_ex_mul(x, J->c, u[0]), fm_ex_mul(x, J->s, u[1]));
    y[1] = fm_ex_add(x, fm_ex_mul(x, J->s, u[0]), fm_ex_mul(x, J->c, u[1]));
    y[2] = u[2];
    dv_cmat(b, J->D, y, out);
}

// a parent-frame motion vector in the child frame: [R^T w ; R^T (v + w x r)]
static void motion_in(dynb *b, const joint *J, const dyn_sv *m, dyn_sv *out)
{
    fm_ex t[3];
    dv_cross(b, m->a, J->r, t);
    dv_add(b, m->l, t, t);
    joint_rt(b, J, m->a, out->a);
    joint_rt(b, J, t, out->l);
}

// a child-frame force in the parent frame: [R n + r x R f ; R f]
static void force_out(dynb *b, const joint *J, const dyn_sv *f, dyn_sv *out)
{
    fm_ex rf[3], rn[3], t[3];
    joint_r(b, J, f->l, rf);
    joint_r(b, J, f->a, rn);
    dv_cross(b, J->r, rf, t);
    dv_add(b, rn, t, out->a);
    memcpy(out->l, rf, sizeof rf);
}

// Newton-Euler with qdd = 0 in each DOF's own frame, where the inertias
// are constants and S is a unit axis: h_j is one component of the force
static void bias_local(dynb *b)
{
    fm_expool *x = b->x;
    int n = b->n;
    dyn_sv *v = calloc(n + 1, sizeof *v), *a = calloc(n + 1, sizeof *a),
           *fc = calloc(n + 1, sizeof *fc);
    joint *J = calloc(n + 1, sizeof *J);
    if (!v || !a || !fc || !J) {
        fprintf(stderr, "flexmill: out of memory (dynamics)\n");
        abort(); // as the expression pool does
    }
    fm_ex zero = dv_k(b, 0);
    for (int j = 0; j < n; j++) {
        int rev = b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE;
        fm_ex qd = fm_ex_var(x, FM_EX_QD, j);
        dyn_sv vj = {{zero, zero, rev ? qd : zero}, {zero, zero, rev ? zero : qd}};
        joint_of(b, j, &J[j]);
        int p = b->pd[j];
        if (p < 0) {
            v[j] = vj;
            a[j] = (dyn_sv){{zero, zero, zero}, {zero, zero, zero}};
        } else {
            dyn_sv vp, ap, c;
            motion_in(b, &J[j], &v[p], &vp);
            motion_in(b, &J[j], &a[p], &ap);
            dv_sadd(b, &vp, &vj, &v[j]);
            dv_crossm(b, &vp, &vj, &c);
            dv_sadd(b, &ap, &c, &a[j]);
        }
        dv_hint3(b, v[j].a, "wL%d", j);
        dv_hint3(b, v[j].l, "vL%d", j);
        dv_hint3(b, a[j].a, "dwL%d", j);
        dv_hint3(b, a[j].l, "aL%d", j);
    }
    for (int j = 0; j < n; j++) {
        fc[j] = (dyn_sv){{zero, zero, zero}, {zero, zero, zero}};
        if (!b->hasI[j])
            continue; // a massless frame exerts nothing
        dyn_sv ia, iv, g;
        dv_inertia_mul(b, &b->IL[j], &a[j], &ia);
        dv_inertia_mul(b, &b->IL[j], &v[j], &iv);
        dv_crossf(b, &v[j], &iv, &g);
        dv_sadd(b, &ia, &g, &fc[j]);
    }
    static const char *const fx[6] = {"_1", "_2", "_3", "_4", "_5", "_6"};
    fm_ex *h = b->d->out[FM_H];
    for (int j = n - 1; j >= 0; j--) {
        for (int k = 0; k < 3; k++) {
            dv_hint(b, fc[j].a[k], "fL%d", j, fx[k]);
            dv_hint(b, fc[j].l[k], "fL%d", j, fx[3 + k]);
        }
        int rev = b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE;
        h[j] = rev ? fc[j].a[2] : fc[j].l[2];
        int p = b->pd[j];
        if (p >= 0) {
            dyn_sv t;
            force_out(b, &J[j], &fc[j], &t);
            dv_sadd(b, &fc[p], &t, &fc[p]);
        }
    }
    free(v);
    free(a);
    free(fc);
    free(J);
}

// classical acceleration of the TCP point and angular acceleration, qdd = 0
static void tcp_accel(dynb *b)
{
    fm_ex *out = b->d->out[FM_JDQD_TCP], P[3];
    int f = dyn_tcp_point(b, P);
    if (f < 0) {
        for (int i = 0; i < 6; i++)
            out[i] = dv_k(b, 0);
        return;
    }
    const dyn_sv *v = &b->v[f], *a = &b->a[f];
    fm_ex pd[3], pdd[3], t[3];
    dv_cross(b, v->a, P, t);
    dv_add(b, v->l, t, pd);
    dv_cross(b, a->a, P, t);
    dv_add(b, a->l, t, pdd);
    dv_cross(b, v->a, pd, t);
    dv_add(b, pdd, t, pdd);
    const fm_ex *R = b->W[b->root[f]].R;
    dv_rot(b, R, pdd, out);
    dv_rot(b, R, a->a, out + 3);
}

void dyn_bias(dynb *b)
{
    bias_local(b);
    forward(b);
    tcp_accel(b);
}

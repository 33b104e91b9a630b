/* dyn_bias.c: h(q, qd) by Newton-Euler with qdd = 0 and no gravity (O(n)),
 * Jdot*qd at the TCP from the same acceleration recursion, and the inverse
 * dynamics M qdd + h - F_gravity by the same recursion with qdd and with
 * gravity as an acceleration of the base (O(n): M is never formed).
 *
 * h is computed in each DOF's own (axis-aligned) frame, in the classical
 * form (angular velocity, angular acceleration, acceleration of the frame
 * origin): there the inertias are constants and the joint axis is z, and a
 * DH-like joint transform is a permutation times one planar rotation, so
 * the transforms cost less than building world-frame inertias would (this
 * halved h on the 40-DOF chain).
 */
#include <stdlib.h>
#include <string.h>

#include "generator/dyn_int.h"

//---- h in the DOF frames ----

// the symbolic transform of DOF j's joint
void dyn_joint_of(dynb *b, int j, dyn_joint *J)
{
    fm_expool *x = b->x;
    fm_ex q = dyn_angle(b, j), K[9];
    const double *D = b->D[j];
    for (int i = 0; i < 9; i++)
        K[i] = dv_k(b, b->split[j] ? b->Dx[j][i] : D[i]);
    dv_const(b, D + 9, J->r);
    if (b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE) {
        fm_ex c = fm_ex_cos(x, q), s = fm_ex_sin(x, q);
        if (b->split[j])
            dyn_turn_angle(b, j, c, s, &c, &s);
        dv_turnz(b, K, c, s, J->R);
    } else {
        memcpy(J->R, K, sizeof K);
        fm_ex ax[3] = {K[2], K[5], K[8]};
        dv_scale(b, q, ax, ax);
        dv_add(b, J->r, ax, J->r);
    }
}

// R^T u
void dyn_joint_rt(dynb *b, const dyn_joint *J, const fm_ex u[3],
                  fm_ex out[3])
{
    fm_ex r[3];
    for (int i = 0; i < 3; i++) {
        fm_ex c[3] = {J->R[i], J->R[3 + i], J->R[6 + i]};
        r[i] = dv_dot(b, c, u);
    }
    memcpy(out, r, sizeof r);
}

// R u
void dyn_joint_r(dynb *b, const dyn_joint *J, const fm_ex u[3],
                 fm_ex out[3])
{
    dv_rot(b, J->R, u, out);
}

// a child-frame force in the parent frame: [R n + r x R f ; R f]
void dyn_force_out(dynb *b, const dyn_joint *J, const dyn_sv *f,
                   dyn_sv *out)
{
    fm_ex rf[3], rn[3], t[3];
    dyn_joint_r(b, J, f->l, rf);
    dyn_joint_r(b, J, f->a, rn);
    dv_cross(b, J->r, rf, t);
    dv_add(b, rn, t, out->a);
    memcpy(out->l, rf, sizeof rf);
}

// Jdot*qd at the TCP: the classical acceleration of the TCP point and the
// angular acceleration with qdd = 0, from the frame it is welded to
static void tcp_accel(dynb *b, const dyn_sv *w, const dyn_sv *a)
{
    fm_ex *out = b->d->out[FM_JDQD_TCP];
    double et[12];
    int f = dyn_tcp_const(b, et);
    if (f < 0) {
        for (int i = 0; i < 6; i++)
            out[i] = dv_k(b, 0);
        return;
    }
    const fm_ex *om = w[f].a, *dw = a[f].a;
    fm_ex e[3], t[3], pdd[3];
    dv_const(b, et + 9, e);
    dv_cross(b, om, e, t);
    dv_cross(b, om, t, t);
    dv_cross(b, dw, e, pdd);
    dv_add(b, pdd, t, pdd);
    dv_add(b, a[f].l, pdd, pdd);
    // to the world: the frame's rotation in its root, then the root's
    const fm_ex *RF = b->F[f].R, *RW = b->W[b->root[f]].R;
    dv_rot(b, RF, pdd, t);
    dv_rot(b, RW, t, out);
    dv_rot(b, RF, dw, t);
    dv_rot(b, RW, t, out + 3);
}

// the planar part of u x (e_z s): (u_y s, -u_x s, 0)
void dyn_cross_ez(dynb *b, const fm_ex u[3], fm_ex s, fm_ex out[3])
{
    out[0] = fm_ex_mul(b->x, u[1], s);
    out[1] = fm_ex_neg(b->x, fm_ex_mul(b->x, u[0], s));
    out[2] = dv_k(b, 0);
}

// the joint acceleration of DOF j: qdd[j], or a mimic's qm qdd[qi]
static fm_ex accel_of(dynb *b, int j)
{
    fm_expool *x = b->x;
    fm_ex a = fm_ex_var(x, FM_EX_QDD, b->qi[j]);
    if (!b->t->body[b->body[j]].mimic)
        return a;
    return fm_ex_mul(x, dv_k(b, b->qm[j]), a);
}

// names of the recursion's values: h's, or the inverse dynamics' (whose
// accelerations and forces differ from h's)
static const char *const names[2][3] = {{"dwL%d", "aL%d", "fL%d"},
                                        {"dwI%d", "aI%d", "fI%d"}};

// Newton-Euler in each DOF's own frame, where the inertias are constants
// and the joint axis is z: a DOF's generalized force is one component of
// its body's force.  Classical form (angular velocity and acceleration,
// acceleration of the frame origin): no linear velocity is needed.  h
// (inverse = 0: qdd = 0, no gravity) into out[FM_H] and Jdot*qd, or the
// inverse dynamics into d->inv
static int newton_euler(dynb *b, int inverse)
{
    fm_expool *x = b->x;
    int n = b->n;
    const char *const *nm = names[inverse != 0];
    dyn_sv *w = calloc(n + 1, sizeof *w), *a = calloc(n + 1, sizeof *a),
           *fc = calloc(n + 1, sizeof *fc);
    dyn_joint *J = calloc(n + 1, sizeof *J);
    if (!w || !a || !fc || !J) {
        free(w);
        free(a);
        free(fc);
        free(J);
        return FM_FAIL;
    }
    fm_ex zero = dv_k(b, 0), z3[3] = {zero, zero, zero};
    // w[j].a: angular velocity; a[j].a: angular acceleration, a[j].l:
    // acceleration of the frame's origin
    for (int j = 0; j < n; j++) {
        int rev = b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE;
        fm_ex qd = dyn_rate(b, j), t[3], u[3];
        dyn_joint_of(b, j, &J[j]);
        int p = b->pd[j];
        memcpy(w[j].a, z3, sizeof z3);
        memcpy(a[j].a, z3, sizeof z3);
        memcpy(a[j].l, z3, sizeof z3);
        if (p >= 0) {
            // the origin's acceleration as a point of the parent
            dv_cross(b, w[p].a, J[j].r, u);
            dv_cross(b, w[p].a, u, u);
            dv_cross(b, a[p].a, J[j].r, t);
            dv_add(b, t, u, t);
            dv_add(b, a[p].l, t, t);
            dyn_joint_rt(b, &J[j], t, a[j].l);
            dyn_joint_rt(b, &J[j], w[p].a, w[j].a);
            dyn_joint_rt(b, &J[j], a[p].a, a[j].a);
        } else if (inverse) {
            dv_base_accel(b, u);
            dyn_joint_rt(b, &J[j], u, a[j].l);
        }
        dyn_cross_ez(b, w[j].a, qd, t);
        if (rev) {
            dv_add(b, a[j].a, t, a[j].a);   // w_p x z qd
            w[j].a[2] = fm_ex_add(x, w[j].a[2], qd);
        } else {
            dv_add(b, t, t, t);             // Coriolis: 2 w x z qd
            dv_add(b, a[j].l, t, a[j].l);
        }
        if (inverse) { // + z qdd
            fm_ex *az = rev ? &a[j].a[2] : &a[j].l[2];
            *az = fm_ex_add(x, *az, accel_of(b, j));
        }
        dv_hint3(b, w[j].a, "wL%d", j);
        dv_hint3(b, a[j].a, nm[0], j);
        dv_hint3(b, a[j].l, nm[1], j);
    }
    // about the frame origin: f = m a + dw x h + w x (w x h),
    // n = I dw + w x I w + h x a
    for (int j = 0; j < n; j++) {
        memcpy(fc[j].a, z3, sizeof z3);
        memcpy(fc[j].l, z3, sizeof z3);
        if (!b->hasI[j])
            continue; // a massless frame exerts nothing
        const dyn_inertia *I = &b->IL[j];
        const fm_ex *om = w[j].a, *dw = a[j].a, *ao = a[j].l;
        fm_ex t[3], u[3];
        dv_scale(b, I->m, ao, fc[j].l);
        dv_cross(b, dw, I->h, t);
        dv_add(b, fc[j].l, t, fc[j].l);
        dv_cross(b, om, I->h, t);
        dv_cross(b, om, t, t);
        dv_add(b, fc[j].l, t, fc[j].l);
        dv_symv(b, I->I, dw, fc[j].a);
        dv_symv(b, I->I, om, t);
        dv_cross(b, om, t, u);
        dv_add(b, fc[j].a, u, fc[j].a);
        dv_cross(b, I->h, ao, u);
        dv_add(b, fc[j].a, u, fc[j].a);
    }
    static const char *const fx[6] = {"_1", "_2", "_3", "_4", "_5", "_6"};
    fm_ex *h = inverse ? b->d->inv : b->d->out[FM_H];
    for (int i = 0; b->mimic && i < b->nq; i++)
        h[i] = zero;
    for (int j = n - 1; j >= 0; j--) {
        for (int k = 0; k < 3; k++) {
            dv_hint(b, fc[j].a[k], nm[2], j, fx[k]);
            dv_hint(b, fc[j].l[k], nm[2], j, fx[3 + k]);
        }
        int rev = b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE;
        if (!b->mimic)
            h[j] = rev ? fc[j].a[2] : fc[j].l[2];
        else // h = G^T h_j
            dyn_gather(b, j, rev ? fc[j].a[2] : fc[j].l[2], &h[b->qi[j]]);
        int p = b->pd[j];
        if (p >= 0) {
            dyn_sv t;
            dyn_force_out(b, &J[j], &fc[j], &t);
            dv_sadd(b, &fc[p], &t, &fc[p]);
        }
    }
    if (inverse) {
        // M's armature, where dyn_mass adds it: on the diagonal entry of
        // the DOF's coordinate
        for (int j = 0; j < n; j++) {
            const fm_body *y = &b->t->body[b->body[j]];
            if (y->actuated && y->armature != 0) {
                fm_ex *e = &h[b->qi[j]];
                fm_ex qdd = fm_ex_var(x, FM_EX_QDD, b->qi[j]);
                *e = fm_ex_add(x, *e,
                               fm_ex_mul(x, dv_k(b, y->armature), qdd));
            }
        }
    } else {
        tcp_accel(b, w, a);
    }
    free(w);
    free(a);
    free(fc);
    free(J);
    return FM_OK;
}

// h and Jdot*qd
int dyn_bias(dynb *b)
{
    return newton_euler(b, 0);
}

// M qdd + h - F_gravity
int dyn_inverse(dynb *b)
{
    return newton_euler(b, 1);
}

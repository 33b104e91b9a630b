/* dyn_aba.c: the forward dynamics qdd = M^-1 (tau - h + F_gravity) by the
 * articulated-body algorithm, O(n): M is never formed nor factored.
 *
 * The recursion runs in each DOF's own frame, as the Newton-Euler of
 * dyn_bias.c does, with the same classical accelerations (angular
 * acceleration, acceleration of the frame origin).  The map from a
 * parent's classical acceleration to a child's is the spatial motion
 * transform plus velocity terms (c_j below), and a rigid body's force
 * about its origin is its spatial inertia times the classical acceleration
 * plus (w x I w, w x (w x h)), so Featherstone's algorithm holds with
 * those biases and needs no linear velocities.
 *
 * An articulated inertia is a symmetric 6 x 6, [A H ; H^T M] (angular
 * first), about the frame origin: A and M symmetric (6 entries each), H
 * full.  Moved to the parent frame, with R the child's axes and r its
 * origin in the parent,
 *
 *     A' = R A R^T,  H' = R H R^T,  M' = R M R^T, then with X = H' [r x]
 *     A_p = A' - X - X^T - [r x] M' [r x],  H_p = H' + [r x] M',  M_p = M'.
 *
 * A motor's armature adds to the pivot D_j = S^T I^A S, exactly as it
 * adds to M_jj.  Mimic joints couple DOFs, which the recursion cannot
 * take: such a model has no forward kernel, nor has one whose pivot is
 * identically zero (a DOF that moves no mass: M is singular).
 */
#include <stdlib.h>
#include <string.h>

#include "generator/dyn_int.h"

/* an articulated inertia: A, M as xx yy zz xy xz yz; H row-major */
typedef struct abi {
    fm_ex A[6], H[9], M[6];
} abi;

// index of (i, j) in a symmetric 3 x 3 stored as xx yy zz xy xz yz
static int sy(int i, int j)
{
    static const int k[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
    return k[i][j];
}

// [r x] as a full matrix
static void skew(dynb *b, const fm_ex r[3], fm_ex S[9])
{
    fm_expool *x = b->x;
    fm_ex z = dv_k(b, 0);
    fm_ex m[9] = {z, fm_ex_neg(x, r[2]), r[1],
                  r[2], z, fm_ex_neg(x, r[0]),
                  fm_ex_neg(x, r[1]), r[0], z};
    memcpy(S, m, sizeof m);
}

// a full 3 x 3 from a symmetric one
static void full(const fm_ex s[6], fm_ex F[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            F[3 * i + j] = s[sy(i, j)];
}

// P = A B, or A B^T when bt (full 3 x 3)
static void mul(dynb *b, const fm_ex A[9], const fm_ex B[9], int bt,
                fm_ex P[9])
{
    fm_ex r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            fm_ex row[3] = {A[3 * i], A[3 * i + 1], A[3 * i + 2]}, col[3];
            for (int k = 0; k < 3; k++)
                col[k] = bt ? B[3 * j + k] : B[3 * k + j];
            r[3 * i + j] = dv_dot(b, row, col);
        }
    memcpy(P, r, sizeof r);
}

static void upper(const fm_ex F[9], fm_ex s[6])
{
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++)
            s[sy(i, j)] = F[3 * i + j];
}

// a rigid body's spatial inertia about its frame origin
static void abi_of(dynb *b, const dyn_inertia *I, abi *o)
{
    fm_ex z = dv_k(b, 0);
    memcpy(o->A, I->I, sizeof o->A);
    skew(b, I->h, o->H); // H v = h x v
    fm_ex m[6] = {I->m, I->m, I->m, z, z, z};
    memcpy(o->M, m, sizeof m);
}

static void abi_zero(dynb *b, abi *o)
{
    fm_ex z = dv_k(b, 0);
    for (int i = 0; i < 9; i++)
        o->H[i] = z;
    for (int i = 0; i < 6; i++)
        o->A[i] = o->M[i] = z;
}

static void abi_add(dynb *b, const abi *u, abi *acc)
{
    for (int i = 0; i < 9; i++)
        acc->H[i] = fm_ex_add(b->x, acc->H[i], u->H[i]);
    for (int i = 0; i < 6; i++) {
        acc->A[i] = fm_ex_add(b->x, acc->A[i], u->A[i]);
        acc->M[i] = fm_ex_add(b->x, acc->M[i], u->M[i]);
    }
}

// I u = [A ua + H ul ; H^T ua + M ul]
static void abi_mul(dynb *b, const abi *I, const dyn_sv *u, dyn_sv *out)
{
    fm_ex A[9], M[9], Ht[9], t1[3], t2[3];
    full(I->A, A);
    full(I->M, M);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            Ht[3 * i + j] = I->H[3 * j + i];
    dyn_sv r;
    dv_rot(b, A, u->a, t1);
    dv_rot(b, I->H, u->l, t2);
    dv_add(b, t1, t2, r.a);
    dv_rot(b, Ht, u->a, t1);
    dv_rot(b, M, u->l, t2);
    dv_add(b, t1, t2, r.l);
    *out = r;
}

// U = I S: the column of the joint's axis (angular z or linear z)
static void abi_col(const abi *I, int rev, dyn_sv *U)
{
    for (int i = 0; i < 3; i++) {
        U->a[i] = rev ? I->A[sy(i, 2)] : I->H[3 * i + 2];
        U->l[i] = rev ? I->H[6 + i] : I->M[sy(i, 2)];
    }
}

// I - U Ud^T, with Ud = U / D (the outer product is symmetric).  Without
// armature (axis: 0 or 1, rev) its row and column along the joint axis
// are exactly zero ((I - U U^T/D) S = U - U D/D): set so, not computed as
// D - D (D/D).  With armature a, D = S^T I S + a and they are U a/D
static void abi_sub_outer(dynb *b, abi *I, const dyn_sv *U,
                          const dyn_sv *Ud, int axis, int rev)
{
    fm_expool *x = b->x;
    fm_ex z = dv_k(b, 0);
    int rev0 = axis && rev, lin0 = axis && !rev;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            fm_ex *h = &I->H[3 * i + j];
            *h = (rev0 && i == 2) || (lin0 && j == 2)
                     ? z
                     : fm_ex_sub(x, *h, fm_ex_mul(x, U->a[i], Ud->l[j]));
            if (j < i)
                continue;
            fm_ex *a = &I->A[sy(i, j)], *m = &I->M[sy(i, j)];
            *a = rev0 && j == 2
                     ? z
                     : fm_ex_sub(x, *a, fm_ex_mul(x, U->a[i], Ud->a[j]));
            *m = lin0 && j == 2
                     ? z
                     : fm_ex_sub(x, *m, fm_ex_mul(x, U->l[i], Ud->l[j]));
        }
}

// a child's articulated inertia in its parent's frame (header comment)
static void abi_to_parent(dynb *b, const dyn_joint *J, const abi *c,
                          abi *out)
{
    fm_expool *x = b->x;
    fm_ex A[9], M[9], t[9], Ap[9], Hp[9], Mp[9], S[9], X[9], Y[9], Z[9];
    full(c->A, A);
    full(c->M, M);
    mul(b, J->R, A, 0, t);
    mul(b, t, J->R, 1, Ap);
    mul(b, J->R, c->H, 0, t);
    mul(b, t, J->R, 1, Hp);
    mul(b, J->R, M, 0, t);
    mul(b, t, J->R, 1, Mp);
    skew(b, J->r, S);
    mul(b, Hp, S, 0, X);
    mul(b, S, Mp, 0, Y);
    mul(b, Y, S, 0, Z);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            int k = 3 * i + j;
            out->H[k] = fm_ex_add(x, Hp[k], Y[k]);
            if (j < i)
                continue;
            fm_ex a = fm_ex_sub(x, Ap[k], X[k]);
            a = fm_ex_sub(x, a, X[3 * j + i]);
            out->A[sy(i, j)] = fm_ex_sub(x, a, Z[k]);
        }
    upper(Mp, out->M);
}

// the child's classical acceleration from the parent's: X a_p (no bias)
static void motion_in(dynb *b, const dyn_joint *J, const dyn_sv *ap,
                      dyn_sv *out)
{
    fm_ex t[3];
    dv_cross(b, ap->a, J->r, t);
    dv_add(b, ap->l, t, t);
    dyn_joint_rt(b, J, t, out->l);
    dyn_joint_rt(b, J, ap->a, out->a);
}

// what the passes keep per DOF
typedef struct abadof {
    dyn_joint J;
    int rev;
    fm_ex w[3];     /* angular velocity                                */
    dyn_sv c;       /* velocity terms of the acceleration from the parent */
    abi IA;         /* articulated inertia                             */
    dyn_sv pA;      /* its bias force                                  */
    dyn_sv U;       /* I^A S                                           */
    fm_ex D, invD, u;
} abadof;

// pass 1, root to leaves: velocities, biases, rigid inertias
static void pass_out(dynb *b, abadof *s)
{
    fm_expool *x = b->x;
    fm_ex zero = dv_k(b, 0), z3[3] = {zero, zero, zero};
    for (int j = 0; j < b->n; j++) {
        abadof *d = &s[j];
        fm_ex qd = dyn_rate(b, j), wp[3], t[3];
        d->rev = b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE;
        dyn_joint_of(b, j, &d->J);
        int p = b->pd[j];
        memcpy(wp, p >= 0 ? s[p].w : z3, sizeof wp);
        // c: w_p x (w_p x r) at the origin, and the joint's own rate
        dv_cross(b, wp, d->J.r, t);
        dv_cross(b, wp, t, t);
        dyn_joint_rt(b, &d->J, t, d->c.l);
        dyn_joint_rt(b, &d->J, wp, d->w);
        memcpy(d->c.a, z3, sizeof z3);
        dyn_cross_ez(b, d->w, qd, t);
        if (d->rev) {
            memcpy(d->c.a, t, sizeof t);   // w_p x z qd
            d->w[2] = fm_ex_add(x, d->w[2], qd);
        } else {
            dv_add(b, t, t, t);            // Coriolis: 2 w x z qd
            dv_add(b, d->c.l, t, d->c.l);
        }
        // the body's own inertia and bias force (w x I w, w x (w x h))
        if (b->hasI[j]) {
            const dyn_inertia *I = &b->IL[j];
            abi_of(b, I, &d->IA);
            dv_symv(b, I->I, d->w, t);
            dv_cross(b, d->w, t, d->pA.a);
            dv_cross(b, d->w, I->h, t);
            dv_cross(b, d->w, t, d->pA.l);
        } else {
            abi_zero(b, &d->IA);
            memcpy(d->pA.a, z3, sizeof z3);
            memcpy(d->pA.l, z3, sizeof z3);
        }
    }
}

// pass 2, leaves to root: pivots, and each subtree's inertia and bias
// force handed to its parent; 1 if a pivot is identically zero
static int pass_in(dynb *b, abadof *s)
{
    fm_expool *x = b->x;
    for (int j = b->n - 1; j >= 0; j--) {
        abadof *d = &s[j];
        abi_col(&d->IA, d->rev, &d->U);
        d->D = d->rev ? d->U.a[2] : d->U.l[2];
        const fm_body *y = &b->t->body[b->body[j]];
        int arm = y->actuated && y->armature != 0;
        if (arm)
            d->D = fm_ex_add(x, d->D, dv_k(b, y->armature));
        if (fm_ex_is_zero(x, d->D))
            return 1;
        dv_hint(b, d->D, "D%d", j, "");
        d->invD = fm_ex_div(x, dv_k(b, 1), d->D);
        fm_ex tau = fm_ex_var(x, FM_EX_QDD, j); // the kernel's input
        d->u = fm_ex_sub(x, tau, d->rev ? d->pA.a[2] : d->pA.l[2]);
        dv_hint(b, d->u, "u%d", j, "");
        int p = b->pd[j];
        if (p < 0)
            continue;
        dyn_sv Ud, t, pa;
        dv_scale(b, d->invD, d->U.a, Ud.a);
        dv_scale(b, d->invD, d->U.l, Ud.l);
        abi Ia = d->IA, Ip;
        abi_sub_outer(b, &Ia, &d->U, &Ud, !arm, d->rev);
        // p^a = p^A + I^a c + U u / D
        abi_mul(b, &Ia, &d->c, &t);
        dv_sadd(b, &d->pA, &t, &pa);
        dv_scale(b, d->u, Ud.a, t.a);
        dv_scale(b, d->u, Ud.l, t.l);
        dv_sadd(b, &pa, &t, &pa);
        abi_to_parent(b, &d->J, &Ia, &Ip);
        abi_add(b, &Ip, &s[p].IA);
        dyn_force_out(b, &d->J, &pa, &t);
        dv_sadd(b, &s[p].pA, &t, &s[p].pA);
    }
    return 0;
}

// pass 3, root to leaves: accelerations acc (n), qdd into out
static void pass_acc(dynb *b, abadof *s, dyn_sv *acc, fm_ex *out)
{
    fm_expool *x = b->x;
    fm_ex zero = dv_k(b, 0);
    for (int j = 0; j < b->n; j++) {
        abadof *d = &s[j];
        dyn_sv ap, a;
        int p = b->pd[j];
        if (p >= 0) {
            ap = acc[p];
        } else {
            ap.a[0] = ap.a[1] = ap.a[2] = zero;
            dv_base_accel(b, ap.l);
        }
        motion_in(b, &d->J, &ap, &a);
        dv_sadd(b, &a, &d->c, &a);
        fm_ex qdd = fm_ex_mul(x, fm_ex_sub(x, d->u, dv_sdot(b, &d->U, &a)),
                              d->invD);
        dv_hint(b, qdd, "qdd%d", j, "");
        fm_ex *az = d->rev ? &a.a[2] : &a.l[2];
        *az = fm_ex_add(x, *az, qdd);
        dv_hint3(b, a.a, "dwA%d", j);
        dv_hint3(b, a.l, "aA%d", j);
        acc[j] = a;
        out[j] = qdd;
    }
}

int dyn_forward(dynb *b)
{
    fm_dyn *d = b->d;
    if (b->mimic || b->n == 0)
        return FM_OK; // no forward kernel (header comment)
    abadof *s = calloc(b->n, sizeof *s);
    dyn_sv *acc = calloc(b->n, sizeof *acc);
    fm_ex *out = calloc(b->n, sizeof *out);
    int rc = s && acc && out ? FM_OK : FM_FAIL;
    if (rc == FM_OK) {
        pass_out(b, s);
        // a DOF that moves nothing (M singular): no kernel
        if (!pass_in(b, s)) {
            pass_acc(b, s, acc, out);
            d->fwd = out;
            out = NULL;
        }
    }
    free(s);
    free(acc);
    free(out);
    return rc;
}

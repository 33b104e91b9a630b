/* dyn_kin.c: kinematics, body by body, in each tree's root frame; the
 * motion subspaces S; the world-frame TCP pose, Jacobian and COM.
 */
#include <string.h>

#include "generator/dyn_int.h"

//---- frames ----

// name the entries of a frame: R<k>_<row><col>, p<k>_x
static void hint_frame(dynb *b, const dyn_frame *f, const char *rn,
                       const char *pn, int k)
{
    static const char *const rc[9] = {"_11", "_12", "_13", "_21", "_22",
                                      "_23", "_31", "_32", "_33"};
    for (int i = 0; i < 9; i++)
        dv_hint(b, f->R[i], rn, k, rc[i]);
    dv_hint3(b, f->p, pn, k);
}

// the frame of DOF j and, for a root, the world pose of its tree
static void frame_of(dynb *b, int j)
{
    fm_expool *x = b->x;
    const fm_body *y = &b->t->body[b->body[j]];
    const double *D = b->D[j];
    fm_ex q = dyn_angle(b, j);
    fm_ex c = fm_ex_cos(x, q), s = fm_ex_sin(x, q);
    int rev = y->joint == FM_JOINT_REVOLUTE;
    dyn_frame *f = &b->F[j];
    if (b->pd[j] < 0) {
        // a root: its own frame is the reference, the world sees it as D J(q)
        for (int i = 0; i < 9; i++)
            f->R[i] = dv_k(b, i % 4 == 0);
        for (int i = 0; i < 3; i++)
            f->p[i] = dv_k(b, 0);
        dyn_frame *w = &b->W[j];
        fm_ex K[9];
        for (int i = 0; i < 9; i++)
            K[i] = dv_k(b, D[i]);
        dv_const(b, D + 9, w->p);
        if (rev) {
            dv_turnz(b, K, c, s, w->R);
        } else {
            memcpy(w->R, K, sizeof K);
            fm_ex ax[3] = {K[2], K[5], K[8]}, t[3];
            dv_scale(b, q, ax, t);
            dv_add(b, w->p, t, w->p);
        }
        hint_frame(b, w, "Rw%d", "pw%d", j);
        return;
    }
    const dyn_frame *fp = &b->F[b->pd[j]];
    fm_ex K[9], o[3];
    dv_matc(b, fp->R, b->split[j] ? b->Dx[j] : D, K);
    dv_rotc(b, fp->R, D + 9, o);
    dv_add(b, fp->p, o, o);
    if (rev) {
        if (b->split[j])
            dyn_turn_angle(b, j, c, s, &c, &s);
        dv_turnz(b, K, c, s, f->R);
        memcpy(f->p, o, sizeof o);
    } else {
        memcpy(f->R, K, sizeof K);
        fm_ex ax[3] = {K[2], K[5], K[8]}, t[3];
        dv_scale(b, q, ax, t);
        dv_add(b, o, t, f->p);
    }
    hint_frame(b, f, "R%d", "p%d", j);
}

// every DOF frame and its motion subspace, from the roots out
int dyn_kinematics(dynb *b, fm_error *err)
{
    (void)err;
    for (int j = 0; j < b->n; j++) {
        frame_of(b, j);
        // S = [z ; o x z] for a revolute joint, [0 ; z] for a prismatic one
        const dyn_frame *f = &b->F[j];
        fm_ex z[3] = {f->R[2], f->R[5], f->R[8]};
        dyn_sv *S = &b->S[j];
        if (b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE) {
            memcpy(S->a, z, sizeof z);
            dv_cross(b, f->p, z, S->l);
            dv_hint3(b, S->l, "oz%d", j);
        } else {
            dv_const(b, (double[3]){0, 0, 0}, S->a);
            memcpy(S->l, z, sizeof z);
        }
    }
    return 0;
}

//---- world-frame outputs ----

// world point of a point given in the reference coords of root r
static void to_world_point(dynb *b, int r, const fm_ex u[3], fm_ex out[3])
{
    dv_rot(b, b->W[r].R, u, out);
    dv_add(b, b->W[r].p, out, out);
}

// the TCP's constant pose in the frame of its body's DOF frame
int dyn_tcp_const(dynb *b, double et[12])
{
    const fm_topo *t = b->t;
    double o[12];
    if (t->tcp_body >= 0)
        memcpy(et, b->E[t->tcp_body], 12 * sizeof *et);
    else
        dc_pose_id(et);
    dc_rpy(t->tcp_rpy, o);
    memcpy(o + 9, t->tcp_xyz, 3 * sizeof *o);
    dc_pose_mul(et, o, et);
    return t->tcp_body >= 0 ? b->frame[t->tcp_body] : -1;
}

// the TCP point in its root's coords
int dyn_tcp_point(dynb *b, fm_ex P[3])
{
    double et[12];
    int f = dyn_tcp_const(b, et);
    if (f < 0) {
        dv_const(b, et + 9, P);
        return -1;
    }
    dv_rotc(b, b->F[f].R, et + 9, P);
    dv_add(b, b->F[f].p, P, P);
    dv_hint3(b, P, "ptcp%d", 0);
    return f;
}

// TCP pose and J in the world frame, and every body's COM
void dyn_tcp(dynb *b)
{
    const fm_topo *t = b->t;
    fm_ex *pose = b->d->out[FM_TCP_POSE], *J = b->d->out[FM_J_TCP];
    int n = b->nq;
    for (int i = 0; i < 6 * n; i++)
        J[i] = dv_k(b, 0);
    double et[12];
    fm_ex P[3];
    dyn_tcp_const(b, et);
    int f = dyn_tcp_point(b, P);
    if (f < 0) {
        for (int i = 0; i < 3; i++)
            pose[i] = P[i];
        for (int i = 0; i < 9; i++)
            pose[3 + i] = dv_k(b, et[i]);
    } else {
        int r = b->root[f];
        fm_ex Rt[9], Rw[9];
        to_world_point(b, r, P, pose);
        dv_matc(b, b->F[f].R, et, Rt);
        // world rotation: W.R * Rt, column by column
        for (int c = 0; c < 3; c++) {
            fm_ex col[3] = {Rt[c], Rt[3 + c], Rt[6 + c]}, w[3];
            dv_rot(b, b->W[r].R, col, w);
            for (int i = 0; i < 3; i++)
                Rw[3 * i + c] = w[i];
        }
        memcpy(pose + 3, Rw, sizeof Rw);
        // J: the columns of the DOFs between the root and the TCP frame
        for (int j = f; j >= 0; j = b->pd[j]) {
            const dyn_sv *S = &b->S[j];
            fm_ex v[3], w[3], rp[3];
            if (t->body[b->body[j]].joint == FM_JOINT_REVOLUTE) {
                dv_sub(b, P, b->F[j].p, rp);
                dv_cross(b, S->a, rp, v);
            } else {
                memcpy(v, S->l, sizeof v);
            }
            dv_rot(b, b->W[r].R, v, v);
            dv_rot(b, b->W[r].R, S->a, w);
            for (int i = 0; i < 3; i++) {
                if (!b->mimic) {
                    J[i * n + j] = v[i];
                    J[(3 + i) * n + j] = w[i];
                    continue;
                }
                // J = J_j G: a mimic's column adds to its leader's
                dyn_gather(b, j, v[i], &J[i * n + b->qi[j]]);
                dyn_gather(b, j, w[i], &J[(3 + i) * n + b->qi[j]]);
            }
        }
    }

    // COM of every body with mass
    fm_ex *com = b->d->out[FM_COM];
    int row = 0;
    for (int i = 0; i < t->nbody; i++) {
        const fm_body *y = &t->body[i];
        if (y->mass == 0 && y->mass_param < 0)
            continue;
        double c[3];
        const double *E = b->E[i];
        for (int k = 0; k < 3; k++)
            c[k] = E[9 + k] + E[3 * k] * y->com[0] + E[3 * k + 1] * y->com[1] +
                   E[3 * k + 2] * y->com[2];
        int fb = b->frame[i];
        if (fb < 0) {
            dv_const(b, c, com + 3 * row);
        } else {
            fm_ex u[3];
            dv_rotc(b, b->F[fb].R, c, u);
            dv_add(b, b->F[fb].p, u, u);
            to_world_point(b, b->root[fb], u, com + 3 * row);
        }
        row++;
    }
}

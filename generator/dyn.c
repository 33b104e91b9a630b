/* dyn.c: fm_dyn_build, the driver of the formulations.
 *
 * Checks the topology, folds every constant transform (fixed joints,
 * origins, axis alignments) into one per DOF, then runs the stages in
 * pipeline order: kinematics (dyn_kin.c), inertias, M and gravity
 * (dyn_mass.c), h and Jdot*qd (dyn_bias.c), the TCP and COM (dyn_kin.c),
 * the springs (here).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_int.h"

//---- topology checks ----

// 1 if all n values are finite: a NaN or an infinity would reach the
// generated C as a literal that does not compile
static int finite_all(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

// 0 if every index, number and axis the formulations rely on is sane
static int check_topo(const fm_topo *t, fm_error *err)
{
    if (!finite_all(t->gravity, 3) || !finite_all(t->tcp_xyz, 3) ||
        !finite_all(t->tcp_rpy, 3)) {
        fm_error_set(err, FM_BADINPUT, "%s: gravity or TCP pose is not a "
                     "finite number", t->source);
        return -1;
    }
    for (int i = 0; i < t->nbody; i++) {
        const fm_body *y = &t->body[i];
        if (!finite_all(y->origin_xyz, 3) || !finite_all(y->origin_rpy, 3) ||
            !finite_all(y->axis, 3) || !finite_all(y->com, 3) ||
            !finite_all(y->inertia, 6) || !finite_all(&y->mass, 1) ||
            !finite_all(&y->armature, 1)) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: a value is not a finite number", y->name);
            return -1;
        }
        if (y->mass < 0) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: negative mass", y->name);
            return -1;
        }
        if (y->parent < -1 || y->parent >= i) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: its parent must come before it", y->name);
            return -1;
        }
        if (y->joint != FM_JOINT_FIXED) {
            double n = sqrt(y->axis[0] * y->axis[0] + y->axis[1] * y->axis[1] +
                            y->axis[2] * y->axis[2]);
            if (!(n > 1e-12) || !isfinite(n)) {
                fm_error_at(err, t->source, y->line, y->col,
                            "body %s: joint axis is zero", y->name);
                return -1;
            }
        }
        if (y->mass_param >= t->nparam || y->k_param >= t->nparam ||
            y->d_param >= t->nparam) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: parameter index out of range", y->name);
            return -1;
        }
    }
    if (t->tcp_body < -1 || t->tcp_body >= t->nbody) {
        fm_error_set(err, FM_BADINPUT, "%s: TCP body %d does not exist",
                     t->source, t->tcp_body);
        return -1;
    }
    return 0;
}

//---- constant folding ----

// frames, parents and the constant transforms between symbolic frames
static void fold_constants(dynb *b)
{
    const fm_topo *t = b->t;
    int n = 0;
    for (int i = 0; i < t->nbody; i++) {
        const fm_body *y = &t->body[i];
        double ep[12], o[12], jf[12];
        if (y->parent >= 0)
            memcpy(ep, b->E[y->parent], sizeof ep);
        else
            dc_pose_id(ep);
        int fp = y->parent >= 0 ? b->frame[y->parent] : -1;
        dc_rpy(y->origin_rpy, o);
        memcpy(o + 9, y->origin_xyz, 3 * sizeof *o);
        dc_pose_mul(ep, o, jf);
        if (y->joint == FM_JOINT_FIXED) {
            b->dof[i] = -1;
            b->frame[i] = fp;
            memcpy(b->E[i], jf, sizeof jf);
            continue;
        }
        int j = n++;
        b->dof[i] = j;
        b->body[j] = i;
        double axis[3], na = sqrt(y->axis[0] * y->axis[0] +
                                  y->axis[1] * y->axis[1] +
                                  y->axis[2] * y->axis[2]);
        for (int k = 0; k < 3; k++)
            axis[k] = y->axis[k] / na;
        double al[12];
        dc_align(axis, al);
        memset(al + 9, 0, 3 * sizeof *al);
        dc_pose_mul(jf, al, b->D[j]);
        // the body frame is the aligned frame turned back: E = A^T
        dc_pose_id(b->E[i]);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                b->E[i][3 * r + c] = al[3 * c + r];
        b->frame[i] = j;
        b->pd[j] = fp;
        b->root[j] = fp < 0 ? j : b->root[fp];
    }
}

//---- springs ----

// F_spring = -(k q + d qd) on unactuated DOFs
static void springs(dynb *b)
{
    fm_expool *x = b->x;
    fm_ex *fs = b->d->out[FM_F_SPRING];
    for (int j = 0; j < b->n; j++) {
        const fm_body *y = &b->t->body[b->body[j]];
        fs[j] = dv_k(b, 0);
        if (y->actuated)
            continue;
        fm_ex f = dv_k(b, 0);
        if (y->k_param >= 0)
            f = fm_ex_mul(x, fm_ex_var(x, FM_EX_P, y->k_param),
                          fm_ex_var(x, FM_EX_Q, j));
        if (y->d_param >= 0)
            f = fm_ex_add(x, f, fm_ex_mul(x, fm_ex_var(x, FM_EX_P, y->d_param),
                                          fm_ex_var(x, FM_EX_QD, j)));
        fs[j] = fm_ex_neg(x, f);
    }
}

//---- driver ----

static void free_builder(dynb *b)
{
    free(b->dof);
    free(b->body);
    free(b->frame);
    free(b->E);
    free(b->D);
    free(b->pd);
    free(b->root);
    free(b->F);
    free(b->W);
    free(b->S);
    free(b->I);
    free(b->hasI);
    free(b->Ic);
    free(b->IL);
}

// the pool and the output tables
void fm_dyn_free(fm_dyn *d)
{
    if (!d)
        return;
    fm_ex_pool_free(d->pool);
    for (int k = 0; k < FM_NQUANT; k++)
        free(d->out[k]);
    free(d->crb_S);
    free(d->crb_F);
    free(d->crb_parent);
    free(d->crb_arm);
    memset(d, 0, sizeof *d);
}

// every quantity of t as expressions in one pool
int fm_dyn_build(const fm_topo *t, fm_dyn *d, fm_error *err)
{
    memset(d, 0, sizeof *d);
    if (check_topo(t, err))
        return -1;
    dynb b = {0};
    b.t = t;
    b.d = d;
    b.nb = t->nbody;
    b.n = fm_topo_ndof(t);
    int n = b.n, nb1 = t->nbody + 1, n1 = n + 1;
    b.dof = calloc(nb1, sizeof *b.dof);
    b.frame = calloc(nb1, sizeof *b.frame);
    b.E = calloc(nb1, sizeof *b.E);
    b.body = calloc(n1, sizeof *b.body);
    b.D = calloc(n1, sizeof *b.D);
    b.pd = calloc(n1, sizeof *b.pd);
    b.root = calloc(n1, sizeof *b.root);
    b.F = calloc(n1, sizeof *b.F);
    b.W = calloc(n1, sizeof *b.W);
    b.S = calloc(n1, sizeof *b.S);
    b.I = calloc(n1, sizeof *b.I);
    b.hasI = calloc(n1, sizeof *b.hasI);
    b.Ic = calloc(n1, sizeof *b.Ic);
    b.IL = calloc(n1, sizeof *b.IL);
    d->pool = b.x = fm_ex_pool_new();
    d->ndof = n;
    for (int i = 0; i < t->nbody; i++)
        d->nbody += t->body[i].mass != 0 || t->body[i].mass_param >= 0;
    d->nout[FM_MASS] = n * n;
    d->nout[FM_H] = d->nout[FM_F_GRAVITY] = d->nout[FM_F_SPRING] = n;
    d->nout[FM_TCP_POSE] = 12;
    d->nout[FM_J_TCP] = 6 * n;
    d->nout[FM_JDQD_TCP] = 6;
    d->nout[FM_COM] = 3 * d->nbody;
    d->crb_S = calloc(6 * n1, sizeof *d->crb_S);
    d->crb_F = calloc(6 * n1, sizeof *d->crb_F);
    d->crb_parent = calloc(n1, sizeof *d->crb_parent);
    d->crb_arm = calloc(n1, sizeof *d->crb_arm);
    int ok = b.dof && b.frame && b.E && b.body && b.D && b.pd && b.root &&
             b.F && b.W && b.S && b.I && b.hasI && b.Ic && b.IL && b.x &&
             d->crb_S && d->crb_F && d->crb_parent && d->crb_arm;
    for (int k = 0; k < FM_NQUANT && ok; k++) {
        d->out[k] = calloc(d->nout[k] ? d->nout[k] : 1, sizeof(fm_ex));
        ok = d->out[k] != NULL;
    }
    if (!ok) {
        fm_error_set(err, FM_FAIL, "out of memory building the dynamics");
        free_builder(&b);
        fm_dyn_free(d);
        return -1;
    }

    fold_constants(&b);
    if (dyn_kinematics(&b, err) || dyn_inertias(&b, err)) {
        free_builder(&b);
        fm_dyn_free(d);
        return -1;
    }
    dyn_mass(&b);
    dyn_bias(&b);
    dyn_tcp(&b);
    springs(&b);
    free_builder(&b);
    return 0;
}

/* dyn.c: fm_dyn_build, the driver of the formulations.
 *
 * Checks the topology, folds every constant transform (fixed joints,
 * origins, axis alignments) into one per DOF, then runs the stages in
 * pipeline order: kinematics (dyn_kin.c), inertias, M and gravity
 * (dyn_mass.c), h and Jdot*qd (dyn_bias.c), the TCP and COM (dyn_kin.c),
 * the springs (here).
 *
 * Mimic joints.  A mimic joint is a moving joint without a coordinate of
 * its own: its value is theta_j = qm_j q_L + qo_j (dyn_angle).  The
 * formulations run over the moving joints ("DOFs" in the builder, n of
 * them) exactly as without mimics, each with its own frame and motion
 * subspace S_j; only the joint values and rates are those affine
 * functions.  With G the n x nq matrix G[j][qi_j] = qm_j, theta = G q + qo
 * and thetadot = G qd, thetaddot = G qdd (G is constant), so by virtual
 * work the coordinates see M = G^T M_j G, h = G^T h_j(theta, G qd), F_g =
 * G^T F_g,j, J = J_j G, and Jdot qd is the joint-space one: a mimic's
 * column adds to its leader's with the multiplier (dyn_gather), and the
 * recursions (composite inertias, Newton-Euler) stay those of a tree.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "generator/dyn_int.h"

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

// FM_OK if every index, number and axis the formulations rely on is sane,
// else FM_BADINPUT
static int check_topo(const fm_topo *t, fm_error *err)
{
    if (!finite_all(t->gravity, 3) || !finite_all(t->tcp_xyz, 3) ||
        !finite_all(t->tcp_rpy, 3)) {
        fm_error_set(err, FM_BADINPUT, "%s: gravity or TCP pose is not a "
                     "finite number", t->source);
        return FM_BADINPUT;
    }
    for (int i = 0; i < t->nbody; i++) {
        const fm_body *y = &t->body[i];
        if (!finite_all(y->origin_xyz, 3) || !finite_all(y->origin_rpy, 3) ||
            !finite_all(y->axis, 3) || !finite_all(y->com, 3) ||
            !finite_all(y->inertia, 6) || !finite_all(&y->mass, 1) ||
            !finite_all(&y->armature, 1)) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: a value is not a finite number", y->name);
            return FM_BADINPUT;
        }
        if (y->mass < 0) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: negative mass", y->name);
            return FM_BADINPUT;
        }
        if (y->parent < -1 || y->parent >= i) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: its parent must come before it", y->name);
            return FM_BADINPUT;
        }
        if (y->joint != FM_JOINT_FIXED) {
            double n = sqrt(y->axis[0] * y->axis[0] + y->axis[1] * y->axis[1] +
                            y->axis[2] * y->axis[2]);
            if (!(n > 1e-12) || !isfinite(n)) {
                fm_error_at(err, t->source, y->line, y->col,
                            "body %s: joint axis is zero", y->name);
                return FM_BADINPUT;
            }
        }
        if (y->mimic && (y->mimic_of < 0 || y->mimic_of >= t->nbody ||
                         !fm_body_is_dof(&t->body[y->mimic_of]) ||
                         !isfinite(y->mimic_mult) ||
                         !isfinite(y->mimic_off))) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: a mimic joint must follow a DOF", y->name);
            return FM_BADINPUT;
        }
        if (y->mass_param >= t->nparam || y->k_param >= t->nparam ||
            y->d_param >= t->nparam) {
            fm_error_at(err, t->source, y->line, y->col,
                        "body %s: parameter index out of range", y->name);
            return FM_BADINPUT;
        }
    }
    if (t->tcp_body < -1 || t->tcp_body >= t->nbody) {
        fm_error_set(err, FM_BADINPUT, "%s: TCP body %d does not exist",
                     t->source, t->tcp_body);
        return FM_BADINPUT;
    }
    return FM_OK;
}

//---- constant folding ----

// v within 1e-13 of 0 or +-1 snapped to it
static double snap(double v)
{
    if (fabs(v) < 1e-13)
        return 0;
    if (fabs(fabs(v) - 1) < 1e-13)
        return v > 0 ? 1 : -1;
    return v;
}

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
        double al[12], rz[12];
        dc_align(axis, al);
        memset(al + 9, 0, 3 * sizeof *al);
        dc_pose_id(rz);
        rz[0] = rz[4] = snap(cos(b->phi[j]));
        rz[3] = snap(sin(b->phi[j]));
        rz[1] = -rz[3];
        dc_pose_mul(al, rz, al);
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

// entries of a constant rotation that are not exactly 0
static int nonzeros(const double R[9])
{
    int k = 0;
    for (int i = 0; i < 9; i++)
        k += R[i] != 0;
    return k;
}

// DH-like frames: turn each DOF frame about its axis so that the rotation
// to its first child's joint frame, Rz(a) Rx(b) Rz(c), loses its Rz(a);
// then split every D = Dx Rz(gam) whose Dx is a rotation about x
static void choose_frames(dynb *b)
{
    int n = b->n;
    for (int j = 0; j < n; j++)
        b->phi[j] = 0;
    fold_constants(b);
    for (int c = n - 1; c >= 0; c--) { // the first child is the last set
        int j = b->pd[c];
        const double *D = b->D[c];
        if (j >= 0 && hypot(D[2], D[5]) > 1e-9 && nonzeros(D) > 3)
            b->phi[j] = atan2(D[2], -D[5]);
    }
    fold_constants(b);
    for (int j = 0; j < n; j++) {
        const double *D = b->D[j];
        double g = atan2(-D[1], D[0]), cg = snap(cos(g)), sg = snap(sin(g));
        double X[9];
        // X = D Rz(-g)
        for (int r = 0; r < 3; r++) {
            X[3 * r] = D[3 * r] * cg - D[3 * r + 1] * sg;
            X[3 * r + 1] = D[3 * r] * sg + D[3 * r + 1] * cg;
            X[3 * r + 2] = D[3 * r + 2];
        }
        for (int k = 0; k < 9; k++)
            X[k] = snap(X[k]);
        b->split[j] = nonzeros(D) > 3 && // a permutation: keep it
                      X[0] == 1 && X[1] == 0 && X[2] == 0 && X[3] == 0 &&
                      X[6] == 0 && b->pd[j] >= 0 &&
                      b->t->body[b->body[j]].joint == FM_JOINT_REVOLUTE;
        memcpy(b->Dx[j], X, sizeof X);
        b->gam[j] = snap(g) == 0 ? 0 : g;
    }
}

// cos and sin of q_j + gam_j from c = cos q_j, s = sin q_j
void dyn_turn_angle(dynb *b, int j, fm_ex c, fm_ex s, fm_ex *cg, fm_ex *sg)
{
    fm_expool *x = b->x;
    double g = b->gam[j];
    if (g == 0) {
        *cg = c;
        *sg = s;
        return;
    }
    fm_ex kc = dv_k(b, snap(cos(g))), ks = dv_k(b, snap(sin(g)));
    *cg = fm_ex_sub(x, fm_ex_mul(x, kc, c), fm_ex_mul(x, ks, s));
    *sg = fm_ex_add(x, fm_ex_mul(x, ks, c), fm_ex_mul(x, kc, s));
    dv_hint(b, *cg, "Cg%d", j, "");
    dv_hint(b, *sg, "Sg%d", j, "");
}

//---- springs ----

// F_spring = -(k q + d qd) on unactuated DOFs
static void springs(dynb *b)
{
    fm_expool *x = b->x;
    fm_ex *fs = b->d->out[FM_F_SPRING];
    for (int i = 0; i < b->nq; i++)
        fs[i] = dv_k(b, 0);
    for (int j = 0; j < b->n; j++) {
        const fm_body *y = &b->t->body[b->body[j]];
        if (y->actuated || y->mimic)
            continue;
        int i = b->qi[j];
        fm_ex f = dv_k(b, 0);
        if (y->k_param >= 0)
            f = fm_ex_mul(x, fm_ex_var(x, FM_EX_P, y->k_param),
                          fm_ex_var(x, FM_EX_Q, i));
        if (y->d_param >= 0)
            f = fm_ex_add(x, f, fm_ex_mul(x, fm_ex_var(x, FM_EX_P, y->d_param),
                                          fm_ex_var(x, FM_EX_QD, i)));
        fs[i] = fm_ex_neg(x, f);
    }
}

//---- mimic joints ----

fm_ex dyn_angle(dynb *b, int j)
{
    fm_expool *x = b->x;
    fm_ex q = fm_ex_var(x, FM_EX_Q, b->qi[j]);
    if (!b->t->body[b->body[j]].mimic)
        return q;
    fm_ex a = fm_ex_add(x, fm_ex_mul(x, dv_k(b, b->qm[j]), q),
                        dv_k(b, b->qo[j]));
    dv_hint(b, a, "qm%d", j, "");
    return a;
}

fm_ex dyn_rate(dynb *b, int j)
{
    fm_expool *x = b->x;
    fm_ex qd = fm_ex_var(x, FM_EX_QD, b->qi[j]);
    if (!b->t->body[b->body[j]].mimic)
        return qd;
    return fm_ex_mul(x, dv_k(b, b->qm[j]), qd);
}

void dyn_gather(dynb *b, int j, fm_ex v, fm_ex *acc)
{
    fm_expool *x = b->x;
    if (b->qm[j] != 1)
        v = fm_ex_mul(x, dv_k(b, b->qm[j]), v);
    *acc = fm_ex_add(x, *acc, v);
}

// each DOF's coordinate: its own, or its leader's for a mimic
static void coordinates(dynb *b)
{
    const fm_topo *t = b->t;
    for (int j = 0; j < b->n; j++) {
        const fm_body *y = &t->body[b->body[j]];
        b->qi[j] = fm_topo_dof_of_body(t, y->mimic ? y->mimic_of
                                                    : b->body[j]);
        b->qm[j] = y->mimic ? y->mimic_mult : 1;
        b->qo[j] = y->mimic ? y->mimic_off : 0;
        b->mimic |= y->mimic;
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
    free(b->phi);
    free(b->split);
    free(b->Dx);
    free(b->gam);
    free(b->qi);
    free(b->qm);
    free(b->qo);
}

// the pool and the output tables
void fm_dyn_free(fm_dyn *d)
{
    if (!d)
        return;
    fm_ex_pool_free(d->pool);
    for (int k = 0; k < FM_NQUANT; k++)
        free(d->out[k]);
    free(d->inv);
    free(d->fwd);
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
        return FM_BADINPUT;
    dynb b = {0};
    b.t = t;
    b.d = d;
    b.nb = t->nbody;
    for (int i = 0; i < t->nbody; i++)
        b.n += t->body[i].joint != FM_JOINT_FIXED;
    b.nq = fm_topo_ndof(t);
    int n = b.n, nq = b.nq, nb1 = t->nbody + 1, n1 = n + 1;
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
    b.phi = calloc(n1, sizeof *b.phi);
    b.split = calloc(n1, sizeof *b.split);
    b.Dx = calloc(n1, sizeof *b.Dx);
    b.gam = calloc(n1, sizeof *b.gam);
    b.qi = calloc(n1, sizeof *b.qi);
    b.qm = calloc(n1, sizeof *b.qm);
    b.qo = calloc(n1, sizeof *b.qo);
    d->pool = b.x = fm_ex_pool_new();
    d->ndof = nq;
    for (int i = 0; i < t->nbody; i++)
        d->nbody += t->body[i].mass != 0 || t->body[i].mass_param >= 0;
    d->nout[FM_MASS] = nq * nq;
    d->nout[FM_H] = d->nout[FM_F_GRAVITY] = d->nout[FM_F_SPRING] = nq;
    d->nout[FM_TCP_POSE] = 12;
    d->nout[FM_J_TCP] = 6 * nq;
    d->nout[FM_JDQD_TCP] = 6;
    d->nout[FM_COM] = 3 * d->nbody;
    d->crb_S = calloc(6 * n1, sizeof *d->crb_S);
    d->crb_F = calloc(6 * n1, sizeof *d->crb_F);
    d->crb_parent = calloc(n1, sizeof *d->crb_parent);
    d->crb_arm = calloc(n1, sizeof *d->crb_arm);
    int ok = b.dof && b.frame && b.E && b.body && b.D && b.pd && b.root &&
             b.F && b.W && b.S && b.I && b.hasI && b.Ic && b.IL && b.x &&
             d->crb_S && d->crb_F && d->crb_parent && d->crb_arm &&
             b.phi && b.split && b.Dx && b.gam && b.qi && b.qm && b.qo;
    for (int k = 0; k < FM_NQUANT && ok; k++) {
        d->out[k] = calloc(d->nout[k] ? d->nout[k] : 1, sizeof(fm_ex));
        ok = d->out[k] != NULL;
    }
    ok = ok && (d->inv = calloc(nq ? nq : 1, sizeof(fm_ex)));
    if (!ok) {
        fm_error_set(err, FM_FAIL, "out of memory building the dynamics");
        free_builder(&b);
        fm_dyn_free(d);
        return FM_FAIL;
    }

    choose_frames(&b);
    coordinates(&b);
    int rc = FM_OK;
    if (dyn_kinematics(&b, err) || dyn_inertias(&b, err))
        rc = fm_error_code(err);
    if (rc == FM_OK) {
        dyn_mass(&b);
        if (dyn_bias(&b))
            fm_error_set(err, rc = FM_FAIL, "out of memory building h");
    }
    if (rc == FM_OK) {
        dyn_tcp(&b);
        springs(&b);
        // last, so that the other kernels' nodes keep their numbers
        if (dyn_inverse(&b) || dyn_forward(&b))
            fm_error_set(err, rc = FM_FAIL, "out of memory building the "
                         "inverse and forward dynamics");
        // the pool's failure is sticky: one check covers every stage
        if (fm_ex_pool_error(b.x))
            fm_error_set(err, rc = FM_FAIL, "%s: %s", t->source,
                         fm_ex_pool_error(b.x));
    }
    if (rc == FM_OK && b.mimic) { // M is not S_i . F_j per coordinate
        free(d->crb_S);
        free(d->crb_F);
        free(d->crb_parent);
        free(d->crb_arm);
        d->crb_S = d->crb_F = NULL;
        d->crb_parent = NULL;
        d->crb_arm = NULL;
    }
    free_builder(&b);
    if (rc)
        fm_dyn_free(d);
    return rc;
}

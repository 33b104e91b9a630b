/* dyn_mass.c: spatial inertias in the reference frame, composite rigid
 * bodies for M (O(n*depth)), subtree sums for gravity (O(n)).
 *
 * Every mass welded to one DOF frame is lumped into one constant inertia
 * before anything symbolic is built (a parametric mass stays a lump of
 * its own, so that M stays linear in it).  A lump's rotational inertia
 * R J R^T is written as lambda*1 plus at most two rank-one terms from its
 * principal axes: J is constant, so its eigenvectors are too.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "generator/dyn_int.h"
#include "generator/model_int.h"

//---- lumps ----

// R J R^T for a constant symmetric J (xx yy zz xy xz yz): lambda 1 plus
// signed rank-one terms (R u)(R u)^T; the z axis of a DOF frame is free
static int rotated_inertia(dynb *b, const fm_ex R[9], const double J[6],
                           fm_ex out[6])
{
    fm_expool *x = b->x;
    double a[9], e[3];
    double scale = 0;
    for (int i = 0; i < 6; i++)
        scale = fmax(scale, fabs(J[i]));
    for (int i = 0; i < 6; i++)
        out[i] = dv_k(b, 0);
    if (scale == 0)
        return 0;
    if (fm_inertia_principal(J, e, a))
        return -1;
    double tol = 1e-12 * fmax(fabs(e[0]), fabs(e[2]));
    int ez = -1;
    for (int k = 0; k < 3; k++)
        if (fabs(fabs(a[3 * k + 2]) - 1) < 1e-12)
            ez = k;
    double lambda;
    int use[3] = {1, 1, 1};
    if (e[1] - e[0] <= tol && e[2] - e[1] <= tol) {
        lambda = e[1];
        use[0] = use[1] = use[2] = 0;
    } else if (e[1] - e[0] <= tol) {
        lambda = e[0];
        use[0] = use[1] = 0;
    } else if (e[2] - e[1] <= tol) {
        lambda = e[2];
        use[1] = use[2] = 0;
    } else {
        int drop = ez == 0 ? 1 : 0;
        lambda = e[drop];
        use[drop] = 0;
    }
    for (int i = 0; i < 3; i++)
        out[i] = dv_k(b, lambda);
    for (int k = 0; k < 3; k++) {
        if (!use[k])
            continue;
        double mu = e[k] - lambda, r = sqrt(fabs(mu)), u[3];
        for (int i = 0; i < 3; i++) {
            u[i] = r * a[3 * k + i];
            if (fabs(a[3 * k + i]) < 1e-14)
                u[i] = 0; // an exact principal axis stays one
        }
        fm_ex w[3];
        dv_rotc(b, R, u, w);
        static const int pi[6] = {0, 1, 2, 0, 0, 1}, pj[6] = {0, 1, 2, 1, 2, 2};
        for (int i = 0; i < 6; i++) {
            fm_ex ww = fm_ex_mul(x, w[pi[i]], w[pj[i]]);
            out[i] = mu > 0 ? fm_ex_add(x, out[i], ww) : fm_ex_sub(x, out[i], ww);
        }
    }
    return 0;
}

// add the lump (mass m, CoM c and inertia JG about it, in frame coords) to
// the inertia of DOF frame f
static int add_lump(dynb *b, int f, fm_ex m, const double c[3],
                    const double JG[6])
{
    fm_expool *x = b->x;
    const dyn_frame *F = &b->F[f];
    dyn_inertia L;
    fm_ex cr[3];
    dv_rotc(b, F->R, c, cr);
    dv_add(b, F->p, cr, cr);
    dv_scale(b, m, cr, L.h);
    L.m = m;
    if (rotated_inertia(b, F->R, JG, L.I))
        return -1;
    // parallel axes: m (|c|^2 1 - c c^T) = (h.c) 1 - h c^T
    fm_ex hx = fm_ex_mul(x, L.h[0], cr[0]), hy = fm_ex_mul(x, L.h[1], cr[1]),
          hz = fm_ex_mul(x, L.h[2], cr[2]);
    L.I[0] = fm_ex_add(x, L.I[0], fm_ex_add(x, hy, hz));
    L.I[1] = fm_ex_add(x, L.I[1], fm_ex_add(x, hx, hz));
    L.I[2] = fm_ex_add(x, L.I[2], fm_ex_add(x, hx, hy));
    L.I[3] = fm_ex_sub(x, L.I[3], fm_ex_mul(x, L.h[0], cr[1]));
    L.I[4] = fm_ex_sub(x, L.I[4], fm_ex_mul(x, L.h[0], cr[2]));
    L.I[5] = fm_ex_sub(x, L.I[5], fm_ex_mul(x, L.h[1], cr[2]));
    dv_inertia_add(b, &b->I[f], &L, &b->I[f]);
    b->hasI[f] = 1;
    return 0;
}

// a body's CoM and inertia (about the CoM) in the coords of its frame
static void body_in_frame(const double E[12], const fm_body *y, double c[3],
                          double J[6])
{
    double in[9] = {y->inertia[0], y->inertia[3], y->inertia[4],
                    y->inertia[3], y->inertia[1], y->inertia[5],
                    y->inertia[4], y->inertia[5], y->inertia[2]};
    double t[9];
    for (int i = 0; i < 3; i++)
        c[i] = E[9 + i] + E[3 * i] * y->com[0] + E[3 * i + 1] * y->com[1] +
               E[3 * i + 2] * y->com[2];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = E[3 * i] * in[j] + E[3 * i + 1] * in[3 + j] +
                           E[3 * i + 2] * in[6 + j];
    double r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = t[3 * i] * E[3 * j] + t[3 * i + 1] * E[3 * j + 1] +
                           t[3 * i + 2] * E[3 * j + 2];
    J[0] = r[0];
    J[1] = r[4];
    J[2] = r[8];
    J[3] = 0.5 * (r[1] + r[3]);
    J[4] = 0.5 * (r[2] + r[6]);
    J[5] = 0.5 * (r[5] + r[7]);
}

// m (|c|^2 1 - c c^T), the inertia of a point mass about the origin
static void point_inertia(double m, const double c[3], double J[6])
{
    double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    J[0] = m * (cc - c[0] * c[0]);
    J[1] = m * (cc - c[1] * c[1]);
    J[2] = m * (cc - c[2] * c[2]);
    J[3] = -m * c[0] * c[1];
    J[4] = -m * c[0] * c[2];
    J[5] = -m * c[1] * c[2];
}

// per-frame inertias (reference and own coords) and composites
int dyn_inertias(dynb *b, fm_error *err)
{
    const fm_topo *t = b->t;
    fm_expool *x = b->x;
    int n = b->n;
    for (int j = 0; j < n; j++) {
        dv_inertia_zero(b, &b->I[j]);
        dv_inertia_zero(b, &b->IL[j]);
    }

    // lump the constant masses of each frame about the frame's origin
    double *cm = calloc(n + 1, sizeof *cm);
    double(*cmc)[3] = calloc(n + 1, sizeof *cmc);
    double(*cJ)[6] = calloc(n + 1, sizeof *cJ);
    int rc = 0;
    if (!cm || !cmc || !cJ) {
        fm_error_set(err, FM_FAIL, "out of memory lumping inertias");
        rc = -1;
        goto done;
    }
    for (int i = 0; i < t->nbody && !rc; i++) {
        const fm_body *y = &t->body[i];
        int f = b->frame[i];
        if (f < 0 || (y->mass == 0 && y->mass_param < 0))
            continue; // welded to the world, or massless: no dynamics
        double c[3], J[6], P[6];
        body_in_frame(b->E[i], y, c, J);
        if (y->mass_param >= 0) {
            fm_ex m = fm_ex_var(x, FM_EX_P, y->mass_param);
            rc = add_lump(b, f, m, c, J);
            // in its own frame: J + m (|c|^2 1 - c c^T), m c
            dyn_inertia L;
            point_inertia(1, c, P);
            L.m = m;
            for (int k = 0; k < 3; k++)
                L.h[k] = fm_ex_mul(x, m, dv_k(b, c[k]));
            for (int k = 0; k < 6; k++)
                L.I[k] = fm_ex_add(x, dv_k(b, J[k]),
                                   fm_ex_mul(x, m, dv_k(b, P[k])));
            dv_inertia_add(b, &b->IL[f], &L, &b->IL[f]);
            continue;
        }
        point_inertia(y->mass, c, P);
        cm[f] += y->mass;
        for (int k = 0; k < 3; k++)
            cmc[f][k] += y->mass * c[k];
        for (int k = 0; k < 6; k++)
            cJ[f][k] += J[k] + P[k];
    }
    for (int f = 0; f < n && !rc; f++) {
        int any = cm[f] != 0;
        for (int k = 0; k < 6; k++)
            any |= cJ[f][k] != 0;
        if (!any)
            continue;
        double c[3] = {0, 0, 0}, P[6], JG[6];
        if (cm[f] != 0)
            for (int k = 0; k < 3; k++)
                c[k] = cmc[f][k] / cm[f];
        point_inertia(cm[f], c, P);
        for (int k = 0; k < 6; k++)
            JG[k] = cJ[f][k] - P[k];
        rc = add_lump(b, f, dv_k(b, cm[f]), c, JG);
        dyn_inertia L;
        L.m = dv_k(b, cm[f]);
        dv_const(b, cmc[f], L.h);
        for (int k = 0; k < 6; k++)
            L.I[k] = dv_k(b, cJ[f][k]);
        dv_inertia_add(b, &b->IL[f], &L, &b->IL[f]);
    }
    if (rc) {
        fm_error_set(err, FM_FAIL, "%s: eigen-decomposition of an inertia "
                     "failed", t->source);
        goto done;
    }

    // composite inertias, from the tips to the roots
    static const char *const in[10] = {"_m", "_hx", "_hy", "_hz", "_xx",
                                       "_yy", "_zz", "_xy", "_xz", "_yz"};
    for (int j = 0; j < n; j++)
        b->Ic[j] = b->I[j];
    for (int j = n - 1; j >= 0; j--) {
        if (b->pd[j] >= 0)
            dv_inertia_add(b, &b->Ic[b->pd[j]], &b->Ic[j], &b->Ic[b->pd[j]]);
        const dyn_inertia *c = &b->Ic[j];
        fm_ex all[10] = {c->m, c->h[0], c->h[1], c->h[2], c->I[0], c->I[1],
                         c->I[2], c->I[3], c->I[4], c->I[5]};
        for (int k = 0; k < 10; k++)
            dv_hint(b, all[k], "Ic%d", j, in[k]);
    }
done:
    free(cm);
    free(cmc);
    free(cJ);
    return rc;
}

//---- M ----

// M_ab += qm_i qm_j v, and its mirror: G^T M_j G pair by pair (dyn.c)
static void mimic_mass(dynb *b, int i, int j, fm_ex v)
{
    fm_ex *M = b->d->out[FM_MASS];
    int nq = b->nq, qa = b->qi[i], qb = b->qi[j];
    if (b->qm[i] != 1)
        v = fm_ex_mul(b->x, dv_k(b, b->qm[i]), v);
    dyn_gather(b, j, v, &M[qa * nq + qb]);
    if (i != j)
        dyn_gather(b, j, v, &M[qb * nq + qa]);
}

void dyn_mass(dynb *b)
{
    fm_expool *x = b->x;
    int n = b->n;
    fm_ex *M = b->d->out[FM_MASS];
    for (int i = 0; i < b->nq * b->nq; i++)
        M[i] = dv_k(b, 0);
    static const char *const fx[6] = {"_1", "_2", "_3", "_4", "_5", "_6"};
    for (int j = 0; j < n; j++) {
        // F_j = Ic_j S_j, then M_ij = S_i . F_j up the ancestors
        dyn_sv F;
        dv_inertia_mul(b, &b->Ic[j], &b->S[j], &F);
        for (int k = 0; k < 3; k++) {
            dv_hint(b, F.a[k], "F%d", j, fx[k]);
            dv_hint(b, F.l[k], "F%d", j, fx[3 + k]);
        }
        for (int i = j; i >= 0; i = b->pd[i]) {
            if (b->mimic)
                mimic_mass(b, i, j, dv_sdot(b, &b->S[i], &F));
            else
                M[i * n + j] = M[j * n + i] = dv_sdot(b, &b->S[i], &F);
        }
        const fm_body *y = &b->t->body[b->body[j]];
        int jj = b->qi[j] * b->nq + b->qi[j]; // a mimic has no armature
        if (y->actuated && y->armature != 0)
            M[jj] = fm_ex_add(x, M[jj], dv_k(b, y->armature));
        // the same in the structured form that the emitter loops over
        fm_dyn *d = b->d;
        for (int k = 0; k < 3; k++) {
            d->crb_S[6 * j + k] = b->S[j].a[k];
            d->crb_S[6 * j + 3 + k] = b->S[j].l[k];
            d->crb_F[6 * j + k] = F.a[k];
            d->crb_F[6 * j + 3 + k] = F.l[k];
        }
        d->crb_parent[j] = b->pd[j];
        d->crb_arm[j] = y->actuated ? y->armature : 0;
    }

    // gravity: F_j = S_j . [hc x g ; mc g], g in the reference coords
    fm_ex *fg = b->d->out[FM_F_GRAVITY];
    const double *g = b->t->gravity;
    for (int i = 0; b->mimic && i < b->nq; i++)
        fg[i] = dv_k(b, 0);
    for (int j = 0; j < n; j++) {
        int r = b->root[j];
        const double *D = b->D[r];
        double gd[3];
        for (int k = 0; k < 3; k++)
            gd[k] = D[k] * g[0] + D[3 + k] * g[1] + D[6 + k] * g[2];
        fm_ex gr[3];
        dv_const(b, gd, gr);
        if (b->t->body[b->body[r]].joint == FM_JOINT_REVOLUTE) {
            // Rz(q_r)^T gd
            fm_ex q = dyn_angle(b, r);
            fm_ex c = fm_ex_cos(x, q), s = fm_ex_sin(x, q);
            fm_ex g0 = fm_ex_add(x, fm_ex_mul(x, c, gr[0]), fm_ex_mul(x, s, gr[1]));
            fm_ex g1 = fm_ex_sub(x, fm_ex_mul(x, c, gr[1]), fm_ex_mul(x, s, gr[0]));
            gr[0] = g0;
            gr[1] = g1;
            dv_hint3(b, gr, "g%d", r);
        }
        const dyn_inertia *c = &b->Ic[j];
        dyn_sv w;
        dv_cross(b, c->h, gr, w.a);
        dv_scale(b, c->m, gr, w.l);
        if (b->mimic) // F_g = G^T F_g,j
            dyn_gather(b, j, dv_sdot(b, &b->S[j], &w), &fg[b->qi[j]]);
        else
            fg[j] = dv_sdot(b, &b->S[j], &w);
    }
}

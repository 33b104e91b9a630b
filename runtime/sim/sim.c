/* sim.c: the flexible robot under computed torque, cutting, integrated by
 * SUNDIALS' IDA in residual form.
 *
 * State y = [q_f ; v_f] over the free DOFs f (all DOFs, less the actuated
 * ones when they are prescribed).  Residual:
 *   r_q = q_f' - v_f
 *   r_v = (M a)_f + h_f - (F_gravity + F_spring + B u + Q)_f
 * with a = [v_f' ; qdd of the prescribed DOFs].  Q = J_tcp^T W holds the
 * cutting wrench (and a test wrench) of the last accepted step.
 *
 * IDA's Newton matrix is J = dr/dy + cj dr/dy'.  Keeping the terms that
 * make the problem stiff, the springs, dampers and servo gains (K, D: all
 * linear with constant coefficients), and M:
 *   J ~ [ cj I   -I        ]
 *       [ K      cj M + D  ]
 * whose solve reduces by elimination to one SPD system
 *   (cj^2 M + cj D + K) x_q = b_v + (cj M + D) b_q,   x_v = cj x_q - b_q.
 * The linear solver below ("matrix-embedded" in SUNDIALS' terms) factors it
 * with LAPACK's dpotrf when IDA asks for a setup (cj changed, or a
 * convergence failure) and otherwise reuses the factor, so a step costs
 * residuals, two triangular solves per Newton iteration, and no M^-1.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>

#include "base/clock.h"
#include "base/lapack.h"
#include "base/se3.h"
#include "sim/nvec.h"
#include "sim/sim.h"

struct fm_sim {
    fm_sim_cfg c;
    const fm_kernels *k;   /* the plant: flexible, or rigid for checks   */
    int n, na, nf;         /* plant DOFs, actuated, free (in the state)  */
    int *free_dof;         /* nf: plant DOF of state entry i             */
    int *act;              /* na: plant DOF of actuated DOF i            */
    int *pres;             /* n: 1 if the DOF is prescribed              */
    double *q, *v, *a;     /* n: assembled full vectors                  */
    double *M, *tau, *Fs, *G; /* M (n n); M a + h - F_g, forces (n)     */
    double *Q, *Q0, *Q1;   /* n: the applied wrench's generalized force,
                              that of the last two accepted steps        */
    double *Ks, *Ds;       /* n n: -dF_spring/dq, -dF_spring/dqd         */
    double *S, *C, *Df;    /* nf nf: the factor in use, its cj M + D, D   */
    double *Sk[2], *Ck[2]; /* nf nf: two factors (for two values of cj)
                              and their cj M_ff + D_ff                    */
    double *tcp, *J;       /* 12 + 6 n: [TCP pose | J] (tcp_pose_J)    */
    double *work, *tmp;
    /* controller */
    fm_ik ik;
    fm_ctrl ctrl;
    double *qt, *qdt, *qddt, *u, *Mr; /* na (Mr: na na)                  */
    double t_targets;      /* time the targets were computed for          */
    double t_sample;       /* next controller sample (period > 0)         */
    int statics;           /* 1: targets at rest (equilibrium solve)      */
    fm_target x;
    /* IDA */
    SUNContext sun;
    void *ida;
    N_Vector y, yp, atol;
    SUNLinearSolver ls;
    double cj;             /* cj of the factor in use                     */
    double cjk[2];         /* cj of each factor (0: none)                 */
    long usek[2];          /* solves with each factor since it was made   */
    int slot;              /* the factor in use                           */
    /* milling */
    fm_mill *mill;
    double R_pl[9], t_pl[3];
    /* the accepted state */
    double t, wrench[6];
    int engaged;
    fm_sim_stats st;
    /* the gains: cfg's point here, as a checkpoint outlives the caller's
     * arrays */
    double kp[FM_SIM_MAXACT], kd[FM_SIM_MAXACT];
    int at_restart;        /* the last step restarted IDA                */
    fm_sim_stats ida0;     /* IDA's counts up to its last restart        */
    size_t nd;             /* doubles in the buffer that q starts         */
    fm_stock *own_stock;   /* a clone's copy of the workpiece             */
    char ida_msg[512];     /* IDA's last error message                   */
    fm_error *err;         /* where the residual reports a failure       */
};

void fm_sim_cfg_defaults(fm_sim_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->drive = FM_DRIVE_TORQUE;
    c->equilibrium = 1;
    c->rtol = 1e-5;
    c->atol_q = 1e-9;
    c->atol_v = 1e-6;
    c->dt = 1e-5;
}

int fm_sim_ndof(const fm_sim *s) { return s->n; }

void fm_sim_get_stats(const fm_sim *s, fm_sim_stats *st) { *st = s->st; }

//---- targets and control ----

// the IK joint targets at time t (cached: IDA evaluates several residuals
// at one time); nonzero on failure, reported in s->err
static int targets_at(fm_sim *s, double t)
{
    if (t == s->t_targets)
        return 0;
    double t0 = fm_now();
    s->c.target(s->c.target_ctx, t, &s->x);
    if (s->statics) {
        memset(s->x.pd, 0, sizeof s->x.pd);
        memset(s->x.pdd, 0, sizeof s->x.pdd);
        memset(s->x.w, 0, sizeof s->x.w);
        memset(s->x.wd, 0, sizeof s->x.wd);
    }
    int rc = fm_ik_solve(&s->ik, &s->x, t, s->qt, s->qdt, s->qddt, s->err);
    s->st.ik_calls++;
    s->st.secs_ik += fm_now() - t0;
    if (rc != FM_OK)
        return rc;
    s->t_targets = t;
    return 0;
}

// motor torques for the current q, v and targets
static void control(fm_sim *s, double *Mr)
{
    double qa[FM_SIM_MAXACT], qda[FM_SIM_MAXACT]; /* checked in new */
    for (int i = 0; i < s->na; i++) {
        qa[i] = s->q[s->act[i]];
        qda[i] = s->v[s->act[i]];
    }
    fm_ctrl_torque(&s->ctrl, s->qt, s->qdt, s->qddt, qa, qda, s->u, Mr);
}

//---- residual ----

// q, v, a over all plant DOFs from the state and the prescribed targets
static void assemble(fm_sim *s, const double *y, const double *yp)
{
    int nf = s->nf;
    for (int i = 0; i < s->na; i++)
        if (s->pres[s->act[i]]) {
            s->q[s->act[i]] = s->qt[i];
            s->v[s->act[i]] = s->qdt[i];
            s->a[s->act[i]] = s->qddt[i];
        }
    for (int i = 0; i < nf; i++) {
        int d = s->free_dof[i];
        s->q[d] = y[i];
        s->v[d] = y[nf + i];
        s->a[d] = yp ? yp[nf + i] : 0;
    }
}

// r_v = (M a + h - F_gravity - G)_f at the assembled state, G the
// springs, the cut and the motors; M a + h - F_gravity by the generated
// Newton-Euler kernel (O(n): M is formed only for the Newton matrix).
// The dynamics' share of the time goes to secs_dyn
static void dyn_residual(fm_sim *s, double *rv)
{
    int n = s->n;
    double t0 = fm_now();
    const double *p = s->c.param;
    double *tau = s->tau;
    memcpy(tau, s->a, n * sizeof *tau);
    s->k->inverse(s->q, s->v, p, tau, s->work);
    s->k->fn[FM_F_SPRING](s->q, s->v, p, s->Fs, s->work);
    for (int i = 0; i < n; i++)
        s->G[i] = s->Fs[i] + s->Q[i];

    if (s->c.drive == FM_DRIVE_TORQUE) {
        if (s->c.period <= 0)
            control(s, NULL);
        for (int i = 0; i < s->na; i++)
            s->G[s->act[i]] += s->u[i];
    }
    for (int i = 0; i < s->nf; i++) {
        int d = s->free_dof[i];
        rv[i] = tau[d] - s->G[d];
    }
    s->st.secs_dyn += fm_now() - t0;
}

static int residual(sunrealtype t, N_Vector yv, N_Vector ypv, N_Vector rv,
                    void *ud)
{
    fm_sim *s = ud;
    const double *y = N_VGetArrayPointer(yv), *yp = N_VGetArrayPointer(ypv);
    double *r = N_VGetArrayPointer(rv);
    if (targets_at(s, t))
        return -1; // unrecoverable: the target cannot be reached
    // the wrench of the last two accepted steps, interpolated: continuous
    // in time (a held value would jump at every step and fail IDA's error
    // test), one step late (15 us against a 2.7 ms tooth period)
    double w = fmin(1, fmax(0, (t - s->t) / s->c.dt));
    for (int i = 0; i < s->n; i++)
        s->Q[i] = s->Q0[i] + w * (s->Q1[i] - s->Q0[i]);
    assemble(s, y, yp);
    for (int i = 0; i < s->nf; i++)
        r[i] = yp[i] - y[s->nf + i];
    dyn_residual(s, r + s->nf);
    s->st.res_evals++;
    return 0;
}

//---- the structured linear solver ----

// K and D of the Newton matrix over the free DOFs, servo gains included
// when the controller acts continuously (symmetrised: the matrix is only
// Newton's approximation, and must stay SPD for Cholesky)
static void stiff_blocks(fm_sim *s, double *Kf, double *Df)
{
    int n = s->n, nf = s->nf;
    for (int i = 0; i < nf; i++)
        for (int j = 0; j < nf; j++) {
            int a = s->free_dof[i], b = s->free_dof[j];
            Kf[i * nf + j] = s->Ks[a * n + b];
            Df[i * nf + j] = s->Ds[a * n + b];
        }
    if (s->c.drive != FM_DRIVE_TORQUE || s->c.period > 0)
        return;
    control(s, s->Mr);
    int na = s->na;
    // state index of each actuated DOF (all free in torque drive)
    for (int i = 0; i < na; i++)
        for (int j = 0; j < na; j++) {
            int fi = -1, fj = -1;
            for (int f = 0; f < nf; f++) {
                if (s->free_dof[f] == s->act[i])
                    fi = f;
                if (s->free_dof[f] == s->act[j])
                    fj = f;
            }
            double m = s->Mr[i * na + j];
            Kf[fi * nf + fj] += 0.5 * m * (s->c.kp[i] + s->c.kp[j]);
            Df[fi * nf + fj] += 0.5 * m * (s->c.kd[i] + s->c.kd[j]);
        }
}

static SUNLinearSolver_Type ls_type(SUNLinearSolver ls)
{
    (void)ls;
    return SUNLINEARSOLVER_MATRIX_EMBEDDED;
}

// factor cj^2 M + cj D + K at IDA's current state into slot k
static int ls_setup(fm_sim *s, double cj, int k)
{
    double t0 = fm_now(), t;
    N_Vector ycur;
    IDAGetCurrentTime(s->ida, &t);
    IDAGetCurrentY(s->ida, &ycur);
    if (targets_at(s, t))
        return -1;
    assemble(s, N_VGetArrayPointer(ycur), NULL);
    int n = s->n, nf = s->nf, info = 0;
    s->k->fn[FM_MASS](s->q, NULL, s->c.param, s->M, s->work);
    double *Kf = s->tmp;
    s->S = s->Sk[k];
    s->C = s->Ck[k];
    stiff_blocks(s, Kf, s->Df);
    for (int i = 0; i < nf; i++)
        for (int j = 0; j < nf; j++) {
            double m = s->M[s->free_dof[i] * n + s->free_dof[j]];
            double c = cj * m + s->Df[i * nf + j];
            s->C[i * nf + j] = c;
            s->S[i * nf + j] = cj * c + Kf[i * nf + j];
        }
    dpotrf_("L", &nf, s->S, &nf, &info);
    s->cj = s->cjk[k] = info == 0 ? cj : 0;
    s->usek[k] = 0;
    s->slot = k;
    s->st.lsetups++;
    s->st.secs_ls += fm_now() - t0;
    return info == 0 ? 0 : 1; // not SPD: recoverable, IDA cuts the step
}

// Choose the factor for IDA's current cj.  IDA does not call a
// matrix-embedded solver's setup, so this refactors when no factor is
// within a factor 2 of cj (which also follows every step cut after a
// convergence failure) or the one that is has served FM_LS_MAX_USE
// solves (M changes along the path).  Two factors are kept because a step
// that ends short of an accepted time (IDA's tstop) makes cj alternate
// between two values; IDA's own threshold for matrix-based solvers is
// 25%, wider here because a stale matrix costs at most a Newton iteration
// more and a refactorization ten solves.
#define FM_LS_MAX_USE 4000
static int pick_factor(fm_sim *s)
{
    double cj;
    IDAGetCurrentCj(s->ida, &cj);
    for (int k = 0; k < 2; k++)
        if (s->cjk[k] > 0 && cj <= 2 * s->cjk[k] && cj >= 0.5 * s->cjk[k] &&
            s->usek[k] < FM_LS_MAX_USE) {
            s->slot = k;
            s->S = s->Sk[k];
            s->C = s->Ck[k];
            s->cj = s->cjk[k];
            s->usek[k]++;
            return 0;
        }
    // replace the factor not in use
    return ls_setup(s, cj, 1 - s->slot);
}

// x = J^-1 b by the elimination in the header comment
static int ls_solve(SUNLinearSolver ls, SUNMatrix A, N_Vector xv,
                    N_Vector bv, sunrealtype tol)
{
    (void)A, (void)tol;
    fm_sim *s = ls->content;
    int rc = pick_factor(s);
    if (rc)
        return rc; // < 0: the target failed, > 0: not SPD, IDA cuts h
    double t0 = fm_now();
    int nf = s->nf, one = 1;
    const double *b = N_VGetArrayPointer(bv);
    double *x = N_VGetArrayPointer(xv), cj = s->cj;
    double *xq = x, *xv_ = x + nf;
    const double *bq = b, *bvv = b + nf;
    double *r = s->tmp;
    for (int i = 0; i < nf; i++) {
        double acc = bvv[i];
        const double *Ci = s->C + i * nf;
        for (int j = 0; j < nf; j++)
            acc += Ci[j] * bq[j];
        r[i] = acc;
    }
    // L L^T r = rhs: two triangular solves (dpotrs would call dtrsm, whose
    // reference implementation costs twice as much for one right-hand side)
    dtrsv_("L", "N", "N", &nf, s->S, &nf, r, &one);
    dtrsv_("L", "T", "N", &nf, s->S, &nf, r, &one);
    for (int i = 0; i < nf; i++) {
        double bqi = bq[i];
        xq[i] = r[i];
        xv_[i] = cj * r[i] - bqi;
    }
    s->st.lsolves++;
    s->st.secs_ls += fm_now() - t0;
    return 0;
}

static int ls_free(SUNLinearSolver ls)
{
    SUNLinSolFreeEmpty(ls);
    return 0;
}

static SUNLinearSolver ls_new(fm_sim *s)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(s->sun);
    if (!ls)
        return NULL;
    ls->content = s;
    ls->ops->gettype = ls_type;
    ls->ops->solve = ls_solve;
    ls->ops->free = ls_free;
    return ls;
}

//---- the TCP and the cut ----

// TCP pose and Jacobian at the assembled q; the held generalized force
// Q = J^T W of the cutting and test wrenches; the cut itself at accepted
// steps only (cut = 1)
static void tcp_and_wrench(fm_sim *s, int cut)
{
    int n = s->n;
    const double *p = s->c.param;
    s->k->tcp_pose_J(s->q, NULL, p, s->tcp, s->work);
    double W[6];
    memcpy(W, s->c.ext_wrench, sizeof W);
    if (!s->c.eq_wrench && s->statics)
        memset(W, 0, sizeof W);
    memset(s->wrench, 0, sizeof s->wrench);
    s->engaged = 0;
    if (cut && s->mill) {
        double t0 = fm_now();
        // the tool frame: TCP z points out of the flange towards the tip,
        // the mill's tool axis from the tip towards the shank
        double pose[12], d[3], Rtool[9];
        for (int i = 0; i < 3; i++)
            d[i] = s->tcp[i] - s->t_pl[i];
        fm_so3_tapply(s->R_pl, d, pose);
        for (int r = 0; r < 3; r++) {
            Rtool[3 * r + 0] = s->tcp[3 + 3 * r + 0];
            Rtool[3 * r + 1] = -s->tcp[3 + 3 * r + 1];
            Rtool[3 * r + 2] = -s->tcp[3 + 3 * r + 2];
        }
        fm_so3_tmul(s->R_pl, Rtool, pose + 3);
        fm_mill_out mo;
        fm_mill_step(s->mill, pose, s->c.omega * s->t, &mo);
        fm_so3_apply(s->R_pl, mo.force, s->wrench);
        fm_so3_apply(s->R_pl, mo.moment, s->wrench + 3);
        s->engaged = mo.engaged;
        s->st.secs_mill += fm_now() - t0;
    }
    for (int i = 0; i < 6; i++)
        W[i] += s->wrench[i];
    for (int j = 0; j < n; j++) {
        double acc = 0;
        for (int i = 0; i < 6; i++)
            acc += s->J[i * n + j] * W[i];
        s->Q[j] = acc;
    }
}

//---- start ----

// static equilibrium over the free DOFs at t0 (targets at rest): Newton
// with a finite-difference Jacobian of the static residual, a one-off cost
static int equilibrium(fm_sim *s, double *y)
{
    int nf = s->nf, one = 1, info = 0;
    double *r = malloc(sizeof(double) * (2 * nf + nf * nf));
    int *piv = malloc(sizeof(int) * (nf ? nf : 1));
    if (!r || !piv) {
        free(r), free(piv);
        fm_error_set(s->err, FM_FAIL, "out of memory (equilibrium)");
        return FM_FAIL;
    }
    double *r2 = r + nf, *Jm = r2 + nf, res = INFINITY;
    memset(y + nf, 0, nf * sizeof *y);
    int it;
    for (it = 0; it < 30; it++) {
        assemble(s, y, NULL);
        tcp_and_wrench(s, 0);
        dyn_residual(s, r);
        res = 0;
        for (int i = 0; i < nf; i++)
            res = fmax(res, fabs(r[i]));
        for (int j = 0; j < nf; j++) {
            double hj = 1e-7 * fmax(1.0, fabs(y[j])), keep = y[j];
            y[j] = keep + hj;
            assemble(s, y, NULL);
            tcp_and_wrench(s, 0);
            dyn_residual(s, r2);
            y[j] = keep;
            for (int i = 0; i < nf; i++)
                Jm[j * nf + i] = (r2[i] - r[i]) / hj;
        }
        dgetrf_(&nf, &nf, Jm, &nf, piv, &info);
        if (info)
            break;
        dgetrs_("N", &nf, &one, Jm, &nf, piv, r, &nf, &info);
        double step = 0;
        for (int i = 0; i < nf; i++) {
            y[i] -= r[i];
            step = fmax(step, fabs(r[i]));
        }
        if (step < 1e-14)
            break;
    }
    free(r), free(piv);
    assemble(s, y, NULL);
    if (info || it == 30) {
        fm_error_set(s->err, FM_FAIL,
                     "t = %.6f s: no static equilibrium found (residual "
                     "%.3g)", s->c.t0, res);
        return FM_FAIL;
    }
    return FM_OK;
}

// -dF_spring/dq and -dF_spring/dqd as matrices, from unit vectors: the
// springs and dampers are linear, so this is exact
static void spring_matrices(fm_sim *s)
{
    int n = s->n;
    double *e = s->tmp, *f = s->tmp + n;
    memset(e, 0, n * sizeof *e);
    for (int j = 0; j < n; j++) {
        e[j] = 1;
        s->k->fn[FM_F_SPRING](e, s->a, s->c.param, f, s->work);
        for (int i = 0; i < n; i++)
            s->Ks[i * n + j] = -f[i];
        s->k->fn[FM_F_SPRING](s->a, e, s->c.param, f, s->work);
        for (int i = 0; i < n; i++)
            s->Ds[i * n + j] = -f[i];
        e[j] = 0;
    }
}

static void ida_error(int code, const char *module, const char *fn,
                      char *msg, void *ud)
{
    (void)code, (void)module, (void)fn;
    fm_sim *s = ud;
    snprintf(s->ida_msg, sizeof s->ida_msg, "%s", msg);
}

// sizes, index tables and buffers
static int allocate(fm_sim *s)
{
    int n = s->n, na = s->na, nf = s->nf;
    size_t nd = 3 * n + n * n + 6 * n + 2 * n * n + 5 * nf * nf +
                12 + 6 * n + s->k->nwork + (n * n > 2 * n ? n * n : 2 * n) +
                3 * na + na + na * na + 16;
    double *b = calloc(nd, sizeof *b);
    s->nd = nd;
    s->free_dof = calloc(nf + na + n + 1, sizeof(int));
    if (!b || !s->free_dof) {
        free(b);
        return FM_FAIL;
    }
    s->act = s->free_dof + nf;
    s->pres = s->act + na;
    s->q = b, b += n;
    s->v = b, b += n;
    s->a = b, b += n;
    s->M = b, b += n * n;
    s->tau = b, b += n;
    s->Fs = b, b += n;
    s->G = b, b += n;
    s->Q = b, b += n;
    s->Q0 = b, b += n;
    s->Q1 = b, b += n;
    s->Ks = b, b += n * n;
    s->Ds = b, b += n * n;
    s->Sk[0] = s->S = b, b += nf * nf;
    s->Sk[1] = b, b += nf * nf;
    s->Ck[0] = s->C = b, b += nf * nf;
    s->Ck[1] = b, b += nf * nf;
    s->Df = b, b += nf * nf;
    s->tcp = b, b += 12 + 6 * n;
    s->J = s->tcp + 12;
    s->work = b, b += s->k->nwork;
    s->tmp = b, b += (n * n > 2 * n ? n * n : 2 * n);
    s->qt = b, b += na;
    s->qdt = b, b += na;
    s->qddt = b, b += na;
    s->u = b, b += na;
    s->Mr = b;
    return FM_OK;
}

// the plant's DOF tables: which DOF each motor drives, which are free
static void index_tables(fm_sim *s)
{
    const fm_model *m = s->c.model;
    for (int i = 0; i < s->na; i++) {
        s->act[i] = s->c.rigid_plant ? i : m->act_dof[i];
        s->pres[s->act[i]] = s->c.drive == FM_DRIVE_PRESCRIBED;
    }
    int f = 0;
    for (int d = 0; d < s->n; d++)
        if (!s->pres[d])
            s->free_dof[f++] = d;
}

static int check_cfg(const fm_sim_cfg *c, fm_error *err)
{
    const fm_model *m = c->model;
    if (!m || !c->target || !c->param || !c->q_guess) {
        fm_error_set(err, FM_BADINPUT, "simulation: model, parameters, "
                     "target and initial guess are required");
        return FM_BADINPUT;
    }
    if (!m->flex.inverse || !m->rigid.inverse) {
        fm_error_set(err, FM_BADINPUT, "simulation: the model's code has "
                     "no inverse dynamics kernel: regenerate it");
        return FM_BADINPUT;
    }
    if (m->nact < 1 || m->nact > FM_SIM_MAXACT) {
        fm_error_set(err, FM_BADINPUT, "simulation: %d actuated DOFs "
                     "(1 to %d supported)", m->nact, FM_SIM_MAXACT);
        return FM_BADINPUT;
    }
    if (!(c->dt > 0) || !(c->rtol > 0) || !(c->atol_q > 0) ||
        !(c->atol_v > 0) || !(c->period >= 0)) {
        fm_error_set(err, FM_BADINPUT, "simulation: the step, tolerances "
                     "and sample period must be positive (step %g, rtol %g)",
                     c->dt, c->rtol);
        return FM_BADINPUT;
    }
    if (c->drive == FM_DRIVE_TORQUE && (!c->kp || !c->kd)) {
        fm_error_set(err, FM_BADINPUT, "simulation: computed torque needs "
                     "the gains kp and kd");
        return FM_BADINPUT;
    }
    if (c->mill_cfg && !c->stock) {
        fm_error_set(err, FM_BADINPUT, "simulation: milling needs a stock");
        return FM_BADINPUT;
    }
    return FM_OK;
}

/* BDF order 2 at most: A-stable, which the undamped high modes of the
 * springs want, and measured on the TX200 pass against order 5: the same
 * deviation to 6 digits with 8% fewer steps and 44% fewer refactorizations
 * (the order changes of higher orders move cj) */
#define FM_SIM_MAXORD 2

// IDA on s->y, s->yp (set) and s->atol from t0; nonzero on failure
static int ida_start(fm_sim *s, double t0)
{
    // IDA's predictor and error estimates are linear combinations of the
    // history vectors: one pass each (fused) instead of chains of pairwise
    // sums, with lean loops in place of the library's (sim/nvec.h)
    fm_nvec_lean(s->y);
    fm_nvec_lean(s->yp);
    s->ida = IDACreate(s->sun);
    s->ls = ls_new(s);
    const fm_sim_cfg *cfg = &s->c;
    return !s->ida || !s->ls ||
           IDAInit(s->ida, residual, t0, s->y, s->yp) ||
           IDASVtolerances(s->ida, cfg->rtol, s->atol) ||
           IDASetUserData(s->ida, s) ||
           IDASetErrHandlerFn(s->ida, ida_error, s) ||
           IDASetLinearSolver(s->ida, s->ls, NULL) ||
           IDASetMaxStep(s->ida, cfg->dt) ||
           IDASetMaxNumSteps(s->ida, 100000) ||
           IDASetMaxOrd(s->ida, FM_SIM_MAXORD) ||
           // the first step (and the first after a restart) at the full
           // step, not IDA's tiny guess: backward Euler is L-stable, and
           // the guess costs a dozen growing steps, each refactoring
           IDASetInitStep(s->ida, cfg->dt);
}

fm_sim *fm_sim_new(const fm_sim_cfg *cfg, fm_error *err)
{
    if (check_cfg(cfg, err) != FM_OK)
        return NULL;
    fm_sim *s = calloc(1, sizeof *s);
    if (!s) {
        fm_error_set(err, FM_FAIL, "out of memory (simulation)");
        return NULL;
    }
    s->c = *cfg;
    s->err = err;
    if (cfg->drive == FM_DRIVE_TORQUE) {
        memcpy(s->kp, cfg->kp, cfg->model->nact * sizeof *s->kp);
        memcpy(s->kd, cfg->kd, cfg->model->nact * sizeof *s->kd);
        s->c.kp = s->kp, s->c.kd = s->kd;
    }
    s->k = cfg->rigid_plant ? &cfg->model->rigid : &cfg->model->flex;
    s->n = s->k->ndof;
    s->na = cfg->model->nact;
    s->nf = cfg->drive == FM_DRIVE_PRESCRIBED ? s->n - s->na : s->n;
    s->t = cfg->t0;
    s->t_targets = NAN;
    fm_so3_from_rpy(cfg->placement + 3, s->R_pl);
    memcpy(s->t_pl, cfg->placement, sizeof s->t_pl);
    if (allocate(s) != FM_OK) {
        fm_error_set(err, FM_FAIL, "out of memory (simulation)");
        free(s);
        return NULL;
    }
    index_tables(s);
    if (fm_ik_init(&s->ik, cfg->model, &cfg->task, cfg->param, cfg->q_guess,
                   err) != FM_OK)
        goto fail;
    if (cfg->drive == FM_DRIVE_TORQUE &&
        fm_ctrl_init(&s->ctrl, cfg->model, cfg->param, cfg->kp, cfg->kd,
                     err) != FM_OK)
        goto fail;
    if (cfg->mill_cfg) {
        s->mill = fm_mill_new(cfg->mill_cfg, cfg->stock, err);
        if (!s->mill)
            goto fail;
    }
    spring_matrices(s);

    // the start: targets at rest, IK, then the free DOFs
    int nf = s->nf;
    if (SUNContext_Create(NULL, &s->sun))
        goto fail_ida;
    s->y = N_VNew_Serial(2 * nf, s->sun);
    s->yp = N_VNew_Serial(2 * nf, s->sun);
    s->atol = N_VNew_Serial(2 * nf, s->sun);
    if (!s->y || !s->yp || !s->atol)
        goto fail_ida;
    double *y = N_VGetArrayPointer(s->y), *yp = N_VGetArrayPointer(s->yp);
    s->statics = 1;
    if (targets_at(s, cfg->t0))
        goto fail;
    memset(s->q, 0, s->n * sizeof *s->q);
    for (int i = 0; i < s->na; i++)
        s->q[s->act[i]] = s->qt[i];
    for (int i = 0; i < nf; i++)
        y[i] = s->q[s->free_dof[i]];
    if (cfg->drive == FM_DRIVE_TORQUE) { // servo torque of the held pose
        assemble(s, y, NULL);
        control(s, NULL);
    }
    if (cfg->equilibrium && equilibrium(s, y) != FM_OK)
        goto fail;
    s->statics = 0;
    s->t_targets = NAN;
    if (targets_at(s, cfg->t0))
        goto fail;
    // the moving start: velocities of the targets, accelerations from
    // M a = F - h over the free DOFs (one Cholesky, once)
    for (int i = 0; i < nf; i++) {
        int d = s->free_dof[i];
        y[nf + i] = 0;
        for (int j = 0; j < s->na; j++)
            if (s->act[j] == d)
                y[nf + i] = s->qdt[j];
    }
    assemble(s, y, NULL);
    tcp_and_wrench(s, 1);
    memcpy(s->Q0, s->Q, s->n * sizeof *s->Q);
    memcpy(s->Q1, s->Q, s->n * sizeof *s->Q);
    if (cfg->drive == FM_DRIVE_TORQUE)
        control(s, NULL);
    {
        double *r = s->tmp, *Mff = s->S;
        int one = 1, info = 0;
        dyn_residual(s, r); // with a_f = 0: r = (M_fp a_p + h - G)_f
        s->k->fn[FM_MASS](s->q, NULL, cfg->param, s->M, s->work);
        for (int i = 0; i < nf; i++)
            for (int j = 0; j < nf; j++)
                Mff[i * nf + j] = s->M[s->free_dof[i] * s->n +
                                        s->free_dof[j]];
        dpotrf_("L", &nf, Mff, &nf, &info);
        if (info) {
            fm_error_set(err, FM_FAIL, "the mass matrix is not positive "
                         "definite at the start (leading minor %d)", info);
            goto fail;
        }
        dpotrs_("L", &nf, &one, Mff, &nf, r, &nf, &info);
        for (int i = 0; i < nf; i++) {
            yp[i] = y[nf + i];
            yp[nf + i] = -r[i];
        }
    }
    s->t_sample = cfg->t0 + cfg->period;

    double *at = N_VGetArrayPointer(s->atol);
    for (int i = 0; i < nf; i++) {
        at[i] = cfg->atol_q;
        at[nf + i] = cfg->atol_v;
    }
    if (ida_start(s, cfg->t0))
        goto fail_ida;
    s->err = NULL;
    return s;

fail_ida:
    fm_error_set(err, FM_FAIL, "cannot set up the integrator (IDA): %s",
                 s->ida_msg[0] ? s->ida_msg : "out of memory");
fail:
    s->err = NULL;
    fm_sim_free(s);
    return NULL;
}

void fm_sim_free(fm_sim *s)
{
    if (!s)
        return;
    if (s->ida)
        IDAFree(&s->ida);
    if (s->ls)
        SUNLinSolFree(s->ls);
    if (s->y)
        N_VDestroy(s->y);
    if (s->yp)
        N_VDestroy(s->yp);
    if (s->atol)
        N_VDestroy(s->atol);
    if (s->sun)
        SUNContext_Free(&s->sun);
    fm_mill_free(s->mill);
    fm_stock_free(s->own_stock);
    fm_ik_free(&s->ik);
    fm_ctrl_free(&s->ctrl);
    free(s->q);
    free(s->free_dof);
    free(s);
}

//---- stepping ----

void fm_sim_current(fm_sim *s, fm_sim_out *o)
{
    o->t = s->t;
    o->phi = s->c.omega * s->t;
    o->target = s->x;
    memcpy(o->tcp, s->tcp, sizeof o->tcp);
    o->q = s->q;
    o->qd = s->v;
    o->qt = s->qt;
    o->u = s->u;
    memcpy(o->wrench, s->wrench, sizeof o->wrench);
    o->engaged = s->engaged;
}

// IDA's counters since its last (re)start into c
static void ida_counts(fm_sim *s, fm_sim_stats *c)
{
    long v;
    IDAGetNumSteps(s->ida, &v), c->ida_steps += v;
    IDAGetNumNonlinSolvIters(s->ida, &v), c->newton_iters += v;
    IDAGetNumErrTestFails(s->ida, &v), c->err_fails += v;
    IDAGetNumNonlinSolvConvFails(s->ida, &v), c->conv_fails += v;
}

// a fresh start of IDA at the accepted state: order 1, no history, and
// new Newton matrices at the first solve, so that what follows depends on
// the state alone
static int restart(fm_sim *s)
{
    ida_counts(s, &s->ida0);
    s->cjk[0] = s->cjk[1] = 0;
    s->usek[0] = s->usek[1] = 0;
    s->at_restart = 1;
    return IDAReInit(s->ida, s->t, s->y, s->yp);
}

int fm_sim_step(fm_sim *s, fm_sim_out *out, fm_error *err)
{
    double t0 = fm_now(), tend = s->t + s->c.dt, tret = s->t;
    s->err = err;
    s->at_restart = 0;
    s->ida_msg[0] = '\0';
    IDASetStopTime(s->ida, tend);
    int rc = IDASolve(s->ida, tend, &tret, s->y, s->yp, IDA_NORMAL);
    if (rc < 0) {
        if (!err || err->code == FM_OK) {
            double hmin = 0;
            IDAGetCurrentStep(s->ida, &hmin);
            fm_error_set(err, FM_FAIL,
                         "t = %.6f s: the integration failed (%s: %s); "
                         "last step %.3g s, TCP at (%.6g, %.6g, %.6g) m",
                         tret, IDAGetReturnFlagName(rc), s->ida_msg, hmin,
                         s->tcp[0], s->tcp[1], s->tcp[2]);
        }
        s->err = NULL;
        return FM_FAIL;
    }
    // the accepted state: targets (checked), TCP, controller sample, cut
    s->t = tend;
    if (targets_at(s, tend) || fm_ik_check(&s->ik, s->qdt, tend, err)) {
        s->err = NULL;
        return FM_FAIL;
    }
    assemble(s, N_VGetArrayPointer(s->y), N_VGetArrayPointer(s->yp));
    tcp_and_wrench(s, 1);
    memcpy(s->Q0, s->Q1, s->n * sizeof *s->Q);
    memcpy(s->Q1, s->Q, s->n * sizeof *s->Q);
    if (s->c.drive == FM_DRIVE_TORQUE) {
        if (s->c.period <= 0)
            control(s, NULL);
        else if (tend >= s->t_sample - 1e-12 * s->c.period) {
            control(s, NULL);
            s->t_sample += s->c.period;
        }
    }
    s->st.steps++;
    if (s->c.restart_every > 0 && s->st.steps % s->c.restart_every == 0 &&
        restart(s)) {
        fm_error_set(err, FM_FAIL, "t = %.6f s: cannot restart the "
                     "integrator (IDA): %s", s->t, s->ida_msg);
        s->err = NULL;
        return FM_FAIL;
    }
    s->st.secs_total += fm_now() - t0;
    s->err = NULL;
    if (out)
        fm_sim_current(s, out);
    return FM_OK;
}

//---- checkpoints ----

fm_sim *fm_sim_clone(const fm_sim *src, fm_error *err)
{
    if (!src->at_restart) {
        fm_error_set(err, FM_FAIL, "a checkpoint must be taken at a restart "
                     "of the integrator (step %ld is not one)", src->st.steps);
        return NULL;
    }
    fm_sim *s = calloc(1, sizeof *s);
    if (!s) {
        fm_error_set(err, FM_FAIL, "out of memory (checkpoint)");
        return NULL;
    }
    // the scalar state, then the buffers (same sizes, same layout)
    s->c = src->c;
    memcpy(s->kp, src->kp, sizeof s->kp);
    memcpy(s->kd, src->kd, sizeof s->kd);
    if (s->c.drive == FM_DRIVE_TORQUE)
        s->c.kp = s->kp, s->c.kd = s->kd;
    s->k = src->k;
    s->n = src->n, s->na = src->na, s->nf = src->nf;
    s->t_targets = src->t_targets;
    s->t_sample = src->t_sample;
    s->x = src->x;
    memcpy(s->R_pl, src->R_pl, sizeof s->R_pl);
    memcpy(s->t_pl, src->t_pl, sizeof s->t_pl);
    s->t = src->t;
    memcpy(s->wrench, src->wrench, sizeof s->wrench);
    s->engaged = src->engaged;
    s->st = src->st;
    s->ida0 = src->ida0;
    s->at_restart = 1;
    s->slot = src->slot;
    if (allocate(s) != FM_OK) {
        free(s);
        fm_error_set(err, FM_FAIL, "out of memory (checkpoint)");
        return NULL;
    }
    memcpy(s->q, src->q, s->nd * sizeof *s->q);
    memcpy(s->free_dof, src->free_dof,
           (s->nf + s->na + s->n + 1) * sizeof *s->free_dof);
    s->S = s->Sk[s->slot];
    s->C = s->Ck[s->slot];
    const fm_sim_cfg *cfg = &s->c;
    int nf = s->nf;
    if (fm_ik_init(&s->ik, cfg->model, &cfg->task, cfg->param, src->ik.q,
                   err) != FM_OK)
        goto fail;
    fm_ik_copy(&s->ik, &src->ik);
    if (cfg->drive == FM_DRIVE_TORQUE &&
        fm_ctrl_init(&s->ctrl, cfg->model, cfg->param, cfg->kp, cfg->kd,
                     err) != FM_OK)
        goto fail;
    if (src->mill) {
        s->own_stock = fm_stock_copy(fm_sim_stock(src));
        s->c.stock = s->own_stock;
        if (!s->own_stock ||
            !(s->mill = fm_mill_copy(src->mill, s->own_stock, err)))
            goto fail_mem;
    }
    if (SUNContext_Create(NULL, &s->sun))
        goto fail_mem;
    s->y = N_VNew_Serial(2 * nf, s->sun);
    s->yp = N_VNew_Serial(2 * nf, s->sun);
    s->atol = N_VNew_Serial(2 * nf, s->sun);
    if (!s->y || !s->yp || !s->atol)
        goto fail_mem;
    memcpy(N_VGetArrayPointer(s->y), N_VGetArrayPointer(src->y),
           2 * nf * sizeof(double));
    memcpy(N_VGetArrayPointer(s->yp), N_VGetArrayPointer(src->yp),
           2 * nf * sizeof(double));
    memcpy(N_VGetArrayPointer(s->atol), N_VGetArrayPointer(src->atol),
           2 * nf * sizeof(double));
    if (ida_start(s, s->t)) {
        fm_error_set(err, FM_FAIL, "cannot set up the integrator (IDA): %s",
                     s->ida_msg[0] ? s->ida_msg : "out of memory");
        goto fail;
    }
    // as the source after its restart: fresh Newton matrices
    s->cjk[0] = s->cjk[1] = 0;
    s->usek[0] = s->usek[1] = 0;
    return s;
fail_mem:
    if (!err || err->code == FM_OK)
        fm_error_set(err, FM_FAIL, "out of memory (checkpoint)");
fail:
    fm_sim_free(s);
    return NULL;
}

void fm_sim_set_target(fm_sim *s, fm_target_fn fn, void *ctx)
{
    s->c.target = fn;
    s->c.target_ctx = ctx;
}

long fm_sim_steps(const fm_sim *s) { return s->st.steps; }

int fm_sim_at_restart(const fm_sim *s) { return s->at_restart; }

const double *fm_sim_state(const fm_sim *s, int *len)
{
    *len = 2 * s->nf;
    return N_VGetArrayPointer(s->y);
}

fm_stock *fm_sim_stock(const fm_sim *s)
{
    return s->own_stock ? s->own_stock : s->c.stock;
}

void fm_sim_finish(fm_sim *s)
{
    if (s->mill)
        fm_mill_finish(s->mill);
    fm_sim_stats c = s->ida0; // the counts before the last restart
    ida_counts(s, &c);
    s->st.ida_steps = c.ida_steps;
    s->st.newton_iters = c.newton_iters;
    s->st.err_fails = c.err_fails;
    s->st.conv_fails = c.conv_fails;
}

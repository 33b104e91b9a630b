/* bench_integrators.c: which time integrator for the flexible robot, by
 * measurement (issue #7; the results are in docs/integrators.md).
 *
 * The problem: the shipped 40-DOF TX200 with its 6 motors held fixed at
 * the pose "milling" (prescribed, at rest), so the state is the 34
 * flexible DOFs, y = [q_f ; v_f].  It starts undeflected and at rest, so
 * gravity sets the structure swinging (modes 12 Hz to 2.5 kHz, the stiff
 * ones overdamped with d = 1e-3 k); a 200 N force step at the TCP follows
 * at half time, ramped over one output step as runtime/sim interpolates
 * the cutting wrench (or, with -jump, a true jump).  0.2 s are integrated
 * with an output at every degree of spindle rotation at 11250 rpm
 * (1/67500 s = 14.8 us, also the largest step), as the coupled simulation
 * must update the cut at every degree.
 *
 * The methods, all with rtol 1e-5 and atol 1e-9 (q) / 1e-6 (v), and all
 * with the same structured Newton solver (one Cholesky of an n_f x n_f SPD
 * matrix built from M, the diagonal springs K and dampers D, reused while
 * its c = cj or 1/gamma stays within a factor 2):
 *   ida        IDA, BDF order <= 2 (as runtime/sim), residual form
 *              r = [q' - v ; M(q) v' + h - F] by the generated inverse
 *              dynamics (O(n): M is formed only for the Newton matrix);
 *   ida5       the same, order <= 5;
 *   cvode2/5   CVODE BDF (order <= 2 / <= 5) on y' = [v ; M^-1 (F - h)]:
 *              a Cholesky of M in every right-hand side;
 *   dirk4/3    ARKODE ARKStep, fully implicit SDIRK (order 4 / 3), same
 *              explicit form;
 *   imex4/3    ARKODE ARKStep IMEX: springs and dampers implicit with the
 *              mass frozen at t = 0 (a linear implicit part with a constant
 *              Jacobian: one Newton iteration per stage), the rest
 *              explicit;
 *   erk4       ARKODE ERKStep, explicit order 4: no Newton solver, its step
 *              bounded by the stiffness.
 * ARKStep with the mass matrix (M(q) v' = F - h) is not among them: in
 * ARKODE 5.4 a mass matrix may depend on t but not on y (ARKLsMassFn gets
 * t only), and M depends on q.
 * A reference (IDA, order 5, rtol 1e-10, atol 1e-14 / 1e-11) gives the
 * errors; CVODE at the same tolerances checks the reference.
 *
 *   bench_integrators [-r REPS] [-T SECONDS] [-jump] [MODEL.yaml]
 *     (default tx200.yaml under $FM_SOURCE_DIR/models or ./models; 3
 *      repetitions, the fastest is reported; 0.2 s; -jump: the force
 *      jumps on instead of ramping over one output step)
 *
 * Per method: wall and CPU time of the fastest repetition, us per output
 * step, the integrator's right-hand side or residual calls, evaluations of
 * the dynamics (M, h, F: the cost that counts; the IMEX split's implicit
 * part needs none),
 * Cholesky factorizations (of M in right-hand sides, of the Newton matrix),
 * steps, Newton iterations, failed error tests and convergence failures,
 * and the errors against the reference: the largest |q_f - q_ref| over all
 * outputs, and the TCP position error (at the end, and the largest over
 * all outputs).  The machine may be shared: compare CPU with wall.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>

#include "base/clock.h"
#include "base/lapack.h"
#include "bench/build_info.h"
#include "load/load.h"

#define STEP (1.0 / 67500) /* 1 degree at 11250 rpm, s */
#define FORCE_N 200.0      /* TCP force step, N */
#define MAX_USE 4000       /* solves per Newton factor (M changes)  */

//---- the problem ----

// A cached Cholesky factor of S = c^2 M + c D + K.  IDA's Newton matrix
// reduces to it with c = cj, CVODE's and ARKODE's (I - gamma J) with
// c = 1/gamma; two slots, because a step cut short by a stop time makes c
// alternate between two values (runtime/sim does the same).
typedef struct factor {
    double c[2];       /* c of each slot; 0: empty                    */
    long use[2];       /* solves with each slot since it was made     */
    int slot;          /* the slot in use                             */
    double *S[2];      /* nf nf: the lower Cholesky factor            */
    double *M[2];      /* nf nf: the M it was built with (ODE solves) */
    double window;     /* reuse while c is within this factor of c[k] */
    const double *Mfix; /* non-NULL: build with this M, not M(q)      */
} factor;

typedef struct prob {
    const fm_model *m;
    int n, nf;
    int *fdof;           /* nf: model DOF of state entry i             */
    const double *p;     /* the model's default parameters             */
    double *q, *qd;      /* n: full state, actuated DOFs at the pose   */
    double *Mh, *Fg, *Fs, *w; /* kernel outputs and work array         */
    double *K, *D;       /* nf: spring and damper diagonals            */
    double *Qf;          /* nf: J_tcp^T W of the force step            */
    double t_force;      /* the force acts for t > t_force             */
    int jump;            /* 1: it jumps on, 0: it ramps over one step  */
    double *Mf, *g;      /* nf nf: M_ff; nf: (F - h)_f at the last eval */
    double *L;           /* nf nf: Cholesky of M_ff (explicit forms)   */
    double *M0, *L0;     /* nf nf: M_ff at t = 0 and its Cholesky (imex) */
    double *r, *a;       /* nf: scratch                                */
    factor fac;
    long ndyn;           /* evaluations of M, h, F_gravity, F_spring   */
    long nchol_m;        /* Cholesky factorizations of M_ff            */
    long nfact;          /* Cholesky factorizations of the Newton S    */
    long nsolve;         /* Newton linear solves                       */
} prob;

// the full q (and qd) of state y: the flexible entries from y, the
// actuated ones stay at the pose, at rest
static void assemble(prob *P, const double *y)
{
    for (int i = 0; i < P->nf; i++) {
        P->q[P->fdof[i]] = y[i];
        P->qd[P->fdof[i]] = y[P->nf + i];
    }
}

// gather the free block of the full M in P->Mh into out (nf nf)
static void gather_m(const prob *P, double *out)
{
    int n = P->n, nf = P->nf;
    for (int i = 0; i < nf; i++)
        for (int j = 0; j < nf; j++)
            out[i * nf + j] = P->Mh[P->fdof[i] * n + P->fdof[j]];
}

// the share of the force step applied at t: 0 up to t_force, then a
// linear ramp over one output step, as runtime/sim interpolates the
// cutting wrench between accepted steps (a continuous right-hand side);
// with -jump a discontinuous step (on for t > t_force)
static double force_share(const prob *P, double t)
{
    if (t <= P->t_force)
        return 0;
    if (P->jump)
        return 1;
    return fmin(1, (t - P->t_force) / STEP);
}

// the dynamics at (t, y): P->Mf = M_ff and P->g = (F_gravity + F_spring +
// Q - h)_f.  With the motors held (a = 0 on the actuated DOFs) the free
// rows of M a + h = F read M_ff v_f' = g.
static void dynamics(prob *P, double t, const double *y)
{
    const fm_kernels *k = &P->m->flex;
    int n = P->n, nf = P->nf;
    double on = force_share(P, t);
    assemble(P, y);
    k->mass_h(P->q, P->qd, P->p, P->Mh, P->w);
    k->fn[FM_F_GRAVITY](P->q, NULL, P->p, P->Fg, P->w);
    k->fn[FM_F_SPRING](P->q, P->qd, P->p, P->Fs, P->w);
    const double *h = P->Mh + n * n;
    for (int i = 0; i < nf; i++) {
        int fi = P->fdof[i];
        P->g[i] = P->Fg[fi] + P->Fs[fi] - h[fi] + on * P->Qf[i];
    }
    gather_m(P, P->Mf);
    P->ndyn++;
}

// x = A^-1 x with A = L L^T (column-major lower factor): two triangular
// solves (dpotrs goes through dtrsm, which the reference BLAS runs at
// about twice the cost for one right-hand side)
static void chol_solve(int nf, const double *L, double *x)
{
    int one = 1;
    dtrsv_("L", "N", "N", &nf, L, &nf, x, &one);
    dtrsv_("L", "T", "N", &nf, L, &nf, x, &one);
}

// Cholesky of the nf x nf SPD matrix A into L (row-major symmetric is its
// own column-major form); nonzero if A is not SPD
static int chol(int nf, const double *A, double *L)
{
    int info = 0;
    memcpy(L, A, (size_t)nf * nf * sizeof *L);
    dpotrf_("L", &nf, L, &nf, &info);
    return info != 0;
}

// the explicit form: acc = M_ff^-1 g after dynamics(), a fresh Cholesky of
// M_ff each time (M depends on q)
static int accel(prob *P, double *acc)
{
    P->nchol_m++;
    if (chol(P->nf, P->Mf, P->L))
        return 1; // recoverable: the integrator cuts the step
    memcpy(acc, P->g, (size_t)P->nf * sizeof *acc);
    chol_solve(P->nf, P->L, acc);
    return 0;
}

// build slot k of the factor for c at state y
static int factor_build(prob *P, int k, double c, const double *y)
{
    factor *f = &P->fac;
    int nf = P->nf;
    if (f->Mfix) {
        memcpy(f->M[k], f->Mfix, (size_t)nf * nf * sizeof(double));
    } else {
        assemble(P, y);
        P->m->flex.fn[FM_MASS](P->q, NULL, P->p, P->Mh, P->w);
        gather_m(P, f->M[k]);
    }
    double *S = f->S[k];
    for (int i = 0; i < nf * nf; i++)
        S[i] = c * c * f->M[k][i];
    for (int i = 0; i < nf; i++)
        S[i * nf + i] += c * P->D[i] + P->K[i];
    P->nfact++;
    f->slot = k;
    f->use[k] = 0;
    int bad = chol(nf, S, S);
    f->c[k] = bad ? 0 : c;
    return bad;
}

// Choose the factor for c: a slot within the reuse window that has not
// served MAX_USE solves, else rebuild the slot not in use at state y.  A
// stale c only costs Newton iterations (the residual is exact); a rebuild
// costs an M and a Cholesky, about ten solves.
static int factor_pick(prob *P, double c, const double *y)
{
    factor *f = &P->fac;
    for (int k = 0; k < 2; k++)
        if (f->c[k] > 0 && c <= f->window * f->c[k] &&
            c >= f->c[k] / f->window && f->use[k] < MAX_USE) {
            f->slot = k;
            f->use[k]++;
            return 0;
        }
    return factor_build(P, 1 - f->slot, c, y);
}

// IDA's Newton system [cj I, -I ; K, cj M + D] x = b, by elimination:
// (cj^2 M + cj D + K) x_q = b_v + (cj M + D) b_q, x_v = cj x_q - b_q,
// with the cj of the factor used (a consistent, slightly stale matrix)
static int solve_dae(prob *P, double cj, const double *y, double *x,
                     const double *b)
{
    int rc = factor_pick(P, cj, y), nf = P->nf;
    if (rc)
        return rc;
    const factor *f = &P->fac;
    int k = f->slot;
    double c = f->c[k], *r = P->r;
    const double *bq = b, *bv = b + nf, *M = f->M[k];
    for (int i = 0; i < nf; i++) {
        double acc = 0;
        for (int j = 0; j < nf; j++)
            acc += M[i * nf + j] * bq[j];
        r[i] = bv[i] + c * acc + P->D[i] * bq[i];
    }
    chol_solve(nf, f->S[k], r);
    for (int i = 0; i < nf; i++) {
        double bqi = bq[i];
        x[i] = r[i];
        x[nf + i] = c * r[i] - bqi;
    }
    P->nsolve++;
    return 0;
}

// The ODE solvers' Newton system (I - gamma J) x = b with
// J ~ [0, I ; -M^-1 K, -M^-1 D]: x_q = b_q + gamma x_v and
// (M + gamma D + gamma^2 K) x_v = M b_v - gamma K b_q, i.e. with c = 1/gamma
// (c^2 M + c D + K) x_v = c^2 M b_v - c K b_q: the same factor as IDA's.
static int solve_ode(prob *P, double gamma, const double *y, double *x,
                     const double *b)
{
    int rc = factor_pick(P, 1 / gamma, y), nf = P->nf;
    if (rc)
        return rc;
    const factor *f = &P->fac;
    int k = f->slot;
    double c = f->c[k], *r = P->r;
    const double *bq = b, *bv = b + nf, *M = f->M[k];
    for (int i = 0; i < nf; i++) {
        double acc = 0;
        for (int j = 0; j < nf; j++)
            acc += M[i * nf + j] * bv[j];
        r[i] = c * c * acc - c * P->K[i] * bq[i];
    }
    chol_solve(nf, f->S[k], r);
    for (int i = 0; i < nf; i++) {
        double ri = r[i];
        x[i] = bq[i] + ri / c;
        x[nf + i] = ri;
    }
    P->nsolve++;
    return 0;
}

static double *dalloc(size_t n) { return calloc(n ? n : 1, sizeof(double)); }

// -dF_spring/dq and -dF_spring/dqd on the free DOFs, probed (F_spring is
// linear and diagonal: -(k q + d qd) on the unactuated DOFs)
static void spring_diag(prob *P)
{
    int n = P->n;
    double *e = dalloc(n), *z = dalloc(n), *f = dalloc(n);
    for (int i = 0; i < P->nf; i++) {
        int fi = P->fdof[i];
        e[fi] = 1;
        P->m->flex.fn[FM_F_SPRING](e, z, P->p, f, P->w);
        P->K[i] = -f[fi];
        P->m->flex.fn[FM_F_SPRING](z, e, P->p, f, P->w);
        P->D[i] = -f[fi];
        e[fi] = 0;
    }
    free(e), free(z), free(f);
}

static int prob_init(prob *P, const fm_model *m)
{
    memset(P, 0, sizeof *P);
    int n = m->ndof, nf = m->ndof - m->nact, pose = fm_model_pose(m, "milling");
    if (pose < 0 || !m->flex.mass_h) {
        fprintf(stderr, "%s: no pose \"milling\" or no fused M|h kernel\n",
                m->name);
        return 1;
    }
    P->m = m, P->n = n, P->nf = nf, P->p = m->param_default;
    P->fdof = calloc(nf, sizeof *P->fdof);
    P->q = dalloc(n), P->qd = dalloc(n);
    P->Mh = dalloc((size_t)n * n + n), P->Fg = dalloc(n), P->Fs = dalloc(n);
    P->w = dalloc(m->flex.nwork + 1);
    P->K = dalloc(nf), P->D = dalloc(nf), P->Qf = dalloc(nf);
    P->Mf = dalloc((size_t)nf * nf), P->g = dalloc(nf);
    P->L = dalloc((size_t)nf * nf), P->L0 = dalloc((size_t)nf * nf);
    P->M0 = dalloc((size_t)nf * nf);
    P->r = dalloc(nf), P->a = dalloc(nf);
    for (int k = 0; k < 2; k++)
        P->fac.S[k] = dalloc((size_t)nf * nf),
        P->fac.M[k] = dalloc((size_t)nf * nf);
    if (!P->fdof || !P->fac.M[1]) // the last allocation
        return 1;
    for (int i = 0, j = 0; i < n; i++)
        if (!m->dof_actuated[i])
            P->fdof[j++] = i;
    for (int i = 0; i < m->nact; i++)
        P->q[m->act_dof[i]] = m->pose_q[pose * m->nact + i];
    spring_diag(P);
    // the force step's generalized force, J_tcp^T [F ; 0] at the
    // undeflected pose (a dead load: the deflections are micrometres)
    double *J = dalloc(6 * (size_t)n), W[6] = {FORCE_N, 0, 0, 0, 0, 0};
    m->flex.fn[FM_J_TCP](P->q, NULL, P->p, J, P->w);
    for (int i = 0; i < nf; i++)
        for (int r = 0; r < 6; r++)
            P->Qf[i] += J[r * n + P->fdof[i]] * W[r];
    free(J);
    // M_ff at the start, for the frozen-mass IMEX split
    double *y0 = dalloc(2 * (size_t)nf);
    dynamics(P, 0, y0);
    memcpy(P->M0, P->Mf, (size_t)nf * nf * sizeof *P->M0);
    int bad = chol(nf, P->Mf, P->L0);
    free(y0);
    return bad;
}

static void prob_reset_counts(prob *P)
{
    P->ndyn = P->nchol_m = P->nfact = P->nsolve = 0;
    memset(P->fac.c, 0, sizeof P->fac.c);
    memset(P->fac.use, 0, sizeof P->fac.use);
    P->fac.slot = 0;
}

static void prob_free(prob *P)
{
    free(P->fdof), free(P->q), free(P->qd), free(P->Mh), free(P->Fg);
    free(P->Fs), free(P->w), free(P->K), free(P->D), free(P->Qf);
    free(P->Mf), free(P->g), free(P->L), free(P->M0), free(P->L0);
    free(P->r);
    free(P->a);
    for (int k = 0; k < 2; k++)
        free(P->fac.S[k]), free(P->fac.M[k]);
}

//---- the methods ----

enum kind { K_IDA, K_CVODE, K_DIRK, K_IMEX, K_ERK };

typedef struct method {
    const char *name;
    enum kind kind;
    int order;           /* max BDF order, or RK order               */
    double rtol, atol_q, atol_v;
} method;

// what one run gives
typedef struct result {
    int failed;          /* the solver's return code, 0 if it finished */
    double t_end;        /* the last time reached                     */
    double wall, cpu;    /* s                                         */
    long steps, newton, etf, ncf, nres, ndyn, nchol_m, nfact, nsolve;
    long nord[6];        /* BDF: outputs whose last step had order i   */
    double *traj;        /* (nout + 1) nf: q_f at every output         */
    double eq, etcp_end, etcp_max; /* errors against the reference     */
} result;

typedef struct run {
    prob *P;
    const method *me;
    SUNContext sun;
    void *mem;
    N_Vector y, yp, atol;
    SUNLinearSolver ls;
} run;

static SUNLinearSolver_Type ls_type(SUNLinearSolver ls)
{
    (void)ls;
    return SUNLINEARSOLVER_MATRIX_EMBEDDED;
}

// the one matrix-embedded linear solver: it asks the integrator for its
// c (cj or gamma) and current state, and solves with the cached factor.
// The integrators never call a matrix-embedded solver's setup, so the
// solve decides when to refactor (factor_pick).
static int ls_solve(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b,
                    sunrealtype tol)
{
    (void)A, (void)tol;
    run *R = ls->content;
    double *xd = N_VGetArrayPointer(x), *bd = N_VGetArrayPointer(b);
    double t, cj, gamma, rl1;
    N_Vector yc, ypred, fn, zn1, sdata;
    void *ud;
    switch (R->me->kind) {
    case K_IDA:
        IDAGetCurrentCj(R->mem, &cj);
        IDAGetCurrentY(R->mem, &yc);
        return solve_dae(R->P, cj, N_VGetArrayPointer(yc), xd, bd);
    case K_CVODE:
        CVodeGetNonlinearSystemData(R->mem, &t, &ypred, &yc, &fn, &gamma,
                                    &rl1, &zn1, &ud);
        return solve_ode(R->P, gamma, N_VGetArrayPointer(ypred), xd, bd);
    default: // ARKStep
        ARKStepGetNonlinearSystemData(R->mem, &t, &ypred, &yc, &fn, &gamma,
                                      &sdata, &ud);
        return solve_ode(R->P, gamma, N_VGetArrayPointer(ypred), xd, bd);
    }
}

static int ls_free(SUNLinearSolver ls)
{
    SUNLinSolFreeEmpty(ls);
    return 0;
}

static SUNLinearSolver ls_new(run *R)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(R->sun);
    if (!ls)
        return NULL;
    ls->content = R;
    ls->ops->gettype = ls_type;
    ls->ops->solve = ls_solve;
    ls->ops->free = ls_free;
    return ls;
}

// IDA: r = [q' - v ; (M a + h - F_gravity - F_spring - Q)_f] with a =
// [v_f' ; 0 on the held motors]: the inverse dynamics kernel, O(n), as
// runtime/sim (M is formed only for the Newton matrix)
static int ida_res(sunrealtype t, N_Vector yv, N_Vector ypv, N_Vector rv,
                   void *ud)
{
    run *R = ud;
    prob *P = R->P;
    const fm_kernels *k = &P->m->flex;
    int nf = P->nf;
    const double *y = N_VGetArrayPointer(yv), *yp = N_VGetArrayPointer(ypv);
    // tau in the F_gravity buffer, which the residual form does not need
    double *r = N_VGetArrayPointer(rv), *tau = P->Fg, on = force_share(P, t);
    assemble(P, y);
    memset(tau, 0, (size_t)P->n * sizeof *tau);
    for (int i = 0; i < nf; i++)
        tau[P->fdof[i]] = yp[nf + i];
    k->inverse(P->q, P->qd, P->p, tau, P->w);
    k->fn[FM_F_SPRING](P->q, P->qd, P->p, P->Fs, P->w);
    P->ndyn++;
    for (int i = 0; i < nf; i++) {
        int fi = P->fdof[i];
        r[i] = yp[i] - y[nf + i];
        r[nf + i] = tau[fi] - P->Fs[fi] - on * P->Qf[i];
    }
    return 0;
}

// the explicit form y' = [v ; M_ff^-1 g] (CVODE, DIRK, ERK)
static int ode_rhs(sunrealtype t, N_Vector yv, N_Vector ydv, void *ud)
{
    run *R = ud;
    prob *P = R->P;
    int nf = P->nf;
    const double *y = N_VGetArrayPointer(yv);
    double *yd = N_VGetArrayPointer(ydv);
    dynamics(P, t, y);
    memcpy(yd, y + nf, (size_t)nf * sizeof *yd);
    return accel(P, yd + nf);
}

// the IMEX split's implicit part: springs and dampers with the mass at
// t = 0, [v ; M0^-1 (-K q - D v)], linear with a constant Jacobian
static void spring_acc(const prob *P, const double *y, double *acc)
{
    int nf = P->nf;
    for (int i = 0; i < nf; i++)
        acc[i] = -P->K[i] * y[i] - P->D[i] * y[nf + i];
    chol_solve(nf, P->L0, acc);
}

static int imex_fi(sunrealtype t, N_Vector yv, N_Vector ydv, void *ud)
{
    (void)t;
    run *R = ud;
    const double *y = N_VGetArrayPointer(yv);
    double *yd = N_VGetArrayPointer(ydv);
    int nf = R->P->nf;
    memcpy(yd, y + nf, (size_t)nf * sizeof *yd);
    spring_acc(R->P, y, yd + nf);
    return 0;
}

// the explicit part: the rest, [0 ; M(q)^-1 g - M0^-1 (-K q - D v)]
// (its stiffness is that of gravity and of M(q) - M0, small)
static int imex_fe(sunrealtype t, N_Vector yv, N_Vector ydv, void *ud)
{
    run *R = ud;
    prob *P = R->P;
    int nf = P->nf;
    const double *y = N_VGetArrayPointer(yv);
    double *yd = N_VGetArrayPointer(ydv);
    dynamics(P, t, y);
    if (accel(P, yd + nf))
        return 1;
    spring_acc(P, y, P->a);
    for (int i = 0; i < nf; i++) {
        yd[i] = 0;
        yd[nf + i] -= P->a[i];
    }
    return 0;
}

// the consistent start for IDA: q' = v = 0, v' = M^-1 g
static void start_state(run *R)
{
    prob *P = R->P;
    int nf = P->nf;
    double *y = N_VGetArrayPointer(R->y), *yp = N_VGetArrayPointer(R->yp);
    memset(y, 0, 2 * (size_t)nf * sizeof *y);
    memset(yp, 0, 2 * (size_t)nf * sizeof *yp);
    dynamics(P, 0, y);
    accel(P, yp + nf);
}

// create the integrator of R->me on R->y from t = 0; nonzero on failure
static int run_create(run *R)
{
    const method *me = R->me;
    prob *P = R->P;
    int nf = P->nf;
    P->fac.window = me->kind == K_IMEX ? 1 + 1e-9 : 2;
    P->fac.Mfix = NULL;
    // the IMEX implicit part is linear (ARKStepSetLinear: one Newton
    // iteration per stage), so its solve must be exact: the frozen M0,
    // and a new factor whenever gamma changes
    if (me->kind == K_IMEX)
        P->fac.Mfix = P->M0;
    double *at = N_VGetArrayPointer(R->atol);
    for (int i = 0; i < nf; i++)
        at[i] = me->atol_q, at[nf + i] = me->atol_v;
    int bad = 1;
    switch (me->kind) {
    case K_IDA:
        R->mem = IDACreate(R->sun);
        bad = !R->mem || IDAInit(R->mem, ida_res, 0, R->y, R->yp) ||
              IDASVtolerances(R->mem, me->rtol, R->atol) ||
              IDASetUserData(R->mem, R) ||
              IDASetLinearSolver(R->mem, R->ls, NULL) ||
              IDASetMaxStep(R->mem, STEP) || IDASetMaxOrd(R->mem, me->order) ||
              IDASetMaxNumSteps(R->mem, 100000) ||
              IDASetInitStep(R->mem, STEP);
        break;
    case K_CVODE:
        R->mem = CVodeCreate(CV_BDF, R->sun);
        bad = !R->mem || CVodeInit(R->mem, ode_rhs, 0, R->y) ||
              CVodeSVtolerances(R->mem, me->rtol, R->atol) ||
              CVodeSetUserData(R->mem, R) ||
              CVodeSetLinearSolver(R->mem, R->ls, NULL) ||
              CVodeSetMaxStep(R->mem, STEP) ||
              CVodeSetMaxOrd(R->mem, me->order) ||
              CVodeSetMaxNumSteps(R->mem, 100000) ||
              CVodeSetInitStep(R->mem, STEP);
        break;
    case K_DIRK:
    case K_IMEX:
        R->mem = me->kind == K_DIRK
                     ? ARKStepCreate(NULL, ode_rhs, 0, R->y, R->sun)
                     : ARKStepCreate(imex_fe, imex_fi, 0, R->y, R->sun);
        bad = !R->mem || ARKStepSVtolerances(R->mem, me->rtol, R->atol) ||
              ARKStepSetUserData(R->mem, R) ||
              ARKStepSetLinearSolver(R->mem, R->ls, NULL) ||
              ARKStepSetOrder(R->mem, me->order) ||
              ARKStepSetMaxStep(R->mem, STEP) ||
              ARKStepSetMaxNumSteps(R->mem, 100000) ||
              ARKStepSetInitStep(R->mem, STEP) ||
              (me->kind == K_IMEX && ARKStepSetLinear(R->mem, 0));
        break;
    case K_ERK:
        R->mem = ERKStepCreate(ode_rhs, 0, R->y, R->sun);
        bad = !R->mem || ERKStepSVtolerances(R->mem, me->rtol, R->atol) ||
              ERKStepSetUserData(R->mem, R) ||
              ERKStepSetOrder(R->mem, me->order) ||
              ERKStepSetMaxStep(R->mem, STEP) ||
              ERKStepSetMaxNumSteps(R->mem, 100000);
        break;
    }
    return bad;
}

// advance to exactly tout (a stop time: every output is a step end, as in
// runtime/sim); the solver's return code, negative on failure
static int run_to(run *R, double tout)
{
    double t;
    switch (R->me->kind) {
    case K_IDA:
        IDASetStopTime(R->mem, tout);
        return IDASolve(R->mem, tout, &t, R->y, R->yp, IDA_NORMAL);
    case K_CVODE:
        CVodeSetStopTime(R->mem, tout);
        return CVode(R->mem, tout, R->y, &t, CV_NORMAL);
    case K_DIRK:
    case K_IMEX:
        ARKStepSetStopTime(R->mem, tout);
        return ARKStepEvolve(R->mem, tout, R->y, &t, ARK_NORMAL);
    case K_ERK:
        ERKStepSetStopTime(R->mem, tout);
        return ERKStepEvolve(R->mem, tout, R->y, &t, ARK_NORMAL);
    }
    return -1;
}

// the BDF order of the last step (IDA, CVODE): with the step held at its
// bound the order choice no longer matters to the step size, and an
// order-1 step (backward Euler) damps the lightly damped modes
static void count_order(run *R, result *res)
{
    int q = 0;
    if (R->me->kind == K_IDA)
        IDAGetLastOrder(R->mem, &q);
    else if (R->me->kind == K_CVODE)
        CVodeGetLastOrder(R->mem, &q);
    if (q > 0 && q < 6)
        res->nord[q]++;
}

static void run_stats(run *R, result *res)
{
    void *m = R->mem;
    long nfe = 0, nfi = 0;
    switch (R->me->kind) {
    case K_IDA:
        IDAGetNumSteps(m, &res->steps);
        IDAGetNumNonlinSolvIters(m, &res->newton);
        IDAGetNumErrTestFails(m, &res->etf);
        IDAGetNumNonlinSolvConvFails(m, &res->ncf);
        IDAGetNumResEvals(m, &res->nres);
        break;
    case K_CVODE:
        CVodeGetNumSteps(m, &res->steps);
        CVodeGetNumNonlinSolvIters(m, &res->newton);
        CVodeGetNumErrTestFails(m, &res->etf);
        CVodeGetNumNonlinSolvConvFails(m, &res->ncf);
        CVodeGetNumRhsEvals(m, &res->nres);
        break;
    case K_DIRK:
    case K_IMEX:
        ARKStepGetNumSteps(m, &res->steps);
        ARKStepGetNumNonlinSolvIters(m, &res->newton);
        ARKStepGetNumErrTestFails(m, &res->etf);
        ARKStepGetNumNonlinSolvConvFails(m, &res->ncf);
        ARKStepGetNumRhsEvals(m, &nfe, &nfi);
        res->nres = nfe + nfi;
        break;
    case K_ERK:
        ERKStepGetNumSteps(m, &res->steps);
        ERKStepGetNumErrTestFails(m, &res->etf);
        ERKStepGetNumRhsEvals(m, &res->nres);
        break;
    }
    const prob *P = R->P;
    res->ndyn = P->ndyn, res->nchol_m = P->nchol_m;
    res->nfact = P->nfact, res->nsolve = P->nsolve;
}

static void run_free(run *R)
{
    switch (R->me->kind) {
    case K_IDA: IDAFree(&R->mem); break;
    case K_CVODE: CVodeFree(&R->mem); break;
    case K_DIRK:
    case K_IMEX: ARKStepFree(&R->mem); break;
    case K_ERK: ERKStepFree(&R->mem); break;
    }
    SUNLinSolFree(R->ls);
    N_VDestroy(R->y), N_VDestroy(R->yp), N_VDestroy(R->atol);
    SUNContext_Free(&R->sun);
}

// one integration of nout outputs; the trajectory into res->traj
// ((nout + 1) nf, allocated by the caller)
static void integrate(prob *P, const method *me, long nout, result *res)
{
    int nf = P->nf;
    run R = {P, me, NULL, NULL, NULL, NULL, NULL, NULL};
    double *traj = res->traj;
    memset(res, 0, sizeof *res);
    res->traj = traj;
    prob_reset_counts(P);
    double t0 = fm_now();
    clock_t c0 = clock();
    if (SUNContext_Create(NULL, &R.sun) ||
        !(R.y = N_VNew_Serial(2 * nf, R.sun)) ||
        !(R.yp = N_VNew_Serial(2 * nf, R.sun)) ||
        !(R.atol = N_VNew_Serial(2 * nf, R.sun)) || !(R.ls = ls_new(&R))) {
        res->failed = -100;
        return;
    }
    start_state(&R);
    if (run_create(&R)) {
        res->failed = -101;
    } else {
        const double *y = N_VGetArrayPointer(R.y);
        memcpy(traj, y, (size_t)nf * sizeof *traj);
        for (long k = 1; k <= nout; k++) {
            int rc = run_to(&R, k * STEP);
            if (rc < 0) {
                res->failed = rc;
                break;
            }
            res->t_end = k * STEP;
            count_order(&R, res);
            memcpy(traj + k * nf, y, (size_t)nf * sizeof *traj);
        }
    }
    res->cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    res->wall = fm_now() - t0;
    run_stats(&R, res);
    run_free(&R);
}

//---- errors against the reference ----

static void tcp_at(prob *P, const double *qf, double out[12])
{
    for (int i = 0; i < P->nf; i++)
        P->q[P->fdof[i]] = qf[i];
    P->m->flex.fn[FM_TCP_POSE](P->q, NULL, P->p, out, P->w);
}

// the largest |q_f - q_ref| and TCP position error over the outputs both
// reached, and the TCP position error at the last output
static void compare(prob *P, long nout, result *res, const result *ref)
{
    int nf = P->nf;
    long last = (long)llround(res->t_end / STEP);
    double eq = 0, et = 0, e = 0, a[12], b[12];
    for (long k = 0; k <= last && k <= nout; k++) {
        const double *x = res->traj + k * nf, *xr = ref->traj + k * nf;
        for (int i = 0; i < nf; i++)
            eq = fmax(eq, fabs(x[i] - xr[i]));
        tcp_at(P, x, a);
        tcp_at(P, xr, b);
        e = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                 (a[2] - b[2]) * (a[2] - b[2]));
        et = fmax(et, e);
    }
    res->eq = eq, res->etcp_max = et, res->etcp_end = e;
}

//---- the machine ----

static void print_load(const char *when)
{
    FILE *f = fopen("/proc/loadavg", "r");
    char buf[128] = "?";
    if (f) {
        if (!fgets(buf, sizeof buf, f))
            strcpy(buf, "?\n");
        fclose(f);
    }
    printf("load average %s: %s", when, buf);
}

// which LAPACK the dynamic linker bound (reference or OpenBLAS)
static void print_lapack(void)
{
    FILE *f = fopen("/proc/self/maps", "r");
    char line[1024], seen[1024] = "";
    while (f && fgets(line, sizeof line, f)) {
        char *p = strchr(line, '/');
        if (p)
            p[strcspn(p, "\n")] = 0;
        if (p && strstr(p, "liblapack") && strcmp(seen, p)) {
            printf("LAPACK: %s\n", p);
            snprintf(seen, sizeof seen, "%s", p);
        }
    }
    if (f)
        fclose(f);
}

//---- unit costs ----

// the building blocks' cost at the start state, best of 5 batches: one
// evaluation of the dynamics, one Cholesky and solve with M (what the
// explicit form adds to every right-hand side), one Newton solve with a
// cached factor, one Newton factorization
static void unit_costs(prob *P)
{
    enum { N = 2000 };
    int nf = P->nf;
    double *y = dalloc(2 * (size_t)nf), *x = dalloc(2 * (size_t)nf), best[4];
    double *b = dalloc(2 * (size_t)nf);
    for (int i = 0; i < 2 * nf; i++)
        b[i] = 1e-3 * (i + 1);
    for (int u = 0; u < 4; u++)
        best[u] = INFINITY;
    prob_reset_counts(P);
    P->fac.window = 2, P->fac.Mfix = NULL;
    factor_build(P, 0, 1 / STEP, y);
    for (int rep = 0; rep < 5; rep++) {
        double t0 = fm_now();
        for (int k = 0; k < N; k++)
            dynamics(P, 0, y);
        double t1 = fm_now();
        for (int k = 0; k < N; k++)
            accel(P, x);
        double t2 = fm_now();
        for (int k = 0; k < N; k++)
            solve_dae(P, 1 / STEP, y, x, b);
        double t3 = fm_now();
        for (int k = 0; k < N; k++)
            factor_build(P, 0, 1 / STEP, y);
        double t4 = fm_now();
        best[0] = fmin(best[0], (t1 - t0) / N);
        best[1] = fmin(best[1], (t2 - t1) / N);
        best[2] = fmin(best[2], (t3 - t2) / N);
        best[3] = fmin(best[3], (t4 - t3) / N);
    }
    printf("unit costs: dynamics (M|h, F_gravity, F_spring) %.2f us; "
           "Cholesky + solve of M_ff %.2f us; Newton solve %.2f us; Newton "
           "factorization (M, S, dpotrf) %.2f us\n", 1e6 * best[0],
           1e6 * best[1], 1e6 * best[2], 1e6 * best[3]);
    free(y), free(x), free(b);
}

//---- main ----

static void print_result(const method *me, long nout, const result *r)
{
    if (r->failed)
        printf("%-7s FAILED (rc %d) at t = %.6f s; ", me->name, r->failed,
               r->t_end);
    else
        printf("%-7s ", me->name);
    printf("%7.3f %7.3f %7.2f %8ld %8ld %8ld %7ld %6ld %8ld %5ld %4ld %9.2e "
           "%9.2e %9.2e\n", r->wall, r->cpu, 1e6 * r->wall / nout, r->nres,
           r->ndyn,
           r->nchol_m, r->nfact, r->steps, r->newton, r->etf, r->ncf, r->eq,
           r->etcp_end, r->etcp_max);
}

int main(int argc, char **argv)
{
    int reps = 3, jump = 0;
    double secs = 0.2;
    const char *model = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-r") && i + 1 < argc)
            reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "-T") && i + 1 < argc)
            secs = atof(argv[++i]);
        else if (!strcmp(argv[i], "-jump"))
            jump = 1;
        else if (argv[i][0] != '-')
            model = argv[i];
        else {
            fprintf(stderr, "usage: %s [-r REPS] [-T SECONDS] [-jump] "
                            "[MODEL.yaml]\n",
                    argv[0]);
            return 2;
        }
    }
    char path[1024];
    if (!model) {
        const char *dir = getenv("FM_SOURCE_DIR");
        snprintf(path, sizeof path, "%s/models/tx200.yaml", dir ? dir : ".");
        model = path;
    }
    if (reps < 1 || !(secs > 0)) {
        fprintf(stderr, "bad -r or -T\n");
        return 2;
    }
    fm_error err = {0};
    fm_model *m = fm_model_load(model, &(fm_load_opts){FM_BACKEND_CC, NULL, 0},
                                &err);
    if (!m) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    prob P;
    if (prob_init(&P, m)) {
        fprintf(stderr, "%s: cannot set up the problem\n", model);
        return 1;
    }
    long nout = (long)llround(secs / STEP);
    P.t_force = (nout / 2) * STEP; // exactly an output time
    P.jump = jump;
    fm_bench_print_build(stdout);
    printf("machine: %ld CPUs online; ", sysconf(_SC_NPROCESSORS_ONLN));
    print_load("at start");
    print_lapack();
    printf("%s: %d DOF, %d flexible in the state (motors held at "
           "\"milling\"); %.3g s in %ld outputs of %.4g us; %.0f N TCP force "
           "along x from t = %.4g s, %s; best of %d\n\n", m->name, P.n,
           P.nf, secs, nout, 1e6 * STEP, FORCE_N, P.t_force,
           jump ? "a jump" : "ramped over one step", reps);

    unit_costs(&P);
    const method ref_ida = {"ref", K_IDA, 5, 1e-10, 1e-14, 1e-11};
    const method ref_cv = {"refcv", K_CVODE, 5, 1e-10, 1e-14, 1e-11};
    const method methods[] = {
        {"ida", K_IDA, 2, 1e-5, 1e-9, 1e-6},
        {"ida5", K_IDA, 5, 1e-5, 1e-9, 1e-6},
        {"cvode2", K_CVODE, 2, 1e-5, 1e-9, 1e-6},
        {"cvode5", K_CVODE, 5, 1e-5, 1e-9, 1e-6},
        {"dirk4", K_DIRK, 4, 1e-5, 1e-9, 1e-6},
        {"dirk3", K_DIRK, 3, 1e-5, 1e-9, 1e-6},
        {"imex4", K_IMEX, 4, 1e-5, 1e-9, 1e-6},
        {"imex3", K_IMEX, 3, 1e-5, 1e-9, 1e-6},
        {"erk4", K_ERK, 4, 1e-5, 1e-9, 1e-6},
    };
    int nm = (int)(sizeof methods / sizeof *methods);
    size_t tsz = (size_t)(nout + 1) * P.nf;
    result ref = {.traj = dalloc(tsz)}, chk = {.traj = dalloc(tsz)};
    integrate(&P, &ref_ida, nout, &ref);
    integrate(&P, &ref_cv, nout, &chk);
    if (ref.failed) {
        fprintf(stderr, "the reference failed (rc %d)\n", ref.failed);
        return 1;
    }
    compare(&P, nout, &chk, &ref);
    double qmax = 0, tcp0[12], tcp1[12];
    for (size_t i = 0; i < tsz; i++)
        qmax = fmax(qmax, fabs(ref.traj[i]));
    tcp_at(&P, ref.traj, tcp0);
    tcp_at(&P, ref.traj + nout * P.nf, tcp1);
    printf("reference (IDA order 5, rtol 1e-10, atol 1e-14/1e-11): %ld steps, "
           "%.1f s; largest |q_f| %.3g rad; TCP moved %.3g um by the end\n",
           ref.steps, ref.wall, qmax,
           1e6 * sqrt((tcp1[0] - tcp0[0]) * (tcp1[0] - tcp0[0]) +
                      (tcp1[1] - tcp0[1]) * (tcp1[1] - tcp0[1]) +
                      (tcp1[2] - tcp0[2]) * (tcp1[2] - tcp0[2])));
    printf("check (CVODE order 5, same tolerances)%s: %ld steps; against the "
           "reference |dq_f| <= %.2e rad, TCP %.2e m at the end, %.2e m at "
           "most\n\n", chk.failed ? " FAILED" : "", chk.steps, chk.eq,
           chk.etcp_end, chk.etcp_max);

    printf("%-7s %7s %7s %7s %8s %8s %8s %7s %6s %8s %5s %4s %9s %9s %9s\n",
           "method", "wall_s", "cpu_s", "us/out", "f_evals", "dyn", "chol_M",
           "fact_S",
           "steps", "newton", "etf", "ncf", "max|dq|", "tcp_end", "tcp_max");
    result r = {.traj = dalloc(tsz)};
    long ord[sizeof methods / sizeof *methods][6];
    for (int i = 0; i < nm; i++) {
        double best = INFINITY, best_cpu = 0;
        for (int k = 0; k < reps; k++) {
            integrate(&P, &methods[i], nout, &r);
            if (r.wall < best)
                best = r.wall, best_cpu = r.cpu;
            if (r.failed)
                break;
        }
        r.wall = best, r.cpu = best_cpu;
        compare(&P, nout, &r, &ref);
        memcpy(ord[i], r.nord, sizeof ord[i]);
        print_result(&methods[i], nout, &r);
        fflush(stdout);
    }
    printf("\nBDF order of the step ending at each output:\n");
    for (int i = 0; i < nm; i++) {
        if (methods[i].kind != K_IDA && methods[i].kind != K_CVODE)
            continue;
        printf("  %-7s", methods[i].name);
        for (int q = 1; q <= methods[i].order; q++)
            printf(" %d: %5.1f%%", q, 100.0 * ord[i][q] / nout);
        printf("\n");
    }
    printf("\n(f_evals: the integrator's residual or right-hand side "
           "calls; dyn: evaluations of M, h, F_gravity, F_spring; chol_M: "
           "Cholesky factorizations of M in right-hand sides; fact_S: of the "
           "Newton matrix; etf: failed error tests; ncf: Newton convergence "
           "failures; errors in rad and m)\n");
    print_load("at end");
    free(ref.traj), free(chk.traj), free(r.traj);
    prob_free(&P);
    fm_model_free(m);
    return 0;
}

/* ik.c: second-order inverse kinematics on the rigid model.
 *
 * Newton on the generated TCP pose: J_s dq = e_s, where e is the position
 * error and the orientation error log(R_t R^T) (both base frame, the rows
 * of FM_J_TCP), and _s takes the task rows.  The task is square (as many
 * rows as actuated DOFs), so each iteration is one LU; the velocity and
 * acceleration then reuse the LU of the converged Jacobian.  The last
 * solution warm-starts the next call: along a trajectory sampled every
 * few microseconds Newton ends after one or two iterations.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/lapack.h"
#include "base/se3.h"
#include "ctrl/ctrl.h"

// buf layout: pose[12] | J[6 nact] | Jdqd[6] | A[n n] | e[6] | work[4 n]
enum { OFF_POSE = 0, OFF_J = 12 }; /* [pose | J]: tcp_pose_J's layout */

// the rigid kernel k at q, qd into out
static void rigid_eval(const fm_ik *ik, enum fm_quantity k, const double *q,
                       const double *qd, double *out, double *w)
{
    ik->m->rigid.fn[k](q, qd, ik->p, out, w);
}

void fm_ik_error(const double *pose, const fm_target *x, double e[6])
{
    for (int i = 0; i < 3; i++)
        e[i] = x->p[i] - pose[i];
    // R_t R^T: the rotation that takes the current orientation to the
    // target, as a base-frame rotation vector (the angular rows of J)
    double dR[9];
    fm_so3_mult(x->R, pose + 3, dR);
    fm_so3_log(dR, e + 3);
}

int fm_ik_init(fm_ik *ik, const fm_model *m, const fm_task *task,
               const double *p, const double *q0, fm_error *err)
{
    memset(ik, 0, sizeof *ik);
    int n = m->nact;
    if (task->n != n) {
        fm_error_set(err, FM_BADINPUT,
                     "the task has %d components but the robot %d actuated "
                     "DOFs: they must be equal", task->n, n);
        return FM_BADINPUT;
    }
    for (int i = 0; i < n; i++)
        if (task->row[i] < 0 || task->row[i] > 5) {
            fm_error_set(err, FM_BADINPUT, "task row %d out of range",
                         task->row[i]);
            return FM_BADINPUT;
        }
    ik->m = m;
    ik->task = *task;
    ik->p = p;
    ik->tol = 1e-12;
    ik->maxit = 50;
    ik->rcond_min = 1e-9;
    size_t nbuf = 12 + 6 * n + 6 + n * n + 6 + 4 * n + m->rigid.nwork + 1;
    ik->q = calloc(n ? 3 * n : 1, sizeof *ik->q);
    ik->buf = calloc(nbuf, sizeof *ik->buf);
    ik->nbuf = nbuf;
    ik->piv = calloc(2 * n + 1, sizeof *ik->piv);
    if (!ik->q || !ik->buf || !ik->piv) {
        fm_ik_free(ik);
        fm_error_set(err, FM_FAIL, "out of memory (inverse kinematics)");
        return FM_FAIL;
    }
    memcpy(ik->q, q0, n * sizeof *q0);
    ik->qd = ik->q + n;
    ik->qdd = ik->q + 2 * n;
    return FM_OK;
}

void fm_ik_free(fm_ik *ik)
{
    free(ik->q);
    free(ik->buf);
    free(ik->piv);
    memset(ik, 0, sizeof *ik);
}

// A = the task rows of J (6 x n, row-major) in column-major order
static void task_rows(const fm_ik *ik, const double *J, double *A)
{
    int n = ik->m->nact;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            A[c * n + r] = J[ik->task.row[r] * n + c];
}

// b_s = the task rows of a 6-vector b
static void task_vec(const fm_ik *ik, const double *b, double *bs)
{
    for (int r = 0; r < ik->task.n; r++)
        bs[r] = b[ik->task.row[r]];
}

void fm_ik_copy(fm_ik *dst, const fm_ik *src)
{
    int n = src->m->nact;
    memcpy(dst->q, src->q, 3 * n * sizeof *dst->q);
    memcpy(dst->buf, src->buf, src->nbuf * sizeof *dst->buf);
    memcpy(dst->piv, src->piv, (2 * n + 1) * sizeof *dst->piv);
    dst->t = src->t;
    dst->have_rates = src->have_rates;
    dst->tol = src->tol;
    dst->maxit = src->maxit;
    dst->rcond_min = src->rcond_min;
    dst->anorm = src->anorm;
    dst->newton = src->newton;
    dst->checks = src->checks;
}

int fm_ik_solve(fm_ik *ik, const fm_target *x, double t, double *q,
                double *qd, double *qdd, fm_error *err)
{
    int n = ik->m->nact, one = 1, info = 0;
    double *pose = ik->buf + OFF_POSE, *J = ik->buf + OFF_J;
    double *Jdqd = J + 6 * n, *A = Jdqd + 6, *e = A + n * n, *wk = e + 6;
    double *kw = wk + 4 * n;
    int *piv = ik->piv;
    double err_max = INFINITY;
    // start from the last solution moved on by its rates: along a smooth
    // path the error is then of order jerk dt^3, below tol, and Newton
    // ends at its first evaluation (one pose, one Jacobian, one LU)
    if (ik->have_rates) {
        double dt = t - ik->t;
        for (int i = 0; i < n; i++)
            ik->q[i] += dt * (ik->qd[i] + 0.5 * dt * ik->qdd[i]);
    }
    int it;
    for (it = 0; it <= ik->maxit; it++) {
        // pose and J in one call: they sit side by side in buf
        ik->m->rigid.tcp_pose_J(ik->q, NULL, ik->p, pose, kw);
        double e6[6];
        fm_ik_error(pose, x, e6);
        task_vec(ik, e6, e);
        err_max = 0;
        for (int r = 0; r < n; r++)
            err_max = fmax(err_max, fabs(e[r]));
        task_rows(ik, J, A);
        dgetrf_(&n, &n, A, &n, piv, &info);
        if (info != 0)
            break;
        if (err_max <= ik->tol)
            break;
        dgetrs_("N", &n, &one, A, &n, piv, e, &n, &info);
        for (int i = 0; i < n; i++)
            ik->q[i] += e[i];
        ik->newton++;
    }
    if (info != 0 || it > ik->maxit || !isfinite(err_max)) {
        fm_error_set(err, FM_BADINPUT,
                     "t = %.6f s: inverse kinematics failed (%s, error %.3g) "
                     "at target (%.6g, %.6g, %.6g) m: unreachable or "
                     "singular", t, info ? "singular Jacobian" :
                     "no convergence", err_max, x->p[0], x->p[1], x->p[2]);
        return FM_BADINPUT;
    }
    // the 1-norm of the task Jacobian, for fm_ik_check's condition number
    ik->anorm = 0;
    for (int c = 0; c < n; c++) {
        double s = 0;
        for (int r = 0; r < n; r++)
            s += fabs(J[ik->task.row[r] * n + c]);
        ik->anorm = fmax(ik->anorm, s);
    }
    // qd = J_s^-1 v_s, qdd = J_s^-1 (a_s - (Jdot qd)_s)
    double v6[6], a6[6];
    memcpy(v6, x->pd, sizeof x->pd);
    memcpy(v6 + 3, x->w, sizeof x->w);
    task_vec(ik, v6, qd);
    dgetrs_("N", &n, &one, A, &n, piv, qd, &n, &info);
    rigid_eval(ik, FM_JDQD_TCP, ik->q, qd, Jdqd, kw);
    for (int i = 0; i < 3; i++) {
        a6[i] = x->pdd[i] - Jdqd[i];
        a6[3 + i] = x->wd[i] - Jdqd[3 + i];
    }
    task_vec(ik, a6, qdd);
    dgetrs_("N", &n, &one, A, &n, piv, qdd, &n, &info);
    memcpy(q, ik->q, n * sizeof *q);
    memcpy(ik->qd, qd, n * sizeof *qd);
    memcpy(ik->qdd, qdd, n * sizeof *qdd);
    ik->t = t;
    ik->have_rates = 1;
    return FM_OK;
}

int fm_ik_check(fm_ik *ik, const double *qd, double t, fm_error *err)
{
    const fm_model *m = ik->m;
    int n = m->nact, info = 0;
    double *A = ik->buf + OFF_J + 6 * n + 6, *wk = A + n * n + 6, rcond;
    // near-singular: the joint rates of a small Cartesian error explode
    if (ik->checks++ % FM_IK_COND_EVERY != 0)
        rcond = INFINITY;
    else
        dgecon_("1", &n, A, &n, &ik->anorm, &rcond, wk, ik->piv + n, &info);
    if (info != 0 || rcond < ik->rcond_min) {
        fm_error_set(err, FM_BADINPUT,
                     "t = %.6f s: the Jacobian is near-singular (reciprocal "
                     "condition %.2g): the path passes close to a singular "
                     "configuration of the robot", t, rcond);
        return FM_BADINPUT;
    }
    // joint limits, where the model states them (+-inf otherwise); without
    // a velocity limit, FM_IK_QD_GUARD: joint rates no drive reaches, the
    // sign of a path that runs into a singularity
    for (int i = 0; i < n; i++) {
        int d = m->act_dof[i];
        double q = ik->q[i];
        double vmax = m->qd_max && isfinite(m->qd_max[d]) ? m->qd_max[d]
                                                          : FM_IK_QD_GUARD;
        if (m->q_lo && m->q_hi && (q < m->q_lo[d] || q > m->q_hi[d])) {
            fm_error_set(err, FM_BADINPUT,
                         "t = %.6f s: joint '%s' at %.6g leaves its limits "
                         "[%.6g, %.6g]", t, m->dof_name[d], q, m->q_lo[d],
                         m->q_hi[d]);
            return FM_BADINPUT;
        }
        if (fabs(qd[i]) > vmax) {
            fm_error_set(err, FM_BADINPUT,
                         "t = %.6f s: joint '%s' would have to move at %.3g "
                         "(limit %.3g): the path runs into a singularity or "
                         "out of reach", t, m->dof_name[d], qd[i], vmax);
            return FM_BADINPUT;
        }
    }
    return FM_OK;
}

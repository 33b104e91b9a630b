/* ctrl.c: the inverse-dynamics (computed-torque) law on the rigid model.
 *
 * u = M_r(q_a) (qdd_t + Kd (qd_t - qd_a) + Kp (q_t - q_a)) + h_r - F_g,r.
 * With a perfect model this makes the tracking error obey
 * e'' + Kd e' + Kp e = 0; on the flexible robot, the springs the rigid
 * model ignores are what the compensation must correct.
 */
#include <stdlib.h>
#include <string.h>

#include "ctrl/ctrl.h"

int fm_ctrl_init(fm_ctrl *c, const fm_model *m, const double *p,
                 const double *kp, const double *kd, fm_error *err)
{
    memset(c, 0, sizeof *c);
    int n = m->nact;
    for (int i = 0; i < n; i++)
        if (!(kp[i] >= 0) || !(kd[i] >= 0)) {
            fm_error_set(err, FM_BADINPUT,
                         "controller gains must be >= 0 (DOF %d: kp %g, kd %g)",
                         i, kp[i], kd[i]);
            return FM_BADINPUT;
        }
    c->m = m;
    c->p = p;
    c->kp = malloc((2 * n + 1) * sizeof *c->kp);
    c->buf = calloc(m->rigid.nwork + 1, sizeof *c->buf);
    if (!c->kp || !c->buf) {
        fm_ctrl_free(c);
        fm_error_set(err, FM_FAIL, "out of memory (controller)");
        return FM_FAIL;
    }
    c->kd = c->kp + n;
    memcpy(c->kp, kp, n * sizeof *kp);
    memcpy(c->kd, kd, n * sizeof *kd);
    return FM_OK;
}

void fm_ctrl_free(fm_ctrl *c)
{
    free(c->kp);
    free(c->buf);
    memset(c, 0, sizeof *c);
}

void fm_ctrl_torque(fm_ctrl *c, const double *qt, const double *qdt,
                    const double *qddt, const double *qa, const double *qda,
                    double *u, double *Mr)
{
    const fm_kernels *k = &c->m->rigid;
    int n = k->ndof;
    // the law is the rigid model's inverse dynamics at the commanded
    // acceleration: one O(n) kernel, M_r only when the caller wants it
    for (int i = 0; i < n; i++)
        u[i] = qddt[i] + c->kd[i] * (qdt[i] - qda[i]) +
               c->kp[i] * (qt[i] - qa[i]);
    k->inverse(qa, qda, c->p, u, c->buf);
    if (Mr)
        k->fn[FM_MASS](qa, NULL, c->p, Mr, c->buf);
}

/* data.c: the per-thread state and scratch of one model */
#include <stdlib.h>
#include <string.h>

#include "flexmill.h"

// the larger of two sizes
static int imax(int a, int b) { return a > b ? a : b; }

// state and buffers sized for both variants, parameters at their defaults
fm_data *fm_data_new(const fm_model *m)
{
    fm_data *d = calloc(1, sizeof *d);
    if (!d)
        return NULL;
    // +1: a model without DOFs or parameters still gets valid pointers
    int n = m->ndof + 1;
    d->q = calloc(n, sizeof *d->q);
    d->qd = calloc(n, sizeof *d->qd);
    d->p = calloc(m->nparam + 1, sizeof *d->p);
    d->work = calloc(imax(m->flex.nwork, m->rigid.nwork) + 1, sizeof *d->work);
    int ok = d->q && d->qd && d->p && d->work;
    for (int k = 0; k < FM_NQUANT; k++) {
        int sz = imax(m->flex.nout[k], m->rigid.nout[k]) + 1;
        d->out[k] = calloc(sz, sizeof *d->out[k]);
        ok = ok && d->out[k];
    }
    if (!ok) {
        fm_data_free(d);
        return NULL;
    }
    if (m->nparam > 0)
        memcpy(d->p, m->param_default, m->nparam * sizeof *d->p);
    return d;
}

void fm_data_free(fm_data *d)
{
    if (!d)
        return;
    free(d->q);
    free(d->qd);
    free(d->p);
    free(d->work);
    for (int k = 0; k < FM_NQUANT; k++)
        free(d->out[k]);
    free(d);
}

// one kernel call: the variant's quantity k at the state in d
const double *fm_data_eval(const fm_model *m, fm_data *d, int rigid,
                           enum fm_quantity k)
{
    const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
    kn->fn[k](d->q, d->qd, d->p, d->out[k], d->work);
    return d->out[k];
}

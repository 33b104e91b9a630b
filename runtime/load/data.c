/* data.c: the per-thread state and scratch of one model */
#include <stdlib.h>
#include <string.h>

#include "flexmill.h"

// the larger of two sizes
static int imax(int a, int b) { return a > b ? a : b; }

// state and buffers sized for both variants, parameters at their defaults
fm_data *fm_data_new(const fm_model *m, fm_error *err)
{
    fm_data *d = calloc(1, sizeof *d);
    if (!d) {
        fm_error_set(err, FM_FAIL, "out of memory (state of model %s)",
                     m->name);
        return NULL;
    }
    // +1: a model without DOFs or parameters still gets valid pointers
    int n = m->ndof + 1, na = m->nact + 1;
    d->q = calloc(n, sizeof *d->q);
    d->qd = calloc(n, sizeof *d->qd);
    d->qr = calloc(na, sizeof *d->qr);
    d->qdr = calloc(na, sizeof *d->qdr);
    d->p = calloc(m->nparam + 1, sizeof *d->p);
    d->work = calloc(imax(m->flex.nwork, m->rigid.nwork) + 1, sizeof *d->work);
    // the flexible variant is the larger: ndof >= nact
    d->mass_h = calloc((size_t)m->ndof * m->ndof + m->ndof + 1,
                       sizeof *d->mass_h);
    int ok = d->q && d->qd && d->qr && d->qdr && d->p && d->work && d->mass_h;
    for (int k = 0; k < FM_NQUANT; k++) {
        int sz = imax(m->flex.nout[k], m->rigid.nout[k]) + 1;
        d->out[k] = calloc(sz, sizeof *d->out[k]);
        ok = ok && d->out[k];
    }
    if (!ok) {
        fm_data_free(d);
        fm_error_set(err, FM_FAIL, "out of memory (state of model %s)",
                     m->name);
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
    free(d->qr);
    free(d->qdr);
    free(d->p);
    free(d->work);
    free(d->mass_h);
    for (int k = 0; k < FM_NQUANT; k++)
        free(d->out[k]);
    free(d);
}

// one kernel call: the variant's quantity k at the given state
const double *fm_data_eval_at(const fm_model *m, fm_data *d, int rigid,
                              enum fm_quantity k, const double *q,
                              const double *qd)
{
    const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
    kn->fn[k](q, qd, d->p, d->out[k], d->work);
    return d->out[k];
}

// the variant's quantity k at its state in d
const double *fm_data_eval(const fm_model *m, fm_data *d, int rigid,
                           enum fm_quantity k)
{
    return fm_data_eval_at(m, d, rigid, k, rigid ? d->qr : d->q,
                           rigid ? d->qdr : d->qd);
}

// the fused M and h at the given state
const double *fm_data_mass_h_at(const fm_model *m, fm_data *d, int rigid,
                                const double *q, const double *qd)
{
    const fm_kernels *kn = rigid ? &m->rigid : &m->flex;
    kn->mass_h(q, qd, d->p, d->mass_h, d->work);
    return d->mass_h;
}

// the fused M and h at the variant's state in d
const double *fm_data_mass_h(const fm_model *m, fm_data *d, int rigid)
{
    return fm_data_mass_h_at(m, d, rigid, rigid ? d->qr : d->q,
                             rigid ? d->qdr : d->qd);
}

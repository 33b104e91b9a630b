/* bench_dynamics.c: the options for the dynamics of one step (issue #7,
 * "measure the options"; the figures are in docs/simulation.md).
 *
 *   bench_dynamics [MODEL.yaml ...]   (default: tx200, chain40,
 *                                       planar2r_flex, toolmass under
 *                                       $FM_SOURCE_DIR/models or ./models)
 *
 * Per model, the generated kernels compiled by the system compiler (cc
 * backend, cached), in ns per evaluation, the minimum of 7 repeats over 64
 * states (actuated DOFs in [-pi, pi), deflections in [-0.01, 0.01),
 * velocities in [-1, 1)):
 *   the residual's dynamics, tau = M(q) qdd + h - F_gravity, which the
 *   residual-form integrator (IDA) evaluates at every Newton iteration:
 *     - mass_h + F_gravity, then the product M qdd (the previous stop);
 *     - inverse (Newton-Euler, O(n): M never formed);
 *   the accelerations, qdd = M^-1 (tau - h + F_gravity), which an
 *   explicit-form integrator (CVODE, ARKODE) evaluates at every
 *   right-hand side:
 *     - mass_h + F_gravity, dpotrf and two dtrsv (LAPACK/BLAS, whichever
 *       the loader picks: run with LD_LIBRARY_PATH at OpenBLAS's directory
 *       to time it);
 *     - forward (the articulated-body algorithm, O(n));
 *   and the parts: M alone, dpotrf alone, the two triangular solves.
 * The machine may be shared: these are minima, the cost without
 * interference.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "base/lapack.h"
#include "bench/build_info.h"
#include "load/load.h"

enum { NSTATE = 64, NCALL = 2000 };

typedef struct bench {
    const fm_kernels *k;
    const double *p;
    int n;
    double *q, *qd, *qdd;   /* NSTATE states                       */
    double *Mh, *g, *L, *x, *w;
} bench;

typedef void (*job)(bench *b, int s);

// tau by the kernels of the quantities: M|h, F_gravity, M qdd + h - F_g
static void tau_parts(bench *b, int s)
{
    int n = b->n;
    const double *q = b->q + s * n, *qd = b->qd + s * n;
    const double *a = b->qdd + s * n, *h = b->Mh + n * n;
    b->k->mass_h(q, qd, b->p, b->Mh, b->w);
    b->k->fn[FM_F_GRAVITY](q, NULL, b->p, b->g, b->w);
    for (int i = 0; i < n; i++) {
        double acc = h[i] - b->g[i];
        const double *Mi = b->Mh + i * n;
        for (int j = 0; j < n; j++)
            acc += Mi[j] * a[j];
        b->x[i] = acc;
    }
}

static void tau_inverse(bench *b, int s)
{
    int n = b->n;
    memcpy(b->x, b->qdd + s * n, n * sizeof *b->x);
    b->k->inverse(b->q + s * n, b->qd + s * n, b->p, b->x, b->w);
}

// qdd by Cholesky: M|h, F_gravity, dpotrf, two triangular solves (tau is
// the state's qdd entry, any vector will do)
static void qdd_cholesky(bench *b, int s)
{
    int n = b->n, info = 0, one = 1;
    const double *q = b->q + s * n, *qd = b->qd + s * n;
    const double *tau = b->qdd + s * n, *h = b->Mh + n * n;
    b->k->mass_h(q, qd, b->p, b->Mh, b->w);
    b->k->fn[FM_F_GRAVITY](q, NULL, b->p, b->g, b->w);
    memcpy(b->L, b->Mh, (size_t)n * n * sizeof *b->L);
    dpotrf_("L", &n, b->L, &n, &info);
    for (int i = 0; i < n; i++)
        b->x[i] = tau[i] - h[i] + b->g[i];
    dtrsv_("L", "N", "N", &n, b->L, &n, b->x, &one);
    dtrsv_("L", "T", "N", &n, b->L, &n, b->x, &one);
}

static void qdd_forward(bench *b, int s)
{
    int n = b->n;
    memcpy(b->x, b->qdd + s * n, n * sizeof *b->x);
    b->k->forward(b->q + s * n, b->qd + s * n, b->p, b->x, b->w);
}

static void mass_only(bench *b, int s)
{
    int n = b->n;
    b->k->fn[FM_MASS](b->q + s * n, NULL, b->p, b->Mh, b->w);
}

// dpotrf of the M of state 0 (copied each time: the copy is in the figure)
static void potrf_only(bench *b, int s)
{
    (void)s;
    int n = b->n, info = 0;
    memcpy(b->L, b->Mh, (size_t)n * n * sizeof *b->L);
    dpotrf_("L", &n, b->L, &n, &info);
}

static void trsv_only(bench *b, int s)
{
    int n = b->n, one = 1;
    memcpy(b->x, b->qdd + s * n, n * sizeof *b->x);
    dtrsv_("L", "N", "N", &n, b->L, &n, b->x, &one);
    dtrsv_("L", "T", "N", &n, b->L, &n, b->x, &one);
}

static double ns_per_call(bench *b, job f)
{
    double best = INFINITY;
    for (int s = 0; s < NSTATE; s++) // warm up
        f(b, s);
    for (int r = 0; r < 7; r++) {
        double t0 = fm_now();
        for (int i = 0; i < NCALL; i++)
            f(b, i % NSTATE);
        best = fmin(best, fm_now() - t0);
    }
    return 1e9 * best / NCALL;
}

static double rnd(uint64_t *s, double lo, double hi)
{
    *s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

static int run(const char *path)
{
    fm_error err = {0};
    fm_model *m = fm_model_load(path, &(fm_load_opts){FM_BACKEND_CC, NULL, 0},
                                &err);
    if (!m) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    const fm_kernels *k = &m->flex;
    int n = k->ndof;
    bench b = {k, m->param_default, n, NULL, NULL, NULL, NULL, NULL, NULL,
               NULL, NULL};
    b.q = calloc((size_t)NSTATE * n, sizeof *b.q);
    b.qd = calloc((size_t)NSTATE * n, sizeof *b.qd);
    b.qdd = calloc((size_t)NSTATE * n, sizeof *b.qdd);
    b.Mh = calloc((size_t)n * n + n, sizeof *b.Mh);
    b.L = calloc((size_t)n * n, sizeof *b.L);
    b.g = calloc(n, sizeof *b.g);
    b.x = calloc(n, sizeof *b.x);
    b.w = calloc(k->nwork + 1, sizeof *b.w);
    int rc = 0;
    if (!b.q || !b.qd || !b.qdd || !b.Mh || !b.L || !b.g || !b.x || !b.w) {
        fprintf(stderr, "out of memory\n");
        rc = 1;
        goto done;
    }
    uint64_t rs = 88172645463325252ull;
    int *act = calloc(n, sizeof *act);
    for (int i = 0; act && i < m->nact; i++)
        act[m->act_dof[i]] = 1;
    for (int s = 0; s < NSTATE; s++)
        for (int i = 0; i < n; i++) {
            double r = act && act[i] ? M_PI : 0.01;
            b.q[s * n + i] = rnd(&rs, -r, r);
            b.qd[s * n + i] = rnd(&rs, -1, 1);
            b.qdd[s * n + i] = rnd(&rs, -10, 10);
        }
    free(act);
    printf("%s: %d DOF (%d actuated)\n", m->name, n, m->nact);
    printf("  tau = M qdd + h - F_gravity: mass_h + F_gravity + M qdd %.0f "
           "ns, inverse %.0f ns\n", ns_per_call(&b, tau_parts),
           ns_per_call(&b, tau_inverse));
    if (k->forward)
        printf("  qdd = M^-1 (tau - h + F_gravity): mass_h + F_gravity + "
               "dpotrf + 2 dtrsv %.0f ns, forward %.0f ns\n",
               ns_per_call(&b, qdd_cholesky), ns_per_call(&b, qdd_forward));
    mass_only(&b, 0);
    printf("  parts: M %.0f ns, dpotrf %.0f ns, 2 dtrsv %.0f ns\n",
           ns_per_call(&b, mass_only), ns_per_call(&b, potrf_only),
           ns_per_call(&b, trsv_only));
done:
    free(b.q), free(b.qd), free(b.qdd), free(b.Mh), free(b.L), free(b.g);
    free(b.x), free(b.w);
    fm_model_free(m);
    return rc;
}

int main(int argc, char **argv)
{
    fm_bench_print_build(stdout);
    int rc = 0;
    if (argc > 1) {
        for (int i = 1; i < argc; i++)
            rc |= run(argv[i]);
        return rc;
    }
    static const char *const shipped[] = {"tx200", "chain40", "planar2r_flex",
                                          "toolmass"};
    const char *src = getenv("FM_SOURCE_DIR");
    for (int i = 0; i < 4; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/models/%s.yaml", src ? src : ".",
                 shipped[i]);
        rc |= run(path);
    }
    return rc;
}

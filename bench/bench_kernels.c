/* bench_kernels.c: the generated M(q) and h(q,qd) of one model, called in
 * a loop that does nothing else, for instruction counts that the load of
 * a shared machine does not change:
 *
 *   valgrind --tool=callgrind --toggle-collect=run_mass \
 *            --toggle-collect=run_h bench_kernels MODEL.yaml|.urdf tcc|cc [N]
 *
 * (--toggle-collect=run_mass_h: the fused kernel, M and h in one call)
 *
 * Without valgrind it prints ns per call (the minimum of 7 repeats);
 * `flexmill bench` is the user-facing timing.  A .urdf is imported first,
 * every joint actuated.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench/build_info.h"
#include "flexmill.h"
#include "load/load.h"
#include "generator/topo.h"

enum { NSTATE = 16 };

typedef struct run {
    const fm_kernels *k;
    double *q, *qd, *p, *out, *w;
    int n;
} run;

// monotonic seconds
static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

// n calls of M over the states; noinline so callgrind can select it
__attribute__((noinline)) void run_mass(const run *r)
{
    int nd = r->k->ndof;
    for (int i = 0; i < r->n; i++)
        r->k->fn[FM_MASS](r->q + (i % NSTATE) * nd, r->qd + (i % NSTATE) * nd,
                          r->p, r->out, r->w);
}

// n calls of h over the states
__attribute__((noinline)) void run_h(const run *r)
{
    int nd = r->k->ndof;
    for (int i = 0; i < r->n; i++)
        r->k->fn[FM_H](r->q + (i % NSTATE) * nd, r->qd + (i % NSTATE) * nd,
                       r->p, r->out, r->w);
}

// n calls of the fused M and h
__attribute__((noinline)) void run_mass_h(const run *r)
{
    int nd = r->k->ndof;
    for (int i = 0; i < r->n; i++)
        r->k->mass_h(r->q + (i % NSTATE) * nd, r->qd + (i % NSTATE) * nd,
                     r->p, r->out, r->w);
}

// minimum over 7 repeats of f, ns per call
static double ns_per_call(void (*f)(const run *), const run *r)
{
    double best = 1e30;
    f(r);
    for (int k = 0; k < 7; k++) {
        double t0 = now();
        f(r);
        double t = now() - t0;
        best = t < best ? t : best;
    }
    return 1e9 * best / r->n;
}

// YAML directly; URDF through the importer and a private temporary
static int read_topo(const char *path, fm_topo *t, fm_error *err)
{
    size_t n = strlen(path);
    if (n < 5 || strcmp(path + n - 5, ".urdf"))
        return fm_topo_read_yaml(path, t, err);
    char dir[] = "/tmp/bench-kernels-XXXXXX", yaml[64];
    if (!mkdtemp(dir))
        return FM_FAIL;
    snprintf(yaml, sizeof yaml, "%s/model.yaml", dir);
    int rc = fm_urdf_import(path, NULL, NULL, yaml, err);
    if (rc == 0)
        rc = fm_topo_read_yaml(yaml, t, err);
    unlink(yaml);
    rmdir(dir);
    return rc;
}

// build the model, fill NSTATE random states, time M and h
int main(int argc, char **argv)
{
    if (argc < 3 || (strcmp(argv[2], "tcc") && strcmp(argv[2], "cc"))) {
        fprintf(stderr, "usage: bench_kernels MODEL.yaml|ROBOT.urdf tcc|cc "
                        "[N]\n");
        return 2;
    }
    fm_error err = {0};
    fm_topo t;
    memset(&t, 0, sizeof t);
    if (read_topo(argv[1], &t, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 2;
    }
    fm_load_opts o = {strcmp(argv[2], "cc") ? FM_BACKEND_TCC : FM_BACKEND_CC,
                      NULL, 0};
    fm_model *m = fm_model_build(&t, &o, NULL, &err);
    fm_topo_free(&t);
    if (!m) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    const fm_kernels *k = &m->flex;
    int nd = k->ndof, nout = 0;
    for (int i = 0; i < FM_NQUANT; i++)
        nout = k->nout[i] > nout ? k->nout[i] : nout;
    if (nd * nd + nd > nout)
        nout = nd * nd + nd; /* mass_h */
    run r = {k, calloc(NSTATE * nd, sizeof(double)),
             calloc(NSTATE * nd, sizeof(double)),
             calloc(m->nparam + 1, sizeof(double)), calloc(nout, sizeof(double)),
             calloc(k->nwork + 1, sizeof(double)), argc > 3 ? atoi(argv[3]) : 2000};
    uint64_t x = 88172645463325252ull;
    for (int i = 0; i < NSTATE * nd; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        r.q[i] = 6.0 * (x >> 11) / 9007199254740992.0 - 3.0;
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        r.qd[i] = 2.0 * (x >> 11) / 9007199254740992.0 - 1.0;
    }
    for (int i = 0; i < m->nparam; i++)
        r.p[i] = m->param_default[i];
    fm_bench_print_build(stdout);
    printf("%s %s: M %.0f ns, h %.0f ns, M+h fused %.0f ns per call\n",
           m->name, argv[2], ns_per_call(run_mass, &r), ns_per_call(run_h, &r),
           ns_per_call(run_mass_h, &r));
    free(r.q);
    free(r.qd);
    free(r.p);
    free(r.out);
    free(r.w);
    fm_model_free(m);
    return 0;
}

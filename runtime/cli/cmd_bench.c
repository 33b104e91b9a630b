/* cmd_bench.c: `flexmill bench`: nanoseconds per call of the generated
 * M and h, compiled by libtcc and by the system compiler */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "cli/cli.h"
#include "cli/cli_model.h"

enum { NSTATE = 64, MAX_REPEATS = 101 };

// the --help text
static void help(void)
{
    printf(
"usage: flexmill bench MODEL.yaml|ROBOT.urdf [options]\n"
"\n"
"Time the generated M(q) and h(q,qd), alone, as two calls and fused into\n"
"one call (PREFIX_mass_h, which computes what they share once), at %d random\n"
"states (revolute actuated DOFs in [-pi, pi), unactuated deflections in\n"
"[-0.01, 0.01), velocities in [-1, 1)), after a warm-up; report the\n"
"median and the minimum over repeats in ns per evaluation (the minimum\n"
"is the cost without interference from other processes), the generation and\n"
"compile times and the op counts.  A .urdf file is imported first, with\n"
"every joint actuated.\n"
"\n"
"options:\n"
"  --n N            evaluations per repeat (default 2000)\n"
"  --repeats R      repeats (default 7)\n"
"  --backend B      tcc, cc or both (default both)\n"
"  --cache-dir DIR  cache of the cc build (default $XDG_CACHE_HOME/flexmill\n"
"                   or ~/.cache/flexmill); an empty directory measures the\n"
"                   full compile time\n"
"  --rigid          time the rigid model instead of the flexible one\n"
"\n"
"exit codes: 0 success, 1 failure, 2 bad usage or input\n", NSTATE);
}

//---- timing ----

typedef struct bench {
    const fm_kernels *k;
    const double *q, *qd, *p; /* NSTATE states of ndof values each */
    double *out, *w;
    int n, repeats;
} bench;

// qsort order of doubles
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

// one pass of n evaluations of M (which & 1), h (which & 2) and the
// fused M and h (which & 4), seconds
static double run_once(const bench *b, int which)
{
    int nd = b->k->ndof;
    fm_kernel fm = b->k->fn[FM_MASS], fh = b->k->fn[FM_H], fmh = b->k->mass_h;
    double t0 = fm_now();
    for (int i = 0; i < b->n; i++) {
        int s = i % NSTATE;
        const double *q = b->q + s * nd, *qd = b->qd + s * nd;
        if (which & 1)
            fm(q, qd, b->p, b->out, b->w);
        if (which & 2)
            fh(q, qd, b->p, b->out, b->w);
        if (which & 4)
            fmh(q, qd, b->p, b->out, b->w);
    }
    return fm_now() - t0;
}

// median and minimum ns per evaluation after a warm-up pass; the minimum
// is the cost without interference, the median what a busy machine gives
static void time_ns(const bench *b, int which, double *med, double *min)
{
    double t[MAX_REPEATS];
    run_once(b, which);
    for (int r = 0; r < b->repeats; r++)
        t[r] = run_once(b, which);
    qsort(t, b->repeats, sizeof t[0], cmp_double);
    *med = 1e9 * t[b->repeats / 2] / b->n;
    *min = 1e9 * t[0] / b->n;
}

// deterministic states, so that runs compare
static void random_states(const fm_model *m, int rigid, double *q, double *qd)
{
    uint64_t x = 0x2545f4914f6cdd1dull;
    int n = fm_model_nq(m, rigid);
    for (int s = 0; s < NSTATE; s++)
        for (int i = 0; i < n; i++) {
            double u[2];
            for (int k = 0; k < 2; k++) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                u[k] = (x >> 11) * (1.0 / 9007199254740992.0);
            }
            int act = m->dof_actuated[fm_model_dof(m, rigid, i)];
            q[s * n + i] = act ? M_PI * (2 * u[0] - 1) : 0.01 * (2 * u[0] - 1);
            qd[s * n + i] = 2 * u[1] - 1;
        }
}

// all operations of one function
static long ops_total(const fm_ops *o)
{
    return o->add + o->mul + o->div + o->trig + o->other;
}

//---- command ----

typedef struct bench_args {
    const char *path, *cache_dir;
    int n, repeats, rigid;
    int backend[2]; /* tcc, cc */
} bench_args;

// a positive integer up to max
static int parse_count(const char *s, int max, int *out)
{
    double x;
    if (cli_parse_list(s, &x, 1) != 1 || x != floor(x) || x < 1 || x > max)
        return -1;
    *out = (int)x;
    return 0;
}

// options into a; FM_BADINPUT (message printed) on bad usage
static int parse_args(int argc, char **argv, bench_args *a)
{
    a->n = 2000;
    a->repeats = 7;
    a->backend[0] = a->backend[1] = 1;
    for (int i = 1; i < argc; i++) {
        const char *v;
        int r;
        if (!strcmp(argv[i], "--rigid")) {
            a->rigid = 1;
        } else if ((r = cli_opt(argc, argv, &i, "--n", &v))) {
            if (r < 0 || parse_count(v, 1000000000, &a->n))
                return cli_usage_error("bench", "--n wants a positive "
                                       "integer");
        } else if ((r = cli_opt(argc, argv, &i, "--repeats", &v))) {
            if (r < 0 || parse_count(v, MAX_REPEATS, &a->repeats))
                return cli_usage_error("bench", "--repeats wants an integer "
                                       "from 1 to %d", MAX_REPEATS);
        } else if ((r = cli_opt(argc, argv, &i, "--backend", &v))) {
            if (r < 0)
                return cli_usage_error("bench", "--backend needs a value");
            a->backend[0] = !strcmp(v, "tcc") || !strcmp(v, "both");
            a->backend[1] = !strcmp(v, "cc") || !strcmp(v, "both");
            if (!a->backend[0] && !a->backend[1])
                return cli_usage_error("bench", "--backend must be tcc, cc "
                                       "or both, not '%s'", v);
        } else if ((r = cli_opt(argc, argv, &i, "--cache-dir", &v))) {
            if (r < 0)
                return cli_usage_error("bench", "--cache-dir needs a value");
            a->cache_dir = v;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cli_usage_error("bench", "unknown option '%s'", argv[i]);
        } else if (a->path) {
            return cli_usage_error("bench", "one model only");
        } else {
            a->path = argv[i];
        }
    }
    if (!a->path)
        return cli_usage_error("bench", "no model file given");
    return 0;
}

// load with one backend, time M, h, M+h as two calls and fused, print
// one row
static int bench_backend(const fm_topo *t, const bench_args *a, int be,
                         int *header_done)
{
    cli_progress prog = {0};
    fm_progress pr = {cli_progress_print, &prog};
    fm_load_opts opts = {be ? FM_BACKEND_CC : FM_BACKEND_TCC, a->cache_dir,
                         &pr};
    fm_load_stats st;
    fm_error err = {0};
    fm_model *m = fm_model_build(t, &opts, &st, &err);
    if (!m)
        return cli_report(&err);
    const fm_kernels *k = a->rigid ? &m->rigid : &m->flex;
    int n = k->ndof, v = a->rigid;
    if (!*header_done) {
        printf("%s (%s): %d DOF, %d actuated; %d random states, %d evaluations"
               " x %d repeats\n", m->name,
               a->rigid ? "rigid" : "flexible", n, m->nact, NSTATE, a->n,
               a->repeats);
        printf("generation: %.3f s (flexible) + %.3f s (rigid)\n",
               st.gen_s[0], st.gen_s[1]);
        // the build the timings of the generator and of libtcc come from
        // (system-compiled kernels: -O2 -march=native or FLEXMILL_CC_MARCH)
        printf("flexmill build: %s, %s, flags %s\n", FM_BUILD_TYPE,
               FM_BUILD_CC, FM_BUILD_FLAGS[0] ? FM_BUILD_FLAGS : "(none)");
        printf("%-8s %-22s %17s %17s %17s %17s\n", "backend", "compile [s]",
               "M [ns] med/min", "h [ns] med/min", "M+h [ns] med/min",
               "M+h fused med/min");
        printf("(M+h: two calls, M then h; M+h fused: one call of "
               "mass_h; ops under each row: what that build runs)\n");
        *header_done = 1;
    }
    double *q = calloc((size_t)NSTATE * n + 1, sizeof *q);
    double *qd = calloc((size_t)NSTATE * n + 1, sizeof *qd);
    double *out = calloc((size_t)n * n + n + 1, sizeof *out);
    double *w = calloc(k->nwork + 1, sizeof *w);
    int rc = FM_FAIL;
    if (!q || !qd || !out || !w)
        goto done;
    random_states(m, a->rigid, q, qd);
    bench b = {k, q, qd, m->param_default, out, w, a->n, a->repeats};
    static const int which[4] = {1, 2, 3, 4};
    double med[4], min[4];
    for (int w = 0; w < 4; w++)
        time_ns(&b, which[w], &med[w], &min[w]);
    char comp[64];
    snprintf(comp, sizeof comp, "%.3f%s", st.compile_s[v],
             be ? (st.cc_built[v] ? " (compiled)" : " (cached)") : "");
    printf("%-8s %-22s", be ? "cc" : "tcc", comp);
    for (int w = 0; w < 4; w++)
        printf(" %8.0f/%-8.0f", med[w], min[w]);
    printf("\n");
    // the two builds run different code (gcc: M as a loop; tcc: expanded)
    const fm_ops *om = &k->ops[FM_MASS], *oh = &k->ops[FM_H],
                 *of = &k->mass_h_ops;
    printf("  ops: M %ld, h %ld, M+h %ld, fused %ld (add %ld, mul %ld, "
           "div %ld, trig %ld)\n", ops_total(om), ops_total(oh),
           ops_total(om) + ops_total(oh), ops_total(of), of->add, of->mul,
           of->div, of->trig);
    fflush(stdout);
    rc = FM_OK;
done:
    if (rc)
        fprintf(stderr, "flexmill bench: out of memory\n");
    free(q);
    free(qd);
    free(out);
    free(w);
    fm_model_free(m);
    return rc;
}

// read the model once, then bench each chosen backend
int cmd_bench(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        help();
        return FM_OK;
    }
    bench_args a = {0};
    if (parse_args(argc, argv, &a))
        return FM_BADINPUT;
    fm_error err = {0};
    fm_topo t;
    memset(&t, 0, sizeof t);
    if (cli_read_topo(a.path, &t, &err))
        return cli_report(&err);
    int rc = FM_OK, header = 0;
    for (int be = 0; be < 2 && rc == FM_OK; be++)
        if (a.backend[be])
            rc = bench_backend(&t, &a, be, &header);
    fm_topo_free(&t);
    return rc;
}

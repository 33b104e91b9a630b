/* bench_mill.c: cost of milling the paper's pass (jobs/face-milling.yaml)
 * at several resolutions, and the mean steady force against Altintas'
 * closed form (exact for this half immersion).
 *
 *   bench_mill [JOB.yaml]     (default: $FM_SOURCE_DIR or . + /jobs/...)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench/build_info.h"
#include "job/job.h"
#include "load/load.h"
#include "millrun/millrun.h"

// the force of every step, for the steady-state mean
typedef struct trace {
    double *f;
    long n, cap;
} trace;

static void on_step(void *ctx, double t, double phi, const fm_mill_out *o)
{
    (void)t;
    (void)phi;
    trace *tr = ctx;
    if (tr->n == tr->cap) {
        tr->cap = tr->cap ? 2 * tr->cap : 65536;
        double *f = realloc(tr->f, sizeof *f * 3 * (size_t)tr->cap);
        if (!f)
            abort();
        tr->f = f;
    }
    memcpy(tr->f + 3 * tr->n++, o->force, sizeof o->force);
}

// mean over whole revolutions with the whole arc inside the block
static void steady_mean(const fm_job *j, const fm_run *r, const trace *tr,
                        double F[3])
{
    double v = j->feed_per_tooth * j->mill.tool.teeth * j->rpm / 60;
    double R = j->mill.tool.diameter / 2;
    double y0 = j->stock_lo[1] + 1e-3, y1 = j->stock_hi[1] - R - 1e-3;
    long per_rev = lround(2 * M_PI / j->step);
    long i0 = (long)ceil((y0 - j->path.start[1]) / v / r->dt);
    long revs = (long)floor((y1 - y0) / v / r->dt / per_rev);
    memset(F, 0, 3 * sizeof *F);
    for (long i = i0; i < i0 + revs * per_rev && i < tr->n; i++)
        for (int k = 0; k < 3; k++)
            F[k] += tr->f[3 * i + k] / (revs * per_rev);
}

// Altintas' mean force for the job's frame (feed +y, material on +x,
// down milling at half immersion: phi from 90 to 180 deg in his frame,
// whose x is our y and whose y is our -x)
static void closed_form(const fm_job *j, double F[3])
{
    const fm_material *m = &j->mill.mat;
    double ke[3], c = j->feed_per_tooth, a = 2e-3;
    fm_material_edge_dz(m, j->mill.tool.helix, ke);
    int N = j->mill.tool.teeth;
    double p0 = M_PI / 2, p1 = M_PI, G[2][3];
    for (int e = 0; e < 2; e++) {
        double p = e ? p1 : p0, s = sin(p), co = cos(p);
        double ss = p / 2 - sin(2 * p) / 4, sc = s * s / 2;
        G[e][0] = -m->kc[0] * c * sc - ke[0] * s - m->kc[1] * c * ss +
                  ke[1] * co;
        G[e][1] = m->kc[0] * c * ss - ke[0] * co - m->kc[1] * c * sc -
                  ke[1] * s;
        G[e][2] = m->kc[2] * c * co - ke[2] * p;
    }
    double A[3];
    for (int k = 0; k < 3; k++)
        A[k] = N * a / (2 * M_PI) * (G[1][k] - G[0][k]);
    F[0] = -A[1]; /* our x = his -y */
    F[1] = A[0];  /* our y = his x  */
    F[2] = A[2];
}

static int bench(const char *path, double dz, int every, double step_deg)
{
    fm_error err = {0};
    fm_job j;
    if (fm_job_load(&j, path, NULL, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    j.mill.dz = dz;
    j.mill.removal_every = every;
    j.step = step_deg * M_PI / 180;
    trace tr = {0};
    fm_run r;
    // CPU time as well as wall time: the machine may be shared
    clock_t c0 = clock();
    int bad = fm_job_run(&j, &r, on_step, &tr, 0, &err);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    if (bad) {
        fprintf(stderr, "%s\n", err.msg);
        fm_run_free(&r);
        fm_job_free(&j);
        return 1;
    }
    double ref[3], sim[3], e = 0, nref = 0;
    closed_form(&j, ref);
    steady_mean(&j, &r, &tr, sim);
    free(tr.f);
    for (int k = 0; k < 3; k++) {
        double d = sim[k] - ref[k];
        e += d * d;
        nref += ref[k] * ref[k];
    }
    printf("dz %.3f mm, step %.1f deg, removal every %4d: %ld steps; pass "
           "%.3f s wall; whole run (ideal workpiece too) %.3f s cpu = %.2f "
           "us/step; mean force error %.3f%% of |F| %.1f N; removed %.6g "
           "mm^3\n", dz * 1e3, step_deg, every, r.steps, r.secs_mill, cpu,
           1e6 * cpu / r.steps, 100 * sqrt(e / nref), sqrt(nref),
           r.vol_removed * 1e9);
    fm_run_free(&r);
    fm_job_free(&j);
    return 0;
}

int main(int argc, char **argv)
{
    char def[1024];
    const char *src = getenv("FM_SOURCE_DIR");
    snprintf(def, sizeof def, "%s/jobs/face-milling.yaml", src ? src : ".");
    const char *path = argc > 1 ? argv[1] : def;
    printf("bench_mill: %s (one core)\n", path);
    fm_bench_print_build(stdout);
    int rc = 0;
    rc |= bench(path, 0.10e-3, 360, 1); /* the defaults */
    rc |= bench(path, 0.10e-3, 90, 1);
    rc |= bench(path, 0.05e-3, 360, 1);
    rc |= bench(path, 0.05e-3, 90, 1);
    rc |= bench(path, 0.20e-3, 360, 1);
    return rc;
}

/* bench_stock.c: cost of the tri-dexel workpiece.
 *
 * A 120 x 30 x 20 mm block at spacings 0.2, 0.1 and 0.05 mm: memory, build
 * time, then a D10 mm flat-end cutter slotting 2 mm deep along x over
 * 100 mm, with the material removed every 0.13 mm (one tooth period at
 * 0.13 mm/tooth) or every 0.0007 mm (1 deg of spindle at 11250 rpm, two
 * teeth).  Also the STL and the comparison with an ideal workpiece.
 *
 *   bench_stock            all spacings; the 0.0007 mm passes at 0.1 and
 *                          0.05 mm are timed over their first 10 mm and
 *                          scaled to 100 mm; no STL at 0.05 mm (0.5 GB)
 *   bench_stock --full     every pass over its whole length
 *   bench_stock --checkpoint  only the checkpoint costs (below)
 * Checkpoints: the stock of jobs/face-milling.yaml (30 x 100 x 10 mm at
 * 0.1 mm) half way through its pass, and a milling state of its tool:
 * the time and memory of fm_stock_copy and fm_mill_copy, and what the
 * first removal after a copy costs.
 * Times are CPU seconds of the process.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench/build_info.h"
#include "mill/mill.h"
#include "mill/stock.h"

#define MM 1e-3

/* CPU seconds of this process: the 2 cores are shared, wall time is not
 * what one run costs */
static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* the slot from x = 10 mm over len, removing every step; seconds */
static double pass(fm_stock *s, double step, double len, long *ncut)
{
    fm_cyl a = {{10 * MM, 15 * MM, 18 * MM}, {0, 0, 1}, 5 * MM, 30 * MM};
    long n = (long)ceil(len / step - 1e-9);
    double t0 = now();
    for (long k = 1; k <= n; k++) {
        fm_cyl b = a;
        b.tip[0] = 10 * MM + (k < n ? k * step : len);
        fm_stock_cut(s, &a, &b);
        a = b;
    }
    *ncut = n;
    return now() - t0;
}

//---- checkpoints ----

/* the face-milling pass (tip at x = 0, z = -2 mm, D10 along +y) from y0 to
 * y1 in removal steps of one revolution (2 teeth x 0.13 mm) */
static void face_pass(fm_stock *s, fm_cyl *a, double y1)
{
    const double step = 0.26 * MM;
    while (a->tip[1] < y1) {
        fm_cyl b = *a;
        b.tip[1] = fmin(y1, a->tip[1] + step);
        fm_stock_cut(s, a, &b);
        *a = b;
    }
}

/* copy time and memory of a checkpoint of the face-milling job */
static int checkpoints(void)
{
    double lo[3] = {0, 0, -10 * MM}, hi[3] = {30 * MM, 100 * MM, 0};
    fm_error err = {0};
    fm_stock *s = fm_stock_block(lo, hi, 0.1 * MM, &err);
    if (!s) {
        fprintf(stderr, "bench_stock: %s\n", err.msg);
        return 1;
    }
    fm_cyl a = {{0, -8 * MM, -2 * MM}, {0, 0, 1}, 5 * MM, 20 * MM};
    face_pass(s, &a, 50 * MM);
    // a milling state of the job's tool (the chip memory is most of it)
    fm_mill_cfg cfg;
    memset(&cfg, 0, sizeof cfg);
    fm_mill_cfg_defaults(&cfg);
    cfg.tool = (fm_tool){10 * MM, 30 * M_PI / 180, 20 * MM, 2};
    fm_mill *m = fm_mill_new(&cfg, s, &err);
    if (!m) {
        fprintf(stderr, "bench_stock: %s\n", err.msg);
        return 1;
    }
    printf("\ncheckpoint of the face-milling job half way (stock 30 x 100 x "
           "10 mm at 0.1 mm, D10 tool):\n");
    enum { NCOPY = 20 };
    fm_stock *c[NCOPY];
    double t0 = now();
    for (int i = 0; i < NCOPY; i++)
        c[i] = fm_stock_copy(s);
    double tc = (now() - t0) / NCOPY;
    fm_mill *mc[NCOPY];
    t0 = now();
    for (int i = 0; i < NCOPY; i++)
        mc[i] = fm_mill_copy(m, c[i], &err);
    double tm = (now() - t0) / NCOPY;
    for (int i = 0; i < NCOPY; i++)
        if (!c[i] || !mc[i]) {
            fprintf(stderr, "bench_stock: out of memory copying\n");
            return 1;
        }
    printf("  stock %.1f MB, fm_stock_copy %.3f ms, the copy holds %.2f MB "
           "of its own\n", fm_stock_bytes(s) / 1e6, 1e3 * tc,
           fm_stock_own_bytes(c[0]) / 1e6);
    printf("  mill state %.1f MB, fm_mill_copy %.3f ms\n",
           fm_mill_bytes(m) / 1e6, 1e3 * tm);
    // the next removal step on a copy: it un-shares what it writes
    fm_cyl a0 = a;
    t0 = now();
    face_pass(c[0], &a, 50.26 * MM);
    double t1 = now() - t0;
    t0 = now();
    face_pass(c[0], &a, 50.52 * MM);
    double t2 = now() - t0;
    printf("  first removal step after the copy %.3f ms (the next one %.3f "
           "ms); the copy then holds %.2f MB of its own\n", 1e3 * t1,
           1e3 * t2, fm_stock_own_bytes(c[0]) / 1e6);
    // the rest of the pass on the copy, which must end where the
    // original's does
    face_pass(c[0], &a, 108 * MM);
    face_pass(s, &a0, 108 * MM);
    fm_stock_diff d;
    fm_stock_compare(c[0], s, &d, NULL, &err);
    printf("  rest of the pass on the copy: %.2f MB of its own; the "
           "original, cut the same, differs by %.3g m at most\n",
           fm_stock_own_bytes(c[0]) / 1e6, d.all.max_abs);
    for (int i = 0; i < NCOPY; i++) {
        fm_mill_free(mc[i]);
        fm_stock_free(c[i]);
    }
    fm_mill_free(m);
    fm_stock_free(s);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--checkpoint"))
        return checkpoints();
    int full = argc > 1 && !strcmp(argv[1], "--full");
    double lo[3] = {0, 0, 0}, hi[3] = {120 * MM, 30 * MM, 20 * MM};
    const double hs[3] = {0.2 * MM, 0.1 * MM, 0.05 * MM};
    const double steps[2] = {0.13 * MM, 0.0007 * MM};
    printf("block 120 x 30 x 20 mm, D10 slot 2 mm deep, 100 mm pass\n");
    fm_bench_print_build(stdout);
    printf("%8s %10s %9s %10s %12s %10s %10s %9s %9s\n", "h mm", "rays",
           "MB", "build s", "step mm", "cuts", "us/cut", "pass s", "err %");
    for (int ih = 0; ih < 3; ih++) {
        double h = hs[ih];
        fm_error err = {0};
        double t0 = now();
        fm_stock *s = fm_stock_block(lo, hi, h, &err);
        double tb = now() - t0;
        if (!s) {
            fprintf(stderr, "bench_stock: %s\n", err.msg);
            return 1;
        }
        double nx = round(120 / (h / MM)), ny = round(30 / (h / MM)),
               nz = round(20 / (h / MM));
        double rays = ny * nz + nx * nz + nx * ny;
        double v0 = fm_stock_volume(s);
        fm_stock *fresh = fm_stock_copy(s);
        for (int is = 0; is < 2; is++) {
            fm_stock *w = is == 0 ? s : fresh;
            double len = 100 * MM;
            // the fine pass at the finest spacing is long: time a part
            if (is == 1 && ih >= 1 && !full)
                len = 10 * MM;
            long ncut;
            double tp = pass(w, steps[is], len, &ncut);
            double scale = 100 * MM / len;
            double removed = v0 - fm_stock_volume(w);
            double exact = 2 * MM * (M_PI * 25 * MM * MM + 10 * MM * len);
            printf("%8.3g %10.0f %9.1f %10.3f %12.4g %10ld %10.2f %9.3f%s "
                   "%8.4f\n",
                   h / MM, rays, fm_stock_bytes(w) / 1048576.0,
                   is == 0 ? tb : 0.0, steps[is] / MM, (long)(ncut * scale),
                   1e6 * tp / ncut, tp * scale, scale > 1 ? "*" : " ",
                   100 * (removed - exact) / exact);
            fflush(stdout);
        }
        // the queries the force model makes per tooth slice: material
        // along 0.2 mm inwards from 0.1 mm outside the slot wall, inside
        {
            int nq = 1000000;
            double sum = 0, tq0 = now();
            for (int q = 0; q < nq; q++) {
                double ang = 6.283185307179586 * q / 997.0;
                double u[3] = {cos(ang), sin(ang), 0};
                double e[3] = {60 * MM + 5.1 * MM * u[0],
                               15 * MM + 5.1 * MM * u[1],
                               18 * MM + 2 * MM * (q % 100) / 100.0};
                double m[3] = {-u[0], -u[1], 0};
                sum += fm_stock_material_along(s, e, m, 0.2 * MM);
            }
            double tq = now() - tq0;
            int nin = 0;
            tq0 = now();
            for (int q = 0; q < nq; q++) {
                double ang = 6.283185307179586 * q / 997.0;
                double e[3] = {60 * MM + 5 * MM * cos(ang),
                               15 * MM + 5 * MM * sin(ang),
                               18 * MM + 2 * MM * (q % 100) / 100.0};
                nin += fm_stock_inside(s, e);
            }
            double ti = now() - tq0;
            printf("%8.3g material_along(0.2 mm) %.0f ns, inside %.0f ns "
                   "(incl. sin/cos; checksum %.3g %d)\n",
                   h / MM, 1e9 * tq / nq, 1e9 * ti / nq, sum, nin);
        }
        // the comparison and the STL of the finished workpiece
        fm_stock *ideal = fm_stock_copy(s);
        fm_cyl c = {{60 * MM, 15 * MM, 18.01 * MM}, {0, 0, 1}, 5 * MM, 30 * MM};
        fm_stock_cut(s, &c, &c);
        fm_stock_diff d;
        t0 = now();
        fm_stock_compare(s, ideal, &d, NULL, &err);
        double tc = now() - t0;
        FILE *f = ih < 2 || full ? tmpfile() : NULL;
        t0 = now();
        int ok = f && fm_stock_write_stl(s, f, &err) == 0;
        double ts = now() - t0;
        long bytes = f ? ftell(f) : 0;
        if (f)
            fclose(f);
        printf("%8.3g compare %.3f s (%d points)", h / MM, tc, d.all.n);
        if (f || ok)
            printf(", STL %.3f s (%.1f MB)%s", ts, bytes / 1048576.0,
                   ok ? "" : " FAILED");
        printf("\n");
        fm_stock_free(ideal);
        fm_stock_free(fresh);
        fm_stock_free(s);
    }
    if (!full)
        printf("* timed over the first 10 mm, scaled to 100 mm\n");
    printf("CPU seconds; err: removed volume vs the analytic slot\n");
    return checkpoints();
}

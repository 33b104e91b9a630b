/* bench_mill_vibrating.c: cost of the milling step when the tool vibrates
 * and tilts as a flexible robot's does.
 *
 * The stock, tool and pass of jobs/face-milling.yaml (30 x 100 x 10 mm at
 * 0.1 mm, D10 mm, 2 teeth, 30 deg helix, 20 mm flutes, half immersion,
 * a_p 2 mm, 0.13 mm/tooth at 11250 rpm, 1 deg steps, removal every 360
 * steps), driven through fm_mill_step with the nominal pass plus a
 * deterministic disturbance:
 *   stiff      none: the ideally stiff machine (bench_mill's case)
 *   vibrating  5 um at 60 Hz and at 400 Hz in x and in y
 *   tilting    the same, and the axis tilted by 1e-4 rad sin(2 pi 30 t)
 *              about a horizontal direction 30 deg from x
 *   robot      the same on an axis tilted by a constant 4e-3 rad, as the
 *              TX200's is at its milling pose (flexmill simulate)
 * For each: CPU microseconds per step, chords swept per step, and
 * the removed volume against a_p a_e L = 1000 mm^3.  Links the milling
 * library only.
 *
 *   bench_mill_vibrating [STEPS]   (default: the whole pass, 160616 steps)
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

/* CPU seconds of this process: the 2 cores are shared */
static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

// one disturbance: translation amplitudes (m) at 60 and 400 Hz, the
// oscillating tilt (rad, at 30 Hz) and a constant tilt (rad)
typedef struct disturbance {
    const char *name;
    double amp, tilt, tilt0;
} disturbance;

// the pose at time t: the nominal pass (0, -8, -2) mm -> (0, 108, -2) mm
// at v, moved by the disturbance; R = rotation by the tilt about the
// horizontal unit vector n (Rodrigues), so the axis is R's third column
static void pose_at(const disturbance *d, double t, double v, double p[12])
{
    const double w60 = 2 * M_PI * 60, w400 = 2 * M_PI * 400;
    p[0] = d->amp * (sin(w60 * t) + sin(w400 * t));
    p[1] = -8 * MM + v * t + d->amp * (sin(w60 * t + 1) + sin(w400 * t + 2));
    p[2] = -2 * MM;
    double th = d->tilt0 + d->tilt * sin(2 * M_PI * 30 * t);
    double n[3] = {cos(M_PI / 6), sin(M_PI / 6), 0};
    double c = cos(th), s = sin(th), k = 1 - c, *R = p + 3;
    R[0] = c + k * n[0] * n[0];
    R[1] = k * n[0] * n[1] - s * n[2];
    R[2] = k * n[0] * n[2] + s * n[1];
    R[3] = k * n[1] * n[0] + s * n[2];
    R[4] = c + k * n[1] * n[1];
    R[5] = k * n[1] * n[2] - s * n[0];
    R[6] = k * n[2] * n[0] - s * n[1];
    R[7] = k * n[2] * n[1] + s * n[0];
    R[8] = c + k * n[2] * n[2];
}

static int run(const fm_mill_cfg *cfg, const disturbance *d, long maxsteps)
{
    const double rpm = 11250, fz = 0.13 * MM, step = M_PI / 180;
    double omega = rpm * 2 * M_PI / 60, dt = step / omega;
    double v = fz * cfg->tool.teeth * rpm / 60;
    long steps = (long)floor(116 * MM / v / dt) + 1;
    if (maxsteps > 0 && maxsteps < steps)
        steps = maxsteps;
    double lo[3] = {0, 0, -10 * MM}, hi[3] = {30 * MM, 100 * MM, 0};
    fm_error err = {0};
    fm_stock *s = fm_stock_block(lo, hi, 0.1 * MM, &err);
    fm_mill *m = s ? fm_mill_new(cfg, s, &err) : NULL;
    if (!m) {
        fprintf(stderr, "bench_mill_vibrating: %s\n", err.msg);
        fm_stock_free(s);
        return 1;
    }
    double v0 = fm_stock_volume(s), fsum = 0;
    double t0 = now();
    for (long i = 0; i < steps; i++) {
        double pose[12];
        fm_mill_out o;
        pose_at(d, i * dt, v, pose);
        if (fm_mill_step(m, pose, i * step, &o)) {
            fprintf(stderr, "bench_mill_vibrating: out of memory\n");
            return 1;
        }
        fsum += o.force[0] + o.force[1] + o.force[2];
    }
    int bad = fm_mill_finish(m);
    double secs = now() - t0;
    printf("%-10s %8ld %9.2f %10.4f %12.6f %14.6g%s\n", d->name, steps,
           1e6 * secs / steps, (double)fm_mill_cuts(m) / steps,
           (v0 - fm_stock_volume(s)) * 1e9, fsum, bad ? " FAILED" : "");
    fflush(stdout);
    fm_mill_free(m);
    fm_stock_free(s);
    return bad;
}

int main(int argc, char **argv)
{
    long maxsteps = argc > 1 ? atol(argv[1]) : 0;
    char mat[1024];
    const char *src = getenv("FM_SOURCE_DIR");
    snprintf(mat, sizeof mat, "%s/models/materials/al6060.yaml",
             src ? src : ".");
    fm_mill_cfg cfg;
    memset(&cfg, 0, sizeof cfg);
    fm_mill_cfg_defaults(&cfg);
    cfg.tool = (fm_tool){10 * MM, 30 * M_PI / 180, 20 * MM, 2};
    fm_error err = {0};
    if (fm_material_load(&cfg.mat, mat, &err)) {
        fprintf(stderr, "bench_mill_vibrating: %s\n", err.msg);
        return 1;
    }
    printf("bench_mill_vibrating: the face-milling pass, vibrating (one "
           "core, CPU time)\n");
    fm_bench_print_build(stdout);
    static const disturbance cases[] = {
        {"stiff", 0, 0, 0},
        {"vibrating", 5e-6, 0, 0},
        {"tilting", 5e-6, 1e-4, 0},
        {"robot", 5e-6, 1e-4, 4e-3},
    };
    printf("%-10s %8s %9s %10s %12s %14s\n", "case", "steps", "us/step",
           "cuts/step", "removed mm3", "sum of forces");
    int rc = 0;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++)
        rc |= run(&cfg, &cases[k], maxsteps);
    printf("a_p a_e L = 1000 mm^3; cuts: chords swept (fm_mill_cuts)\n");
    return rc;
}

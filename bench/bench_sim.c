/* bench_sim.c: cost of the coupled simulation on the three shipped robot
 * jobs (jobs/toolmass-face.yaml, planar2r-face.yaml, tx200-face.yaml): one
 * whole pass each, with the system-compiled kernels (cc backend, cached),
 * no outputs written.
 *
 *   bench_sim [JOB.yaml ...]   (default: the three, under $FM_SOURCE_DIR
 *                               or .)
 *
 * Per job: wall and CPU time of the pass, microseconds per accepted step,
 * the real-time factor (simulated seconds per wall second), and where the
 * time of the steps goes (fm_sim_stats): the dynamics (generated M, h,
 * F_gravity, F_spring and the controller's rigid M, h, F_gravity, in the
 * residuals), the structured linear solver (its factorizations and
 * solves), the milling (fm_mill_step), the inverse kinematics, and the
 * rest (IDA itself, TCP pose and Jacobian, residual assembly).  The shares
 * are of the steps' time; the IK called from a factorization is counted
 * in both.  The machine may be shared: compare CPU with wall.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "base/clock.h"
#include "bench/build_info.h"
#include "load/load.h"
#include "sim/simjob.h"

static int bench(const char *path)
{
    fm_error err = {0};
    static fm_simjob sj; // large
    if (fm_simjob_load(&sj, path, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    double t0 = fm_now();
    fm_model *m = fm_model_load(sj.model_file,
                                &(fm_load_opts){FM_BACKEND_CC, NULL, 0},
                                &err);
    double t_load = fm_now() - t0;
    fm_simrun r;
    if (!m || fm_simrun_init(&r, &sj, m, NULL, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        fm_model_free(m);
        fm_simjob_free(&sj);
        return 1;
    }
    clock_t c0 = clock();
    int bad = fm_simrun_run(&r, NULL, NULL, NULL, &err);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    if (bad) {
        fprintf(stderr, "%s\n", err.msg);
    } else {
        const fm_sim_stats *st = &r.st;
        double sim_t = r.t_end - r.traj.node[0].t, tot = st->secs_total;
        double rest = tot - st->secs_dyn - st->secs_ls - st->secs_mill -
                      st->secs_ik;
        printf("%s: %s, %d DOF (%d actuated), %s drive\n", path, m->name,
               m->ndof, m->nact,
               sj.drive == FM_DRIVE_TORQUE ? "computed-torque"
                                           : "prescribed");
        printf("  %.3f s simulated in %ld steps of %.3g s; model load %.2f "
               "s (cc, cached)\n", sim_t, st->steps,
               fm_job_dt(&sj.job), t_load);
        printf("  pass: %.2f s wall, %.2f s cpu; %.2f us per step; real-time "
               "factor %.3f (wall), %.3f (cpu)\n", r.secs, cpu,
               1e6 * tot / fmax(1, st->steps), sim_t / r.secs, sim_t / cpu);
        printf("  shares of the steps' %.2f s: dynamics %.1f%%, linear "
               "solver %.1f%%, milling %.1f%%, IK %.1f%%, rest %.1f%%\n",
               tot, 100 * st->secs_dyn / tot, 100 * st->secs_ls / tot,
               100 * st->secs_mill / tot, 100 * st->secs_ik / tot,
               100 * rest / tot);
        printf("  per step: %.2f us dynamics, %.2f linear solver, %.2f "
               "milling, %.2f IK, %.2f rest\n",
               1e6 * st->secs_dyn / st->steps, 1e6 * st->secs_ls / st->steps,
               1e6 * st->secs_mill / st->steps,
               1e6 * st->secs_ik / st->steps, 1e6 * rest / st->steps);
        printf("  IDA: %ld steps, %.2f residuals and %.2f Newton iterations "
               "per step, %ld factorizations (one per %.0f steps), %ld "
               "error-test and %ld convergence failures\n", st->ida_steps,
               (double)st->res_evals / st->ida_steps,
               (double)st->newton_iters / st->ida_steps, st->lsetups,
               (double)st->ida_steps / fmax(1, st->lsetups), st->err_fails,
               st->conv_fails);
        printf("  deviation in matter along the wall normal: max %.2f um, "
               "RMS %.2f um; 3D: max %.2f um, RMS %.2f um\n",
               1e6 * r.dev_n.max, 1e6 * r.dev_n.rms, 1e6 * r.dev_3d.max,
               1e6 * r.dev_3d.rms);
    }
    fm_simrun_free(&r);
    fm_model_free(m);
    fm_simjob_free(&sj);
    return bad ? 1 : 0;
}

int main(int argc, char **argv)
{
    static const char *const shipped[] = {"toolmass-face", "planar2r-face",
                                          "tx200-face"};
    const char *src = getenv("FM_SOURCE_DIR");
    printf("bench_sim: the coupled simulation, one whole pass per job (one "
           "core)\n");
    fm_bench_print_build(stdout);
    int rc = 0;
    if (argc > 1)
        for (int i = 1; i < argc; i++)
            rc |= bench(argv[i]);
    else
        for (int i = 0; i < 3; i++) {
            char path[1024];
            snprintf(path, sizeof path, "%s/jobs/%s.yaml", src ? src : ".",
                     shipped[i]);
            rc |= bench(path);
        }
    return rc;
}

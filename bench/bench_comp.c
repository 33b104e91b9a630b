/* bench_comp.c: the whole compensation of a robot milling job (default
 * jobs/tx200-face.yaml, with the job's own compensation settings), as
 * `flexmill compensate` runs it but without the outputs, on 1 thread and
 * then on all the cores.
 *
 *   bench_comp [JOB.yaml [THREADS ...]]   (default: 1 and the cores)
 *
 * Per run: wall time, simulations, the time and simulations of each
 * stage, and what stage 4's checkpoints saved (steps its perturbed runs
 * ran against those of full runs).  The nodes of every thread count are
 * compared: they must be the same bits.  The machine may be shared.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/clock.h"
#include "bench/build_info.h"
#include "comp/comp.h"
#include "load/load.h"

// the parameters a run of the job uses (defaults, then the job's)
static double *job_params(const fm_simjob *sj, const fm_model *m,
                          fm_error *err)
{
    fm_simrun r;
    if (fm_simrun_init(&r, sj, m, NULL, err))
        return NULL;
    double *p = malloc((m->nparam + 1) * sizeof *p);
    if (p)
        memcpy(p, r.param, m->nparam * sizeof *p);
    fm_simrun_free(&r);
    return p;
}

static int same_nodes(const fm_traj *a, const fm_traj *b)
{
    if (a->n != b->n)
        return 0;
    for (int i = 0; i < a->n; i++)
        if (memcmp(a->node[i].p, b->node[i].p, sizeof a->node[i].p) ||
            memcmp(a->node[i].v, b->node[i].v, sizeof a->node[i].v) ||
            a->node[i].t != b->node[i].t)
            return 0;
    return 1;
}

int main(int argc, char **argv)
{
    const char *src = getenv("FM_SOURCE_DIR");
    char def[1024];
    snprintf(def, sizeof def, "%s/jobs/tx200-face.yaml", src ? src : ".");
    const char *job = argc > 1 ? argv[1] : def;
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    int threads[16], nt = 0;
    for (int i = 2; i < argc && nt < 16; i++)
        threads[nt++] = atoi(argv[i]);
    if (nt == 0) {
        threads[nt++] = 1;
        if (nc > 1)
            threads[nt++] = (int)nc;
    }
    printf("bench_comp: the compensation of %s (no outputs)\n", job);
    fm_bench_print_build(stdout);

    fm_error err = {0};
    static fm_simjob sj; // large
    fm_comp_cfg cfg;
    fm_comp_cfg_defaults(&cfg);
    if (fm_simjob_load(&sj, job, &err) ||
        fm_comp_cfg_from_job(&cfg, job, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    fm_model *m = fm_model_load(sj.model_file,
                                &(fm_load_opts){FM_BACKEND_CC, NULL, 0},
                                &err);
    double *p = m ? job_params(&sj, m, &err) : NULL;
    if (!p) {
        fprintf(stderr, "%s\n", err.msg);
        fm_model_free(m);
        fm_simjob_free(&sj);
        return 1;
    }
    fm_traj first = {0};
    int rc = 0;
    for (int k = 0; k < nt && rc == 0; k++) {
        cfg.threads = threads[k];
        fm_traj out = {0};
        fm_comp_result res;
        double t0 = fm_now();
        if (fm_comp_run(&sj, m, p, &cfg, &out, &res, NULL, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            rc = 1;
            break;
        }
        double wall = fm_now() - t0;
        const fm_comp_eval *e0 = &res.stage[0].eval;
        const fm_comp_eval *e1 = &res.stage[res.nstage - 1].eval;
        printf("%d thread(s): %.1f s wall, %ld simulations, %d nodes "
               "added\n", threads[k], wall, res.sims, res.nodes_added);
        for (int i = 0; i < res.nstage; i++)
            printf("  %-10s %5.1f s %4ld simulations%s\n", res.stage[i].name,
                   res.stage[i].secs, res.stage[i].sims,
                   res.stage[i].accepted ? "" : " (not kept)");
        if (res.fd_steps_full > 0)
            printf("  stage 4's perturbed runs ran %.0f%% of the steps of "
                   "full runs\n", 100.0 * res.fd_steps / res.fd_steps_full);
        printf("  in matter, normal max %.1f -> %.1f um, RMS %.1f -> %.1f "
               "um; 3D max %.1f -> %.1f um, RMS %.1f -> %.1f um\n",
               1e6 * e0->dev_n.max, 1e6 * e1->dev_n.max, 1e6 * e0->dev_n.rms,
               1e6 * e1->dev_n.rms, 1e6 * e0->dev_3d.max,
               1e6 * e1->dev_3d.max, 1e6 * e0->dev_3d.rms,
               1e6 * e1->dev_3d.rms);
        if (k == 0) {
            first = out;
        } else {
            printf("  nodes %s those of %d thread(s)\n",
                   same_nodes(&first, &out) ? "identical to" : "DIFFER from",
                   threads[0]);
            rc |= !same_nodes(&first, &out);
            fm_traj_free(&out);
        }
        fm_comp_result_free(&res);
    }
    fm_traj_free(&first);
    free(p);
    fm_model_free(m);
    fm_simjob_free(&sj);
    return rc;
}

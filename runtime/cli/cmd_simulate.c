/* cmd_simulate.c: `flexmill simulate JOB.yaml -o OUTDIR`, the coupled
 * simulation of a robot milling a job (sim/) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "base/out.h"
#include "cli/cli.h"
#include "cli/cli_model.h"
#include "load/load.h"
#include "sim/simjob.h"

static void help(void)
{
    printf("usage: flexmill simulate JOB.yaml -o OUTDIR [options]\n\n"
           "Simulate the job's robot (the flexible model, driven by the "
           "inverse-dynamics\ncontroller of its rigid model through "
           "second-order inverse kinematics)\nmilling the job's workpiece, "
           "integrated by SUNDIALS IDA.  Writes, each\natomically:\n"
           "  OUTDIR/timeseries.csv  per step: t, target and simulated TCP, "
           "deviation\n"
           "                         (3D and along the wall normal), q, "
           "torques u,\n"
           "                         cutting wrench, in-matter flag (SI)\n"
           "  OUTDIR/workpiece.stl   the machined workpiece\n"
           "  OUTDIR/summary.json    TCP deviation in matter (max, RMS, "
           "mean; along the\n"
           "                         wall normal and 3D), surface error, "
           "real-time factor,\n"
           "                         integrator statistics\n"
           "  OUTDIR/deviation.svg, deviation.png  x deviation against y "
           "(paper Fig. 4a)\n"
           "  OUTDIR/forces.svg, forces.png        cutting forces against "
           "time\n\n"
           "options:\n"
           "  -o, --out DIR     output directory (created if missing)\n"
           "  --model FILE      robot model instead of the job's "
           "robot.model\n"
           "  --nodes FILE      send these trajectory nodes (a node file, "
           "e.g. the\n"
           "                    nodes.yaml of `flexmill compensate`) instead "
           "of the\n"
           "                    job's path; the error is still measured "
           "against the job's path\n"
           "  --param NAME=V    override a model parameter (repeatable; "
           "after the job's)\n"
           "  --backend B       cc (default: system compiler, cached) or "
           "tcc\n"
           "  --every N         timeseries.csv (and the plots) every N-th "
           "step only (1);\n"
           "                    summary.json still counts every step\n"
           "  --no-plots        skip the plots (gnuplot)\n"
           "  --progress        report progress on stderr\n\n"
           "The job format (robot:, controller:, integrator:) is in "
           "docs/job-format.md,\nthe method in docs/simulation.md.\n"
           "exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

typedef struct rows {
    FILE *f;
    int n, na;
    long every; /* write every every-th step (the statistics see all) */
} rows;

// timeseries.csv header
static void csv_header(rows *w)
{
    fprintf(w->f, "t,phi,x_t,y_t,z_t,x,y,z,dx,dy,dz,dn,in_matter,engaged,"
            "x_s,y_s,z_s");
    for (int i = 0; i < w->n; i++)
        fprintf(w->f, ",q%d", i);
    for (int i = 0; i < w->na; i++)
        fprintf(w->f, ",u%d", i);
    fprintf(w->f, ",Fx,Fy,Fz,Mx,My,Mz\n");
}

// one row: the ideal path (x_t..), the simulated TCP, their difference,
// the path sent to the robot (x_s..: differs once compensated)
static void csv_row(void *ctx, const fm_simrun *r, const fm_simrun_step *st)
{
    (void)r;
    rows *w = ctx;
    FILE *f = w->f;
    const fm_sim_out *o = st->o;
    if (st->k % w->every != 0)
        return;
    fprintf(f, "%.9g,%.9g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.6g,%.6g,"
            "%.6g,%.6g,%d,%d,%.12g,%.12g,%.12g", o->t, o->phi, st->ideal[0],
            st->ideal[1], st->ideal[2], o->tcp[0], o->tcp[1], o->tcp[2],
            st->dev[0], st->dev[1], st->dev[2], st->dev_n, st->in_matter,
            o->engaged, o->target.p[0], o->target.p[1], o->target.p[2]);
    for (int i = 0; i < w->n; i++)
        fprintf(f, ",%.10g", o->q[i]);
    for (int i = 0; i < w->na; i++)
        fprintf(f, ",%.8g", o->u[i]);
    for (int i = 0; i < 6; i++)
        fprintf(f, ",%.6g", o->wrench[i]);
    fputc('\n', f);
}

static void json_stat(fm_json *js, const char *key, const fm_stat *s)
{
    fm_json_obj(js, key);
    fm_json_num(js, "max", s->max);
    fm_json_num(js, "rms", s->rms);
    fm_json_num(js, "mean", s->mean);
    fm_json_end_obj(js);
}

static void write_summary(FILE *f, const fm_simjob *sj, const fm_simrun *r,
                          const fm_stock_diff *d)
{
    const fm_sim_stats *st = &r->st;
    double sim_t = r->t_end - r->traj.node[0].t;
    fm_json js;
    fm_json_init(&js, f);
    fm_json_obj(&js, NULL);
    fm_json_str(&js, "job", sj->job.file);
    fm_json_str(&js, "model", r->model->name);
    fm_json_str(&js, "drive", sj->drive == FM_DRIVE_TORQUE ?
                "computed-torque" : "prescribed");
    fm_json_int(&js, "steps", r->steps);
    fm_json_int(&js, "steps_in_matter", r->steps_cut);
    fm_json_num(&js, "dt", fm_job_dt(&sj->job));
    fm_json_num(&js, "duration", sim_t);
    fm_json_obj(&js, "deviation_in_matter");
    fm_json_str(&js, "units", "m; normal: along the machined wall's normal, "
                "positive into the wall");
    json_stat(&js, "normal", &r->dev_n);
    json_stat(&js, "3d", &r->dev_3d);
    fm_json_end_obj(&js);
    fm_json_obj(&js, "surface_error");
    fm_json_num(&js, "rms", d->all.rms);
    fm_json_num(&js, "max_abs", d->all.max_abs);
    fm_json_num(&js, "mean", d->all.mean);
    fm_json_int(&js, "points", d->all.n);
    fm_json_end_obj(&js);
    cli_json_motor_torque(&js, "motor_torque", r->model,
                          sj->drive == FM_DRIVE_TORQUE, r->u_peak,
                          r->t_u_peak);
    fm_json_obj(&js, "performance");
    fm_json_num(&js, "wall_seconds", r->secs);
    fm_json_num(&js, "real_time_factor", sim_t / r->secs);
    fm_json_num(&js, "us_per_step", 1e6 * st->secs_total / fmax(1, st->steps));
    fm_json_num(&js, "dynamics_s", st->secs_dyn);
    fm_json_num(&js, "linear_solver_s", st->secs_ls);
    fm_json_num(&js, "milling_s", st->secs_mill);
    fm_json_num(&js, "ik_s", st->secs_ik);
    fm_json_end_obj(&js);
    fm_json_obj(&js, "integrator");
    fm_json_str(&js, "method", "SUNDIALS IDA (BDF), structured Newton "
                "solver (cj^2 M + cj D + K)");
    fm_json_int(&js, "ida_steps", st->ida_steps);
    fm_json_int(&js, "residuals", st->res_evals);
    fm_json_int(&js, "newton_iterations", st->newton_iters);
    fm_json_int(&js, "setups", st->lsetups);
    fm_json_int(&js, "solves", st->lsolves);
    fm_json_int(&js, "error_test_failures", st->err_fails);
    fm_json_int(&js, "convergence_failures", st->conv_fails);
    fm_json_int(&js, "ik_calls", st->ik_calls);
    fm_json_end_obj(&js);
    fm_json_end_obj(&js);
    fm_json_done(&js);
}

static const char *const plot_name[4] = {"deviation.svg", "forces.svg",
                                          "deviation.png", "forces.png"};

// the plots, through gnuplot, from the time series at csv: SVG and PNG of
// the deviation and the forces, each into dir/NAME.tmp (plots_commit
// renames them once every output is complete)
static int plots(const char *dir, const char *csv, fm_error *err)
{
    static const char *const term[2] = {"svg size 900,600",
                                        "pngcairo size 900,600"};
    char gp[8192];
    for (int k = 0; k < 2; k++) {
        char tdev[1100], tfrc[1100];
        snprintf(tdev, sizeof tdev, "%s/%s.tmp", dir, plot_name[2 * k]);
        snprintf(tfrc, sizeof tfrc, "%s/%s.tmp", dir, plot_name[2 * k + 1]);
        snprintf(gp, sizeof gp,
                 "set datafile separator ','\nset terminal %s\n"
                 "set output '%s'\nset grid\n"
                 "set xlabel 'y target (mm)'\nset ylabel 'x deviation (um)'\n"
                 "set title 'TCP deviation along x against y'\n"
                 "plot '%s' every 4::1 using ($4*1e3):($9*1e6) with lines "
                 "lw 1 title 'all steps', '' every 4::1 using ($4*1e3):"
                 "($13 > 0 ? $9*1e6 : 1/0) with lines lw 2 title "
                 "'in matter'\n"
                 "set output '%s'\nset xlabel 't (s)'\nset ylabel 'N'\n"
                 "set title 'cutting force on the tool (base frame)'\n"
                 "plot '%s' every ::1 using 1:(column('Fx')) with lines "
                 "title 'Fx', '' every ::1 using 1:(column('Fy')) with lines "
                 "title 'Fy', '' every ::1 using 1:(column('Fz')) with lines "
                 "title 'Fz'\n", term[k], tdev, csv, tfrc, csv);
        FILE *p = popen("gnuplot 2>&1", "w");
        if (!p) {
            fm_error_set(err, FM_FAIL, "cannot run gnuplot");
            return FM_FAIL;
        }
        fputs(gp, p);
        if (pclose(p) != 0) {
            remove(tdev), remove(tfrc);
            fm_error_set(err, FM_FAIL, "gnuplot failed (is gnuplot-nox "
                         "installed? scripts/setup.sh installs it)");
            return FM_FAIL;
        }
    }
    return FM_OK;
}

// rename (commit = 1) or remove (0) the plots' temporary files
static int plots_commit(const char *dir, int commit, fm_error *err)
{
    for (int i = 0; i < 4; i++) {
        char tmp[1100], dst[1100];
        snprintf(tmp, sizeof tmp, "%s/%s.tmp", dir, plot_name[i]);
        snprintf(dst, sizeof dst, "%s/%s", dir, plot_name[i]);
        if (!commit)
            remove(tmp);
        else if (rename(tmp, dst)) {
            fm_error_set(err, FM_FAIL, "%s: cannot write the plots", dir);
            return FM_FAIL;
        }
    }
    return FM_OK;
}

int cmd_simulate(int argc, char **argv)
{
    const char *job_path = NULL, *outdir = NULL, *model_path = NULL;
    const char *backend = NULL, *nodes_path = NULL;
    int progress = 0, noplots = 0, np = 0;
    long every = 1;
    const char *params[FM_SIM_MAXPARAM];
    if (cli_wants_help(argc, argv)) {
        help();
        return FM_OK;
    }
    for (int i = 1; i < argc; i++) {
        const char *v;
        if (cli_opt(argc, argv, &i, "-o", &v) ||
            cli_opt(argc, argv, &i, "--out", &v))
            outdir = v;
        else if (cli_opt(argc, argv, &i, "--model", &v))
            model_path = v;
        else if (cli_opt(argc, argv, &i, "--nodes", &v))
            nodes_path = v;
        else if (cli_opt(argc, argv, &i, "--backend", &v))
            backend = v;
        else if (cli_opt(argc, argv, &i, "--param", &v)) {
            if (np == FM_SIM_MAXPARAM)
                return cli_usage_error("simulate", "too many --param");
            params[np++] = v;
        } else if (cli_opt(argc, argv, &i, "--every", &v)) {
            char *end;
            every = strtol(v, &end, 10);
            if (end == v || *end || every < 1 || every > 1000000)
                return cli_usage_error("simulate", "--every: '%s' is not a "
                                       "whole number in [1, 1000000]", v);
        } else if (!strcmp(argv[i], "--progress"))
            progress = 1;
        else if (!strcmp(argv[i], "--no-plots"))
            noplots = 1;
        else if (argv[i][0] == '-')
            return cli_usage_error("simulate", "unknown option '%s'",
                                   argv[i]);
        else if (job_path)
            return cli_usage_error("simulate", "more than one job file");
        else
            job_path = argv[i];
    }
    if (!job_path || !outdir)
        return cli_usage_error("simulate", "need JOB.yaml and -o OUTDIR");

    fm_error err = {0};
    static fm_simjob sj; // large: keep it off the stack
    if (fm_simjob_load(&sj, job_path, &err))
        return cli_report(&err);
    if (model_path)
        snprintf(sj.model_file, sizeof sj.model_file, "%s", model_path);
    fm_load_opts lo = {sj.backend, NULL, 0};
    if (backend && cli_backend("simulate", backend, &lo.backend)) {
        fm_simjob_free(&sj);
        return FM_BADINPUT;
    }
    fm_model *m = NULL;
    fm_simrun run = {0};
    fm_traj nodes = {0};
    fm_out ot = {0}, os = {0}, oj = {0};
    int rc = -1;
    char path[1024];
    FILE *f;
    if (progress)
        fprintf(stderr, "simulate: loading %s (%s)\n", sj.model_file,
                lo.backend == FM_BACKEND_CC ? "cc" : "tcc");
    if (nodes_path && fm_traj_load(&nodes, nodes_path, &err))
        goto done;
    if (!(m = fm_model_load(sj.model_file, &lo, &err)) ||
        fm_simrun_init(&run, &sj, m, nodes_path ? &nodes : NULL, &err))
        goto done;
    for (int i = 0; i < np; i++) // --param NAME=V, after the job's
        if (cli_param_set(m, run.param, params[i], &err))
            goto done;
    if (fm_mkdir_p(outdir, &err) ||
        fm_path_join(path, sizeof path, outdir, "timeseries.csv") ||
        !(f = fm_out_open(&ot, path, &err)))
        goto done;
    rows w = {f, m->ndof, m->nact, every};
    csv_header(&w);
    cli_progress prog = {0};
    fm_progress pr = {cli_progress_print, &prog};
    // every output is complete before any replaces a previous one
    if (fm_simrun_run(&run, csv_row, &w, progress ? &pr : NULL, &err))
        goto done;
    if (fflush(ot.f)) {
        fm_error_set(&err, FM_FAIL, "%s: write error", ot.path);
        goto done;
    }
    fm_stock_diff diff;
    if (fm_stock_compare(run.stock, run.ideal, &diff, NULL, &err) ||
        fm_path_join(path, sizeof path, outdir, "workpiece.stl") ||
        !(f = fm_out_open(&os, path, &err)) ||
        fm_stock_write_stl(run.stock, f, &err))
        goto done;
    if (fm_path_join(path, sizeof path, outdir, "summary.json") ||
        !(f = fm_out_open(&oj, path, &err)))
        goto done;
    write_summary(f, &sj, &run, &diff);
    if (!noplots && plots(outdir, ot.tmp, &err))
        goto done;
    if (fm_out_commit(&ot, &err) || fm_out_commit(&os, &err) ||
        fm_out_commit(&oj, &err) ||
        (!noplots && plots_commit(outdir, 1, &err)))
        goto done;
    if (sj.drive == FM_DRIVE_TORQUE)
        cli_warn_motor_torque("simulate", NULL, m, run.u_peak, run.t_u_peak);
    if (progress)
        fprintf(stderr, "simulate: %.3f s simulated in %.2f s (%.2fx real "
                "time); deviation along the wall normal in matter: max "
                "%.2f um, RMS %.2f um; outputs in %s\n",
                run.t_end - run.traj.node[0].t, run.secs,
                (run.t_end - run.traj.node[0].t) / run.secs,
                run.dev_n.max * 1e6, run.dev_n.rms * 1e6, outdir);
    rc = 0;
done:
    fm_out_abort(&ot);
    fm_out_abort(&os);
    fm_out_abort(&oj);
    if (rc && outdir)
        plots_commit(outdir, 0, NULL);
    fm_simrun_free(&run);
    fm_traj_free(&nodes);
    fm_model_free(m);
    fm_simjob_free(&sj);
    return rc ? cli_report(&err) : FM_OK;
}

/* cmd_mill.c: `flexmill mill JOB.yaml -o OUTDIR`, a job milled with an
 * ideally stiff machine */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/clock.h"
#include "base/out.h"
#include "cli/cli.h"
#include "job/job.h"
#include "load/load.h"
#include "mill/mesh.h"
#include "millrun/millrun.h"

/* a boundary point has moved when its deviation from the ideal workpiece
 * exceeds this, m: far below any machining tolerance (1-10 um), far above
 * the rounding of the comparison (1e-12 m) */
#define MILL_MOVED_MIN 1e-7

// the --help text
static void help(void)
{
    printf("usage: flexmill mill JOB.yaml -o OUTDIR [--all-points] "
           "[--progress]\n\n"
           "Mill the job with an ideally stiff machine: the tool follows "
           "the path\n(plus the job's optional offset) exactly.  Writes, "
           "each atomically:\n"
           "  OUTDIR/forces.csv      t, spindle angle, Fx, Fy, Fz (on the "
           "tool, stock\n"
           "                         frame, N), engaged teeth, per time "
           "step\n"
           "  OUTDIR/workpiece.stl   the machined workpiece (binary STL, "
           "m; flat faces\n"
           "                         merged)\n"
           "  OUTDIR/workpiece.vtp   the same surface with the deviation "
           "from the ideal\n"
           "                         part as a point field (VTK XML "
           "PolyData, m; ParaView)\n"
           "  OUTDIR/deviations.csv  machined minus ideal boundary per "
           "dexel end (eq. 11),\n"
           "                         the ends moved by more than 0.1 um\n"
           "  OUTDIR/summary.json    volumes, force statistics, surface "
           "errors per face,\n"
           "                         timings\n\n"
           "  -o, --out DIR   output directory (created if missing)\n"
           "  --all-points    deviations.csv lists every dexel end, moved "
           "or not\n"
           "  --progress      report progress on stderr\n\n"
           "The job format is described in docs/job-format.md.\n"
           "exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

// forces.csv, one row per step
static void write_row(void *ctx, double t, double phi, const fm_mill_out *o)
{
    fprintf((FILE *)ctx, "%.9g,%.9g,%.9g,%.9g,%.9g,%d\n", t, phi,
            o->force[0], o->force[1], o->force[2], o->engaged);
}

// {x: {mean, rms, min, max}, y: ..., z: ...}
static void json_stats(fm_json *js, const char *key, const fm_axis_stats *s)
{
    static const char *const ax[3] = {"x", "y", "z"};
    fm_json_obj(js, key);
    for (int k = 0; k < 3; k++) {
        fm_json_obj(js, ax[k]);
        fm_json_num(js, "mean", s[k].mean);
        fm_json_num(js, "rms", s[k].rms);
        fm_json_num(js, "min", s[k].min);
        fm_json_num(js, "max", s[k].max);
        fm_json_end_obj(js);
    }
    fm_json_end_obj(js);
}

// one face of the surface-error summary
static void json_face(fm_json *js, const char *key, const fm_face_err *f)
{
    fm_json_obj(js, key);
    fm_json_int(js, "points", f->n);
    fm_json_num(js, "mean", f->mean);
    fm_json_num(js, "rms", f->rms);
    fm_json_num(js, "max_abs", f->max_abs);
    fm_json_end_obj(js);
}

// summary.json
// what the geometry outputs hold and cost
typedef struct out_stats {
    long stl_triangles, vtp_points, csv_rows, quads, quads_merged;
    int all_points;
    double secs_mesh, secs_stl, secs_vtp, secs_csv, secs_total;
} out_stats;

static void write_summary(FILE *f, const fm_job *j, const fm_run *r,
                          const fm_stock_diff *d, const out_stats *o)
{
    static const char *const faces[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};
    fm_json js;
    fm_json_init(&js, f);
    fm_json_obj(&js, NULL);
    fm_json_str(&js, "job", j->file);
    fm_json_str(&js, "material", j->mill.mat.name);
    fm_json_bool(&js, "material_stand_in", j->mill.mat.stand_in);
    fm_json_str(&js, "force_convention", "on the tool, stock frame, N");
    fm_json_int(&js, "steps", r->steps);
    fm_json_num(&js, "dt", r->dt);
    fm_json_num(&js, "duration", r->duration);
    fm_json_obj(&js, "volume");
    fm_json_num(&js, "block", r->vol_block);
    fm_json_num(&js, "removed", r->vol_removed);
    fm_json_num(&js, "removed_ideal", r->vol_ideal_removed);
    fm_json_num(&js, "expected_ap_ae_L", r->expected);
    fm_json_num(&js, "ap", r->ap);
    fm_json_num(&js, "ae", r->ae);
    fm_json_num(&js, "L", r->len);
    fm_json_end_obj(&js);
    json_stats(&js, "force", r->force);
    json_stats(&js, "force_cutting", r->force_cut);
    fm_json_int(&js, "steps_cutting", r->steps_cut);
    fm_json_num(&js, "t_first_cut", r->steps_cut ? r->t_first_cut : NAN);
    fm_json_num(&js, "t_last_cut", r->steps_cut ? r->t_last_cut : NAN);
    fm_json_obj(&js, "surface_error");
    for (int i = 0; i < 6; i++)
        json_face(&js, faces[i], &d->face[i]);
    json_face(&js, "all", &d->all);
    fm_json_nums(&js, "sum_abs_xyz", d->sum_abs, 3);
    double topo[3] = {d->topo[0], d->topo[1], d->topo[2]};
    fm_json_nums(&js, "rays_topology_changed_xyz", topo, 3);
    fm_json_end_obj(&js);
    fm_json_obj(&js, "seconds");
    fm_json_num(&js, "ideal", r->secs_ideal);
    fm_json_num(&js, "mill", r->secs_mill);
    fm_json_num(&js, "outputs", o->secs_total);
    fm_json_obj(&js, "output_parts");
    fm_json_num(&js, "mesh", o->secs_mesh);
    fm_json_num(&js, "stl", o->secs_stl);
    fm_json_num(&js, "vtp", o->secs_vtp);
    fm_json_num(&js, "compare_csv", o->secs_csv);
    fm_json_end_obj(&js);
    fm_json_end_obj(&js);
    fm_json_obj(&js, "outputs");
    fm_json_int(&js, "stl_triangles", o->stl_triangles);
    fm_json_int(&js, "lattice_quads", o->quads);
    fm_json_int(&js, "lattice_quads_merged", o->quads_merged);
    fm_json_int(&js, "vtp_points", o->vtp_points);
    fm_json_num(&js, "moved_threshold", MILL_MOVED_MIN);
    fm_json_bool(&js, "csv_all_points", o->all_points);
    fm_json_int(&js, "csv_rows", o->csv_rows);
    fm_json_end_obj(&js);
    fm_json_end_obj(&js);
    fm_json_done(&js);
}

// open OUTDIR/name through fm_out
static FILE *open_out(fm_out *o, const char *dir, const char *name,
                      fm_error *err)
{
    char path[1024];
    if (fm_path_join(path, sizeof path, dir, name)) {
        fm_error_set(err, FM_BADINPUT, "%s: output path too long", dir);
        return NULL;
    }
    return fm_out_open(o, path, err);
}

// parse, run, write the four outputs
int cmd_mill(int argc, char **argv)
{
    const char *job_path = NULL, *outdir = NULL;
    int progress = 0, all_points = 0;
    if (cli_wants_help(argc, argv)) {
        help();
        return FM_OK;
    }
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-o") || !strcmp(argv[i], "--out")) {
            if (++i == argc)
                return cli_usage_error("mill", "%s needs a directory",
                                       argv[i - 1]);
            outdir = argv[i];
        } else if (!strcmp(argv[i], "--progress")) {
            progress = 1;
        } else if (!strcmp(argv[i], "--all-points")) {
            all_points = 1;
        } else if (argv[i][0] == '-') {
            return cli_usage_error("mill", "unknown option '%s'", argv[i]);
        } else if (job_path) {
            return cli_usage_error("mill", "more than one job file");
        } else {
            job_path = argv[i];
        }
    }
    if (!job_path || !outdir)
        return cli_usage_error("mill", "need JOB.yaml and -o OUTDIR");

    fm_error err = {0};
    fm_job job;
    char shipped[1200];
    job_path = cli_shipped(job_path, "jobs", shipped, sizeof shipped);
    if (fm_job_load(&job, job_path, NULL, &err))
        return cli_report(&err);
    fm_run run = {0};
    fm_out of = {0}, os = {0}, ov = {0}, od = {0}, oj = {0};
    fm_mesh mesh = {0};
    out_stats st = {0};
    st.all_points = all_points;
    FILE *f;
    int rc = -1;
    if (fm_mkdir_p(outdir, &err) ||
        !(f = open_out(&of, outdir, "forces.csv", &err)))
        goto done;
    fprintf(f, "t,phi,Fx,Fy,Fz,engaged\n");
    cli_progress prog = {0};
    fm_progress pr = {cli_progress_print, &prog};
    if (fm_job_run(&job, &run, write_row, f, progress ? &pr : NULL, &err) ||
        fm_out_commit(&of, &err))
        goto done;
    // the surface once, with its deviation, for the STL and the .vtp
    double t0 = fm_now(), t1;
    if (fm_stock_mesh(run.stock, run.ideal, MILL_MOVED_MIN, &mesh, &err))
        goto done;
    st.stl_triangles = mesh.ntri;
    st.quads = mesh.quads;
    st.quads_merged = mesh.quads_merged;
    st.secs_mesh = (t1 = fm_now()) - t0;
    char title[80];
    double lo[3], hi[3], h;
    fm_stock_bounds(run.stock, lo, hi, &h);
    snprintf(title, sizeof title, "flexmill workpiece, tri-dexel spacing %g m",
             h);
    if (!(f = open_out(&os, outdir, "workpiece.stl", &err)) ||
        fm_mesh_write_stl(&mesh, f, title, &err) || fm_out_commit(&os, &err))
        goto done;
    st.secs_stl = fm_now() - t1;
    t1 = fm_now();
    if (!(f = open_out(&ov, outdir, "workpiece.vtp", &err)) ||
        fm_mesh_write_vtp(&mesh, f, &st.vtp_points, &err) ||
        fm_out_commit(&ov, &err))
        goto done;
    st.secs_vtp = fm_now() - t1;
    t1 = fm_now();
    fm_stock_diff diff;
    if (!(f = open_out(&od, outdir, "deviations.csv", &err)))
        goto done;
    fprintf(f, "axis,i,j,s_ideal,s_actual,deviation\n");
    if (fm_stock_compare_csv(run.stock, run.ideal, &diff, f,
                             all_points ? -1 : MILL_MOVED_MIN, &st.csv_rows,
                             &err) ||
        fm_out_commit(&od, &err))
        goto done;
    st.secs_csv = fm_now() - t1;
    if (!(f = open_out(&oj, outdir, "summary.json", &err)))
        goto done;
    st.secs_total = fm_now() - t0;
    write_summary(f, &job, &run, &diff, &st);
    if (fm_out_commit(&oj, &err))
        goto done;
    if (progress)
        fprintf(stderr, "mill: removed %.6g mm^3 in %.2f s; outputs in %s\n",
                run.vol_removed * 1e9, run.secs_mill, outdir);
    rc = 0;
done:
    fm_out_abort(&of);
    fm_out_abort(&os);
    fm_out_abort(&ov);
    fm_out_abort(&od);
    fm_mesh_free(&mesh);
    fm_out_abort(&oj);
    fm_run_free(&run);
    fm_job_free(&job);
    return rc ? cli_report(&err) : FM_OK;
}

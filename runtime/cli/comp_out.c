/* comp_out.c: what `flexmill compensate` writes (comp_out.h).
 *
 *   nodes.yaml         the compensated nodes (docs/trajectory.md)
 *   path.nc            the compensated path as G-code, stock frame
 *   trajectories.csv   per step: the ideal path, and the path sent and the
 *                      simulated TCP of the initial, repositioned and final
 *                      nodes (three more simulations, run in parallel)
 *   summary.json       the error and the work per stage, the settings
 *   deviation, entry, exit, cost (.svg, .png)   gnuplot
 *   report.html        all of it, the SVGs inlined
 *
 * Every file is staged: written under a temporary name beside its
 * destination (base/out.h), closed, and only once all of them are
 * complete renamed into place together, report.html last.  A run that
 * fails or is killed before that point leaves the previous results as
 * they were, byte for byte.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/num.h"
#include "base/out.h"
#include "base/par.h"
#include "base/se3.h"
#include "cli/cli.h"
#include "cli/comp_out.h"

//---- staged files ----

#define NSTAGED 24

typedef struct staged {
    const char *dir;
    fm_out f[NSTAGED];
    int n;
} staged;

// open dir/name for writing under a temporary name
static FILE *stage_open(staged *s, const char *name, fm_error *err)
{
    char path[1024];
    if (s->n == NSTAGED) {
        fm_error_set(err, FM_FAIL, "compensate: too many output files");
        return NULL;
    }
    if (fm_path_join(path, sizeof path, s->dir, name)) {
        fm_error_set(err, FM_BADINPUT, "%s: output path too long", s->dir);
        return NULL;
    }
    FILE *f = fm_out_open(&s->f[s->n], path, err);
    if (f)
        s->n++;
    return f;
}

// the temporary name of the last staged file
static const char *stage_tmp(const staged *s)
{
    return s->f[s->n - 1].tmp;
}

// the last staged file is complete: flush and close it, still under its
// temporary name (fm_out_commit would rename it at once)
static int stage_close(staged *s, fm_error *err)
{
    fm_out *o = &s->f[s->n - 1];
    int bad = ferror(o->f) != 0;
    bad |= fflush(o->f) != 0;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad) {
        fm_error_set(err, FM_FAIL, "%s: write failed: %s", o->path,
                     FM_STRERROR(errno));
        return FM_FAIL;
    }
    return FM_OK;
}

// rename every staged file into place, in the order staged
static int stage_commit(staged *s, fm_error *err)
{
    for (int i = 0; i < s->n; i++) {
        fm_out *o = &s->f[i];
        if (rename(o->tmp, o->path) != 0) {
            fm_error_set(err, FM_FAIL, "%s: cannot rename into place: %s",
                         o->path, FM_STRERROR(errno));
            return FM_FAIL;
        }
        o->tmp[0] = 0;
    }
    return FM_OK;
}

// remove what is left under temporary names
static void stage_abort(staged *s)
{
    for (int i = 0; i < s->n; i++)
        fm_out_abort(&s->f[i]);
}

//---- frames ----

/* the stock frame: p_stock = R^T (p_base - T) */
typedef struct frame {
    double T[12], Ti[12]; /* stock in base, base in stock (p, R) */
} frame;

static void frame_of(const fm_job *j, frame *fr)
{
    fm_se3_from_xyzrpy(j->placement, fr->T);
    fm_se3_inv(fr->T, fr->Ti);
}

//---- path.nc ----

/* one sample of the compensated trajectory: time, stock position, and
 * the vertex it would be as written (mm to 5 decimals, read back) */
typedef struct gsample {
    double t, s[3], q[3];
} gsample;

// x (m) as the G-code reader will see it: %.5f mm, back to m
static double as_written(double x)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.5f", x * 1e3);
    return fm_strtod(buf, NULL) * 1e-3;
}

// whether the chord a -> b, run at constant speed from t_a to t_b, passes
// within tol of every sample between them at the sample's own time
static int chord_ok(const gsample *g, long a, long b, double tol)
{
    double h = g[b].t - g[a].t;
    for (long k = a + 1; k < b; k++) {
        double w = (g[k].t - g[a].t) / h, d2 = 0;
        for (int i = 0; i < 3; i++) {
            double e = g[k].s[i] - (g[a].q[i] + w * (g[b].q[i] - g[a].q[i]));
            d2 += e * e;
        }
        if (d2 > tol * tol)
            return 0;
    }
    return 1;
}

// the farthest vertex b > a with a valid chord: doubling, then bisection
static long chord_end(const gsample *g, long a, long n, double tol)
{
    long good = a + 1, bad = -1;
    for (long len = 2;; len *= 2) {
        long b = a + len < n - 1 ? a + len : n - 1;
        if (b <= good)
            return good;
        if (!chord_ok(g, a, b, tol)) {
            bad = b;
            break;
        }
        good = b;
        if (b == n - 1)
            return good;
    }
    while (bad - good > 1) {
        long mid = good + (bad - good) / 2;
        if (chord_ok(g, a, mid, tol))
            good = mid;
        else
            bad = mid;
    }
    return good;
}

/* the samples of tr in the stock frame, every dt, with node times added
 * (the corners of pdd); *pdd_max the largest |p''| seen */
static gsample *gsamples(const fm_traj *tr, const frame *fr, double dt,
                         long *n, double *pdd_max, fm_error *err)
{
    double t0 = tr->node[0].t, t1 = tr->node[tr->n - 1].t;
    long m = (long)ceil((t1 - t0) / dt - 1e-9);
    long cap = m + 1 + tr->n;
    gsample *g = malloc(cap * sizeof *g);
    if (!g) {
        fm_error_set(err, FM_FAIL, "out of memory (G-code samples)");
        return NULL;
    }
    long k = 0;
    int nd = 1;
    *pdd_max = 0;
    for (long i = 0; i <= m; i++) {
        double t = i < m ? t0 + i * dt : t1;
        // a node between the last sample and this one comes first
        while (nd < tr->n - 1 && tr->node[nd].t < t) {
            if (k == 0 || tr->node[nd].t > g[k - 1].t)
                g[k++].t = tr->node[nd].t;
            nd++;
        }
        if (k > 0 && t <= g[k - 1].t)
            continue;
        g[k++].t = t;
    }
    for (long i = 0; i < k; i++) {
        fm_traj_pt x;
        fm_traj_sample(tr, g[i].t, &x);
        fm_se3_apply(fr->Ti, x.p, g[i].s);
        for (int a = 0; a < 3; a++)
            g[i].q[a] = as_written(g[i].s[a]);
        *pdd_max = fmax(*pdd_max, fm_v3_norm(x.pdd));
    }
    *n = k;
    return g;
}

typedef struct gcode_info {
    long moves;     /* G1 lines                                   */
    double dt;      /* sample interval                            */
    double tol;     /* stated tolerance, m                        */
} gcode_info;

/* path.nc: G1 moves within tol of the compensated trajectory in space and
 * time (hence within tol of the polyline), F from the local speed */
static int write_gcode(FILE *f, const fm_comp_outputs *o, double tol,
                       gcode_info *info, fm_error *err)
{
    const fm_job *j = &o->sj->job;
    const fm_traj *tr = o->nodes;
    frame fr;
    frame_of(j, &fr);
    // samples dense enough that the trajectory between two of them stays
    // within a tenth of tol of their chord: |p''| dt^2 / 8 <= tol / 10
    double dt = fm_job_dt(j), pdd = 0, margin = 0;
    gsample *g = NULL;
    long n = 0;
    for (int it = 0; it < 12; it++) {
        free(g);
        if (!(g = gsamples(tr, &fr, dt, &n, &pdd, err)))
            return FM_FAIL;
        margin = 2 * pdd * dt * dt / 8; // 2: p'' between the samples
        if (margin <= 0.1 * tol)
            break;
        dt /= 2;
    }
    double teff = tol - margin;
    info->dt = dt;
    info->tol = tol;
    info->moves = 0;
    // the tool axis of the pass, in the stock frame
    double ax[3], zb[3] = {tr->node[0].R[2], tr->node[0].R[5],
                           tr->node[0].R[8]}, worst = 0;
    fm_so3_tapply(fr.T + 3, zb, ax);
    for (int i = 1; i < tr->n; i++) {
        const double *R = tr->node[i].R;
        double c = R[2] * zb[0] + R[5] * zb[1] + R[8] * zb[2];
        worst = fmax(worst, acos(fmax(-1, fmin(1, c))));
    }
    fprintf(f, "%%\n"
            "; flexmill compensate: the compensated path of %s (model %s)\n"
            "; stock frame, mm and mm/min, as the job's own G-code "
            "(docs/job-format.md)\n"
            "; chord tolerance %.6g mm: the trajectory sampled every %.6g s "
            "is within it,\n"
            ";   at the same time, of these moves run at their feeds F, "
            "hence of their polyline\n"
            "; F is the mean speed over each move: the timing of the "
            "compensation is in it\n"
            "; the first G1 starts at t = %.9g s of the nodes "
            "(nodes.yaml), the last ends at %.9g s\n"
            "; tool axis (TCP z, towards the tip) in the stock frame: "
            "%.6f %.6f %.6f,\n"
            ";   constant over the pass within %.3g deg (the job's pose)\n"
            "; as a job's path: start at the G0 point, gcode: path.nc; "
            "flexmill's own path\n"
            ";   reader stops the tool at every corner, so re-simulate "
            "the nodes, not this file\n",
            j->file, o->m->name, tol * 1e3, dt, tr->node[0].t,
            tr->node[tr->n - 1].t, ax[0], ax[1], ax[2], worst * 180 / M_PI);
    fprintf(f, "G21 G90 G17\nS%.10g %s\n", j->rpm, j->mill.dir < 0 ? "M3"
                                                                : "M4");
    fprintf(f, "G0 X%.5f Y%.5f Z%.5f\n", g[0].s[0] * 1e3, g[0].s[1] * 1e3,
            g[0].s[2] * 1e3);
    for (long a = 0; a < n - 1;) {
        long b = chord_end(g, a, n, teff);
        double L = 0;
        for (int i = 0; i < 3; i++)
            L += (g[b].q[i] - g[a].q[i]) * (g[b].q[i] - g[a].q[i]);
        L = sqrt(L);
        if (L > 0) { // a stop (no motion) has no G-code in this subset
            fprintf(f, "G1 X%.5f Y%.5f Z%.5f F%.10g\n", g[b].s[0] * 1e3,
                    g[b].s[1] * 1e3, g[b].s[2] * 1e3,
                    L / (g[b].t - g[a].t) * 6e4);
            info->moves++;
        }
        a = b;
    }
    fputs("M5\n%\n", f);
    free(g);
    return FM_OK;
}

//---- trajectories.csv: three more simulations ----

#define NREC 12 /* t, in, ideal[3], sent[3], tcp[3], dn */

typedef struct run3 {
    const fm_comp_outputs *o;
    const fm_traj *tr;
    double *v; /* NREC per step */
    long n, cap;
    int oom;
    int code;
    fm_error err;
    double u_peak[FM_SIM_MAXACT], t_u_peak[FM_SIM_MAXACT];
} run3;

static void run3_record(void *ctx, const fm_simrun *r,
                        const fm_simrun_step *st)
{
    (void)r;
    run3 *w = ctx;
    if (w->n == w->cap) {
        long cap = w->cap ? 2 * w->cap : 8192;
        double *v = realloc(w->v, cap * NREC * sizeof *v);
        if (!v) {
            w->oom = 1;
            return;
        }
        w->v = v, w->cap = cap;
    }
    double *x = w->v + w->n++ * NREC;
    x[0] = st->o->t;
    x[1] = st->in_matter;
    memcpy(x + 2, st->ideal, 3 * sizeof *x);
    memcpy(x + 5, st->o->target.p, 3 * sizeof *x);
    memcpy(x + 8, st->o->tcp, 3 * sizeof *x);
    x[11] = st->dev_n;
}

static void run3_one(run3 *w)
{
    fm_simrun r;
    const fm_comp_outputs *o = w->o;
    w->code = fm_simrun_init(&r, o->sj, o->m, w->tr, &w->err);
    if (w->code != FM_OK)
        return;
    memcpy(r.param, o->param, o->m->nparam * sizeof *o->param);
    w->code = fm_simrun_run(&r, run3_record, w, NULL, &w->err);
    memcpy(w->u_peak, r.u_peak, sizeof w->u_peak);
    memcpy(w->t_u_peak, r.t_u_peak, sizeof w->t_u_peak);
    if (w->code == FM_OK && (w->oom || w->n != r.steps)) {
        fm_error_set(&w->err, FM_FAIL, "out of memory (trajectories.csv)");
        w->code = FM_FAIL;
    }
    fm_simrun_free(&r);
}

// job i of an array of run3 (fm_par_for)
static void run3_job(void *ctx, int i)
{
    run3_one(&((run3 *)ctx)[i]);
}

// the same nodes (then the same simulation)
static int same_nodes(const fm_traj *a, const fm_traj *b)
{
    if (a->n != b->n)
        return 0;
    for (int i = 0; i < a->n; i++) {
        const fm_traj_node *x = &a->node[i], *y = &b->node[i];
        if (x->t != y->t || x->has_frame != y->has_frame ||
            memcmp(x->p, y->p, sizeof x->p) || memcmp(x->R, y->R, sizeof x->R)
            || memcmp(x->v, y->v, sizeof x->v) ||
            memcmp(x->w, y->w, sizeof x->w) ||
            (x->has_frame && memcmp(x->frame, y->frame, sizeof x->frame)))
            return 0;
    }
    return 1;
}

/* simulate the initial, repositioned and final nodes, on up to three
 * threads; a set equal to an earlier one is not simulated again (its
 * record is shared: w[i].v == w[k].v) */
static int run_three(const fm_comp_outputs *o, run3 w[3], fm_error *err)
{
    const fm_traj *tr[3] = {&o->res->initial, &o->res->repositioned,
                            o->nodes};
    run3 todo[3];
    int map[3], n = 0;
    for (int i = 0; i < 3; i++) {
        map[i] = -1;
        for (int k = 0; k < i && map[i] < 0; k++)
            if (same_nodes(tr[i], tr[k]))
                map[i] = map[k];
        if (map[i] < 0) {
            memset(&todo[n], 0, sizeof todo[n]);
            todo[n].o = o;
            todo[n].tr = tr[i];
            map[i] = n++;
        }
    }
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    int nt = o->cfg->threads ? o->cfg->threads : (int)(nc > 0 ? nc : 1);
    fm_par_for(nt, n, run3_job, todo);
    int code = FM_OK;
    for (int i = 0; i < n && code == FM_OK; i++)
        if (todo[i].code != FM_OK) {
            fm_error_set(err, todo[i].code, "%s", todo[i].err.msg);
            code = todo[i].code;
        }
    for (int i = 1; i < n && code == FM_OK; i++)
        if (todo[i].n != todo[0].n) {
            fm_error_set(err, FM_FAIL, "compensate: the simulations of the "
                         "stages have different step counts (%ld, %ld)",
                         todo[0].n, todo[i].n);
            code = FM_FAIL;
        }
    for (int i = 0; i < 3; i++)
        w[i] = todo[map[i]];
    if (code != FM_OK)
        for (int i = 0; i < n; i++)
            free(todo[i].v);
    return code;
}

static void run_three_free(run3 w[3])
{
    for (int i = 0; i < 3; i++) {
        int shared = 0;
        for (int k = 0; k < i; k++)
            shared |= w[k].v == w[i].v;
        if (!shared)
            free(w[i].v);
    }
}

static const char *const stage3[3] = {"initial", "repositioned", "final"};

static void write_csv(FILE *f, const run3 w[3])
{
    fputs("t,in_matter,x_ideal,y_ideal,z_ideal", f);
    for (int s = 0; s < 3; s++)
        fprintf(f, ",x_sent_%s,y_sent_%s,z_sent_%s,x_tcp_%s,y_tcp_%s,"
                "z_tcp_%s,dn_%s", stage3[s], stage3[s], stage3[s], stage3[s],
                stage3[s], stage3[s], stage3[s]);
    fputc('\n', f);
    for (long k = 0; k < w[0].n; k++) {
        const double *x = w[0].v + k * NREC;
        fprintf(f, "%.9g,%d,%.12g,%.12g,%.12g", x[0], (int)x[1], x[2], x[3],
                x[4]);
        for (int s = 0; s < 3; s++) {
            const double *y = w[s].v + k * NREC;
            fprintf(f, ",%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.6g", y[5],
                    y[6], y[7], y[8], y[9], y[10], y[11]);
        }
        fputc('\n', f);
    }
}

//---- summary.json ----

static void json_eval(fm_json *js, const char *key, const fm_comp_eval *e)
{
    fm_json_obj(js, key);
    fm_json_num(js, "cost_eq8", e->cost);
    fm_json_obj(js, "normal");
    fm_json_num(js, "max", e->dev_n.max);
    fm_json_num(js, "rms", e->dev_n.rms);
    fm_json_num(js, "mean", e->dev_n.mean);
    fm_json_end_obj(js);
    fm_json_obj(js, "3d");
    fm_json_num(js, "max", e->dev_3d.max);
    fm_json_num(js, "rms", e->dev_3d.rms);
    fm_json_num(js, "mean", e->dev_3d.mean);
    fm_json_end_obj(js);
    fm_json_obj(js, "surface");
    fm_json_num(js, "rms", e->surf_rms);
    fm_json_num(js, "max_abs", e->surf_max);
    fm_json_end_obj(js);
    fm_json_end_obj(js);
}

// summary.json: the error per stage, the work per stage, the settings
static void write_summary(FILE *f, const fm_comp_outputs *o,
                          const gcode_info *gi, const run3 w[3])
{
    const fm_comp_result *r = o->res;
    const fm_comp_cfg *c = o->cfg;
    fm_json js;
    fm_json_init(&js, f);
    fm_json_obj(&js, NULL);
    fm_json_str(&js, "job", o->sj->job.file);
    fm_json_str(&js, "model", o->m->name);
    fm_json_str(&js, "units", "m, m^2 (cost), s");
    fm_json_arr(&js, "stages");
    for (int i = 0; i < r->nstage; i++) {
        const fm_comp_stage *s = &r->stage[i];
        fm_json_obj(&js, NULL);
        fm_json_str(&js, "name", s->name);
        fm_json_bool(&js, "accepted", s->accepted);
        fm_json_int(&js, "nodes", s->nodes);
        fm_json_int(&js, "simulations", s->sims);
        fm_json_num(&js, "seconds", s->secs);
        json_eval(&js, "error_in_matter", &s->eval);
        fm_json_end_obj(&js);
    }
    fm_json_end_arr(&js);
    const fm_comp_eval *e0 = &r->stage[0].eval;
    const fm_comp_eval *e1 = &r->stage[r->nstage - 1].eval;
    fm_json_obj(&js, "reduction");
    fm_json_num(&js, "max_3d", 1 - e1->dev_3d.max / e0->dev_3d.max);
    fm_json_num(&js, "rms_3d", 1 - e1->dev_3d.rms / e0->dev_3d.rms);
    fm_json_num(&js, "max_normal", 1 - e1->dev_n.max / e0->dev_n.max);
    fm_json_num(&js, "rms_normal", 1 - e1->dev_n.rms / e0->dev_n.rms);
    fm_json_num(&js, "surface_rms", 1 - e1->surf_rms / e0->surf_rms);
    fm_json_end_obj(&js);
    fm_json_int(&js, "nodes_initial", r->nodes_initial);
    fm_json_int(&js, "nodes_added", r->nodes_added);
    fm_json_int(&js, "simulations", r->sims);
    fm_json_num(&js, "seconds", r->secs);
    // stage 4's perturbed runs, resumed from checkpoints and stopped when
    // rejoined: the steps they ran against those of full runs
    fm_json_obj(&js, "finite_differences");
    fm_json_int(&js, "steps_run", r->fd_steps);
    fm_json_int(&js, "steps_full_runs", r->fd_steps_full);
    fm_json_end_obj(&js);
    // the motor torques of the three paths (trajectories.csv's runs)
    int torque = o->sj->drive == FM_DRIVE_TORQUE;
    if (torque) {
        fm_json_obj(&js, "motor_torque");
        for (int s = 0; s < 3; s++)
            cli_json_motor_torque(&js, stage3[s], o->m, 1, w[s].u_peak,
                                  w[s].t_u_peak);
        fm_json_end_obj(&js);
    } else {
        cli_json_motor_torque(&js, "motor_torque", o->m, 0, NULL, NULL);
    }
    fm_json_obj(&js, "gcode");
    fm_json_num(&js, "chord_tolerance", gi->tol);
    fm_json_num(&js, "sample_interval", gi->dt);
    fm_json_int(&js, "moves", gi->moves);
    fm_json_end_obj(&js);
    if (o->eval_model) {
        const fm_comp_eval *b = o->eval_before, *a = o->eval_after;
        fm_json_obj(&js, "evaluate_on");
        fm_json_str(&js, "model", o->eval_model);
        if (o->eval_m && o->eval_param) {
            fm_json_obj(&js, "parameters");
            for (int i = 0; i < o->eval_m->nparam; i++)
                fm_json_num(&js, o->eval_m->param_name[i], o->eval_param[i]);
            fm_json_end_obj(&js);
        }
        json_eval(&js, "uncompensated", b);
        json_eval(&js, "compensated", a);
        fm_json_num(&js, "rms_3d_reduction", 1 - a->dev_3d.rms / b->dev_3d.rms);
        fm_json_num(&js, "max_3d_reduction", 1 - a->dev_3d.max / b->dev_3d.max);
        fm_json_end_obj(&js);
    }
    fm_json_obj(&js, "settings");
    fm_json_bool(&js, "mirror", c->mirror);
    fm_json_bool(&js, "reposition", c->reposition);
    fm_json_bool(&js, "insert", c->insert);
    fm_json_bool(&js, "optimise", c->optimize);
    fm_json_str(&js, "method", c->method == FM_COMP_LBFGS ? "lbfgs"
                                                          : "gauss-newton");
    fm_json_str(&js, "cost", c->cost == FM_COST_TCP ? "tcp" : "workpiece");
    fm_json_num(&js, "vel_weight", c->vel_weight);
    fm_json_int(&js, "max_reposition", c->max_reposition);
    fm_json_num(&js, "stall", c->stall);
    fm_json_num(&js, "threshold", c->threshold);
    fm_json_int(&js, "max_insert", c->max_insert);
    fm_json_num(&js, "min_spacing", c->min_spacing);
    fm_json_int(&js, "max_mirror", c->max_mirror);
    fm_json_int(&js, "max_iter", c->max_iter);
    fm_json_int(&js, "opt_nodes", c->opt_nodes);
    fm_json_bool(&js, "opt_vel", c->opt_vel);
    fm_json_bool(&js, "opt_time", c->opt_time);
    fm_json_num(&js, "rejoin", c->rejoin);
    fm_json_num(&js, "edge_weight", c->edge_weight);
    fm_json_num(&js, "bound_pos", c->bound_pos);
    fm_json_num(&js, "bound_vel", c->bound_vel);
    fm_json_num(&js, "fd_pos", c->fd_pos);
    fm_json_num(&js, "fd_vel", c->fd_vel);
    fm_json_end_obj(&js);
    fm_json_arr(&js, "cost_history");
    for (int i = 0; i < r->nhist; i++) {
        fm_json_arr(&js, NULL);
        fm_json_int(&js, NULL, r->hist[i].stage);
        fm_json_num(&js, NULL, r->hist[i].cost);
        fm_json_end_arr(&js);
    }
    fm_json_end_arr(&js);
    fm_json_end_obj(&js);
    fm_json_done(&js);
}

//---- plots ----

/* where the ideal tool enters and leaves the material, in stock y (mm),
 * and the close-up windows: 3 mm before to 15 mm after (path length) */
typedef struct cut_span {
    int any;
    double y_in, y_out;
    double span;          /* |y| range of the whole pass, mm         */
    double win_in[2], win_out[2];
} cut_span;

// stock y (mm) of the ideal path at step k
static double ideal_y(const run3 *w, const frame *fr, long k)
{
    double s[3];
    fm_se3_apply(fr->Ti, w->v + k * NREC + 2, s);
    return s[1] * 1e3;
}

// the step at path length len from step k, going by dir (+1, -1)
static long along(const run3 *w, long k, double len, int dir)
{
    double acc = 0;
    for (long i = k; i + dir >= 0 && i + dir < w->n; i += dir) {
        const double *a = w->v + i * NREC + 2;
        const double *b = w->v + (i + dir) * NREC + 2;
        double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        acc += fm_v3_norm(d);
        if (acc >= len)
            return i + dir;
    }
    return dir > 0 ? w->n - 1 : 0;
}

static void span_of(const run3 *w, const frame *fr, cut_span *c)
{
    long k_in = -1, k_out = -1;
    for (long k = 0; k < w->n; k++)
        if (w->v[k * NREC + 1] != 0) {
            if (k_in < 0)
                k_in = k;
            k_out = k;
        }
    memset(c, 0, sizeof *c);
    if (w->n > 0)
        c->span = fabs(ideal_y(w, fr, w->n - 1) - ideal_y(w, fr, 0));
    if (k_in < 0)
        return;
    c->any = 1;
    c->y_in = ideal_y(w, fr, k_in);
    c->y_out = ideal_y(w, fr, k_out);
    double a = ideal_y(w, fr, along(w, k_in, 3e-3, -1));
    double b = ideal_y(w, fr, along(w, k_in, 15e-3, +1));
    c->win_in[0] = fmin(a, b), c->win_in[1] = fmax(a, b);
    a = ideal_y(w, fr, along(w, k_out, 15e-3, -1));
    b = ideal_y(w, fr, along(w, k_out, 3e-3, +1));
    c->win_out[0] = fmin(a, b), c->win_out[1] = fmax(a, b);
    for (int i = 0; i < 2; i++) { // a window of no width: gnuplot refuses
        if (c->win_in[1] - c->win_in[0] < 1e-3)
            c->win_in[1] = c->win_in[0] + 1e-3;
        if (c->win_out[1] - c->win_out[0] < 1e-3)
            c->win_out[1] = c->win_out[0] + 1e-3;
    }
}

// s as a gnuplot single-quoted string ('' is a quote)
static void gp_str(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputc('\'', f);
        fputc(*s, f);
    }
    fputc('\'', f);
}

// s as a shell single-quoted word
static void sh_str(char *buf, size_t size, const char *s)
{
    size_t k = 0;
    if (k + 1 < size)
        buf[k++] = '\'';
    for (; *s && k + 5 < size; s++) {
        if (*s == '\'') {
            memcpy(buf + k, "'\\''", 4);
            k += 4;
        } else {
            buf[k++] = *s;
        }
    }
    if (k + 1 < size)
        buf[k++] = '\'';
    buf[k] = 0;
}

static const char *const color3[3] = {"#d62728", "#1f77b4", "#2ca02c"};
static const int point3[3] = {6, 8, 4}; /* circles, triangles, squares */

// the stage colour in the cost plot
static const char *stage_color(const char *name)
{
    static const struct {
        const char *name, *color;
    } c[] = {{"initial", "#7f7f7f"}, {"mirror", "#ff7f0e"},
             {"reposition", "#1f77b4"}, {"insert", "#9467bd"},
             {"optimise", "#2ca02c"}};
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++)
        if (!strcmp(name, c[i].name))
            return c[i].color;
    return "#000000";
}

// the stock frame and the columns of trajectories.csv, for gnuplot: Y(c)
// the stock y (mm) of the point in columns c..c+2, DX(c) its stock x
// minus the ideal path's (um)
static void gp_preamble(FILE *f, const frame *fr, const char *csv)
{
    const double *T = fr->T, *R = fr->T + 3;
    fprintf(f, "T0 = %.17g; T1 = %.17g; T2 = %.17g\n", T[0], T[1], T[2]);
    for (int i = 0; i < 9; i++)
        fprintf(f, "R%d%d = %.17g\n", i / 3, i % 3, R[i]);
    fputs("xs(c) = R00*(column(c)-T0) + R10*(column(c+1)-T1) + "
          "R20*(column(c+2)-T2)\n"
          "ys(c) = R01*(column(c)-T0) + R11*(column(c+1)-T1) + "
          "R21*(column(c+2)-T2)\n"
          "Y(c) = 1e3*ys(c)\nDX(c) = 1e6*(xs(c) - xs(3))\nCSV = ", f);
    gp_str(f, csv);
    fputc('\n', f);
}

// x deviation against y for the three node sets, over [lo, hi] (mm of
// stock y; the whole pass if lo >= hi); entry and exit dotted
static void gp_deviation(FILE *f, long nrows, const cut_span *c,
                         const char *title, double lo, double hi)
{
    long every = nrows / 3000 + 1, pts = nrows / every;
    // about 14 symbols across the plot
    long pi = pts / 14 + 1;
    if (lo < hi && c->span > 0)
        pi = (long)(pts * (hi - lo) / c->span / 10) + 1;
    fputs("reset\nset datafile separator ','\nset grid\n"
          "set key outside bottom center horizontal maxrows 3 samplen 4\n"
          "set xlabel 'y, stock frame (mm)'\n"
          "set ylabel 'x - x ideal, stock frame ({/Symbol m}m)'\n"
          "set title ", f);
    gp_str(f, title);
    fputc('\n', f);
    if (lo < hi)
        fprintf(f, "set xrange [%.6g:%.6g]\n", lo, hi);
    if (c->any)
        fprintf(f, "set arrow 1 from %.9g, graph 0 to %.9g, graph 1 nohead "
                "dt 3 lc rgb 'black'\nset arrow 2 from %.9g, graph 0 to "
                "%.9g, graph 1 nohead dt 3 lc rgb 'black'\n", c->y_in,
                c->y_in, c->y_out, c->y_out);
    fputs("plot ", f);
    for (int s = 0; s < 3; s++) {
        int col = 6 + 7 * s;
        fprintf(f, "%sCSV every %ld::1 using (Y(3)):(DX(%d)) with "
                "linespoints dt 2 lc rgb '%s' pt %d ps 0.8 pi %ld "
                "title '%s: sent', CSV every %ld::1 using (Y(3)):(DX(%d)) "
                "with lines lc rgb '%s' lw %s title '%s: response'",
                s ? ", " : "", every, col, color3[s], point3[s], pi,
                stage3[s], every, col + 3, color3[s], s == 2 ? "2" : "1.2",
                stage3[s]);
    }
    fputc('\n', f);
}

// cost against the simulation index (Fig. 4b/7b)
static void gp_cost(FILE *f, const fm_comp_result *r)
{
    fputs("reset\nset grid\nset logscale y\nset key inside top right "
          "vertical box opaque\nset xlabel 'simulation'\n"
          "set ylabel 'cost, eq. 8 (mm^2)'\n"
          "set title 'eq. 8 of every simulation, by stage'\n", f);
    for (int s = 0; s < r->nstage; s++) {
        fprintf(f, "$S%d << EOD\n", s);
        for (int i = 0; i < r->nhist; i++)
            if (r->hist[i].stage == s && r->hist[i].cost > 0)
                fprintf(f, "%d %.9g\n", i + 1, r->hist[i].cost * 1e6);
        fputs("EOD\n", f);
    }
    fputs("$BEST << EOD\n", f);
    double best = INFINITY;
    for (int i = 0; i < r->nhist; i++) {
        if (r->hist[i].cost > 0)
            best = fmin(best, r->hist[i].cost);
        if (isfinite(best))
            fprintf(f, "%d %.9g\n", i + 1, best * 1e6);
    }
    if (isfinite(best)) // so that the last drop shows
        fprintf(f, "%.1f %.9g\n", r->nhist + 0.5, best * 1e6);
    fputs("EOD\n", f);
    for (int i = 0; i < r->nhist; i++)
        if (!strcmp(r->stage[r->hist[i].stage].name, "optimise")) {
            fprintf(f, "set arrow 1 from %.1f, graph 0 to %.1f, graph 1 "
                    "nohead lw 2 lc rgb 'black'\nset label 1 'repositioning "
                    "| optimisation' at %.1f, graph 0.95 center front "
                    "boxed\nset style textbox opaque noborder\n",
                    i + 0.5, i + 0.5, i + 0.5);
            break;
        }
    fputs("plot ", f);
    int first = 1;
    for (int s = 0; s < r->nstage; s++) {
        int any = 0;
        for (int i = 0; i < r->nhist; i++)
            any |= r->hist[i].stage == s && r->hist[i].cost > 0;
        if (!any)
            continue;
        fprintf(f, "%s$S%d using 1:2 with points pt 7 ps 1 lc rgb '%s' "
                "title '%s'", first ? "" : ", ", s,
                stage_color(r->stage[s].name), r->stage[s].name);
        first = 0;
    }
    fprintf(f, "%s$BEST using 1:2 with steps lw 1.5 lc rgb 'black' "
            "title 'best so far'\n", first ? "" : ", ");
}

/* the plot names, in the order written */
static const char *const plot_name[4] = {"deviation", "entry", "exit",
                                         "cost"};

/* stage the 8 plot files and draw them with one gnuplot run; the SVGs'
 * temporary names go to svg[4] */
static int plots(staged *st, const fm_comp_outputs *o, const char *csv,
                 long nrows, const cut_span *c, const frame *fr,
                 const char *svg[4], fm_error *err)
{
    static const char *const term[2][2] = {
        {"svg size 900,600 dynamic enhanced font 'sans,12'", "svg"},
        {"pngcairo size 900,600 enhanced font 'sans,10'", "png"}};
    const char *tmp[2][4];
    for (int k = 0; k < 2; k++)
        for (int p = 0; p < 4; p++) {
            char name[64];
            snprintf(name, sizeof name, "%s.%s", plot_name[p], term[k][1]);
            if (!stage_open(st, name, err) || stage_close(st, err))
                return FM_FAIL;
            tmp[k][p] = stage_tmp(st);
        }
    for (int p = 0; p < 4; p++)
        svg[p] = tmp[0][p];
    // gnuplot's messages go to a log beside the outputs, shown on failure
    char log[1100], qlog[2300], cmd[2400];
    snprintf(log, sizeof log, "%s/.gnuplot.logXXXXXX", st->dir);
    int fd = mkstemp(log);
    if (fd < 0) {
        fm_error_set(err, FM_FAIL, "%s: cannot create: %s", log,
                     FM_STRERROR(errno));
        return FM_FAIL;
    }
    close(fd);
    sh_str(qlog, sizeof qlog, log);
    snprintf(cmd, sizeof cmd, "gnuplot >/dev/null 2>%s", qlog);
    FILE *g = popen(cmd, "w");
    if (!g) {
        remove(log);
        fm_error_set(err, FM_FAIL, "cannot run gnuplot");
        return FM_FAIL;
    }
    gp_preamble(g, fr, csv);
    for (int k = 0; k < 2; k++) {
        for (int p = 0; p < 4; p++) {
            fprintf(g, "set terminal %s\nset output ", term[k][0]);
            gp_str(g, tmp[k][p]);
            fputc('\n', g);
            if (p == 3) {
                gp_cost(g, o->res);
                continue;
            }
            const char *title[3] = {
                "x against y: path sent and response per stage "
                "(paper Figs. 4a, 7a, 9b)",
                "entry into the material (paper Figs. 5a, 8a)",
                "exit from the material (paper Figs. 5b, 8b)"};
            double lo = 0, hi = 0;
            if (p == 1 && c->any)
                lo = c->win_in[0], hi = c->win_in[1];
            if (p == 2 && c->any)
                lo = c->win_out[0], hi = c->win_out[1];
            gp_deviation(g, nrows, c, title[p], lo, hi);
        }
    }
    fputs("exit\n", g);
    int rc = pclose(g);
    if (rc != 0) {
        char msg[300] = "";
        FILE *lf = fopen(log, "r");
        if (lf) {
            if (!fgets(msg, sizeof msg, lf))
                msg[0] = 0;
            fclose(lf);
        }
        msg[strcspn(msg, "\n")] = 0;
        remove(log);
        fm_error_set(err, FM_FAIL, "gnuplot failed%s%s (is gnuplot-nox "
                     "installed? scripts/setup.sh installs it)",
                     msg[0] ? ": " : "", msg);
        return FM_FAIL;
    }
    remove(log);
    return FM_OK;
}

//---- report.html ----

// s with &, <, > and " escaped
static void html_str(FILE *f, const char *s)
{
    for (; *s; s++)
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
}

/* a gnuplot SVG as markup inside the page: from its <svg> on, its ids
 * prefixed with pN (the page holds several SVGs, each defining the same
 * ids) and made unique within it (gnuplot repeats some: a key drawn
 * twice) */
static int inline_svg(FILE *out, const char *path, int n, fm_error *err)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    long len = -1;
    if (f && fseek(f, 0, SEEK_END) == 0 && (len = ftell(f)) >= 0 &&
        fseek(f, 0, SEEK_SET) == 0 && (buf = malloc(len + 1)) &&
        fread(buf, 1, len, f) == (size_t)len) {
        buf[len] = 0;
    } else {
        fm_error_set(err, FM_FAIL, "%s: cannot read the plot", path);
        if (f)
            fclose(f);
        free(buf);
        return FM_FAIL;
    }
    fclose(f);
    static const char *const pat[] = {"id='", "id=\"", "href='#", "href=\"#",
                                      "url(#"};
    const int npat = sizeof pat / sizeof pat[0];
    const char **seen = NULL; // ids defined so far (pointers into buf)
    size_t *seen_len = NULL;
    int nseen = 0, capseen = 0;
    const char *s = strstr(buf, "<svg");
    for (s = s ? s : buf; *s;) {
        int k = 0;
        size_t m = 0;
        for (; k < npat; k++)
            if (!strncmp(s, pat[k], m = strlen(pat[k])))
                break;
        if (k == npat) {
            fputc(*s++, out);
            continue;
        }
        fwrite(s, 1, m, out);
        fprintf(out, "p%d", n);
        s += m;
        if (k >= 2)
            continue;
        // a definition: the id up to its closing quote
        char q = pat[k][3];
        size_t l = strcspn(s, q == '\'' ? "'" : "\"");
        int dup = 0;
        for (int i = 0; i < nseen; i++)
            dup += seen_len[i] == l && !strncmp(seen[i], s, l);
        fwrite(s, 1, l, out);
        if (dup)
            fprintf(out, "_%d", dup + 1);
        s += l;
        if (nseen == capseen) {
            int cap = capseen ? 2 * capseen : 64;
            const char **a = realloc(seen, cap * sizeof *a);
            if (a)
                seen = a;
            size_t *b = realloc(seen_len, cap * sizeof *b);
            if (b)
                seen_len = b;
            if (!a || !b)
                continue; // only the uniqueness of later ids suffers
            capseen = cap;
        }
        seen[nseen] = s - l, seen_len[nseen++] = l;
    }
    free(seen);
    free(seen_len);
    free(buf);
    return FM_OK;
}

// one row of the stage table, um
static void html_eval_cells(FILE *f, const fm_comp_eval *e)
{
    fprintf(f, "<td>%.4g</td><td>%.2f</td><td>%.2f</td><td>%.2f</td>"
            "<td>%.2f</td><td>%.2f</td><td>%+.2f</td><td>%.2f</td>"
            "<td>%.2f</td>", e->cost * 1e6, e->dev_3d.max * 1e6,
            e->dev_3d.rms * 1e6, e->dev_3d.mean * 1e6, e->dev_n.max * 1e6,
            e->dev_n.rms * 1e6, e->dev_n.mean * 1e6, e->surf_rms * 1e6,
            e->surf_max * 1e6);
}

static const char *const eval_head =
    "<th>cost, eq. 8 (mm²)</th><th>3D max</th><th>3D RMS</th>"
    "<th>3D mean</th><th>normal max |·|</th><th>normal RMS</th>"
    "<th>normal mean</th><th>surface RMS</th><th>surface max |·|</th>";

// NAME = value, ... of a parameter vector
static void html_params(FILE *f, const fm_model *m, const double *p)
{
    for (int i = 0; i < m->nparam; i++) {
        fprintf(f, "%s", i ? ", " : "");
        html_str(f, m->param_name[i]);
        fprintf(f, " = %.6g", p[i]);
    }
}

// 1 - b / a as a percentage
static double gain(double a, double b)
{
    return a > 0 ? 100 * (1 - b / a) : 0;
}

static int write_report(FILE *f, const fm_comp_outputs *o,
                        const gcode_info *gi, const cut_span *c,
                        const char *const *svg, fm_error *err)
{
    const fm_comp_result *r = o->res;
    const fm_comp_cfg *cfg = o->cfg;
    const fm_comp_eval *e0 = &r->stage[0].eval;
    const fm_comp_eval *e1 = &r->stage[r->nstage - 1].eval;
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset="
          "\"utf-8\">\n<title>flexmill compensate: ", f);
    html_str(f, o->sj->job.file);
    fputs("</title>\n<style>\n"
          "body{font-family:sans-serif;max-width:1100px;margin:2em auto;"
          "padding:0 1em;color:#222;line-height:1.4}\n"
          "table{border-collapse:collapse;margin:.5em 0 1.5em}\n"
          "th,td{border:1px solid #ccc;padding:.2em .5em;text-align:right}\n"
          "th{background:#f2f2f2}\ntd:first-child,th:first-child"
          "{text-align:left}\n"
          "svg{max-width:100%;height:auto;display:block}\n"
          "figure{margin:1em 0 2em}\nfigcaption{color:#555;font-size:.9em}"
          "\ncode{background:#f5f5f5;padding:0 .2em}\n"
          ".rej{color:#999}\n</style>\n</head>\n<body>\n", f);
    fputs("<h1>Trajectory compensation</h1>\n<p>Job <code>", f);
    html_str(f, o->sj->job.file);
    fputs("</code>, model <code>", f);
    html_str(f, o->m->name);
    fprintf(f, "</code>: %d nodes at the start, %d added, %ld simulations "
            "in %.1f s.</p>\n", r->nodes_initial, r->nodes_added, r->sims,
            r->secs);
    fprintf(f, "<p><b>In matter, the compensation takes the largest TCP "
            "error from %.1f to %.1f µm (%.1f%% less) and its RMS from %.1f "
            "to %.1f µm (%.1f%% less)</b>; along the machined wall's normal "
            "%.1f → %.1f µm max (%.1f%%), %.1f → %.1f µm RMS (%.1f%%); the "
            "dexel surface error of the workpiece %.1f → %.1f µm RMS "
            "(%.1f%%).</p>\n",
            e0->dev_3d.max * 1e6, e1->dev_3d.max * 1e6,
            gain(e0->dev_3d.max, e1->dev_3d.max), e0->dev_3d.rms * 1e6,
            e1->dev_3d.rms * 1e6, gain(e0->dev_3d.rms, e1->dev_3d.rms),
            e0->dev_n.max * 1e6, e1->dev_n.max * 1e6,
            gain(e0->dev_n.max, e1->dev_n.max), e0->dev_n.rms * 1e6,
            e1->dev_n.rms * 1e6, gain(e0->dev_n.rms, e1->dev_n.rms),
            e0->surf_rms * 1e6, e1->surf_rms * 1e6,
            gain(e0->surf_rms, e1->surf_rms));

    fputs("<h2>Machining error per stage</h2>\n<table>\n<tr><th>stage</th>"
          "<th>kept</th><th>nodes</th><th>simulations</th><th>s</th>", f);
    fputs(eval_head, f);
    fputs("</tr>\n", f);
    for (int i = 0; i < r->nstage; i++) {
        const fm_comp_stage *s = &r->stage[i];
        fprintf(f, "<tr%s><td>%s</td><td>%s</td><td>%d</td><td>%ld</td>"
                "<td>%.1f</td>", s->accepted ? "" : " class=\"rej\"",
                s->name, s->accepted ? "yes" : "no: input kept", s->nodes,
                s->sims, s->secs);
        html_eval_cells(f, &s->eval);
        fputs("</tr>\n", f);
    }
    fputs("</table>\n<p>Errors in µm over the time steps in matter (the "
          "ideal tool overlaps the block: γ = 1 of eq. 8).  3D: |p<sub>TCP"
          "</sub> − p<sub>ideal</sub>|; normal: its component along the "
          "machined wall's normal, positive into the wall; surface: the "
          "dexel deviation of the simulated workpiece from the ideal one.  "
          "A stage that does not lower eq. 8 is not kept: the next stage "
          "starts from its input.  Simulation counts exclude the runs that "
          "measure the surface error.</p>\n", f);

    if (o->eval_model) {
        const fm_comp_eval *b = o->eval_before, *a = o->eval_after;
        fputs("<h2>On another model (<code>--evaluate-on</code>)</h2>\n"
              "<p>The initial and the compensated nodes replayed on <code>",
              f);
        html_str(f, o->eval_model);
        fprintf(f, "</code> (its parameters are under Settings): a model "
                "that is not the one compensated for.  "
                "%.1f%% of the max and %.1f%% of the RMS 3D error in matter "
                "are removed there (%.1f%% and %.1f%% on the model "
                "itself).</p>\n<table>\n<tr><th>nodes</th>",
                gain(b->dev_3d.max, a->dev_3d.max),
                gain(b->dev_3d.rms, a->dev_3d.rms),
                gain(e0->dev_3d.max, e1->dev_3d.max),
                gain(e0->dev_3d.rms, e1->dev_3d.rms));
        fputs(eval_head, f);
        fputs("</tr>\n<tr><td>uncompensated</td>", f);
        html_eval_cells(f, b);
        fputs("</tr>\n<tr><td>compensated</td>", f);
        html_eval_cells(f, a);
        fputs("</tr>\n</table>\n", f);
    }

    if (svg) {
        static const char *const cap[4] = {
            "x of the path sent to the robot (dashed, with symbols) and of "
            "the simulated TCP (solid) minus the ideal path's, against y, "
            "for the initial (red, circles), repositioned (blue, "
            "triangles) and final (green, squares) nodes; dotted: entry "
            "into and exit from the material.",
            "Close-up of the entry: from 3 mm before to 15 mm into the "
            "material.",
            "Close-up of the exit: the last 15 mm in the material and 3 mm "
            "beyond.",
            "Eq. 8's cost of every simulation, coloured by stage, and the "
            "best so far; the vertical line marks where repositioning "
            "ends and the optimisation starts."};
        fputs("<h2>Plots</h2>\n", f);
        for (int p = 0; p < 4; p++) {
            fputs("<figure>\n", f);
            if (inline_svg(f, svg[p], p, err))
                return FM_FAIL;
            fprintf(f, "\n<figcaption>%s (%s.svg, %s.png)</figcaption>\n"
                    "</figure>\n", cap[p], plot_name[p], plot_name[p]);
        }
    } else {
        fputs("<p>Plots skipped (<code>--no-plots</code>).</p>\n", f);
    }
    if (c->any)
        fprintf(f, "<p>The ideal tool enters the material at y = %.3f mm "
                "and leaves it at y = %.3f mm (stock frame).</p>\n", c->y_in,
                c->y_out);

    fputs("<h2>Settings</h2>\n<table>\n", f);
    char stages[64] = "";
    const char *nm[4] = {"mirror", "reposition", "insert", "optimise"};
    int on[4] = {cfg->mirror, cfg->reposition, cfg->insert, cfg->optimize};
    for (int i = 0; i < 4; i++)
        if (on[i])
            snprintf(stages + strlen(stages), sizeof stages - strlen(stages),
                     "%s%s", stages[0] ? ", " : "", nm[i]);
    fprintf(f, "<tr><td>stages</td><td>%s</td></tr>\n"
            "<tr><td>method</td><td>%s</td></tr>\n"
            "<tr><td>repositioning rounds (max), stall</td><td>%d, %g</td>"
            "</tr>\n<tr><td>insertion threshold, max nodes</td>"
            "<td>%g µm, %d</td></tr>\n"
            "<tr><td>mirroring rounds per insertion round (max)</td>"
            "<td>%d</td></tr>\n"
            "<tr><td>optimisation iterations (max), design nodes, "
            "rejoin</td><td>%d, %d, %g</td></tr>\n"
            "<tr><td>eq. 9 bounds: position, velocity</td>"
            "<td>± %g mm, ± %g mm/s</td></tr>\n"
            "<tr><td>finite-difference steps: position, velocity</td>"
            "<td>%g µm, %g µm/s</td></tr>\n"
            "<tr><td>threads</td><td>%s</td></tr>\n"
            "<tr><td>G-code chord tolerance, samples</td>"
            "<td>%g µm, every %.3g s; %ld moves</td></tr>\n",
            stages[0] ? stages : "none",
            cfg->method == FM_COMP_LBFGS ? "L-BFGS (NLopt LD_LBFGS)"
                                         : "Gauss-Newton",
            cfg->max_reposition, cfg->stall, cfg->threshold * 1e6,
            cfg->max_insert, cfg->max_mirror, cfg->max_iter,
            cfg->opt_nodes, cfg->rejoin, cfg->bound_pos * 1e3,
            cfg->bound_vel * 1e3, cfg->fd_pos * 1e6, cfg->fd_vel * 1e6,
            cfg->threads ? "as set" : "one per core", gi->tol * 1e6, gi->dt,
            gi->moves);
    fputs("<tr><td>model parameters</td><td>", f);
    html_params(f, o->m, o->param);
    fputs("</td></tr>\n", f);
    if (o->eval_m && o->eval_param) {
        fputs("<tr><td><code>--evaluate-on</code> parameters</td><td>", f);
        html_params(f, o->eval_m, o->eval_param);
        fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
    fputs("<h2>Files</h2>\n<ul>\n"
          "<li><a href=\"nodes.yaml\">nodes.yaml</a>: the compensated nodes "
          "(base frame; docs/trajectory.md)</li>\n"
          "<li><a href=\"path.nc\">path.nc</a>: the compensated path as "
          "G-code (stock frame)</li>\n"
          "<li><a href=\"trajectories.csv\">trajectories.csv</a>: per step, "
          "the ideal path, and the path sent and the simulated TCP for the "
          "initial, repositioned and final nodes (base frame, SI)</li>\n"
          "<li><a href=\"summary.json\">summary.json</a>: these figures, "
          "the cost history and the settings</li>\n</ul>\n"
          "<p>Made by <code>flexmill compensate</code>; the method is in "
          "docs/compensation.md.</p>\n</body>\n</html>\n", f);
    return FM_OK;
}

//---- all of it ----

int fm_comp_outputs_check(const char *dir, int plots, fm_error *err)
{
    staged st = {.dir = dir};
    if (!stage_open(&st, "report.html", err))
        return err->code;
    stage_abort(&st);
    if (plots && system("gnuplot --version >/dev/null 2>&1") != 0) {
        fm_error_set(err, FM_FAIL, "compensate: gnuplot does not run (is "
                     "gnuplot-nox installed? scripts/setup.sh installs it); "
                     "--no-plots skips the plots");
        return FM_FAIL;
    }
    return FM_OK;
}

int fm_comp_write_outputs(const fm_comp_outputs *o, const char *dir,
                          fm_error *err)
{
    staged st = {.dir = dir};
    run3 w[3];
    int have_runs = 0, code = FM_FAIL;
    const char *svg[4] = {0};
    double tol = o->chord_tol > 0 ? o->chord_tol : 1e-6;
    gcode_info gi = {0};
    cut_span cs;
    frame fr;
    FILE *f;
    frame_of(&o->sj->job, &fr);
    memset(w, 0, sizeof w);

    if (!(f = stage_open(&st, "nodes.yaml", err)))
        goto done;
    fputs("# flexmill trajectory nodes (docs/trajectory.md), compensated by "
          "`flexmill compensate`\n", f);
    fm_traj_write(o->nodes, f);
    if (stage_close(&st, err) ||
        !(f = stage_open(&st, "path.nc", err)) ||
        write_gcode(f, o, tol, &gi, err) || stage_close(&st, err))
        goto done;
    if (run_three(o, w, err))
        goto done;
    have_runs = 1;
    if (!(f = stage_open(&st, "trajectories.csv", err)))
        goto done;
    write_csv(f, w);
    if (stage_close(&st, err))
        goto done;
    const char *csv = stage_tmp(&st);
    if (!(f = stage_open(&st, "summary.json", err)))
        goto done;
    write_summary(f, o, &gi, w);
    if (stage_close(&st, err))
        goto done;
    if (o->sj->drive == FM_DRIVE_TORQUE)
        cli_warn_motor_torque("compensate", "the compensated path", o->m,
                              w[2].u_peak, w[2].t_u_peak);
    span_of(&w[0], &fr, &cs);
    if (o->plots && plots(&st, o, csv, w[0].n, &cs, &fr, svg, err))
        goto done;
    if (!(f = stage_open(&st, "report.html", err)) ||
        write_report(f, o, &gi, &cs, o->plots ? svg : NULL, err) ||
        stage_close(&st, err))
        goto done;
    code = stage_commit(&st, err);
done:
    stage_abort(&st);
    if (have_runs)
        run_three_free(w);
    if (code != FM_OK && err->code == FM_OK)
        fm_error_set(err, FM_FAIL, "%s: cannot write the outputs", dir);
    return code == FM_OK ? FM_OK : err->code;
}

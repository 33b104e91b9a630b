/* comp.c: the four compensation stages of comp.h.
 *
 * Everything is driven by one operation, simulate(nodes) -> the error at
 * every step, which is a pure function of the nodes (the model, the job
 * and the parameters are constant).  A stage proposes nodes, simulates
 * them (in parallel where it has several proposals: the finite
 * differences of stage 4), and keeps them only if eq. 8's cost falls.
 * The steps "in matter" (gamma = 1) are those where the ideal tool
 * overlaps the block: the same steps in every simulation, so residual
 * vectors of different runs line up index by index.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <nlopt.h>

#include "base/clock.h"
#include "base/lapack.h"
#include "base/par.h"
#include "comp/comp.h"

void fm_comp_cfg_defaults(fm_comp_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->mirror = c->reposition = c->insert = c->optimize = 1;
    c->max_reposition = 8;
    c->stall = 0.02;
    c->threshold = 10e-6;
    c->max_insert = 32;
    c->max_mirror = 4;
    c->method = FM_COMP_GAUSS_NEWTON;
    c->max_iter = 4;
    c->bound_pos = 0.5e-3;
    c->bound_vel = 5e-3;
    c->fd_pos = 1e-6;
    c->fd_vel = 1e-5;
    c->rejoin = 1e-5;
    c->opt_nodes = 8;
    c->opt_vel = 1;
    c->fd_time = 1e-5;
    c->edge_weight = 1;
}

int fm_comp_cfg_check(const fm_comp_cfg *c, fm_error *err)
{
    const char *bad = NULL;
    if (!(c->threshold >= 0))
        bad = "threshold must be >= 0";
    else if (c->max_reposition < 0 || c->max_insert < 0 || c->max_iter < 0 ||
             c->max_mirror < 0 || c->opt_nodes < 0)
        bad = "iteration counts must be >= 0";
    else if (!(c->stall >= 0 && c->stall < 1))
        bad = "stall must be in [0, 1)";
    else if (!(c->bound_pos > 0) || !(c->bound_vel > 0))
        bad = "bounds must be > 0 (an empty interval cannot hold a node)";
    else if (!(c->fd_pos > 0 && c->fd_pos < c->bound_pos) ||
             !(c->fd_vel > 0 && c->fd_vel < c->bound_vel))
        bad = "finite-difference steps must be > 0 and inside the bounds";
    else if (!(c->edge_weight > 0 && c->edge_weight < 1e6))
        bad = "edge weight must be in (0, 1e6)";
    else if (c->cost == FM_COST_WORKPIECE &&
             c->method == FM_COMP_GAUSS_NEWTON && c->optimize)
        bad = "the workpiece cost has no residuals for Gauss-Newton: use "
              "the lbfgs method with it";
    else if (!(c->vel_weight >= 0 && c->vel_weight < 1e6))
        bad = "vel_weight must be in [0, 1e6) s^2";
    else if (!(c->fd_time > 0 && c->fd_time < 1))
        bad = "the time step of the finite differences must be in (0, 1) s";
    else if (!(c->rejoin >= 0 && c->rejoin < 1))
        bad = "rejoin must be in [0, 1)";
    else if (!(c->margin >= 0) || !(c->min_spacing >= 0) || c->threads < 0)
        bad = "margin, min_spacing and threads must be >= 0";
    if (bad) {
        fm_error_set(err, FM_BADINPUT, "compensation: %s", bad);
        return FM_BADINPUT;
    }
    return FM_OK;
}

//---- eq. 9 ----

double fm_barrier(double x, double lo, double hi)
{
    return log(x - lo) - log(hi - x);
}

double fm_barrier_inv(double y, double lo, double hi)
{
    // the logistic form, which does not overflow for large |y|
    return y >= 0 ? (hi + lo * exp(-y)) / (1 + exp(-y))
                  : (hi * exp(y) + lo) / (1 + exp(y));
}

double fm_barrier_inv_d(double y, double lo, double hi)
{
    double e = exp(-fabs(y));
    return (hi - lo) * e / ((1 + e) * (1 + e));
}

//---- one simulation ----

/* what a simulation leaves for the stages: the error at every step, and
 * separately the in-matter residuals (3 per step) */
typedef struct rec {
    long n, cap;
    double *t, *dev;     /* n, 3n                    */
    unsigned char *in;   /* n                        */
    long nres;           /* in-matter steps          */
} rec;

static void rec_free(rec *r)
{
    free(r->t);
    free(r->dev);
    free(r->in);
    memset(r, 0, sizeof *r);
}

static void record(void *ctx, const fm_simrun *r, const fm_simrun_step *st)
{
    (void)r;
    rec *c = ctx;
    if (c->n == c->cap) {
        long cap = c->cap ? 2 * c->cap : 4096;
        double *t = realloc(c->t, cap * sizeof *t);
        if (t)
            c->t = t;
        double *d = realloc(c->dev, 3 * cap * sizeof *d);
        if (d)
            c->dev = d;
        unsigned char *in = realloc(c->in, cap);
        if (in)
            c->in = in;
        if (!t || !d || !in)
            return; // checked after the run: n < steps
        c->cap = cap;
    }
    c->t[c->n] = st->o->t;
    memcpy(c->dev + 3 * c->n, st->dev, sizeof st->dev);
    c->in[c->n] = (unsigned char)st->in_matter;
    c->nres += st->in_matter;
    c->n++;
}

typedef struct comp {
    const fm_simjob *sj;
    const fm_model *m;
    const double *param;
    const fm_comp_cfg *cfg;
    fm_comp_result *res;
    const fm_progress *prog;
    int threads, stage;
    const fm_simrun *proto; /* prepared run the simulations copy, or NULL */
    /* the entry into and exit from the material (ideal engagement) and the
     * half-width of the sections around them, s (NaN: not known yet) */
    double t_in, t_out, dt_edge;
    double t_start, t_stage; /* fm_now() at the start, and of the stage */
} comp;

// gamma of eq. 8 at a step: 0 out of matter, 1 in matter, edge_weight in
// the sections around the entry and the exit
static double gamma_at(const comp *c, const rec *r, long k)
{
    if (!r->in[k])
        return 0;
    double t = r->t[k], w = c->cfg->edge_weight;
    if (w != 1 && (fabs(t - c->t_in) <= c->dt_edge ||
                   fabs(t - c->t_out) <= c->dt_edge))
        return w;
    return 1;
}

/* a windowed run stops after FM_COMP_QUIET steps within cfg.rejoin of
 * its largest difference from the base run */
#define FM_COMP_QUIET 1000

// the entry into and exit from the material in a record (the ideal
// engagement: the same for every run) and the sections around them
static void find_edges(comp *c, const rec *rc)
{
    c->t_in = c->t_out = NAN;
    for (long k = 0; k < rc->n; k++)
        if (rc->in[k]) {
            if (isnan(c->t_in))
                c->t_in = rc->t[k];
            c->t_out = rc->t[k];
        }
    const fm_job *j = &c->sj->job;
    double feed = j->mill.tool.teeth * j->feed_per_tooth * j->rpm / 60;
    double margin = c->cfg->margin > 0 ? c->cfg->margin
                                       : j->mill.tool.diameter / 2;
    c->dt_edge = margin / feed;
}

// a step's share of the cost: eq. 8's gamma |e|^2, or the workpiece
// cost's velocity penalty, vel_weight gamma |v_TCP - v_t|^2, the error's
// rate from the step before (dev is 3 per step, k > 0 for the rate)
static double step_cost(const comp *c, const rec *r, long k,
                        const double *dev, const double *dev_prev)
{
    if (!r->in[k])
        return 0;
    double g = gamma_at(c, r, k), s = 0;
    if (c->cfg->cost == FM_COST_TCP) {
        for (int a = 0; a < 3; a++)
            s += dev[a] * dev[a];
        return g * s;
    }
    if (k == 0)
        return 0;
    double dt = r->t[k] - r->t[k - 1];
    for (int a = 0; a < 3; a++) {
        double v = (dev[a] - dev_prev[a]) / dt;
        s += v * v;
    }
    return c->cfg->vel_weight * g * s;
}

// the cost over a record (the workpiece cost: its velocity part)
static double rec_cost(const comp *c, const rec *r)
{
    double cost = 0;
    for (long k = 0; k < r->n; k++)
        cost += step_cost(c, r, k, r->dev + 3 * k,
                          k > 0 ? r->dev + 3 * (k - 1) : NULL);
    return cost;
}

// eq. 11's dexel deviations, sum of squares (the boundary points of the
// rays whose interval counts agree: diff.all)
static double dexel_cost(const fm_stock_diff *d)
{
    return d->all.n * d->all.rms * d->all.rms;
}

// simulate nodes tr: the cost and statistics into ev, the error of every
// step into rc (may be NULL); surface: also the dexel surface error.
// keep (may be NULL) receives the run itself, with checkpoints at the
// nck steps ck_at, for the caller to free
static int simulate_keep(const comp *c, const fm_traj *tr, rec *rc,
                         fm_comp_eval *ev, int surface, const long *ck_at,
                         int nck, fm_simrun *keep, fm_error *err)
{
    fm_simrun r;
    rec local = {0};
    rec *out = rc ? rc : &local;
    memset(out, 0, sizeof *out);
    int code = c->proto ? fm_simrun_init_like(&r, c->proto, tr, err)
                        : fm_simrun_init(&r, c->sj, c->m, tr, err);
    if (code != FM_OK)
        return code;
    memcpy(r.param, c->param, c->m->nparam * sizeof *c->param);
    r.ckpt_at = ck_at;
    r.nckpt_at = nck;
    code = fm_simrun_run(&r, record, out, NULL, err);
    if (code == FM_OK && out->n != r.steps) {
        fm_error_set(err, FM_FAIL, "out of memory (compensation records)");
        code = FM_FAIL;
    }
    if (code == FM_OK) {
        memset(ev, 0, sizeof *ev);
        ev->cost = rec_cost(c, out);
        ev->dev_n = r.dev_n;
        ev->dev_3d = r.dev_3d;
        if (surface || c->cfg->cost == FM_COST_WORKPIECE) {
            fm_stock_diff diff;
            code = fm_stock_compare(r.stock, r.ideal, &diff, NULL, err);
            ev->surf_rms = diff.all.rms;
            ev->surf_max = diff.all.max_abs;
            if (c->cfg->cost == FM_COST_WORKPIECE) {
                ev->cost_wp = dexel_cost(&diff);
                ev->cost += ev->cost_wp;
            }
        }
    }
    r.ckpt_at = NULL;
    if (keep && code == FM_OK)
        *keep = r;
    else
        fm_simrun_free(&r);
    if (!rc)
        rec_free(&local);
    return code;
}

static int simulate(const comp *c, const fm_traj *tr, rec *rc,
                    fm_comp_eval *ev, int surface, fm_error *err)
{
    return simulate_keep(c, tr, rc, ev, surface, NULL, 0, NULL, err);
}

//---- windowed runs from checkpoints ----

/* A perturbed run for a finite difference, resumed from a checkpoint of
 * the base run taken before the perturbed node's segment begins: before
 * it, the two runs are the same.  It records the error of its steps after
 * the checkpoint and stops once it has rejoined the base: past the
 * perturbed segments, for FM_COMP_QUIET steps in a row, its error differs
 * from the base's by less than FM_COMP_REJOIN times the largest
 * difference seen.  Beyond that the base's error stands for it. */
typedef struct win {
    const rec *base;
    long k0;            /* the checkpoint's step (-1: none, a full run) */
    long kmin;          /* no stop before this step                     */
    long n, cap;
    double *dev;        /* 3 per step: steps k0 + 1 .. k0 + n           */
    double peak;        /* largest difference from the base             */
    long quiet;         /* steps in a row below the rejoin threshold    */
    double rejoin;      /* the threshold, relative to peak (0: never)   */
    int stop;
} win;

static void win_record(void *ctx, const fm_simrun *r, const fm_simrun_step *st)
{
    (void)r;
    win *w = ctx;
    long k = st->k;
    if (k <= w->k0 || k >= w->base->n)
        return;
    if (w->n == w->cap) {
        long cap = w->cap ? 2 * w->cap : 4096;
        double *d = realloc(w->dev, 3 * cap * sizeof *d);
        if (!d) {
            w->stop = -1; // out of memory: reported by the caller
            return;
        }
        w->dev = d, w->cap = cap;
    }
    memcpy(w->dev + 3 * w->n++, st->dev, sizeof st->dev);
    const double *b = w->base->dev + 3 * k;
    double d = fmax(fabs(st->dev[0] - b[0]),
                    fmax(fabs(st->dev[1] - b[1]), fabs(st->dev[2] - b[2])));
    w->peak = fmax(w->peak, d);
    if (k < w->kmin || w->rejoin <= 0)
        return;
    w->quiet = d <= w->rejoin * w->peak ? w->quiet + 1 : 0;
    if (w->quiet >= FM_COMP_QUIET)
        w->stop = 1;
}

typedef struct wjob {
    const fm_traj *tr;
    const fm_sim *ck;   /* NULL: from the start */
    win w;
    double wp;          /* the workpiece cost's dexel part (its cost)   */
    fm_error err;
} wjob;

typedef struct wbatch {
    const comp *c;
    wjob *job;
} wbatch;

// one windowed run (fm_par_for)
static void window_one(void *ctx, int i)
{
    const wbatch *b = ctx;
    const comp *c = b->c;
    wjob *j = &b->job[i];
    fm_simrun r;
    if (fm_simrun_init_like(&r, c->proto, j->tr, &j->err) != FM_OK)
        return;
    r.stop = &j->w.stop;
    if (j->ck)
        fm_simrun_resume(&r, j->ck, win_record, &j->w, &j->err);
    else
        fm_simrun_run(&r, win_record, &j->w, NULL, &j->err);
    if (j->w.stop < 0 && j->err.code == FM_OK)
        fm_error_set(&j->err, FM_FAIL, "out of memory (window)");
    if (c->cfg->cost == FM_COST_WORKPIECE && j->err.code == FM_OK) {
        fm_stock_diff diff; // the run went to the end: its workpiece
        if (fm_stock_compare(r.stock, r.ideal, &diff, NULL, &j->err) ==
            FM_OK)
            j->wp = dexel_cost(&diff);
    }
    fm_simrun_free(&r);
}

// the windowed runs of n jobs on the worker threads; the first error wins
static int run_windows(comp *c, wjob *job, int n, fm_error *err)
{
    wbatch b = {c, job};
    fm_par_for(c->threads, n, window_one, &b);
    c->res->sims += n;
    for (int i = 0; i < n; i++)
        if (job[i].err.code != FM_OK) {
            fm_error_set(err, job[i].err.code, "%s", job[i].err.msg);
            return job[i].err.code;
        }
    return FM_OK;
}

//---- parallel batches ----

typedef struct batch {
    const comp *c;
    const fm_traj *tr; /* n */
    rec *rc;           /* n, or NULL */
    fm_comp_eval *ev;  /* n */
    fm_error *err;     /* n */
    int surface;       /* also the dexel surface error */
} batch;

// one simulation of a batch (fm_par_for)
static void batch_one(void *ctx, int i)
{
    batch *b = ctx;
    simulate(b->c, &b->tr[i], b->rc ? &b->rc[i] : NULL, &b->ev[i],
             b->surface, &b->err[i]);
}

// one point of the cost history (lost, not fatal, without memory)
static void hist_add(comp *c, double cost)
{
    fm_comp_result *r = c->res;
    if (r->nhist == r->caphist) {
        int cap = r->caphist ? 2 * r->caphist : 64;
        fm_comp_hist *h = realloc(r->hist, cap * sizeof *h);
        if (!h)
            return;
        r->hist = h, r->caphist = cap;
    }
    r->hist[r->nhist++] = (fm_comp_hist){c->stage, cost};
}

// simulate n node sets on the worker threads; the first error wins
static int run_batch(comp *c, const fm_traj *tr, rec *rc, fm_comp_eval *ev,
                     int n, int surface, fm_error *err)
{
    fm_error *errs = calloc(n, sizeof *errs);
    if (!errs) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    batch b = {c, tr, rc, ev, errs, surface};
    fm_par_for(c->threads, n, batch_one, &b);
    int code = FM_OK;
    for (int i = 0; i < n && code == FM_OK; i++)
        if (errs[i].code != FM_OK) {
            fm_error_set(err, errs[i].code, "%s", errs[i].msg);
            code = errs[i].code;
        }
    free(errs);
    c->res->sims += n;
    for (int i = 0; i < n && code == FM_OK; i++)
        hist_add(c, ev[i].cost);
    return code;
}

// one simulation of a candidate, counted, with its surface error (the
// comparison of the workpieces costs about 1% of the run)
static int sim1(comp *c, const fm_traj *tr, rec *rc, fm_comp_eval *ev,
                fm_error *err)
{
    return run_batch(c, tr, rc, ev, 1, 1, err);
}

static void progress(const comp *c, const char *stage, double done,
                     double total)
{
    fm_progress_report(c->prog, stage, done, total);
}

// one line for a long run: the stage's round, the cost, the simulations
// so far, the time, and the stage's time left at its pace so far (an
// upper bound: a stage may end early when its gain stalls)
static void progress_round(const comp *c, const char *stage, int done,
                           int total, double cost)
{
    char line[256];
    double now = fm_now(), in_stage = now - c->t_stage;
    total = total > done ? total : done; // L-BFGS may exceed its budget
    int n = snprintf(line, sizeof line, "%s %d/%d: cost %.4g mm^2, %ld "
                     "simulations, %.1f s", stage, done, total, cost * 1e6,
                     c->res->sims, now - c->t_start);
    if (done > 0 && done < total && n > 0 && (size_t)n < sizeof line)
        snprintf(line + n, sizeof line - n, ", at most %.0f s left in the "
                 "stage", in_stage / done * (total - done));
    fm_progress_report(c->prog, line, 0, 0);
}

//---- reading the error at nodes and over sections ----

// the error at time t, interpolated between the recorded steps
static void dev_at(const rec *r, double t, double e[3])
{
    long lo = 0, hi = r->n - 1;
    if (t <= r->t[0] || r->n < 2) {
        memcpy(e, r->dev, 3 * sizeof *e);
        return;
    }
    if (t >= r->t[hi]) {
        memcpy(e, r->dev + 3 * hi, 3 * sizeof *e);
        return;
    }
    while (hi - lo > 1) {
        long mid = (lo + hi) / 2;
        if (r->t[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    double w = (t - r->t[lo]) / (r->t[hi] - r->t[lo]);
    for (int i = 0; i < 3; i++)
        e[i] = (1 - w) * r->dev[3 * lo + i] + w * r->dev[3 * hi + i];
}

// mean error over the in-matter steps of [t0, t1); 0 if there are none
static int section_mean(const rec *r, double t0, double t1, double e[3])
{
    long n = 0;
    e[0] = e[1] = e[2] = 0;
    for (long k = 0; k < r->n; k++)
        if (r->in[k] && r->t[k] >= t0 && r->t[k] < t1) {
            for (int i = 0; i < 3; i++)
                e[i] += r->dev[3 * k + i];
            n++;
        }
    for (int i = 0; i < 3 && n; i++)
        e[i] /= n;
    return n > 0;
}

// the error near t, smoothed: a least-squares line through the recorded
// steps within +-w/2 of t (w: a few spindle revolutions, so that the
// tooth-passing ripple, which no path correction can follow, averages
// out); its value e at t
static void fit_at(const rec *r, double t, double w, double e[3])
{
    long lo = 0, hi = r->n;
    while (lo < hi) { // first step at or after t - w/2
        long mid = (lo + hi) / 2;
        if (r->t[mid] < t - 0.5 * w)
            lo = mid + 1;
        else
            hi = mid;
    }
    double st = 0, se[3] = {0, 0, 0};
    long n = 0, k1;
    for (k1 = lo; k1 < r->n && r->t[k1] <= t + 0.5 * w; k1++) {
        st += r->t[k1] - t;
        for (int i = 0; i < 3; i++)
            se[i] += r->dev[3 * k1 + i];
        n++;
    }
    if (n < 3) {
        dev_at(r, t, e);
        return;
    }
    double tm = st / n, stt = 0, ste[3] = {0, 0, 0};
    for (long k = lo; k < k1; k++) {
        double d = r->t[k] - t - tm;
        stt += d * d;
        for (int i = 0; i < 3; i++)
            ste[i] += d * (r->dev[3 * k + i] - se[i] / n);
    }
    for (int i = 0; i < 3; i++) // the line at t (tm: the steps' mean)
        e[i] = se[i] / n - (stt > 0 ? ste[i] / stt : 0) * tm;
}

// move node i by -e (position only)
static int shift_node(fm_traj *tr, int i, const double e[3], fm_error *err)
{
    fm_traj_node nd = tr->node[i];
    for (int k = 0; k < 3; k++)
        nd.p[k] -= e[k];
    return fm_traj_set_node(tr, i, &nd, err);
}

// the task's position components (a planar arm corrects x and y only)
static int task_axes(const comp *c, int ax[3])
{
    int n = 0;
    if (!c->sj->task_given) {
        for (int k = 0; k < 3; k++)
            ax[n++] = k;
        return n;
    }
    for (int k = 0; k < c->sj->task.n; k++)
        if (c->sj->task.row[k] < 3)
            ax[n++] = c->sj->task.row[k];
    return n;
}

// e restricted to the task's position components
static void mask_task(const comp *c, double e[3])
{
    int ax[3], n = task_axes(c, ax), keep[3] = {0, 0, 0};
    for (int k = 0; k < n; k++)
        keep[ax[k]] = 1;
    for (int k = 0; k < 3; k++)
        if (!keep[k])
            e[k] = 0;
}

//---- stage bookkeeping ----

static void stage_done(comp *c, const char *name, const fm_comp_eval *ev,
                       const fm_traj *tr, long sims0, double t0, int acc)
{
    fm_comp_stage *s = &c->res->stage[c->res->nstage++];
    snprintf(s->name, sizeof s->name, "%s", name);
    s->eval = *ev;
    s->nodes = tr->n;
    s->sims = c->res->sims - sims0;
    s->secs = fm_now() - t0;
    s->accepted = acc;
}

// replace *cur (nodes, record, evaluation) by the candidate
static void take(fm_traj *cur, rec *cur_rec, fm_comp_eval *cur_ev,
                 fm_traj *cand, rec *cand_rec, const fm_comp_eval *cand_ev)
{
    fm_traj_free(cur);
    *cur = *cand;
    memset(cand, 0, sizeof *cand);
    rec_free(cur_rec);
    *cur_rec = *cand_rec;
    memset(cand_rec, 0, sizeof *cand_rec);
    *cur_ev = *cand_ev;
}

//---- stages 1 to 3 ----

// the smoothing window of fit_at: two spindle revolutions
static double fit_window(const comp *c)
{
    return 2 * 60 / c->sj->job.rpm;
}

// the nodes moved by -alpha times the error at their times, smoothed
// over the tooth-passing ripple.  Only positions: mirroring the error's
// rate into the node velocities too was measured worse on the TX200
// (sparse nodes carry a local slope over a whole segment, and the entry
// transient's slope is not the response to a velocity change).
static int mirrored(const comp *c, const fm_traj *cur, const rec *rc,
                    double alpha, fm_traj *cand, fm_error *err)
{
    int code = fm_traj_copy(cand, cur, err);
    for (int i = 0; i < cand->n && code == FM_OK; i++) {
        double e[3];
        fit_at(rc, cand->node[i].t, fit_window(c), e);
        mask_task(c, e);
        fm_traj_node nd = cand->node[i];
        for (int k = 0; k < 3; k++)
            nd.p[k] -= alpha * e[k];
        code = fm_traj_set_node(cand, i, &nd, err);
    }
    return code;
}

// the candidates cand[0..n) simulated in one parallel batch; the best that
// lowers the current cost replaces *cur.  Returns 1 if one did (its gain
// into *gain), 0 if none, -1 on failure.  The candidates are freed.
static int take_best(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                     fm_traj *cand, int n, double *gain, fm_error *err)
{
    rec crec[2] = {{0}}; // n <= 2: alpha_batch below
    fm_comp_eval cev[2];
    int code = run_batch(c, cand, crec, cev, n, 1, err), best = -1;
    for (int i = 0; i < n && code == FM_OK; i++)
        if (cev[i].cost < ev->cost &&
            (best < 0 || cev[i].cost < cev[best].cost))
            best = i;
    if (best >= 0) {
        *gain = 1 - cev[best].cost / ev->cost;
        take(cur, rc, ev, &cand[best], &crec[best], &cev[best]);
    }
    for (int i = 0; i < n; i++) {
        fm_traj_free(&cand[i]);
        rec_free(&crec[i]);
    }
    return code != FM_OK ? -1 : best >= 0;
}

/* the step sizes a round tries: the full move and half of it in one
 * parallel batch (both, whatever the thread count: results must not
 * depend on it), then a quarter if neither lowers the cost.  Where the
 * error varies within a section its mean overshoots at the node, and the
 * full move alone can make things worse. */
static const double alpha_batch[2][2] = {{1, 0.5}, {0.25, 0}};

typedef int (*move_fn)(const comp *c, const fm_traj *cur, const rec *rc,
                       double alpha, fm_traj *cand, fm_error *err);

// rounds of a move (mirroring, repositioning), each at the step sizes
// above, while a round lowers the cost by at least stall; returns the
// rounds accepted, -1 on failure
static int rounds_of(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                     move_fn move, int rounds, const char *stage,
                     fm_error *err)
{
    int kept = 0;
    for (int it = 0; it < rounds; it++) {
        int better = 0;
        double gain = 0;
        for (int b = 0; b < 2 && !better; b++) {
            fm_traj cand[2] = {{0}};
            int n = 0, code = FM_OK;
            for (; n < 2 && alpha_batch[b][n] > 0 && code == FM_OK; n++)
                code = move(c, cur, rc, alpha_batch[b][n], &cand[n], err);
            better = code == FM_OK ? take_best(c, cur, rc, ev, cand, n,
                                               &gain, err)
                                   : -1;
            if (code != FM_OK)
                for (int i = 0; i < n; i++)
                    fm_traj_free(&cand[i]);
            if (better < 0)
                return -1;
        }
        kept += better;
        if (stage)
            progress_round(c, stage, it + 1, rounds, ev->cost);
        if (!better || gain < c->cfg->stall)
            break;
    }
    return kept;
}

// mirroring rounds (rounds_of); returns the rounds accepted, -1 on failure
static int mirror_rounds(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                         int rounds, fm_error *err)
{
    return rounds_of(c, cur, rc, ev, mirrored, rounds, NULL, err);
}

// stage 1, the paper's mirroring: one round
static int stage_mirror(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                        fm_error *err)
{
    return mirror_rounds(c, cur, rc, ev, 1, err) < 0 ? FM_FAIL : FM_OK;
}

// the nodes moved by -alpha times their section's mean error: node i by
// that of section i -> i+1, and the node closing the last section in
// matter by that of the section it closes
static int moved_nodes(const comp *c, const fm_traj *cur, const rec *rc,
                       double alpha, fm_traj *cand, fm_error *err)
{
    if (fm_traj_copy(cand, cur, err) != FM_OK)
        return FM_FAIL;
    double prev[3] = {0, 0, 0};
    int prev_in = 0;
    for (int i = 0; i < cand->n; i++) {
        double e[3];
        double t1 = i + 1 < cand->n ? cand->node[i + 1].t : INFINITY;
        int in = section_mean(rc, cand->node[i].t, t1, e);
        const double *use = in ? e : prev_in ? prev : NULL;
        if (use) {
            double u[3] = {alpha * use[0], alpha * use[1], alpha * use[2]};
            mask_task(c, u);
            if (shift_node(cand, i, u, err) != FM_OK)
                return FM_FAIL;
        }
        memcpy(prev, e, sizeof prev);
        prev_in = in;
    }
    return FM_OK;
}

// Repositioning rounds until the gain stalls (rounds_of); returns the
// rounds accepted (-1 on failure)
static int reposition(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                      fm_error *err)
{
    return rounds_of(c, cur, rc, ev, moved_nodes, c->cfg->max_reposition,
                     "reposition", err);
}

// the largest in-matter error over [t0, t1) and its time, at least gap
// from the nodes of tr (tr NULL: anywhere); -1 if there is no such step
static double worst_in(const rec *r, const fm_traj *tr, double t0,
                       double t1, double gap, double *t);

// how close to a node insertion may put another: min_spacing of path
// (default half the tool radius), and at least 10 steps.  Nodes closer
// than the structure's response can follow only make mirroring ring
// (measured on the tool mass: 32 nodes at 1 mm, RMS 77 um; 3 nodes at
// 2.5 mm, RMS 40 um)
static double min_gap(const comp *c, const rec *r)
{
    const fm_job *j = &c->sj->job;
    double feed = j->mill.tool.teeth * j->feed_per_tooth * j->rpm / 60;
    double d = c->cfg->min_spacing > 0 ? c->cfg->min_spacing
                                       : j->mill.tool.diameter / 4;
    double steps = r->n > 1 ? 10 * (r->t[1] - r->t[0]) : 0;
    return fmax(d / feed, steps);
}

// the largest in-matter error over [t0, t1) and its time, at least gap
// from the nodes of tr (tr NULL: anywhere); -1 if there is no such step
static double worst_in(const rec *r, const fm_traj *tr, double t0,
                       double t1, double gap, double *t)
{
    double best = -1;
    int j = 0;
    for (long k = 0; k < r->n; k++) {
        if (!r->in[k] || r->t[k] < t0 || r->t[k] >= t1)
            continue;
        if (tr) {
            while (j + 1 < tr->n && tr->node[j + 1].t <= r->t[k])
                j++;
            if (fabs(r->t[k] - tr->node[j].t) < gap ||
                (j + 1 < tr->n && fabs(tr->node[j + 1].t - r->t[k]) < gap))
                continue;
        }
        const double *d = r->dev + 3 * k;
        double v = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (v > best)
            best = v, *t = r->t[k];
    }
    return best;
}

// Stage 3.  A round inserts, in every section whose largest error in
// matter is above the threshold, one node where that error is largest
// (on the curve, which it leaves unchanged), then mirrors all nodes again
// until the gain stalls: the nodes go only where the error asks for them,
// and a round costs a few simulations however many sections it refines
// (one node per simulation, as in the paper, would cost the TX200 a
// minute per node).  Rounds end at the threshold, at max_insert nodes,
// or when a round does not lower the cost.
static int stage_insert(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                        fm_error *err)
{
    while (c->res->nodes_added < c->cfg->max_insert) {
        fm_traj cand = {0};
        fm_comp_eval cev = *ev;
        if (fm_traj_copy(&cand, cur, err) != FM_OK)
            return FM_FAIL;
        // the times first, from the current nodes' sections, then insert
        int room = c->cfg->max_insert - c->res->nodes_added, nt = 0;
        double *ts = malloc((cur->n + 1) * sizeof *ts);
        if (!ts) {
            fm_traj_free(&cand);
            fm_error_set(err, FM_FAIL, "out of memory");
            return FM_FAIL;
        }
        for (int i = 0; i + 1 < cur->n && nt < room; i++) {
            double t = 0;
            if (worst_in(rc, cur, cur->node[i].t, cur->node[i + 1].t,
                         min_gap(c, rc), &t) > c->cfg->threshold)
                ts[nt++] = t;
        }
        int added = 0;
        for (int i = 0; i < nt; i++) {
            int n0 = cand.n;
            if (fm_traj_insert(&cand, ts[i], NULL, err) != FM_OK) {
                fm_error_reset(err);
                continue; // too close to a node to be inserted
            }
            added += cand.n - n0;
        }
        free(ts);
        int kept = 0;
        if (added > 0) {
            // the curve is unchanged: the current run is the new nodes' run
            if (mirror_rounds(c, &cand, rc, &cev, c->cfg->max_mirror,
                              err) < 0) {
                fm_traj_free(&cand);
                return FM_FAIL;
            }
            kept = cev.cost < ev->cost;
        }
        progress_round(c, "insert", c->res->nodes_added + added,
                       c->cfg->max_insert, kept ? cev.cost : ev->cost);
        if (kept) {
            fm_traj_free(cur);
            *cur = cand;
            *ev = cev;
            c->res->nodes_added += added;
        } else {
            fm_traj_free(&cand);
            break;
        }
    }
    return FM_OK;
}

//---- stage 4 ----

/* the design variables: position and velocity components of the nodes
 * that bound a section in matter */
typedef struct var {
    int node, comp; /* comp 0-2: p[comp]; 3-5: v[comp - 3]; 6: t */
    double lo, hi, h;
} var;

typedef struct opt {
    comp *c;
    const fm_traj *base;
    var *v;
    int nv;
    fm_traj best;
    rec best_rec;
    fm_comp_eval best_ev;
    double *x;     /* nv: current design values */
    double *J;     /* GN: nres x nv sensitivities, column-major */
    rec base_rec;  /* GN: the run at the last gradient's point  */
    long nres;
    int evals;
    long steps_run, steps_full; /* windowed runs' steps, and full runs' */
    fm_error *err;
    int failed;
} opt;

// the base nodes with design values x
static int apply(const opt *o, const double *x, fm_traj *out, fm_error *err)
{
    if (fm_traj_copy(out, o->base, err) != FM_OK)
        return FM_FAIL;
    for (int j = 0; j < o->nv; j++) {
        fm_traj_node nd = out->node[o->v[j].node];
        int k = o->v[j].comp;
        if (k < 3)
            nd.p[k] = x[j];
        else if (k < 6)
            nd.v[k - 3] = x[j];
        else
            nd.t = x[j];
        if (fm_traj_set_node(out, o->v[j].node, &nd, err) != FM_OK)
            return FM_FAIL;
    }
    return FM_OK;
}

static int make_vars(opt *o, const rec *rc, fm_error *err)
{
    comp *c = o->c;
    int ax[3], na = task_axes(c, ax);
    const fm_traj *tr = o->base;
    o->v = calloc(7 * tr->n + 1, sizeof *o->v);
    o->x = calloc(7 * tr->n + 1, sizeof *o->x);
    if (!o->v || !o->x) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    // the design nodes: those whose two sections hold steps in matter,
    // and of them the opt_nodes with the largest error there (0: all)
    double *score = malloc((tr->n + 1) * sizeof *score);
    if (!score) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    int nd = 0;
    for (int i = 0; i < tr->n; i++) {
        double e[3], t;
        double ta = i > 0 ? tr->node[i - 1].t : -INFINITY;
        double tb = i + 1 < tr->n ? tr->node[i + 1].t : INFINITY;
        score[i] = section_mean(rc, ta, tb, e)
                       ? fmax(0, worst_in(rc, NULL, ta, tb, 0, &t))
                       : -1;
        nd += score[i] >= 0;
    }
    double cut = -1;
    if (c->cfg->opt_nodes > 0 && nd > c->cfg->opt_nodes) {
        // the opt_nodes-th largest score
        for (int r = 0; r < c->cfg->opt_nodes; r++) {
            double best = -1;
            for (int i = 0; i < tr->n; i++)
                if (score[i] > best && (r == 0 || score[i] < cut))
                    best = score[i];
            cut = best;
        }
    }
    for (int i = 0; i < tr->n; i++) {
        if (score[i] < 0 || (cut >= 0 && score[i] < cut))
            continue; // moves nothing in matter, or little error there
        for (int a = 0; a < na; a++)
            for (int pv = 0; pv < (c->cfg->opt_vel ? 2 : 1); pv++) {
                var *v = &o->v[o->nv];
                v->node = i;
                v->comp = ax[a] + 3 * pv;
                double x0 = pv ? tr->node[i].v[ax[a]] : tr->node[i].p[ax[a]];
                double b = pv ? c->cfg->bound_vel : c->cfg->bound_pos;
                v->lo = x0 - b, v->hi = x0 + b;
                v->h = pv ? c->cfg->fd_vel : c->cfg->fd_pos;
                o->x[o->nv++] = x0;
            }
        // its time code: within a quarter of the gaps to its neighbours
        // (the path's first and last nodes keep theirs)
        if (c->cfg->opt_time && i > 0 && i + 1 < tr->n) {
            var *v = &o->v[o->nv];
            double t = tr->node[i].t;
            v->node = i;
            v->comp = 6;
            v->lo = t - 0.25 * (t - tr->node[i - 1].t);
            v->hi = t + 0.25 * (tr->node[i + 1].t - t);
            v->h = fmin(c->cfg->fd_time, 0.1 * (v->hi - t));
            o->x[o->nv++] = t;
        }
    }
    free(score);
    return FM_OK;
}

// keep the run at x if it is the best seen (takes tr and rc)
static void keep_best(opt *o, fm_traj *tr, rec *rc, const fm_comp_eval *ev)
{
    if (ev->cost < o->best_ev.cost) {
        fm_traj_free(&o->best);
        o->best = *tr;
        memset(tr, 0, sizeof *tr);
        rec_free(&o->best_rec);
        o->best_rec = *rc;
        memset(rc, 0, sizeof *rc);
        o->best_ev = *ev;
    }
}

// a copy of record a into b
static int rec_copy(rec *b, const rec *a)
{
    memset(b, 0, sizeof *b);
    b->t = malloc((a->n + 1) * sizeof *b->t);
    b->dev = malloc((3 * a->n + 1) * sizeof *b->dev);
    b->in = malloc(a->n + 1);
    if (!b->t || !b->dev || !b->in) {
        rec_free(b);
        return FM_FAIL;
    }
    memcpy(b->t, a->t, a->n * sizeof *b->t);
    memcpy(b->dev, a->dev, 3 * a->n * sizeof *b->dev);
    memcpy(b->in, a->in, a->n);
    b->n = b->cap = a->n;
    b->nres = a->nres;
    return FM_OK;
}

// the step index at time t of a record (the last step at or before t)
static long step_at(const rec *r, double t)
{
    long lo = 0, hi = r->n - 1;
    if (r->n == 0 || t < r->t[0])
        return -1;
    while (lo < hi) {
        long mid = (lo + hi + 1) / 2;
        if (r->t[mid] <= t)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

/* Cost at x and, if g, its gradient by forward differences.  The base run
 * at x keeps checkpoints; each perturbed run (variable j moves node i,
 * which changes the path on [t_i-1, t_i+1] only) resumes from the last
 * checkpoint before t_i-1 and stops once it has rejoined the base (win),
 * all in one parallel batch.  J (Gauss-Newton) receives the residuals'
 * sensitivities, zero outside each run's window. */
static int cost_and_grad(opt *o, const double *x, double *f, double *g,
                         fm_error *err)
{
    comp *c = o->c;
    fm_traj tr0 = {0};
    rec rc0 = {0};
    fm_comp_eval ev0;
    if (!g) {
        int code = apply(o, x, &tr0, err);
        if (code == FM_OK)
            code = sim1(c, &tr0, &rc0, &ev0, err);
        if (code == FM_OK) {
            *f = ev0.cost;
            o->evals++;
            keep_best(o, &tr0, &rc0, &ev0);
        }
        fm_traj_free(&tr0);
        rec_free(&rc0);
        return code;
    }
    int nv = o->nv, nck = 0;
    long *kc = calloc(nv + 1, sizeof *kc), *ck = calloc(nv + 1, sizeof *ck);
    wjob *job = calloc(nv + 1, sizeof *job);
    fm_traj *tr = calloc(nv + 1, sizeof *tr);
    double *xp = malloc((nv + 1) * sizeof *xp);
    fm_simrun base;
    int have_base = 0;
    int code = kc && ck && job && tr && xp ? FM_OK : FM_FAIL;
    if (code != FM_OK)
        fm_error_set(err, FM_FAIL, "out of memory");
    if (code == FM_OK)
        code = apply(o, x, &tr0, err);
    // the checkpoint of each variable: the last restart (the runs' own,
    // every R steps) at or before the start of its node's first segment;
    // the distinct ones, ascending
    const fm_traj *nodes = o->base;
    double dt = fm_job_dt(&c->sj->job);
    long R = c->proto->restart_every;
    for (int j = 0; j < nv && code == FM_OK; j++) {
        int i = o->v[j].node;
        double ta = nodes->node[i > 0 ? i - 1 : 0].t - nodes->node[0].t;
        long k = (long)floor(ta / dt * (1 - 1e-12));
        kc[j] = R > 0 ? k / R * R : -1;
        if (kc[j] <= 0)
            kc[j] = -1;
        int seen = 0;
        for (int q = 0; q < nck; q++)
            seen |= ck[q] == kc[j];
        if (kc[j] > 0 && !seen)
            ck[nck++] = kc[j];
    }
    for (int a = 1; a < nck; a++) // insertion sort: nck is small
        for (int b = a; b > 0 && ck[b - 1] > ck[b]; b--) {
            long t = ck[b];
            ck[b] = ck[b - 1], ck[b - 1] = t;
        }
    if (code == FM_OK) {
        code = simulate_keep(c, &tr0, &rc0, &ev0, 0, ck, nck, &base, err);
        have_base = code == FM_OK;
        if (have_base) {
            c->res->sims++;
            hist_add(c, ev0.cost);
        }
    }
    for (int j = 0; j < nv && code == FM_OK; j++) {
        memcpy(xp, x, nv * sizeof *xp);
        xp[j] += o->v[j].h;
        code = apply(o, xp, &tr[j], err);
        int i = o->v[j].node;
        double tb = nodes->node[i + 1 < nodes->n ? i + 1 : i].t;
        job[j].tr = &tr[j];
        job[j].w.base = &rc0;
        job[j].w.k0 = kc[j];
        job[j].w.kmin = step_at(&rc0, tb) + 1;
        // the workpiece is known only at the end: no early stop then
        job[j].w.rejoin = c->cfg->cost == FM_COST_WORKPIECE ? 0
                                                            : c->cfg->rejoin;
        for (int q = 0; q < nck && kc[j] > 0; q++)
            if (ck[q] == kc[j])
                job[j].ck = base.ckpt[q];
    }
    if (code == FM_OK)
        code = run_windows(c, job, nv, err);
    if (code == FM_OK) {
        *f = ev0.cost;
        o->evals++;
        for (int j = 0; j < nv; j++) {
            const win *w = &job[j].w;
            // the base's cost with the window's steps (and, for the
            // workpiece cost, the workpiece) replaced by the perturbed run's
            double fj = ev0.cost - ev0.cost_wp + job[j].wp;
            for (long m = 0; m < w->n; m++) {
                long k = w->k0 + 1 + m;
                const double *d = w->dev + 3 * m, *d0 = rc0.dev + 3 * k;
                const double *p0 = k > 0 ? rc0.dev + 3 * (k - 1) : NULL;
                fj += step_cost(c, &rc0, k, d, m > 0 ? d - 3 : p0) -
                      step_cost(c, &rc0, k, d0, p0);
            }
            g[j] = (fj - ev0.cost) / o->v[j].h;
            hist_add(c, fj);
        }
        if (o->J) { // residual sensitivities, in-matter steps only
            memset(o->J, 0, (size_t)nv * o->nres * sizeof *o->J);
            long *row = malloc((rc0.n + 1) * sizeof *row), r = 0;
            if (!row) {
                fm_error_set(err, FM_FAIL, "out of memory");
                code = FM_FAIL;
            }
            for (long k = 0; row && k < rc0.n; k++) {
                row[k] = rc0.in[k] ? r : -1;
                r += rc0.in[k] ? 3 : 0;
            }
            for (int j = 0; row && j < nv; j++) {
                const win *w = &job[j].w;
                for (long m = 0; m < w->n; m++) {
                    long k = w->k0 + 1 + m;
                    if (row[k] < 0)
                        continue;
                    double sw = sqrt(gamma_at(c, &rc0, k));
                    for (int a = 0; a < 3; a++)
                        o->J[j * o->nres + row[k] + a] =
                            sw * (w->dev[3 * m + a] - rc0.dev[3 * k + a]) /
                            o->v[j].h;
                }
            }
            free(row);
            rec_free(&o->base_rec);
            if (code == FM_OK && rec_copy(&o->base_rec, &rc0) != FM_OK) {
                fm_error_set(err, FM_FAIL, "out of memory");
                code = FM_FAIL;
            }
        }
        // how much of the runs the windows saved (steps run / full)
        for (int j = 0; j < nv; j++)
            o->steps_run += job[j].w.n, o->steps_full += rc0.n;
        if (code == FM_OK)
            keep_best(o, &tr0, &rc0, &ev0);
    }
    if (have_base)
        fm_simrun_free(&base);
    for (int j = 0; tr && j < nv; j++) {
        fm_traj_free(&tr[j]);
        free(job[j].w.dev);
    }
    fm_traj_free(&tr0);
    rec_free(&rc0);
    free(kc), free(ck), free(job), free(tr), free(xp);
    return code;
}

// NLopt's objective in barrier space: x = tr^-1(z), df/dz = df/dx dx/dz
static double nlopt_obj(unsigned n, const double *z, double *gz, void *ud)
{
    opt *o = ud;
    double *x = calloc(n + 1, sizeof *x);
    double *gx = gz ? calloc(n + 1, sizeof *gx) : NULL;
    double f = HUGE_VAL;
    if (!x || (gz && !gx)) {
        o->failed = 1;
    } else {
        for (unsigned j = 0; j < n; j++)
            x[j] = fm_barrier_inv(z[j], o->v[j].lo, o->v[j].hi);
        if (cost_and_grad(o, x, &f, gx, o->err) != FM_OK)
            o->failed = 1;
        for (unsigned j = 0; gz && j < n && !o->failed; j++)
            gz[j] = gx[j] * fm_barrier_inv_d(z[j], o->v[j].lo, o->v[j].hi);
        progress_round(o->c, "optimise", o->evals, o->c->cfg->max_iter,
                       o->best_ev.cost);
    }
    free(x);
    free(gx);
    return o->failed ? HUGE_VAL : f;
}

static int optimise_lbfgs(opt *o)
{
    nlopt_opt nl = nlopt_create(NLOPT_LD_LBFGS, o->nv);
    double *z = calloc(o->nv, sizeof *z), fz;
    if (!nl || !z) {
        nlopt_destroy(nl);
        free(z);
        fm_error_set(o->err, FM_FAIL, "out of memory (NLopt)");
        return FM_FAIL;
    }
    for (int j = 0; j < o->nv; j++)
        z[j] = fm_barrier(o->x[j], o->v[j].lo, o->v[j].hi);
    nlopt_set_min_objective(nl, nlopt_obj, o);
    nlopt_set_maxeval(nl, o->c->cfg->max_iter);
    nlopt_set_ftol_rel(nl, 1e-4);
    // NLopt may return a failure code with a good x (an inconsistent
    // gradient near the optimum): what counts is the best cost seen
    nlopt_optimize(nl, z, &fz);
    nlopt_destroy(nl);
    free(z);
    return o->failed ? FM_FAIL : FM_OK;
}

// Gauss-Newton with a little Levenberg damping, clamped to the bounds:
// eq. 8 is a sum of squares, nearly linear in the nodes
static int optimise_gn(opt *o)
{
    int nv = o->nv, one = 1, info;
    double *A = malloc((size_t)nv * nv * sizeof *A);
    double *b = malloc(nv * sizeof *b), *x = malloc(nv * sizeof *x);
    double *r = malloc(o->nres * sizeof *r), f;
    int code = A && b && x && r ? FM_OK : FM_FAIL;
    for (int it = 0; it < o->c->cfg->max_iter && code == FM_OK; it++) {
        code = cost_and_grad(o, o->x, &f, b, o->err); // b: scratch here
        if (code != FM_OK)
            break;
        long k2 = 0;
        const rec *br = &o->base_rec;
        for (long k = 0; k < br->n; k++)
            if (br->in[k]) {
                double sw = sqrt(gamma_at(o->c, br, k));
                for (int a = 0; a < 3; a++)
                    r[k2++] = sw * br->dev[3 * k + a];
            }
        for (int i = 0; i < nv; i++) {
            const double *Ji = o->J + (size_t)i * o->nres;
            double s = 0;
            for (long k = 0; k < o->nres; k++)
                s += Ji[k] * r[k];
            b[i] = -s;
            for (int j = 0; j <= i; j++) {
                const double *Jj = o->J + (size_t)j * o->nres;
                double t = 0;
                for (long k = 0; k < o->nres; k++)
                    t += Ji[k] * Jj[k];
                A[i * nv + j] = A[j * nv + i] = t;
            }
        }
        for (int i = 0; i < nv; i++)
            A[i * nv + i] *= 1 + 1e-6;
        dpotrf_("L", &nv, A, &nv, &info);
        if (info)
            break; // the sensitivities do not determine a step
        dpotrs_("L", &nv, &one, A, &nv, b, &nv, &info);
        double fbest = o->best_ev.cost, scale = 1;
        for (int tries = 0; tries < 3; tries++, scale *= 0.5) {
            for (int j = 0; j < nv; j++)
                x[j] = fmin(o->v[j].hi, fmax(o->v[j].lo,
                                             o->x[j] + scale * b[j]));
            double fx;
            if ((code = cost_and_grad(o, x, &fx, NULL, o->err)) != FM_OK)
                break;
            if (fx < fbest)
                break;
        }
        progress_round(o->c, "optimise", it + 1, o->c->cfg->max_iter,
                       o->best_ev.cost);
        if (code != FM_OK || o->best_ev.cost >= fbest * (1 - 1e-4))
            break;
        memcpy(o->x, x, nv * sizeof *x);
    }
    free(A), free(b), free(x), free(r);
    if (code != FM_OK && o->err->code == FM_OK)
        fm_error_set(o->err, FM_FAIL, "out of memory (Gauss-Newton)");
    return code;
}

static int stage_optimise(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                          fm_error *err)
{
    opt o = {.c = c, .base = cur, .err = err};
    o.best_ev = *ev;
    int code = make_vars(&o, rc, err);
    if (code == FM_OK && o.nv > 0) {
        o.nres = 3 * rc->nres;
        if (c->cfg->method == FM_COMP_GAUSS_NEWTON) {
            o.J = malloc((size_t)o.nv * o.nres * sizeof *o.J);
            if (!o.J) {
                fm_error_set(err, FM_FAIL, "out of memory (sensitivities)");
                code = FM_FAIL;
            }
        }
        if (code == FM_OK)
            code = c->cfg->method == FM_COMP_GAUSS_NEWTON ? optimise_gn(&o)
                                                          : optimise_lbfgs(&o);
    }
    c->res->fd_steps += o.steps_run;
    c->res->fd_steps_full += o.steps_full;
    if (code == FM_OK && o.best.n > 0 && o.best_ev.cost < ev->cost)
        take(cur, rc, ev, &o.best, &o.best_rec, &o.best_ev);
    fm_traj_free(&o.best);
    rec_free(&o.best_rec);
    rec_free(&o.base_rec);
    free(o.v), free(o.x), free(o.J);
    return code;
}

// stage 4's cost and gradient at given design values (comp.h)
int fm_comp_cost(const fm_simjob *sj, const fm_model *m, const double *param,
                 const fm_comp_cfg *cfg, const fm_traj *nodes, int *nv,
                 double *x0, const double *x, int nx, double *f, double *g,
                 fm_error *err)
{
    fm_comp_result res = {0};
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    comp c = {.sj = sj, .m = m, .param = param, .cfg = cfg, .res = &res,
              .threads = cfg->threads ? cfg->threads
                                      : (int)(nc > 0 ? nc : 1),
              .t_in = NAN, .t_out = NAN, .t_start = fm_now()};
    opt o = {.c = &c, .base = nodes, .err = err};
    rec rc = {0};
    fm_comp_eval ev;
    fm_traj *tr = NULL;
    fm_comp_eval *evs = NULL;
    fm_simrun r0;
    int code = fm_simrun_init(&r0, sj, m, NULL, err);
    if (code != FM_OK)
        return code;
    memcpy(r0.param, param, m->nparam * sizeof *param);
    c.proto = &r0;
    code = sim1(&c, nodes, &rc, &ev, err);
    if (code == FM_OK) {
        find_edges(&c, &rc);
        ev.cost = rec_cost(&c, &rc) + ev.cost_wp;
    }
    if (code == FM_OK)
        code = make_vars(&o, &rc, err);
    o.best_ev.cost = -1; // keep no "best" nodes
    if (code == FM_OK) {
        *nv = o.nv;
        if (x0)
            memcpy(x0, o.x, o.nv * sizeof *x0);
    }
    if (code == FM_OK && nx > 0 && g)
        code = cost_and_grad(&o, x, &f[0], g, err);
    int first = g ? 1 : 0, n = nx - first;
    if (code == FM_OK && n > 0) {
        tr = calloc(n, sizeof *tr);
        evs = calloc(n, sizeof *evs);
        if (!tr || !evs) {
            fm_error_set(err, FM_FAIL, "out of memory");
            code = FM_FAIL;
        }
        for (int i = 0; i < n && code == FM_OK; i++)
            code = apply(&o, x + (size_t)(first + i) * o.nv, &tr[i], err);
        if (code == FM_OK)
            code = run_batch(&c, tr, NULL, evs, n, 0, err);
        for (int i = 0; i < n && code == FM_OK; i++)
            f[first + i] = evs[i].cost;
    }
    for (int i = 0; tr && i < n; i++)
        fm_traj_free(&tr[i]);
    free(tr), free(evs);
    rec_free(&rc);
    rec_free(&o.base_rec);
    free(o.v), free(o.x);
    fm_comp_result_free(&res);
    fm_simrun_free(&r0);
    return code;
}

//---- the initial nodes ----

// nodes around the entry into and the exit from the material and one in
// the middle of the cut (paper section 4), from the ideal engagement
static int initial_nodes(comp *c, fm_traj *tr, fm_error *err)
{
    double t_in = c->t_in, t_out = c->t_out, dt = c->dt_edge;
    if (isnan(t_in))
        return FM_OK; // never in matter: nothing to compensate
    double ts[5] = {t_in - dt, t_in + dt, 0.5 * (t_in + t_out), t_out - dt,
                    t_out + dt};
    double t0 = tr->node[0].t, t1 = tr->node[tr->n - 1].t;
    for (int i = 0; i < 5; i++)
        if (ts[i] > t0 && ts[i] < t1 &&
            fm_traj_insert(tr, ts[i], NULL, err) != FM_OK)
            return FM_FAIL;
    return FM_OK;
}

//---- the whole compensation ----

int fm_comp_run(const fm_simjob *sj, const fm_model *m, const double *param,
                const fm_comp_cfg *cfg, fm_traj *out, fm_comp_result *res,
                const fm_progress *prog, fm_error *err)
{
    memset(res, 0, sizeof *res);
    if (fm_comp_cfg_check(cfg, err) != FM_OK)
        return FM_BADINPUT;
    double t_start = fm_now();
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    comp c = {.sj = sj, .m = m, .param = param, .cfg = cfg, .res = res,
              .prog = prog,
              .threads = cfg->threads ? cfg->threads
                                      : (int)(nc > 0 ? nc : 1),
              .t_in = NAN, .t_out = NAN, .t_start = t_start};
    fm_traj cur = {0};
    rec rc = {0};
    fm_comp_eval ev;
    int code;
    // the path's own nodes: those fm_simrun builds from the job; the
    // prepared run (block, ideal workpiece) is what every simulation copies
    fm_simrun r0;
    if ((code = fm_simrun_init(&r0, sj, m, NULL, err)) != FM_OK)
        return code;
    memcpy(r0.param, param, m->nparam * sizeof *param);
    c.proto = &r0;
    code = fm_traj_copy(&cur, &r0.traj, err);
    double t0 = fm_now();
    long s0 = 0;
    if (code == FM_OK)
        code = sim1(&c, &cur, &rc, &ev, err);
    if (code == FM_OK) { // gamma needs the edges, known from the run
        find_edges(&c, &rc);
        ev.cost = rec_cost(&c, &rc) + ev.cost_wp;
        if (res->nhist > 0)
            res->hist[res->nhist - 1].cost = ev.cost;
    }
    // inserted on the curve, the extra nodes leave the run as it is
    if (code == FM_OK)
        code = initial_nodes(&c, &cur, err);
    if (code == FM_OK)
        code = fm_traj_copy(&res->initial, &cur, err);
    res->nodes_initial = cur.n;
    if (code == FM_OK)
        stage_done(&c, "initial", &ev, &cur, s0, t0, 1);

    struct {
        const char *name;
        int on;
    } st[4] = {{"mirror", cfg->mirror}, {"reposition", cfg->reposition},
               {"insert", cfg->insert}, {"optimise", cfg->optimize}};
    for (int k = 0; k < 4 && code == FM_OK; k++) {
        if (!st[k].on)
            continue;
        c.stage = res->nstage;
        t0 = fm_now();
        s0 = res->sims;
        double before = ev.cost;
        c.t_stage = fm_now();
        progress(&c, st[k].name, 0, 1);
        if (k == 3 && fm_traj_copy(&res->repositioned, &cur, err) != FM_OK)
            code = FM_FAIL;
        else if (k == 0)
            code = stage_mirror(&c, &cur, &rc, &ev, err);
        else if (k == 1)
            code = reposition(&c, &cur, &rc, &ev, err) < 0 ? FM_FAIL : FM_OK;
        else if (k == 2)
            code = stage_insert(&c, &cur, &rc, &ev, err);
        else
            code = stage_optimise(&c, &cur, &rc, &ev, err);
        if (code == FM_OK && k == 3 && ev.cost < before) {
            // the optimiser's best point may come from a gradient's runs,
            // which skip the surface error
            fm_comp_eval evs;
            code = simulate(&c, &cur, NULL, &evs, 1, err);
            ev.surf_rms = evs.surf_rms, ev.surf_max = evs.surf_max;
        }
        if (code == FM_OK)
            stage_done(&c, st[k].name, &ev, &cur, s0, t0, ev.cost < before);
    }
    if (code == FM_OK && res->repositioned.n == 0)
        code = fm_traj_copy(&res->repositioned, &cur, err);
    res->secs = fm_now() - t_start;
    rec_free(&rc);
    fm_simrun_free(&r0);
    if (code != FM_OK) {
        fm_traj_free(&cur);
        return code;
    }
    *out = cur;
    return FM_OK;
}

void fm_comp_result_free(fm_comp_result *res)
{
    free(res->hist);
    fm_traj_free(&res->initial);
    fm_traj_free(&res->repositioned);
    memset(res, 0, sizeof *res);
}

int fm_comp_evaluate(const fm_simjob *sj, const fm_model *m,
                     const double *param, const fm_traj *nodes,
                     fm_comp_eval *ev, fm_error *err)
{
    fm_comp_cfg cfg;
    fm_comp_cfg_defaults(&cfg);
    fm_comp_result res = {0};
    comp c = {.sj = sj, .m = m, .param = param, .cfg = &cfg, .res = &res,
              .threads = 1, .t_in = NAN, .t_out = NAN, .t_start = fm_now()};
    int code = simulate(&c, nodes, NULL, ev, 1, err);
    fm_comp_result_free(&res);
    return code;
}

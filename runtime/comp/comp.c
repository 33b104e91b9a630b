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
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <nlopt.h>

#include "base/clock.h"
#include "base/lapack.h"
#include "comp/comp.h"

void fm_comp_cfg_defaults(fm_comp_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->mirror = c->reposition = c->insert = c->optimize = 1;
    c->max_reposition = 8;
    c->stall = 0.02;
    c->threshold = 10e-6;
    c->max_insert = 4;
    c->method = FM_COMP_LBFGS;
    c->max_iter = 8;
    c->bound_pos = 0.5e-3;
    c->bound_vel = 5e-3;
    c->fd_pos = 1e-6;
    c->fd_vel = 1e-5;
}

int fm_comp_cfg_check(const fm_comp_cfg *c, fm_error *err)
{
    const char *bad = NULL;
    if (!(c->threshold >= 0))
        bad = "threshold must be >= 0";
    else if (c->max_reposition < 0 || c->max_insert < 0 || c->max_iter < 0)
        bad = "iteration counts must be >= 0";
    else if (!(c->stall >= 0 && c->stall < 1))
        bad = "stall must be in [0, 1)";
    else if (!(c->bound_pos > 0) || !(c->bound_vel > 0))
        bad = "bounds must be > 0 (an empty interval cannot hold a node)";
    else if (!(c->fd_pos > 0 && c->fd_pos < c->bound_pos) ||
             !(c->fd_vel > 0 && c->fd_vel < c->bound_vel))
        bad = "finite-difference steps must be > 0 and inside the bounds";
    else if (!(c->margin >= 0) || c->threads < 0)
        bad = "margin and threads must be >= 0";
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
} comp;

// simulate nodes tr: the cost and statistics into ev, the error of every
// step into rc (may be NULL); surface: also the dexel surface error
static int simulate(const comp *c, const fm_traj *tr, rec *rc,
                    fm_comp_eval *ev, int surface, fm_error *err)
{
    fm_simrun r;
    rec local = {0};
    rec *out = rc ? rc : &local;
    memset(out, 0, sizeof *out);
    int code = fm_simrun_init(&r, c->sj, c->m, tr, err);
    if (code != FM_OK)
        return code;
    memcpy(r.param, c->param, c->m->nparam * sizeof *c->param);
    code = fm_simrun_run(&r, record, out, NULL, err);
    if (code == FM_OK && out->n != r.steps) {
        fm_error_set(err, FM_FAIL, "out of memory (compensation records)");
        code = FM_FAIL;
    }
    if (code == FM_OK) {
        double cost = 0;
        for (long k = 0; k < out->n; k++)
            if (out->in[k]) {
                const double *d = out->dev + 3 * k;
                cost += d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            }
        memset(ev, 0, sizeof *ev);
        ev->cost = cost;
        ev->dev_n = r.dev_n;
        ev->dev_3d = r.dev_3d;
        if (surface) {
            fm_stock_diff diff;
            code = fm_stock_compare(r.stock, r.ideal, &diff, NULL, err);
            ev->surf_rms = diff.all.rms;
            ev->surf_max = diff.all.max_abs;
        }
    }
    fm_simrun_free(&r);
    if (!rc)
        rec_free(&local);
    return code;
}

//---- parallel batches ----

typedef struct batch {
    const comp *c;
    const fm_traj *tr; /* n */
    rec *rc;           /* n, or NULL */
    fm_comp_eval *ev;  /* n */
    fm_error *err;     /* n */
    int n, next;
    pthread_mutex_t lock;
} batch;

static void *batch_worker(void *arg)
{
    batch *b = arg;
    for (;;) {
        pthread_mutex_lock(&b->lock);
        int i = b->next++;
        pthread_mutex_unlock(&b->lock);
        if (i >= b->n)
            return NULL;
        simulate(b->c, &b->tr[i], b->rc ? &b->rc[i] : NULL, &b->ev[i], 0,
                 &b->err[i]);
    }
}

// simulate n node sets on the worker threads; the first error wins
static int run_batch(comp *c, const fm_traj *tr, rec *rc, fm_comp_eval *ev,
                     int n, fm_error *err)
{
    fm_error *errs = calloc(n, sizeof *errs);
    if (!errs) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    batch b = {c, tr, rc, ev, errs, n, 0, PTHREAD_MUTEX_INITIALIZER};
    int nt = c->threads < n ? c->threads : n;
    pthread_t th[64];
    int started = 0;
    for (; started < nt - 1 && started < 64; started++)
        if (pthread_create(&th[started], NULL, batch_worker, &b))
            break;
    batch_worker(&b);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    int code = FM_OK;
    for (int i = 0; i < n && code == FM_OK; i++)
        if (errs[i].code != FM_OK) {
            fm_error_set(err, errs[i].code, "%s", errs[i].msg);
            code = errs[i].code;
        }
    free(errs);
    pthread_mutex_destroy(&b.lock);
    c->res->sims += n;
    for (int i = 0; i < n && code == FM_OK; i++) {
        fm_comp_result *r = c->res;
        if (r->nhist == r->caphist) {
            int cap = r->caphist ? 2 * r->caphist : 64;
            fm_comp_hist *h = realloc(r->hist, cap * sizeof *h);
            if (!h)
                break;
            r->hist = h, r->caphist = cap;
        }
        r->hist[r->nhist++] = (fm_comp_hist){c->stage, ev[i].cost};
    }
    return code;
}

// one simulation, counted
static int sim1(comp *c, const fm_traj *tr, rec *rc, fm_comp_eval *ev,
                fm_error *err)
{
    return run_batch(c, tr, rc, ev, 1, err);
}

static void progress(const comp *c, const char *stage, double done,
                     double total)
{
    fm_progress_report(c->prog, stage, done, total);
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

static int stage_mirror(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                        fm_error *err)
{
    fm_traj cand = {0};
    rec crec = {0};
    fm_comp_eval cev;
    int code = fm_traj_copy(&cand, cur, err);
    for (int i = 0; i < cand.n && code == FM_OK; i++) {
        double e[3];
        dev_at(rc, cand.node[i].t, e);
        mask_task(c, e);
        code = shift_node(&cand, i, e, err);
    }
    if (code == FM_OK)
        code = sim1(c, &cand, &crec, &cev, err);
    int acc = code == FM_OK && cev.cost < ev->cost;
    if (acc)
        take(cur, rc, ev, &cand, &crec, &cev);
    fm_traj_free(&cand);
    rec_free(&crec);
    return code;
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

// Repositioning rounds until the gain stalls; returns the rounds accepted
// (-1 on failure).  A round tries the full move first and then halves it
// (twice at most): where the error varies within a section its mean
// overshoots at the node, and the paper's rule alone can make things
// worse.
static int reposition(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                      fm_error *err)
{
    int kept = 0;
    for (int it = 0; it < c->cfg->max_reposition; it++) {
        int better = 0;
        double gain = 0;
        for (double alpha = 1; alpha > 0.2 && !better; alpha *= 0.5) {
            fm_traj cand = {0};
            rec crec = {0};
            fm_comp_eval cev;
            if (moved_nodes(c, cur, rc, alpha, &cand, err) != FM_OK ||
                sim1(c, &cand, &crec, &cev, err) != FM_OK) {
                fm_traj_free(&cand);
                rec_free(&crec);
                return -1;
            }
            if (cev.cost < ev->cost) {
                better = 1;
                gain = 1 - cev.cost / ev->cost;
                take(cur, rc, ev, &cand, &crec, &cev);
                kept++;
            }
            fm_traj_free(&cand);
            rec_free(&crec);
        }
        progress(c, "reposition", it + 1, c->cfg->max_reposition);
        if (!better || gain < c->cfg->stall)
            break;
    }
    return kept;
}

// the largest in-matter error and its time
// (away from the nodes: a node cannot be inserted where one is)
static double worst(const rec *r, const fm_traj *tr, double *t)
{
    double best = -1, gap = r->n > 1 ? 10 * (r->t[1] - r->t[0]) : 0;
    int j = 0;
    for (long k = 0; k < r->n; k++)
        if (r->in[k]) {
            while (j + 1 < tr->n && tr->node[j + 1].t <= r->t[k])
                j++;
            if (fabs(r->t[k] - tr->node[j].t) < gap ||
                (j + 1 < tr->n && fabs(tr->node[j + 1].t - r->t[k]) < gap))
                continue;
            const double *d = r->dev + 3 * k;
            double v = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (v > best)
                best = v, *t = r->t[k];
        }
    return best;
}

static int stage_insert(comp *c, fm_traj *cur, rec *rc, fm_comp_eval *ev,
                        fm_error *err)
{
    for (int added = 0; added < c->cfg->max_insert; added++) {
        double t = 0;
        if (worst(rc, cur, &t) <= c->cfg->threshold)
            break;
        fm_traj cand = {0};
        rec crec = {0};
        fm_comp_eval cev = *ev;
        int idx;
        if (fm_traj_copy(&cand, cur, err) != FM_OK)
            return FM_FAIL;
        int n0 = cand.n;
        if (fm_traj_insert(&cand, t, &idx, err) != FM_OK || cand.n == n0) {
            fm_traj_free(&cand);
            fm_error_reset(err);
            break; // a node is already there, or it cannot be inserted
        }
        // the insertion leaves the curve unchanged; the new node then
        // mirrors the error at its time, the fix where it is largest
        double e[3];
        dev_at(rc, t, e);
        mask_task(c, e);
        if (shift_node(&cand, idx, e, err) != FM_OK ||
            sim1(c, &cand, &crec, &cev, err) != FM_OK) {
            fm_traj_free(&cand);
            rec_free(&crec);
            return FM_FAIL;
        }
        if (reposition(c, &cand, &crec, &cev, err) < 0) {
            fm_traj_free(&cand);
            rec_free(&crec);
            return FM_FAIL;
        }
        progress(c, "insert", added + 1, c->cfg->max_insert);
        int better = cev.cost < ev->cost;
        if (better) {
            take(cur, rc, ev, &cand, &crec, &cev);
            c->res->nodes_added++;
        }
        fm_traj_free(&cand);
        rec_free(&crec);
        if (!better)
            break;
    }
    return FM_OK;
}

//---- stage 4 ----

/* the design variables: position and velocity components of the nodes
 * that bound a section in matter */
typedef struct var {
    int node, comp; /* comp 0-2: p[comp]; 3-5: v[comp - 3] */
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
        else
            nd.v[k - 3] = x[j];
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
    o->v = calloc(6 * tr->n + 1, sizeof *o->v);
    o->x = calloc(6 * tr->n + 1, sizeof *o->x);
    if (!o->v || !o->x) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    for (int i = 0; i < tr->n; i++) {
        double e[3];
        double ta = i > 0 ? tr->node[i - 1].t : -INFINITY;
        double tb = i + 1 < tr->n ? tr->node[i + 1].t : INFINITY;
        if (!section_mean(rc, ta, tb, e))
            continue; // moves nothing in matter
        for (int a = 0; a < na; a++)
            for (int pv = 0; pv < 2; pv++) {
                var *v = &o->v[o->nv];
                v->node = i;
                v->comp = ax[a] + 3 * pv;
                double x0 = pv ? tr->node[i].v[ax[a]] : tr->node[i].p[ax[a]];
                double b = pv ? c->cfg->bound_vel : c->cfg->bound_pos;
                v->lo = x0 - b, v->hi = x0 + b;
                v->h = pv ? c->cfg->fd_vel : c->cfg->fd_pos;
                o->x[o->nv++] = x0;
            }
    }
    return FM_OK;
}

// cost at x and, if g, its gradient by forward differences: nv + 1
// simulations in one parallel batch; J (GN) receives the sensitivities
static int cost_and_grad(opt *o, const double *x, double *f, double *g,
                         fm_error *err)
{
    int n = g ? o->nv + 1 : 1;
    fm_traj *tr = calloc(n, sizeof *tr);
    rec *rc = calloc(n, sizeof *rc);
    fm_comp_eval *ev = calloc(n, sizeof *ev);
    double *xp = malloc((o->nv + 1) * sizeof *xp);
    int code = tr && rc && ev && xp ? FM_OK : FM_FAIL;
    if (code != FM_OK)
        fm_error_set(err, FM_FAIL, "out of memory");
    for (int i = 0; i < n && code == FM_OK; i++) {
        memcpy(xp, x, o->nv * sizeof *xp);
        if (i > 0)
            xp[i - 1] += o->v[i - 1].h;
        code = apply(o, xp, &tr[i], err);
    }
    if (code == FM_OK)
        code = run_batch(o->c, tr, rc, ev, n, err);
    if (code == FM_OK) {
        *f = ev[0].cost;
        o->evals++;
        for (int j = 0; g && j < o->nv; j++)
            g[j] = (ev[j + 1].cost - ev[0].cost) / o->v[j].h;
        if (g && o->J) { // residual sensitivities, in-matter steps only
            rec_free(&o->base_rec);
            o->base_rec = rc[0];
            // the base run stays in rc[0] for the best-so-far test below:
            // copy its arrays rather than share them
            rc[0].t = malloc(rc[0].n * sizeof *rc[0].t);
            rc[0].dev = malloc(3 * rc[0].n * sizeof *rc[0].dev);
            rc[0].in = malloc(rc[0].n ? rc[0].n : 1);
            if (!rc[0].t || !rc[0].dev || !rc[0].in) {
                fm_error_set(err, FM_FAIL, "out of memory");
                code = FM_FAIL;
                rc[0].n = 0;
            } else {
                memcpy(rc[0].t, o->base_rec.t, rc[0].n * sizeof *rc[0].t);
                memcpy(rc[0].dev, o->base_rec.dev,
                       3 * rc[0].n * sizeof *rc[0].dev);
                memcpy(rc[0].in, o->base_rec.in, rc[0].n);
            }
            for (int j = 0; j < o->nv; j++) {
                long r = 0;
                for (long k = 0; k < rc[0].n; k++)
                    if (rc[0].in[k])
                        for (int a = 0; a < 3; a++, r++)
                            o->J[j * o->nres + r] =
                                (rc[j + 1].dev[3 * k + a] -
                                 rc[0].dev[3 * k + a]) / o->v[j].h;
            }
        }
        if (ev[0].cost < o->best_ev.cost) { // keep the best nodes seen
            fm_traj_free(&o->best);
            o->best = tr[0];
            memset(&tr[0], 0, sizeof tr[0]);
            rec_free(&o->best_rec);
            o->best_rec = rc[0];
            memset(&rc[0], 0, sizeof rc[0]);
            o->best_ev = ev[0];
        }
    }
    for (int i = 0; tr && i < n; i++)
        fm_traj_free(&tr[i]);
    for (int i = 0; rc && i < n; i++)
        rec_free(&rc[i]);
    free(tr), free(rc), free(ev), free(xp);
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
        progress(o->c, "optimise", o->evals, o->c->cfg->max_iter);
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
            if (br->in[k])
                for (int a = 0; a < 3; a++)
                    r[k2++] = br->dev[3 * k + a];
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
        progress(o->c, "optimise", it + 1, o->c->cfg->max_iter);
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
    comp c = {sj, m, param, cfg, &res, NULL,
              cfg->threads ? cfg->threads : (int)(nc > 0 ? nc : 1), 0};
    opt o = {.c = &c, .base = nodes, .err = err};
    rec rc = {0};
    fm_comp_eval ev;
    fm_traj *tr = NULL;
    fm_comp_eval *evs = NULL;
    int code = sim1(&c, nodes, &rc, &ev, err);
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
            code = run_batch(&c, tr, NULL, evs, n, err);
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
    return code;
}

//---- the initial nodes ----

// nodes around the entry into and the exit from the material and one in
// the middle of the cut (paper section 4), from the ideal engagement
static int initial_nodes(comp *c, fm_traj *tr, const rec *rc, fm_error *err)
{
    double t_in = NAN, t_out = NAN;
    for (long k = 0; k < rc->n; k++)
        if (rc->in[k]) {
            if (isnan(t_in))
                t_in = rc->t[k];
            t_out = rc->t[k];
        }
    if (isnan(t_in))
        return FM_OK; // never in matter: nothing to compensate
    const fm_job *j = &c->sj->job;
    double feed = j->mill.tool.teeth * j->feed_per_tooth * j->rpm / 60;
    double margin = c->cfg->margin > 0 ? c->cfg->margin
                                       : j->mill.tool.diameter / 2;
    double dt = margin / feed;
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
    comp c = {sj, m, param, cfg, res, prog,
              cfg->threads ? cfg->threads : (int)(nc > 0 ? nc : 1), 0};
    fm_traj cur = {0};
    rec rc = {0};
    fm_comp_eval ev;
    int code;
    // the path's own nodes: those fm_simrun builds from the job
    fm_simrun r0;
    if ((code = fm_simrun_init(&r0, sj, m, NULL, err)) != FM_OK)
        return code;
    code = fm_traj_copy(&cur, &r0.traj, err);
    fm_simrun_free(&r0);
    double t0 = fm_now();
    long s0 = 0;
    if (code == FM_OK)
        code = sim1(&c, &cur, &rc, &ev, err);
    if (code == FM_OK)
        code = initial_nodes(&c, &cur, &rc, err);
    if (code == FM_OK)
        code = fm_traj_copy(&res->initial, &cur, err);
    if (code == FM_OK) {
        // the run itself, once more, with the surface error
        fm_comp_eval ev0;
        code = simulate(&c, &cur, NULL, &ev0, 1, err);
        ev.surf_rms = ev0.surf_rms, ev.surf_max = ev0.surf_max;
    }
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
        if (code == FM_OK) {
            fm_comp_eval evs;
            code = simulate(&c, &cur, NULL, &evs, 1, err); // surface error
            ev.surf_rms = evs.surf_rms, ev.surf_max = evs.surf_max;
        }
        if (code == FM_OK)
            stage_done(&c, st[k].name, &ev, &cur, s0, t0, ev.cost < before);
    }
    if (code == FM_OK && res->repositioned.n == 0)
        code = fm_traj_copy(&res->repositioned, &cur, err);
    res->secs = fm_now() - t_start;
    rec_free(&rc);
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
    comp c = {sj, m, param, &cfg, &res, NULL, 1, 0};
    int code = simulate(&c, nodes, NULL, ev, 1, err);
    fm_comp_result_free(&res);
    return code;
}
